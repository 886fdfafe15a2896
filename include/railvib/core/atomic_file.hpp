// Atomic file writing: the content goes to a temporary file beside the target (same
// directory, so the same file system), which is then renamed over the target, so a
// reader never sees a half-written file and a failed write leaves none behind. The
// one implementation of the write-then-rename that the outputs (io/atomic_file.hpp)
// and the disk caches (soil/greens_cache.hpp) use.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string_view>

namespace railvib {

/// Writes what `write` puts on the stream to `path` atomically: into a temporary file
/// `.<name>.tmp.<pid>.<n>` in the target's directory (created if missing), flushed and
/// renamed over `path`. If `write` throws, or the stream fails, or the rename fails, the
/// temporary file is removed and `path` is left as it was: `write`'s exception
/// propagates; the others throw std::runtime_error naming the path.
void WriteFileAtomicWith(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

/// WriteFileAtomicWith for content already in memory.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

}  // namespace railvib
