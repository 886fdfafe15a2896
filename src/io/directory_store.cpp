#include "railvib/io/directory_store.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <vector>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "railvib/core/atomic_file.hpp"
#include "railvib/core/error.hpp"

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

// Fraction of the limit a trim goes down to, so that not every Save past it trims again.
constexpr double kTrimTarget = 0.8;

// Removes the least recently used store files of `dir` until they total at most
// kTrimTarget * max_bytes, keeping `keep` (file comment of the header).
void Trim(const std::string& dir, std::uint64_t max_bytes, const std::string& keep) {
  namespace fs = std::filesystem;
  struct File {
    fs::path path;
    std::uint64_t size;
    fs::file_time_type used;
  };
  std::vector<File> files;
  std::uint64_t total = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (!IsStoreFile(name)) continue;
    std::error_code fe;
    const auto size = e.file_size(fe);
    const auto used = e.last_write_time(fe);
    if (fe) continue;  // removed meanwhile
    files.push_back({e.path(), size, used});
    total += size;
  }
  if (ec || total <= max_bytes) return;
  std::sort(files.begin(), files.end(), [](const File& a, const File& b) { return a.used < b.used; });
  const auto target = static_cast<std::uint64_t>(kTrimTarget * static_cast<double>(max_bytes));
  for (const File& f : files) {
    if (total <= target) break;
    if (f.path.filename() == keep) continue;
    std::error_code re;
    if (fs::remove(f.path, re) || !re) total -= f.size;  // gone: by us or by another process
  }
}

}  // namespace

bool IsStoreFile(const std::string& filename) {
  const auto dash = filename.find('-');
  constexpr std::size_t kHexDigits = 16;
  if (dash == std::string::npos || dash == 0 || filename.size() != dash + 1 + kHexDigits + 4) return false;
  for (std::size_t i = 0; i < dash; ++i)
    if (filename[i] < 'a' || filename[i] > 'z') return false;
  for (std::size_t i = dash + 1; i < dash + 1 + kHexDigits; ++i)
    if (!std::isxdigit(static_cast<unsigned char>(filename[i])) || std::isupper(static_cast<unsigned char>(filename[i])))
      return false;
  return filename.compare(dash + 1 + kHexDigits, 4, ".bin") == 0;
}

std::uint64_t CacheSizeLimit() {
  constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;
  const char* v = std::getenv("RAILVIB_CACHE_MAX_GB");
  if (!v || !*v) return static_cast<std::uint64_t>(kDefaultCacheLimitGiB * kGiB);
  char* end = nullptr;
  const double gb = std::strtod(v, &end);
  constexpr double kMaxGiB = 1e6;
  if (end == v || *end != '\0' || !std::isfinite(gb) || gb < 0.0 || gb > kMaxGiB)
    throw ConfigError("environment variable RAILVIB_CACHE_MAX_GB = '" + std::string(v) +
                      "': expected the cache's size limit in GiB, a number in [0, 1e6] (0: no limit; unset: " +
                      std::to_string(static_cast<int>(kDefaultCacheLimitGiB)) + ")");
  return static_cast<std::uint64_t>(gb * kGiB);
}

std::string DirectoryStore::PathOf(const std::string& name) const { return (std::filesystem::path(dir_) / name).string(); }

std::optional<Blob> DirectoryStore::Load(const std::string& name) const {
  const std::string path = PathOf(name);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct stat st {};
  std::optional<Blob> out;
  // A use: the size limit removes the least recently used files first (header comment).
  if (max_bytes_ > 0) (void)::futimens(fd, nullptr);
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
    if (max_bytes_ > 0) Trim(dir_, max_bytes_, name);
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

namespace {
std::uint64_t LimitOrDefault() {
  try {
    return CacheSizeLimit();
  } catch (const ConfigError&) {  // refused by the CLI before it runs (header comment)
    return static_cast<std::uint64_t>(kDefaultCacheLimitGiB * 1024.0 * 1024.0 * 1024.0);
  }
}
}  // namespace

std::optional<Blob> CacheDirectoryStore::Load(const std::string& name) const {
  const std::string dir = DefaultCacheDir();
  if (dir.empty()) return std::nullopt;
  return DirectoryStore(dir, LimitOrDefault()).Load(name);
}

bool CacheDirectoryStore::Save(const std::string& name, std::span<const char> bytes) const {
  const std::string dir = DefaultCacheDir();
  return !dir.empty() && DirectoryStore(dir, LimitOrDefault()).Save(name, bytes);
}

void InstallDefaultStore() { SetDefaultBlobStore(std::make_shared<const CacheDirectoryStore>()); }

}  // namespace railvib::io
