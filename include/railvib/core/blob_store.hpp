// A store of named byte blobs: where the physics keeps the tables that a later process
// may reuse instead of rebuilding them (the Green's tables, soil/greens_table.hpp; the
// screening's transfers, screening/transfer_cache.hpp). The physics sees only this
// interface and never the file system; io/directory_store.hpp implements it on a
// directory ($RAILVIB_CACHE_DIR, ...).
//
// Which store is used. A settings struct may name its own (GreensTableSettings::store,
// ScreeningSettings::store); otherwise the program's default store is used, which the
// program installs once at start-up (SetDefaultBlobStore: the CLI, the Python module,
// the tests and the benchmarks install io's directory store). With none installed the
// tables are built in every process: the results are the same either way.
//
// Contract. Names are file-name-safe (letters, digits, '-', '.'). Load returns the bytes
// last saved under the name, or nothing; Save is atomic (a concurrent Load sees the old
// blob, none, or the new one whole) and a failure to save is not an error (the table
// is only rebuilt next time). The callers check what they load (a checksum and the full
// key text in every blob): a store may return anything.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>

namespace railvib {

/// Bytes loaded from a store, kept alive by their owner (e.g. a memory mapping).
class Blob {
 public:
  Blob(std::shared_ptr<const void> owner, std::span<const char> bytes) : owner_(std::move(owner)), bytes_(bytes) {}
  const char* data() const { return bytes_.data(); }
  std::size_t size() const { return bytes_.size(); }
  operator std::span<const char>() const { return bytes_; }

 private:
  std::shared_ptr<const void> owner_;
  std::span<const char> bytes_;
};

class BlobStore {
 public:
  virtual ~BlobStore() = default;
  /// The blob saved under `name`, or nullopt if there is none or it cannot be read.
  virtual std::optional<Blob> Load(const std::string& name) const = 0;
  /// Saves `bytes` under `name`, atomically; false (and nothing half-written) on failure.
  virtual bool Save(const std::string& name, std::span<const char> bytes) const = 0;
  /// Where the blobs are, for messages (e.g. the directory).
  virtual std::string Where() const = 0;
};

/// Installs the program's default store (nullptr: none). Thread-safe; meant for start-up.
void SetDefaultBlobStore(std::shared_ptr<const BlobStore> store);
/// The program's default store, or nullptr if none is installed.
std::shared_ptr<const BlobStore> DefaultBlobStore();

}  // namespace railvib
