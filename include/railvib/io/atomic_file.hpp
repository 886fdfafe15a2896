// Atomic file output: content goes to a temporary file in the target's
// directory, which is then renamed over the target, so a reader never sees a
// half-written file and a failed run leaves no partial output.
#pragma once

#include <filesystem>
#include <string_view>

namespace railvib::io {

/// Writes `content` to `path` atomically (temp file + rename). Creates the
/// parent directory if needed. @throws ConfigError if `path` is a directory,
/// std::runtime_error naming the path if the write fails.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

/// Reads a whole text file. @throws ConfigError naming the path if unreadable.
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace railvib::io
