// Tabulated Green's function: build in parallel, interpolate, cache; see greens_table.hpp.
#include "railvib/soil/greens_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <list>
#include <map>
#include <mutex>
#include <numbers>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "railvib/core/archive.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/parallel.hpp"
#include "railvib/soil/greens_cache.hpp"

namespace railvib::soil {

/// Immutable table contents.
struct GreensTable::Data {
  GreensGridSpec grid;
  std::uint64_t key{};
  std::string key_text;
  // Per frequency: distance step, sample count, offset into `samples`, phase rate Re k_R.
  std::vector<double> dr, r_max;
  std::vector<std::uint64_t> count, offset;
  std::vector<double> phase_rate;
  std::vector<Complex> samples;  ///< A(r_i) = r_i G(r_i) e^{+i phase_rate r_i} (remainder: G_h(r_i) e^{...})
  // A view of a similar soil's table (GreensSimilarity): G(r) = amplitude G_ref(r / length_scale);
  // grid, r_max and the key are the view's own, the rows above are empty.
  std::shared_ptr<const Data> reference;
  double length_scale = 1.0, amplitude = 1.0;
};

namespace {

constexpr std::uint32_t kFormatVersion = 3;
constexpr char kMagic[8] = {'R', 'V', 'G', 'R', 'E', 'E', 'N', 'S'};

/// Canonical text of everything the table depends on (doubles in hexfloat: exact).
std::string KeyText(const SoilParams& s, const GreensGridSpec& g, const GreensSettings& o) {
  std::ostringstream t;
  t << std::hexfloat << "v" << kFormatVersion << ";damping=" << s.damping_model;
  auto mat = [&](const SoilLayerParams& l) {
    t << "[" << l.thickness << "," << l.young_modulus << "," << l.density << ","
      << l.poisson_ratio << "," << l.viscous_damping << "," << l.hysteretic_damping_ratio << "]";
  };
  t << ";hs=";
  mat(s.half_space);
  t << ";layers=" << s.layers.size();
  for (const auto& l : s.layers) mat(l);
  // The method's version (kLayeredMethodVersion: the trapped poles in the split, the
  // remainder interpolant, the sums by transform; kHalfSpaceMethodVersion: the sums by transform).
  if (!s.layers.empty()) t << ";layered_method=" << kLayeredMethodVersion;
  else t << ";halfspace_method=" << kHalfSpaceMethodVersion;
  t << ";grid=" << g.df << "," << g.num_freqs << "," << g.r_min << "," << g.r_max << ","
    << g.points_per_wavelength << "," << g.max_spacing << "," << g.frequency_stride << ",part="
    << (g.part == GreensPart::kFull ? "full" : "remainder") << "," << g.reach_wavelengths << "," << g.r_cap << "," << g.r_extra;
  t << ";method=" << o.rel_tol << "," << o.gauss_points << "," << o.periods_per_panel << ","
    << o.min_cutoff_over_ks << "," << o.max_cutoff_over_ks << "," << o.max_bisections << ","
    << o.max_panels << ","
    << o.static_freq;
  return t.str();
}

void ValidateGrid(const GreensGridSpec& g) {
  auto fail = [](const std::string& key, double v, const std::string& range) {
    std::ostringstream s;
    s << "Green's table grid '" << key << "' = " << v << " is outside the allowed range " << range;
    throw ConfigError(s.str());
  };
  if (!(g.df > 0.0) || !std::isfinite(g.df)) fail("df", g.df, "(0, inf) Hz");
  if (g.num_freqs < 1) fail("num_freqs", static_cast<double>(g.num_freqs), "[1, inf)");
  if (!(g.r_min > 0.0)) fail("r_min", g.r_min, "(0, inf) m");
  if (!(g.r_max > g.r_min) || !std::isfinite(g.r_max)) fail("r_max", g.r_max, "(r_min, inf) m");
  if (!(g.points_per_wavelength >= 4.0)) fail("points_per_wavelength", g.points_per_wavelength, "[4, inf)");
  if (!(g.max_spacing > 0.0)) fail("max_spacing", g.max_spacing, "(0, inf) m");
  if (g.frequency_stride < 1 || g.frequency_stride > 8)
    fail("frequency_stride", static_cast<double>(g.frequency_stride), "[1, 8]");
  if (!(g.reach_wavelengths >= 0.0) || !std::isfinite(g.reach_wavelengths))
    fail("reach_wavelengths", g.reach_wavelengths, "[0, inf)");
  if (!(g.r_cap >= g.r_max) || !std::isfinite(g.r_cap)) fail("r_cap", g.r_cap, "[r_max, inf) m");
  if (!(g.r_extra >= 0.0) || !std::isfinite(g.r_extra)) fail("r_extra", g.r_extra, "[0, inf) m");
}

/// Slowest material: its Rayleigh wavenumber sets the distance step and the phase rate.
const SoilLayerParams& SlowestMaterial(const SoilParams& s) {
  const SoilLayerParams* slow = &s.half_space;
  for (const auto& l : s.layers)
    if (ShearModulus(l) / l.density < ShearModulus(*slow) / slow->density) slow = &l;
  return *slow;
}

/// The elastic Rayleigh speed c_S / (k_R / k_S) of a material [m/s].
double RayleighSpeed(const SoilLayerParams& m) {
  return std::sqrt(ShearModulus(m) / m.density) / RayleighSlownessRatio(m.poisson_ratio);
}

// ---- serialisation ----
std::vector<char> Serialise(const GreensTable::Data& d) {
  CacheWriter w;
  w.bytes.reserve(64 + d.key_text.size() + d.samples.size() * sizeof(Complex) + d.dr.size() * 32);
  w.PutRaw(kMagic, 8);
  w.Put(kFormatVersion);
  w.Put(d.key);
  w.PutCounted(d.key_text.data(), d.key_text.size());
  w.Put(static_cast<std::uint64_t>(d.dr.size()));
  w.Put(static_cast<std::uint64_t>(d.samples.size()));
  w.PutRaw(d.dr.data(), d.dr.size());
  w.PutRaw(d.r_max.data(), d.r_max.size());
  w.PutRaw(d.count.data(), d.count.size());
  w.PutRaw(d.offset.data(), d.offset.size());
  w.PutRaw(d.phase_rate.data(), d.phase_rate.size());
  w.PutRaw(d.samples.data(), d.samples.size());
  w.Put(WordChecksum(w.bytes.data(), w.bytes.size()));
  return std::move(w.bytes);
}

/// Parses a cache file; nullptr if it is corrupt or for another key.
std::shared_ptr<GreensTable::Data> Deserialise(std::span<const char> b, const GreensGridSpec& grid,
                                               std::uint64_t key, const std::string& key_text) {
  if (b.size() < 8 + 4 + 8 + 8 + 8 || std::memcmp(b.data(), kMagic, 8) != 0) return nullptr;
  const std::uint64_t stored_sum = [&] {
    std::uint64_t v;
    std::memcpy(&v, b.data() + b.size() - 8, 8);
    return v;
  }();
  if (WordChecksum(b.data(), b.size() - 8) != stored_sum) return nullptr;
  CacheReader r(b, 8);
  if (r.Get<std::uint32_t>() != kFormatVersion || r.Get<std::uint64_t>() != key) return nullptr;
  const std::span<const char> text = r.View(static_cast<std::size_t>(r.Get<std::uint64_t>()));
  if (!r.ok() || std::string_view(text.data(), text.size()) != key_text) return nullptr;
  auto d = std::make_shared<GreensTable::Data>();
  const auto nf = r.Get<std::uint64_t>(), ns = r.Get<std::uint64_t>();
  if (!r.ok() || nf != grid.num_freqs) return nullptr;
  r.GetRaw(d->dr, nf);
  r.GetRaw(d->r_max, nf);
  r.GetRaw(d->count, nf);
  r.GetRaw(d->offset, nf);
  r.GetRaw(d->phase_rate, nf);
  r.GetRaw(d->samples, ns);
  if (!r.ok() || r.pos() + 8 != b.size()) return nullptr;
  for (std::size_t k = 0; k < nf; ++k)
    if (d->count[k] < 4 || d->offset[k] + d->count[k] > ns || !(d->dr[k] > 0.0) ||
        !(d->r_max[k] >= grid.r_max))
      return nullptr;
  d->grid = grid;
  d->key = key;
  d->key_text = key_text;
  return d;
}

/// 4-point Lagrange weights at offset t from node 0 of nodes -1, 0, 1, 2.
inline void LagrangeWeights(double t, double w[4]) {
  w[0] = -t * (t - 1.0) * (t - 2.0) / 6.0;
  w[1] = (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0;
  w[2] = -(t + 1.0) * t * (t - 2.0) / 2.0;
  w[3] = (t + 1.0) * t * (t - 1.0) / 6.0;
}

/// A(x) of frequency k by cubic interpolation in distance (stencil kept in the table).
inline Complex InterpolateA(const GreensTable::Data& d, std::size_t k, double x) {
  const double s = (x - d.grid.r_min) / d.dr[k];
  const auto n = static_cast<std::ptrdiff_t>(d.count[k]);
  const auto i = std::clamp<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(s), 1, n - 3);
  double w[4];
  LagrangeWeights(s - static_cast<double>(i), w);
  const Complex* a = d.samples.data() + d.offset[k];
  return w[0] * a[i - 1] + w[1] * a[i] + w[2] * a[i + 1] + w[3] * a[i + 2];
}

/// Row k's largest distance on `grid` (greens_table.hpp "Parts and reach"), c_s_max the
/// stiffest material's shear speed [m].
double RowReach(const GreensGridSpec& grid, double c_s_max, std::size_t k) {
  const double f = grid.frequency(k);
  double r_max = grid.r_max;
  if (grid.reach_wavelengths > 0.0)
    r_max = f > 0.0 ? std::clamp(grid.reach_wavelengths * c_s_max / f, grid.r_max, grid.r_cap) : grid.r_max;
  return r_max + grid.r_extra;
}

double StiffestShearSpeed(const SoilParams& soil) {
  double c = std::sqrt(ShearModulus(soil.half_space) / soil.half_space.density);
  for (const auto& l : soil.layers) c = std::max(c, std::sqrt(ShearModulus(l) / l.density));
  return c;
}

// The rows' layout: per frequency its reach, distance step, sample count and offset, and
// the phase rate taken out of the samples (greens_table.hpp, "Grid").
void LayOutRows(const SoilParams& soil, const GreensGridSpec& grid, GreensTable::Data& d) {
  const std::size_t nf = grid.num_freqs;
  d.dr.resize(nf);
  d.r_max.resize(nf);
  d.count.resize(nf);
  d.offset.resize(nf);
  d.phase_rate.resize(nf);
  const SoilLayerParams& slow = SlowestMaterial(soil);
  // A layered soil's full G keeps its trapped modes, whose phase is not the reference's:
  // twice the density. Its remainder has none (they are in the split) and runs at the
  // body waves' k_S, as a half-space's does: the given density (since kLayeredMethodVersion 6;
  // converged: test_layered_transfer.cpp, docs/ground-transfer.md).
  const bool full_layered = !soil.layers.empty() && grid.part == GreensPart::kFull;
  const double ppw = grid.points_per_wavelength * (full_layered ? 2.0 : 1.0);
  const double c_r = RayleighSpeed(slow);
  const double c_s_max = StiffestShearSpeed(soil);
  std::uint64_t total = 0;
  for (std::size_t k = 0; k < nf; ++k) {
    const double f = grid.frequency(k);
    const double r_max = RowReach(grid, c_s_max, k);
    d.r_max[k] = r_max;
    const double dr = f > 0.0 ? std::min(grid.max_spacing, c_r / f / ppw) : grid.max_spacing;
    const auto n = static_cast<std::uint64_t>(std::ceil((r_max - grid.r_min) / dr)) + 1;
    d.count[k] = std::max<std::uint64_t>(n, 4);
    d.dr[k] = dr;
    d.offset[k] = total;
    total += d.count[k];
  }
  d.samples.resize(total);
  // Phase rate: Re k_R of the slowest material (exact far-field rate for a half-space).
  for (std::size_t k = 0; k < nf; ++k) {
    const double omega = grid.omega(k);
    const double kS = MakeComplexMaterial(slow, soil.damping_model, omega).ks.real();
    // The remainder has no Rayleigh wave (its body waves run at k_S and k_P): sampled as it is.
    d.phase_rate[k] = grid.part == GreensPart::kFull ? RayleighSlownessRatio(slow.poisson_ratio) * kS : 0.0;
  }
}

// The integrated frequencies: every stride-th and the last one.
std::vector<std::size_t> IntegratedFrequencies(const SoilParams& soil, const GreensGridSpec& grid) {
  const std::size_t nf = grid.num_freqs;
  const SoilLayerParams& slow = SlowestMaterial(soil);
  const double c_r = RayleighSpeed(slow);
  std::vector<std::size_t> exact;
  // Stride actually used: the P-wave beat left in A(r) may turn by at most kMaxBeatPhase
  // between integrated frequencies at r_max (cubic interpolation error <= (0.3)^4/24 * 9/16
  // = 2e-4 of the beat, itself a few per cent of G). Layered soils: no frequency
  // interpolation (their far-field wavenumber is not the phase reference).
  constexpr double kMaxBeatPhase = 0.3;  // [rad]
  std::size_t stride = 1;
  if (soil.layers.empty() && grid.reach_wavelengths == 0.0 && grid.part == GreensPart::kFull &&
      nf >= 4 * grid.frequency_stride) {
    const double c_p = std::sqrt((ShearModulus(slow) * 2.0 * (1.0 - slow.poisson_ratio) /
                                  (1.0 - 2.0 * slow.poisson_ratio)) / slow.density);
    const double beat_per_hz = 2.0 * std::numbers::pi * grid.r_max * (1.0 / c_r - 1.0 / c_p);
    while (stride < grid.frequency_stride &&
           beat_per_hz * static_cast<double>(stride + 1) * grid.df <= kMaxBeatPhase)
      ++stride;
  }
  for (std::size_t k = 0; k < nf; k += stride) exact.push_back(k);
  if (exact.back() != nf - 1) exact.push_back(nf - 1);
  return exact;
}

// The integrated frequencies' rows, in parallel (an atomic counter hands them out).
void IntegrateRows(const GreensFunction& g, const GreensGridSpec& grid, const std::vector<std::size_t>& exact,
                   unsigned num_threads, const ProgressFn& progress, GreensTable::Data& d) {
  if (num_threads == 0) num_threads = std::max(1u, std::thread::hardware_concurrency());
  ProgressCounter counter(progress, exact.size());
  ParallelFor(static_cast<int>(exact.size()), static_cast<int>(num_threads), [&](int e) {
    const std::size_t k = exact[static_cast<std::size_t>(e)];
    const double omega = grid.omega(k);
    const std::span<Complex> out(d.samples.data() + d.offset[k], d.count[k]);
    if (omega == 0.0 && grid.part == GreensPart::kRemainder) {  // see greens_table.hpp
      std::fill(out.begin(), out.end(), Complex(0.0, 0.0));
      counter.Done();
      return;
    }
    g.EvaluateUniform(omega, grid.r_min, d.dr[k], out, grid.part);
    // The remainder's samples are G_h itself (phase rate 0: no factor, no sincos per row).
    const bool scaled = grid.part == GreensPart::kFull || d.phase_rate[k] != 0.0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      const double r = grid.r_min + static_cast<double>(i) * d.dr[k];
      if (scaled) out[i] *= (grid.part == GreensPart::kFull ? r : 1.0) * std::polar(1.0, d.phase_rate[k] * r);
      if (!std::isfinite(out[i].real()) || !std::isfinite(out[i].imag()))
        throw NumericalError("Green's function is not finite at r = " + std::to_string(r) +
                             " m, f = " + std::to_string(grid.frequency(k)) + " Hz");
    }
    counter.Done();
  });
}

// The other frequencies: 4-point Lagrange in f (nodes: the integrated frequencies around
// k, non-uniform at the end) of A(r) = r G e^{i Re(k_R) r}, each A at its own phase rate.
void InterpolateRows(const GreensGridSpec& grid, const std::vector<std::size_t>& exact, GreensTable::Data& d) {
  for (std::size_t e = 0; e + 1 < exact.size(); ++e) {
    for (std::size_t k = exact[e] + 1; k < exact[e + 1]; ++k) {
      const std::size_t c = std::clamp<std::size_t>(e, 1, std::max<std::size_t>(exact.size(), 4) - 3);
      std::size_t nodes[4];
      for (int j = 0; j < 4; ++j) nodes[j] = exact[std::min(c - 1 + j, exact.size() - 1)];
      double w[4];
      for (int j = 0; j < 4; ++j) {  // general Lagrange weights in f
        w[j] = 1.0;
        for (int m = 0; m < 4; ++m)
          if (m != j)
            w[j] *= (static_cast<double>(k) - static_cast<double>(nodes[m])) /
                    (static_cast<double>(nodes[j]) - static_cast<double>(nodes[m]));
      }
      Complex* out = d.samples.data() + d.offset[k];
      for (std::size_t i = 0; i < d.count[k]; ++i) {
        const double r = grid.r_min + static_cast<double>(i) * d.dr[k];
        Complex v = 0.0;
        for (int j = 0; j < 4; ++j) v += w[j] * InterpolateA(d, nodes[j], r);
        out[i] = v;  // = r G(r, f_k) e^{i phi_k r}: each A_j is referred to its own phase rate
      }
    }
  }
}

// A table built: its layout, the integrated rows, the interpolated ones.
std::shared_ptr<GreensTable::Data> Build(const SoilParams& soil, const GreensGridSpec& grid,
                                         const GreensSettings& method, const GreensTableSettings& options) {
  const std::shared_ptr<const GreensFunction> own =
      options.function ? nullptr : std::make_shared<const GreensFunction>(soil, method);
  const GreensFunction& g = options.function ? *options.function : *own;
  RAILVIB_DEMAND(!options.function || CanonicalText(options.function->soil()) == CanonicalText(soil),
                 "GreensTable: GreensTableSettings::function is of another soil");
  const unsigned num_threads = options.num_threads;
  const ProgressFn& progress = options.progress;
  auto d = std::make_shared<GreensTable::Data>();
  d->grid = grid;
  LayOutRows(soil, grid, *d);
  const std::vector<std::size_t> exact = IntegratedFrequencies(soil, grid);
  IntegrateRows(g, grid, exact, num_threads, progress, *d);
  InterpolateRows(grid, exact, *d);
  return d;
}

[[noreturn]] void ThrowOutOfRange(double r, const GreensGridSpec& g, double r_max) {
  std::ostringstream s;
  s << "Green's table distance r = " << r << " m is outside the tabulated range [" << g.r_min
    << ", " << r_max << "] m";
  throw ConfigError(s.str());
}

// Rows of `d` (not a view) at distances r into out; out-of-range distances throw.
void EvaluateRows(const GreensTable::Data& d, std::size_t freq_index, std::span<const double> r, std::span<Complex> out) {
  const double r0 = d.grid.r_min, dr = d.dr[freq_index], inv_dr = 1.0 / dr;
  const auto n = static_cast<std::ptrdiff_t>(d.count[freq_index]);
  const Complex* a = d.samples.data() + d.offset[freq_index];
  const double rate = d.phase_rate[freq_index];
  const double r_max = d.r_max[freq_index];
  const bool full = d.grid.part == GreensPart::kFull;
  for (std::size_t m = 0; m < r.size(); ++m) {
    const double x = r[m];
    if (!(x >= d.grid.r_min && x <= r_max)) ThrowOutOfRange(x, d.grid, r_max);
    const double s = (x - r0) * inv_dr;
    // Stencil i-1 .. i+2 around s, kept inside the table.
    const auto i = std::clamp<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(s), 1, n - 3);
    const double t = s - static_cast<double>(i);  // in [-1, 2] at the ends, [0, 1) inside
    double w[4];
    LagrangeWeights(t, w);
    const Complex av = w[0] * a[i - 1] + w[1] * a[i] + w[2] * a[i + 1] + w[3] * a[i + 2];
    out[m] = full ? av * std::polar(1.0 / x, -rate * x) : av;
  }
}

// A view `d` at distances r: each checked against the view's own range, scaled into the
// reference's (kept inside it against round-off: the range covers it, GreensSimilarity),
// evaluated there in chunks on the stack and multiplied by the amplitude.
void EvaluateView(const GreensTable::Data& d, std::size_t freq_index, std::span<const double> r,
                  std::span<Complex> out) {
  const GreensTable::Data& ref = *d.reference;
  const double inv_s = 1.0 / d.length_scale, lo = ref.grid.r_min, hi = ref.r_max[freq_index];
  constexpr std::size_t kChunk = 64;
  double scaled[kChunk];
  for (std::size_t m0 = 0; m0 < r.size(); m0 += kChunk) {
    const std::size_t n = std::min(kChunk, r.size() - m0);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = r[m0 + i];
      if (!(x >= d.grid.r_min && x <= d.r_max[freq_index])) ThrowOutOfRange(x, d.grid, d.r_max[freq_index]);
      scaled[i] = std::clamp(x * inv_s, lo, hi);
    }
    const std::span<Complex> o = out.subspan(m0, n);
    EvaluateRows(ref, freq_index, std::span<const double>(scaled, n), o);
    for (Complex& v : o) v *= d.amplitude;
  }
}

std::size_t BytesOf(const GreensTable::Data& d) {
  return d.samples.size() * sizeof(Complex) +
         (d.dr.size() + d.r_max.size() + d.phase_rate.size()) * sizeof(double) +
         (d.count.size() + d.offset.size()) * sizeof(std::uint64_t) + d.key_text.size();
}


}  // namespace

// The memory cache: a list in order of last use (front: newest) and an index into it.
struct GreensTableCache::Impl {
  using Entry = std::pair<std::string, std::shared_ptr<const GreensTable::Data>>;
  std::size_t max_bytes = 0;
  mutable std::mutex mutex;
  std::list<Entry> order;
  std::unordered_map<std::string, std::list<Entry>::iterator> index;
  std::size_t bytes = 0;
  std::optional<GreensSimilarity> similarity;
  // The similarity's reference tables by key text, kept for the cache's life (apart from
  // max_bytes: a study has one or a few), and the lock that makes one thread build each.
  std::map<std::string, std::shared_ptr<const GreensTable::Data>> references;
  std::mutex reference_mutex;

  std::shared_ptr<const GreensTable::Data> Find(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = index.find(key);
    if (it == index.end()) return nullptr;
    order.splice(order.begin(), order, it->second);
    return it->second->second;
  }
  void Put(const std::string& key, std::shared_ptr<const GreensTable::Data> data) {
    std::lock_guard<std::mutex> lock(mutex);
    if (index.count(key)) return;  // another thread built it too: the same table
    const std::size_t b = BytesOf(*data);
    if (b > max_bytes) return;
    order.emplace_front(key, std::move(data));
    index.emplace(key, order.begin());
    bytes += b;
    while (bytes > max_bytes) {
      bytes -= BytesOf(*order.back().second);
      index.erase(order.back().first);
      order.pop_back();
    }
  }
};

GreensTableCache::GreensTableCache(std::size_t max_bytes) : impl_(std::make_unique<Impl>()) {
  impl_->max_bytes = max_bytes;
}
GreensTableCache::~GreensTableCache() = default;
std::size_t GreensTableCache::size() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->order.size();
}
std::size_t GreensTableCache::bytes() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->bytes;
}
std::size_t GreensTableCache::max_bytes() const { return impl_->max_bytes; }
void GreensTableCache::SetSimilarity(std::optional<GreensSimilarity> similarity) {
  if (similarity) {
    Validate(similarity->reference, "similarity reference soil");
    if (!similarity->reference.layers.empty())
      throw ConfigError("Green's table similarity: the reference soil has layers (only a homogeneous half-space scales)");
    if (!(similarity->min_scale > 0.0) || !(similarity->max_scale >= similarity->min_scale) ||
        !std::isfinite(similarity->max_scale)) {
      std::ostringstream m;
      m << "Green's table similarity: scale range [" << similarity->min_scale << ", " << similarity->max_scale
        << "] is not 0 < min_scale <= max_scale < inf";
      throw ConfigError(m.str());
    }
  }
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->similarity = std::move(similarity);
}

std::optional<GreensSimilarity> GreensTableCache::similarity() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->similarity;
}

void GreensTableCache::Clear() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->order.clear();
  impl_->index.clear();
  impl_->bytes = 0;
}

GreensTable::GreensTable(const SoilParams& soil, const GreensGridSpec& grid,
                         const GreensSettings& method, const GreensTableSettings& options) {
  Validate(soil);
  ValidateGrid(grid);
  const std::string key_text = KeyText(soil, grid, method);
  const std::uint64_t key = Fnv1a(key_text.data(), key_text.size());
  if (options.memory) {
    if (auto found = options.memory->impl_->Find(key_text)) {
      data_ = std::move(found);
      source_ = GreensTableSource::kMemoryCache;
      return;
    }
    // Before the disk: with a similarity set, a soil in its range always gets the view,
    // whatever else the disk holds, so that a study's results do not depend on it.
    if (auto view = SimilarView(soil, grid, method, options, key_text)) {
      data_ = std::move(view);
      source_ = GreensTableSource::kSimilarSoil;
      return;
    }
  }
  const std::shared_ptr<const BlobStore> store =
      options.use_disk_cache ? (options.store ? options.store : DefaultBlobStore()) : nullptr;
  const std::string name = GreensBlobName(key);
  std::shared_ptr<const Data> data;
  if (store) {
    if (auto bytes = store->Load(name)) {
      data = Deserialise(*bytes, grid, key, key_text);
      if (data) source_ = GreensTableSource::kDiskCache;
    }
  }
  if (!data) {
    auto built = Build(soil, grid, method, options);
    built->key = key;
    built->key_text = key_text;
    if (store) {
      const std::vector<char> bytes = Serialise(*built);
      store->Save(name, bytes);
    }
    data = std::move(built);
    source_ = GreensTableSource::kBuilt;
  }
  if (options.memory) options.memory->impl_->Put(key_text, data);
  data_ = std::move(data);
}

std::shared_ptr<const GreensTable::Data> GreensTable::SimilarView(const SoilParams& soil, const GreensGridSpec& grid,
                                                                  const GreensSettings& method,
                                                                  const GreensTableSettings& options,
                                                                  const std::string& key_text) {
  GreensTableCache::Impl& cache = *options.memory->impl_;
  const std::optional<GreensSimilarity> sim = options.memory->similarity();
  if (!sim || grid.part != GreensPart::kRemainder) return nullptr;
  const double s = SimilarScale(*sim, soil);
  if (s == 0.0) return nullptr;
  // The reference's grid covers every scale of the range (GreensSimilarity): at scale s a
  // view needs distances [r_min / s, r_max(k) / s] of it and a step at most dr_k / s.
  GreensGridSpec ref_grid = grid;
  ref_grid.r_min = grid.r_min / sim->max_scale;
  ref_grid.r_max = grid.r_max / sim->min_scale;
  ref_grid.r_cap = grid.r_cap / sim->min_scale;
  ref_grid.r_extra = grid.r_extra / sim->min_scale;
  ref_grid.max_spacing = grid.max_spacing / sim->max_scale;
  std::shared_ptr<const Data> ref;
  {
    const std::lock_guard<std::mutex> lock(cache.reference_mutex);  // the other workers wait for it
    const std::string ref_text = KeyText(sim->reference, ref_grid, method);
    auto it = cache.references.find(ref_text);
    if (it == cache.references.end()) {
      GreensTableSettings ref_options = options;
      ref_options.memory = nullptr;  // kept in `references` (and the disk cache, if on)
      ref_options.function = nullptr;  // the caller's is of the sample's soil
      ref_options.use_disk_cache = sim->use_disk_cache;
      ref_options.store = sim->store;
      ref_options.num_threads = 0;   // every core: the study's workers are waiting
      it = cache.references.emplace(ref_text, GreensTable(sim->reference, ref_grid, method, ref_options).data_).first;
    }
    ref = it->second;
  }
  auto v = std::make_shared<Data>();
  v->grid = grid;
  v->reference = ref;
  v->length_scale = s;
  v->amplitude = ShearModulus(sim->reference.half_space) / (ShearModulus(soil.half_space) * s);
  const double c_s = StiffestShearSpeed(soil);
  // Covered by construction; a row that is not (round-off at the range's ends) falls back
  // to the soil's own table.
  constexpr double kSlack = 1e-12;
  if (s * ref->grid.r_min > grid.r_min * (1.0 + kSlack)) return nullptr;
  v->r_max.resize(grid.num_freqs);
  for (std::size_t k = 0; k < grid.num_freqs; ++k) {
    v->r_max[k] = RowReach(grid, c_s, k);
    if (v->r_max[k] > s * ref->r_max[k] * (1.0 + kSlack)) return nullptr;
  }
  std::ostringstream t;
  t << std::hexfloat << key_text << ";similar_to:" << ref->key_text << ";scale=" << s;
  v->key_text = t.str();
  v->key = Fnv1a(v->key_text.data(), v->key_text.size());
  return v;
}

double SimilarScale(const GreensSimilarity& similarity, const SoilParams& soil) {
  const SoilLayerParams& a = soil.half_space;
  const SoilLayerParams& b = similarity.reference.half_space;
  if (!soil.layers.empty() || !similarity.reference.layers.empty() ||
      soil.damping_model != similarity.reference.damping_model || a.poisson_ratio != b.poisson_ratio ||
      a.viscous_damping != b.viscous_damping || a.hysteretic_damping_ratio != b.hysteretic_damping_ratio)
    return 0.0;
  const double s = std::sqrt((ShearModulus(a) / a.density) / (ShearModulus(b) / b.density));
  return s >= similarity.min_scale && s <= similarity.max_scale ? s : 0.0;
}

std::size_t GreensTable::num_freqs() const { return data_->grid.num_freqs; }
double GreensTable::r_max(std::size_t k) const { return data_->r_max.at(k); }
double GreensTable::frequency(std::size_t k) const { return data_->grid.frequency(k); }
const GreensGridSpec& GreensTable::grid() const { return data_->grid; }
std::uint64_t GreensTable::key() const { return data_->key; }
std::size_t GreensTable::num_samples() const {
  return data_->reference ? data_->reference->samples.size() : data_->samples.size();
}

Complex GreensTable::operator()(double r, std::size_t freq_index) const {
  Complex out;
  Evaluate(freq_index, std::span<const double>(&r, 1), std::span<Complex>(&out, 1));
  return out;
}

void GreensTable::Evaluate(std::size_t freq_index, std::span<const double> r,
                           std::span<Complex> out) const {
  const Data& d = *data_;
  if (freq_index >= d.grid.num_freqs) {
    std::ostringstream s;
    s << "Green's table frequency index " << freq_index << " is outside the range [0, "
      << d.grid.num_freqs - 1 << "]";
    throw ConfigError(s.str());
  }
  RAILVIB_DEMAND(out.size() == r.size(), "GreensTable::Evaluate: out.size() != r.size()");
  if (data_->reference) EvaluateView(*data_, freq_index, r, out);
  else EvaluateRows(*data_, freq_index, r, out);
}

}  // namespace railvib::soil
