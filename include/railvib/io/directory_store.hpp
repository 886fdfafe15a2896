// The store of the physics' reusable tables (core/blob_store.hpp) on a directory: one
// file <dir>/<name> per blob, read through a read-only memory mapping (no copy; the
// mapping outlives a newer file renamed over the same name, since the writers never
// change a file in place) and written atomically (core/atomic_file.hpp: a temporary file
// in the directory, renamed over the name; the directory is created if needed).
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>

#include "railvib/core/blob_store.hpp"

namespace railvib::io {

class DirectoryStore final : public BlobStore {
 public:
  explicit DirectoryStore(std::string dir) : dir_(std::move(dir)) {}
  std::optional<Blob> Load(const std::string& name) const override;
  bool Save(const std::string& name, std::span<const char> bytes) const override;
  std::string Where() const override { return dir_; }
  /// The file that holds `name`'s blob.
  std::string PathOf(const std::string& name) const;

 private:
  std::string dir_;
};

/// $RAILVIB_CACHE_DIR if set and non-empty, else $XDG_CACHE_HOME/railvib, else
/// $HOME/.cache/railvib; empty if none of these is available.
std::string DefaultCacheDir();

/// A DirectoryStore on DefaultCacheDir(), the directory taken from the environment at each
/// Load and Save (so a program, or a Python session, may set RAILVIB_CACHE_DIR later);
/// with no such directory every Load misses and every Save fails.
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
