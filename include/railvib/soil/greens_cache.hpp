// On-disk cache of Green's function tables: the only file I/O of the physics layer.
//
// Files are opaque byte blobs named by their key; the table code (greens_table.cpp)
// serialises, validates and rejects them. Writes are atomic: the bytes go to a unique
// temporary file in the cache directory, which is then renamed over the final name, so a
// reader sees either no file or a complete one. Failures to read or write are not
// errors: the table is rebuilt (and the write silently skipped).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace railvib::soil {

/// $RAILVIB_CACHE_DIR if set and non-empty, else $XDG_CACHE_HOME/railvib, else
/// $HOME/.cache/railvib; empty if none of these is available.
std::string DefaultGreensCacheDir();

/// Full path of the cache file of `key` in `dir`: <dir>/greens-<16 hex digits>.bin.
std::string GreensCachePath(const std::string& dir, std::uint64_t key);

/// A cache file mapped read-only into memory: read without a copy. The mapping outlives
/// a rename of a newer file over the same name (the writers never change a file in place).
class CacheBytes {
 public:
  CacheBytes() = default;
  CacheBytes(void* addr, std::size_t size) : addr_(addr), size_(size) {}
  ~CacheBytes();
  CacheBytes(CacheBytes&& o) noexcept : addr_(std::exchange(o.addr_, nullptr)), size_(std::exchange(o.size_, 0)) {}
  CacheBytes& operator=(CacheBytes&& o) noexcept {
    std::swap(addr_, o.addr_);
    std::swap(size_, o.size_);
    return *this;
  }
  const char* data() const { return static_cast<const char*>(addr_); }
  std::size_t size() const { return size_; }
  operator std::span<const char>() const { return {data(), size_}; }

 private:
  void* addr_ = nullptr;
  std::size_t size_ = 0;
};

/// The whole file, or nullopt if it cannot be read.
std::optional<CacheBytes> ReadCacheFile(const std::string& path);

/// Creates the directory if needed, writes to a temporary file and renames it to path.
/// @returns false (and leaves no temporary file) on any failure.
bool WriteCacheFileAtomic(const std::string& path, const std::vector<char>& bytes);

/// 64-bit FNV-1a hash of n bytes (cache keys), continuing from h.
std::uint64_t Fnv1a(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ull);

/// Checksum of a cache file body: FNV-style mixing of 8-byte words (the byte-wise FNV-1a
/// runs at ~1 ns/byte, too slow for the 20 ms load target on ~10 MB).
std::uint64_t WordChecksum(const char* data, std::size_t n);


/// Appends trivially copyable values and arrays to a cache file's bytes.
class CacheWriter {
 public:
  template <class T>
  void Put(const T& v) {
    PutRaw(&v, 1);
  }
  /// n elements, without their count.
  template <class T>
  void PutRaw(const T* data, std::size_t n) {
    const auto* p = reinterpret_cast<const char*>(data);
    bytes.insert(bytes.end(), p, p + n * sizeof(T));
  }
  /// The count, then the n elements (CacheReader::GetCounted).
  template <class T>
  void PutCounted(const T* data, std::size_t n) {
    Put<std::uint64_t>(n);
    PutRaw(data, n);
  }
  std::vector<char> bytes;
};

/// Reads a cache file's bytes; every read is bounds-checked, and ok() turns false on the
/// first that runs past the end (the values read after it are zero or empty).
class CacheReader {
 public:
  explicit CacheReader(std::span<const char> bytes, std::size_t pos = 0) : b_(bytes), pos_(pos) {}
  template <class T>
  T Get() {
    T v{};
    if (ok_ && sizeof(T) <= b_.size() - pos_) {
      std::memcpy(&v, b_.data() + pos_, sizeof(T));
      pos_ += sizeof(T);
    } else {
      ok_ = false;
    }
    return v;
  }
  /// n elements into `out` (anything with resize(n) and data()).
  template <class V>
  void GetRaw(V& out, std::size_t n) {
    using T = std::remove_cvref_t<decltype(*out.data())>;
    if (!ok_ || n > (b_.size() - pos_) / sizeof(T)) {
      ok_ = false;
      return;
    }
    out.resize(static_cast<decltype(out.size())>(n));
    std::memcpy(static_cast<void*>(out.data()), b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  /// What CacheWriter::PutCounted wrote.
  template <class V>
  void GetCounted(V& out) {
    GetRaw(out, static_cast<std::size_t>(Get<std::uint64_t>()));
  }
  /// The next n bytes, not copied.
  std::span<const char> View(std::size_t n) {
    if (!ok_ || n > b_.size() - pos_) {
      ok_ = false;
      return {};
    }
    pos_ += n;
    return b_.subspan(pos_ - n, n);
  }
  bool ok() const { return ok_; }
  bool at_end() const { return ok_ && pos_ == b_.size(); }
  std::size_t pos() const { return pos_; }

 private:
  std::span<const char> b_;
  std::size_t pos_;
  bool ok_ = true;
};

}  // namespace railvib::soil
