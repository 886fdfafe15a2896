#include "transfer_cache.hpp"

#include <cstdio>
#include <cstring>
#include <sstream>

#include "railvib/core/archive.hpp"
#include "railvib/soil/greens_cache.hpp"
#include "railvib/soil/greens_function.hpp"

namespace railvib::screening::internal {
namespace {

constexpr char kMagic[8] = {'R', 'V', 'X', 'F', 'E', 'R', '0', '1'};

std::string BlobName(const std::string& key) {
  char name[64];
  std::snprintf(name, sizeof name, "transfer-%016llx.bin",
                static_cast<unsigned long long>(soil::Fnv1a(key.data(), key.size())));
  return name;
}

/// magic, key text, body, checksum of all before it.
void WriteFile(const BlobStore& store, const std::string& key, soil::CacheWriter body) {
  soil::CacheWriter w;
  w.bytes.reserve(body.bytes.size() + key.size() + 64);
  w.PutRaw(kMagic, sizeof kMagic);
  w.PutCounted(key.data(), key.size());
  w.PutCounted(body.bytes.data(), body.bytes.size());
  body.bytes = {};
  w.Put<std::uint64_t>(soil::WordChecksum(w.bytes.data(), w.bytes.size()));
  store.Save(BlobName(key), w.bytes);
}

/// The file of `key`, if it exists, is whole and is that key's, and where its body starts.
struct CacheFile {
  Blob bytes;
  std::span<const char> body;
};
std::optional<CacheFile> ReadFile(const BlobStore& store, const std::string& key) {
  auto bytes = store.Load(BlobName(key));
  if (!bytes || bytes->size() < sizeof kMagic + 8 || std::memcmp(bytes->data(), kMagic, sizeof kMagic) != 0)
    return std::nullopt;
  const std::size_t end = bytes->size() - 8;
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes->data() + end, 8);
  if (soil::WordChecksum(bytes->data(), end) != stored) return std::nullopt;
  soil::CacheReader r(std::span<const char>(bytes->data(), end), sizeof kMagic);
  const std::span<const char> stored_key = r.View(static_cast<std::size_t>(r.Get<std::uint64_t>()));
  if (!r.ok() || std::string_view(stored_key.data(), stored_key.size()) != key) return std::nullopt;
  const std::span<const char> body = r.View(static_cast<std::size_t>(r.Get<std::uint64_t>()));
  if (!r.at_end()) return std::nullopt;
  return CacheFile{std::move(*bytes), body};
}

}  // namespace

TransferCache::TransferCache(const site::SiteParams& site, const ScreeningSettings& st) {
  if (!st.use_disk_cache) return;
  store_ = st.store ? st.store : DefaultBlobStore();
  site::SiteParams s = site;
  s.name.clear();  // labels: not physics
  s.description.clear();
  std::ostringstream k;
  const soil::GroundTransferSettings& g = st.ground;
  k << std::hexfloat << "railvib-transfer-v" << kTransferCacheVersion << ";max_freq=" << st.max_freq
    << ";rate=" << st.sample_rate << ";kernel_tol=" << st.kernel_tolerance << ";ground=" << g.remainder_reach
    << "," << g.remainder_reach_wavelengths << "," << g.taper_fraction << "," << g.points_per_wavelength << ","
    << g.ring_cut_exponent << ";greens:" << CanonicalText(g.greens) << ";site:" << CanonicalText(s);
  // Transfers built on a similar soil's Green's table (soil/greens_table.hpp
  // GreensSimilarity) are not those built on the soil's own: they key on the reference.
  if (st.tables)
    if (const auto sim = st.tables->similarity())
      k << ";greens_similar:" << sim->min_scale << "," << sim->max_scale << "," << CanonicalText(sim->reference);
  // The soil's wavenumber method's version (greens_function.hpp).
  if (!site.soil.layers.empty()) k << ";layered_method=" << soil::kLayeredMethodVersion;
  else k << ";halfspace_method=" << soil::kHalfSpaceMethodVersion;
  site_key_ = k.str();
}

std::string TransferCache::SpeedKey(const SpeedTransfer& s) const {
  std::ostringstream k;
  k << std::hexfloat << site_key_ << ";speed=" << s.speed << ";samples=" << s.num_samples;
  return k.str();
}

std::string TransferCache::ReceiverKey(const SpeedTransfer& s, const ReceiverTransfer& r) const {
  std::ostringstream k;
  k << std::hexfloat << SpeedKey(s) << ";receiver=" << r.distance;
  if (r.section) k << ";section=" << r.section->half_length << "," << r.section->clearance << "," << r.section->taper;
  return k.str();
}

bool TransferCache::LoadSpeed(SpeedTransfer& s) const {
  if (!enabled()) return false;
  const auto file = ReadFile(*store_, SpeedKey(s));
  if (!file) return false;
  soil::CacheReader r(file->body);
  std::vector<ZoneSamples> zones(s.num_bins);
  for (ZoneSamples& z : zones) {
    r.GetCounted(z.ballast);
    r.GetCounted(z.rail);
  }
  CVec static_ballast, static_rail;
  r.GetCounted(static_ballast);
  r.GetCounted(static_rail);
  if (!r.at_end() || static_ballast.size() != s.num_bins || static_rail.size() != s.num_bins) return false;
  for (const ZoneSamples& z : zones)
    if (z.ballast.size() != kKappaSamples + 3 || z.rail.size() != kKappaSamples + 3) return false;
  s.zones = std::move(zones);
  s.phi_static_ballast = std::move(static_ballast);
  s.phi_static_rail = std::move(static_rail);
  ++loads_;
  return true;
}

void TransferCache::SaveSpeed(const SpeedTransfer& s) const {
  if (!enabled()) return;
  soil::CacheWriter w;
  auto put = [&w](const CVec& v) { w.PutCounted(v.data(), static_cast<std::size_t>(v.size())); };
  for (const ZoneSamples& z : s.zones) {
    put(z.ballast);
    put(z.rail);
  }
  put(s.phi_static_ballast);
  put(s.phi_static_rail);
  WriteFile(*store_, SpeedKey(s), std::move(w));
  ++saves_;
}

bool TransferCache::LoadReceiver(const SpeedTransfer& s, ReceiverTransfer& out) const {
  if (!enabled()) return false;
  const auto file = ReadFile(*store_, ReceiverKey(s, out));
  if (!file) return false;
  soil::CacheReader r(file->body);
  CVec psi_static;
  r.GetCounted(psi_static);
  const bool has_dynamic = r.Get<std::uint8_t>() != 0;
  std::vector<Window> windows;
  std::vector<std::complex<float>> values;
  if (has_dynamic) {
    r.GetCounted(windows);
    r.GetCounted(values);
  }
  if (!r.at_end() || psi_static.size() != s.num_bins ||
      (has_dynamic && windows.size() != static_cast<std::size_t>(s.num_bins)))
    return false;
  for (const Window& w : windows)
    if (w.length < 0 || w.offset + static_cast<std::size_t>(w.length) > values.size()) return false;
  out.psi_static = std::move(psi_static);
  out.has_dynamic = has_dynamic;
  out.windows = std::move(windows);
  out.values = std::move(values);
  ++loads_;
  return true;
}

void TransferCache::SaveReceiver(const SpeedTransfer& s, const ReceiverTransfer& r) const {
  if (!enabled()) return;
  soil::CacheWriter w;
  w.PutCounted(r.psi_static.data(), static_cast<std::size_t>(r.psi_static.size()));  // (CVec)
  w.Put<std::uint8_t>(r.has_dynamic ? 1 : 0);
  if (r.has_dynamic) {
    w.PutCounted(r.windows.data(), r.windows.size());
    w.PutCounted(r.values.data(), r.values.size());
  }
  WriteFile(*store_, ReceiverKey(s, r), std::move(w));
  ++saves_;
}

bool TransferCache::LoadContact(double wheelbase, double step_hz, std::size_t n,
                                std::vector<Eigen::Matrix2cd>& values) const {
  if (!enabled()) return false;
  std::ostringstream k;
  k << std::hexfloat << site_key_ << ";contact=" << wheelbase << "," << step_hz << "," << n;
  const auto file = ReadFile(*store_, k.str());
  if (!file) return false;
  soil::CacheReader r(file->body);
  std::vector<Eigen::Matrix2cd> v;
  r.GetCounted(v);
  if (!r.at_end() || v.size() != n) return false;
  values = std::move(v);
  ++loads_;
  return true;
}

void TransferCache::SaveContact(double wheelbase, double step_hz, const std::vector<Eigen::Matrix2cd>& values) const {
  if (!enabled()) return;
  std::ostringstream k;
  k << std::hexfloat << site_key_ << ";contact=" << wheelbase << "," << step_hz << "," << values.size();
  soil::CacheWriter w;
  w.PutCounted(values.data(), values.size());
  WriteFile(*store_, k.str(), std::move(w));
  ++saves_;
}

}  // namespace railvib::screening::internal
