// On-disk cache files for Green's function tables; see greens_cache.hpp.
#include "railvib/soil/greens_cache.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string_view>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "railvib/core/atomic_file.hpp"

namespace railvib::soil {

std::string DefaultGreensCacheDir() {
  auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v ? std::string(v) : std::string();
  };
  if (const std::string d = env("RAILVIB_CACHE_DIR"); !d.empty()) return d;
  if (const std::string x = env("XDG_CACHE_HOME"); !x.empty()) return x + "/railvib";
  if (const std::string h = env("HOME"); !h.empty()) return h + "/.cache/railvib";
  return {};
}

std::string GreensCachePath(const std::string& dir, std::uint64_t key) {
  char name[64];
  std::snprintf(name, sizeof name, "greens-%016llx.bin", static_cast<unsigned long long>(key));
  return (std::filesystem::path(dir) / name).string();
}

CacheBytes::~CacheBytes() {
  if (addr_) ::munmap(addr_, size_);
}

std::optional<CacheBytes> ReadCacheFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct stat st {};
  std::optional<CacheBytes> out;
  if (::fstat(fd, &st) == 0 && st.st_size > 0) {
    const auto size = static_cast<std::size_t>(st.st_size);
    void* addr = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (addr != MAP_FAILED) out.emplace(addr, size);
  }
  ::close(fd);
  return out;
}

bool WriteCacheFileAtomic(const std::string& path, const std::vector<char>& bytes) {
  // A cache that cannot be written is only slower next time: the failure is not an error.
  try {
    WriteFileAtomic(path, std::string_view(bytes.data(), bytes.size()));  // core/atomic_file.hpp
    return true;
  } catch (const std::runtime_error&) {
    return false;
  }
}

std::uint64_t Fnv1a(const void* data, std::size_t n, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::uint64_t WordChecksum(const char* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull ^ n;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, data + i, 8);
    h = (h ^ w) * 0x100000001b3ull;
    h ^= h >> 29;
  }
  return Fnv1a(data + i, n - i, h);
}

}  // namespace railvib::soil
