// The store of the physics' reusable tables (core/blob_store.hpp) on a directory: one
// file <dir>/<name> per blob, read through a read-only memory mapping (no copy; the
// mapping outlives a newer file renamed over the same name, since the writers never
// change a file in place) and written atomically (core/atomic_file.hpp: a temporary file
// in the directory, renamed over the name; the directory is created if needed).
//
// Size limit. With a limit, each Save that leaves the store's files (names
// <kind>-<16 hex digits>.bin, as the Green's tables and the transfers are named; other
// files in the directory are neither counted nor touched) above it removes the least
// recently used ones (by modification time, which a Load refreshes) down to 80 % of it,
// never the file just written. Removing a file that another process has mapped is safe:
// its mapping stays; a process that looks for it next rebuilds it.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "railvib/core/blob_store.hpp"

namespace railvib::io {

class DirectoryStore final : public BlobStore {
 public:
  /// max_bytes: the size limit of the store's files (file comment); 0: none.
  explicit DirectoryStore(std::string dir, std::uint64_t max_bytes = 0) : dir_(std::move(dir)), max_bytes_(max_bytes) {}
  std::optional<Blob> Load(const std::string& name) const override;
  bool Save(const std::string& name, std::span<const char> bytes) const override;
  std::string Where() const override { return dir_; }
  /// The file that holds `name`'s blob.
  std::string PathOf(const std::string& name) const;

 private:
  std::string dir_;
  std::uint64_t max_bytes_ = 0;
};

/// Whether `filename` is one of the store's files: <kind>-<16 hex digits>.bin, kind in a-z.
bool IsStoreFile(const std::string& filename);

/// The cache's default size limit, 10 GiB: a few hundred sites' tables and transfers.
inline constexpr double kDefaultCacheLimitGiB = 10.0;

/// The cache's size limit [bytes]: $RAILVIB_CACHE_MAX_GB GiB if set (a number >= 0; 0: no
/// limit), else kDefaultCacheLimitGiB. @throws ConfigError naming the variable, its value
/// and the allowed range if it is not such a number.
std::uint64_t CacheSizeLimit();

/// $RAILVIB_CACHE_DIR if set and non-empty, else $XDG_CACHE_HOME/railvib, else
/// $HOME/.cache/railvib; empty if none of these is available.
std::string DefaultCacheDir();

/// A DirectoryStore on DefaultCacheDir() with the limit CacheSizeLimit(), both taken from
/// the environment at each Load and Save (so a program, or a Python session, may set
/// RAILVIB_CACHE_DIR later; a bad RAILVIB_CACHE_MAX_GB leaves the default limit here, and
/// the CLI refuses it before it runs); with no such directory every Load misses and every
/// Save fails.
class CacheDirectoryStore final : public BlobStore {
 public:
  std::optional<Blob> Load(const std::string& name) const override;
  bool Save(const std::string& name, std::span<const char> bytes) const override;
  std::string Where() const override { return DefaultCacheDir(); }
};

/// Installs a CacheDirectoryStore as the program's default store (SetDefaultBlobStore):
/// what the CLI, the Python module, the tests and the benchmarks do at start-up.
void InstallDefaultStore();

}  // namespace railvib::io
