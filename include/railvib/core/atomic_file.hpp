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

/// Produces `path` atomically with a writer given a path rather than a stream (e.g.
/// another program): `produce(tmp)` writes the temporary file
/// `.<name>.tmp.<pid>.<n><extension>` in the target's directory (created if missing; the
/// target's extension kept, for writers that choose a format by it), which is then renamed
/// over `path`. If `produce` throws, or the rename fails, the temporary file is removed and
/// `path` is left as it was: `produce`'s exception propagates; a failed rename throws
/// std::runtime_error naming both paths.
void ProduceFileAtomic(const std::filesystem::path& path,
                       const std::function<void(const std::filesystem::path& tmp)>& produce);

/// Writes what `write` puts on the stream to `path` atomically (ProduceFileAtomic): into
/// the temporary file, flushed and renamed over `path`. If `write` throws, or the stream
/// fails, or the rename fails, the temporary file is removed and `path` is left as it was:
/// `write`'s exception propagates; the others throw std::runtime_error naming the path.
void WriteFileAtomicWith(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

/// WriteFileAtomicWith for content already in memory.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

}  // namespace railvib
