// The byte format of the soil's reusable tables (the Green's tables, greens_table.hpp;
// the screening's transfers reuse it): what a table writes into a blob of the program's
// store and reads back (core/blob_store.hpp; the store itself, e.g. a directory, is io's).
// Blobs are named by a hash of their key; each holds its full key text and a checksum,
// which the table code checks before it trusts a blob (a store may return anything).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace railvib::soil {

/// The blob name of a Green's table: greens-<16 hex digits of its key hash>.bin.
std::string GreensBlobName(std::uint64_t key);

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
