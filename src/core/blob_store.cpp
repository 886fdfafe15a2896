#include "railvib/core/blob_store.hpp"

#include <mutex>

namespace railvib {
namespace {

std::mutex& DefaultMutex() {
  static std::mutex m;
  return m;
}
std::shared_ptr<const BlobStore>& DefaultStore() {
  static std::shared_ptr<const BlobStore> s;
  return s;
}

}  // namespace

void SetDefaultBlobStore(std::shared_ptr<const BlobStore> store) {
  const std::lock_guard lock(DefaultMutex());
  DefaultStore() = std::move(store);
}

std::shared_ptr<const BlobStore> DefaultBlobStore() {
  const std::lock_guard lock(DefaultMutex());
  return DefaultStore();
}

}  // namespace railvib
