#include "railvib/io/directory_store.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string_view>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "railvib/core/atomic_file.hpp"

namespace railvib::io {
namespace {

// A read-only mapping of a whole file, unmapped with its last Blob.
struct Mapping {
  void* addr = nullptr;
  std::size_t size = 0;
  Mapping(void* a, std::size_t s) : addr(a), size(s) {}
  Mapping(const Mapping&) = delete;
  Mapping& operator=(const Mapping&) = delete;
  ~Mapping() { ::munmap(addr, size); }
};

}  // namespace

std::string DirectoryStore::PathOf(const std::string& name) const { return (std::filesystem::path(dir_) / name).string(); }

std::optional<Blob> DirectoryStore::Load(const std::string& name) const {
  const std::string path = PathOf(name);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct stat st {};
  std::optional<Blob> out;
  if (::fstat(fd, &st) == 0 && st.st_size > 0) {
    const auto size = static_cast<std::size_t>(st.st_size);
    void* addr = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (addr != MAP_FAILED) {
      auto mapping = std::make_shared<const Mapping>(addr, size);
      out.emplace(mapping, std::span<const char>(static_cast<const char*>(addr), size));
    }
  }
  ::close(fd);
  return out;
}

bool DirectoryStore::Save(const std::string& name, std::span<const char> bytes) const {
  // A store that cannot be written is only slower next time: the failure is not an error.
  try {
    WriteFileAtomic(PathOf(name), std::string_view(bytes.data(), bytes.size()));  // core/atomic_file.hpp
    return true;
  } catch (const std::runtime_error&) {  // std::filesystem::filesystem_error among them
    return false;
  }
}

std::string DefaultCacheDir() {
  auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v ? std::string(v) : std::string();
  };
  if (const std::string d = env("RAILVIB_CACHE_DIR"); !d.empty()) return d;
  if (const std::string x = env("XDG_CACHE_HOME"); !x.empty()) return x + "/railvib";
  if (const std::string h = env("HOME"); !h.empty()) return h + "/.cache/railvib";
  return {};
}

std::optional<Blob> CacheDirectoryStore::Load(const std::string& name) const {
  const std::string dir = DefaultCacheDir();
  if (dir.empty()) return std::nullopt;
  return DirectoryStore(dir).Load(name);
}

bool CacheDirectoryStore::Save(const std::string& name, std::span<const char> bytes) const {
  const std::string dir = DefaultCacheDir();
  return !dir.empty() && DirectoryStore(dir).Save(name, bytes);
}

void InstallDefaultStore() { SetDefaultBlobStore(std::make_shared<const CacheDirectoryStore>()); }

}  // namespace railvib::io
