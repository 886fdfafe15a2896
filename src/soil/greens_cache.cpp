// The byte format of the soil's reusable tables; see greens_cache.hpp.
#include "railvib/soil/greens_cache.hpp"

#include <cstdio>
#include <cstring>

namespace railvib::soil {

std::string GreensBlobName(std::uint64_t key) {
  char name[64];
  std::snprintf(name, sizeof name, "greens-%016llx.bin", static_cast<unsigned long long>(key));
  return name;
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
