// The ground transfer of a track; see ground_transfer.hpp.
#include "railvib/soil/ground_transfer.hpp"

#include <algorithm>
#include <mutex>
#include <cmath>
#include <numbers>
#include <sstream>

#include "railvib/core/complex_fft.hpp"
#include "railvib/core/error.hpp"
#include "railvib/soil/greens_function.hpp"

namespace railvib::soil {
namespace {

constexpr double kPi = std::numbers::pi;
// Aliases m != 0 of the Poisson sum are kept while e^{-(|kappa_m| - k_w) y} exceeds
// e^{-kAliasExponent} = 1e-16: below round-off of the m = 0 term.
constexpr double kAliasExponent = 36.8;
// Smallest remainder-table distance [m]: below any receiver offset (>= 1 m).
constexpr double kTableMinDistance = 0.5;

void CheckSettings(const GroundTransferSettings& s, const TrackFootprint& t, double df, std::size_t n) {
  auto fail = [](const char* field, double v, const char* range) {
    std::ostringstream m;
    m << "ground transfer: '" << field << "' = " << v << " is outside the allowed range " << range;
    throw ConfigError(m.str());
  };
  ValidateBounds(s, "ground");
  Validate(s.greens, "ground.greens");
  if (!(t.sleeper_spacing > 0.0)) fail("sleeper_spacing", t.sleeper_spacing, "(0, inf) m");
  if (!(t.track_gauge >= 0.0)) fail("track_gauge", t.track_gauge, "[0, inf) m");
  if (!(df > 0.0) || !std::isfinite(df)) fail("df", df, "(0, inf) Hz");
  if (n < 2) fail("num_freqs", static_cast<double>(n), "[2, inf)");
}

}  // namespace

double MinReceiverDistance(const TrackFootprint& track) { return 0.5 * track.track_gauge + 1.0; }

double TrackSection::Weight(double x) const {
  const double end = half_length - clearance, inner = end - taper;
  const double ax = std::abs(x);
  if (ax <= inner) return 1.0;
  if (ax >= end) return 0.0;
  return 0.5 * (1.0 + std::cos(kPi * (ax - inner) / taper));
}

struct GroundTransfer::Impl {
  TrackFootprint track;
  GroundTransferSettings settings;
  double df = 0.0;
  std::vector<GreensSplit> splits;
  std::vector<double> wave_re;  ///< largest real wavenumber of the split's terms, per bin [rad/m]
  // The remainder table, built on first use (Floquet alone does not need it).
  SoilParams soil;
  GreensTableSettings table_options;
  mutable std::once_flag table_once;
  mutable std::unique_ptr<GreensTable> table_ptr;
  std::shared_ptr<const GreensFunction> greens;  // shared with the table's build (its memo)

  const GreensTable& Table() const {
    std::call_once(table_once, [&] {
      GreensGridSpec grid;
      grid.df = df;
      grid.num_freqs = splits.size();
      grid.r_min = kTableMinDistance;
      grid.r_max = settings.remainder_reach;
      grid.reach_wavelengths = settings.remainder_reach_wavelengths;
      grid.points_per_wavelength = settings.points_per_wavelength;
      grid.max_spacing = 1e9;    // G_h is smooth on the wavelength scale at every distance
      grid.frequency_stride = 1;
      grid.part = GreensPart::kRemainder;
      grid.r_extra = settings.max_receiver_distance;
      GreensTableSettings options = table_options;
      options.function = greens;
      table_ptr = std::make_unique<GreensTable>(soil, grid, settings.greens, options);
    });
    return *table_ptr;
  }

  double Reach(std::size_t k, double d) const {
    const double extra = settings.max_receiver_distance;
    return Table().r_max(k) - extra + std::min(std::max(d, 0.0), extra);
  }

  double Taper(double r, double reach) const {
    const double r_taper = (1.0 - settings.taper_fraction) * reach;
    if (r <= r_taper) return 1.0;
    if (r >= reach) return 0.0;
    return 0.5 * (1.0 + std::cos(kPi * (r - r_taper) / (reach - r_taper)));
  }

  void CheckCall(std::size_t k, double d) const {
    RAILVIB_DEMAND(k >= 1 && k < splits.size(), "ground transfer: frequency index outside 1 .. num_freqs-1");
    if (!(d >= MinReceiverDistance(track)) || !std::isfinite(d)) {
      std::ostringstream m;
      m << "ground transfer: receiver distance " << d << " m is below the smallest allowed, "
        << MinReceiverDistance(track) << " m (1 m beyond the outer rail seat)";
      throw ConfigError(m.str());
    }
  }

  /// (1/L) sum_m T(kappa_m) over the aliases kappa_m = kappa + 2 pi m / L that are not
  /// negligible at the near seat y_near, for T(k_x) = a mixed-domain term summed over both seats.
  template <class Term>
  Complex AliasSum(std::size_t k, double kappa, double y_near, const Term& t) const {
    const double l = track.sleeper_spacing, step = 2.0 * kPi / l;
    Complex sum = t(kappa);
    const double limit = wave_re[k] + kAliasExponent / y_near;  // |kappa_m| beyond: negligible
    for (int m = 1;; ++m) {
      const double kp = kappa + m * step, km = kappa - m * step;
      const bool use_p = std::abs(kp) < limit, use_m = std::abs(km) < limit;
      if (!use_p && !use_m) break;
      if (use_p) sum += t(kp);
      if (use_m) sum += t(km);
    }
    return sum / l;
  }
  /// The closed-form part of W; exactly 0 where every term is below e^{-cut_exponent}.
  Complex Analytic(std::size_t k, double kappa, double y_near, double y_far, double cut_exponent = kAliasExponent) const {
    const GreensSplit& s = splits[k];
    if (std::abs(kappa) > wave_re[k] + cut_exponent / y_near && std::abs(kappa) < kPi / track.sleeper_spacing)
      return 0.0;
    return AliasSum(k, kappa, y_near, [&](double kx) { return s.MixedSum(kx, y_near, y_far); });
  }

};

GroundTransfer::GroundTransfer(const SoilParams& soil, const TrackFootprint& track, double df_hz,
                               std::size_t num_freqs, const GroundTransferSettings& settings,
                               const GreensTableSettings& table_options)
    : impl_(std::make_unique<Impl>()) {
  Validate(soil);
  CheckSettings(settings, track, df_hz, num_freqs);
  Impl& im = *impl_;
  im.track = track;
  im.settings = settings;
  im.df = df_hz;
  im.greens = std::make_shared<const GreensFunction>(soil, settings.greens);
  const GreensFunction& g = *im.greens;
  im.splits.resize(num_freqs);
  im.wave_re.resize(num_freqs);
  for (std::size_t k = 0; k < num_freqs; ++k) {
    im.splits[k] = g.Split(BinAngularFrequency(k, df_hz));  // as the table's rows (greens_table.hpp)
    double w = std::max(im.splits[k].a, im.splits[k].a_deep);
    for (const GreensPole& p : im.splits[k].poles) w = std::max(w, p.wavenumber.real());
    im.wave_re[k] = w;
  }
  im.soil = soil;
  im.table_options = table_options;
}

GroundTransfer::~GroundTransfer() = default;
GroundTransfer::GroundTransfer(GroundTransfer&&) noexcept = default;
GroundTransfer& GroundTransfer::operator=(GroundTransfer&&) noexcept = default;

std::size_t GroundTransfer::num_freqs() const { return impl_->splits.size(); }
double GroundTransfer::df() const { return impl_->df; }
const TrackFootprint& GroundTransfer::track() const { return impl_->track; }
const GroundTransferSettings& GroundTransfer::settings() const { return impl_->settings; }
const GreensSplit& GroundTransfer::split(std::size_t k) const { return impl_->splits.at(k); }
double GroundTransfer::remainder_reach(std::size_t k) const {
  return impl_->Table().r_max(k) - impl_->settings.max_receiver_distance;
}
double GroundTransfer::remainder_reach(std::size_t k, double d) const { return impl_->Reach(k, d); }
const GreensTable& GroundTransfer::remainder_table() const { return impl_->Table(); }

GroundTransfer::Seats GroundTransfer::SeatsWithin(double d, double reach) const {
  const Impl& im = *impl_;
  const double l = im.track.sleeper_spacing;
  Seats seats;
  seats.distance = d;
  seats.reach = reach;
  for (double y : {d - 0.5 * im.track.track_gauge, d + 0.5 * im.track.track_gauge}) {
    if (y >= reach) continue;
    const long jmax = static_cast<long>(std::floor(std::sqrt(reach * reach - y * y) / l));
    for (long j = -jmax; j <= jmax; ++j) {
      const double r = std::hypot(static_cast<double>(j) * l, y);
      const double w = im.Taper(r, reach);
      if (w <= 0.0) continue;
      seats.j.push_back(j);
      seats.r.push_back(r);
      seats.w.push_back(w);
    }
  }
  return seats;
}

void GroundTransfer::FloquetRing(std::size_t k, double d, double kappa0, std::span<Complex> out,
                                 const Seats* cached) const {
  const Impl& im = *impl_;
  im.CheckCall(k, d);
  const auto n = static_cast<long>(out.size());
  if (n == 0) return;
  const double l = im.track.sleeper_spacing;
  const double reach = im.Reach(k, d);
  Seats local;
  if (!cached || cached->distance != d || cached->reach != reach) local = SeatsWithin(d, reach);
  const Seats& seats = (!cached || cached->distance != d || cached->reach != reach) ? local : *cached;
  std::vector<Complex> g(seats.r.size());
  im.Table().Evaluate(k, seats.r, g);
  CVec ring = CVec::Zero(n);
  // e^{-i kappa_0 j L} by rotation along runs of consecutive j (round-off ~ J eps).
  const Complex step = std::polar(1.0, -kappa0 * l);
  Complex phase(0.0, 0.0);
  long last_j = 0;
  for (std::size_t i = 0; i < seats.j.size(); ++i) {
    const long j = seats.j[i];
    phase = (i > 0 && j == last_j + 1) ? phase * step : std::polar(1.0, -kappa0 * static_cast<double>(j) * l);
    last_j = j;
    ring(((j % n) + n) % n) += seats.w[i] * g[i] * phase;
  }
  fft::ComplexDft(ring, fft::Direction::kBackward);  // sum_j s_j e^{+2 pi i i' j / n}
  const double dkappa = 2.0 * kPi / (static_cast<double>(n) * l);
  const double y_near = d - 0.5 * im.track.track_gauge, y_far = d + 0.5 * im.track.track_gauge;
  for (long i = 0; i < n; ++i)
    out[static_cast<std::size_t>(i)] =
        ring(i) + im.Analytic(k, kappa0 - static_cast<double>(i) * dkappa, y_near, y_far, im.settings.ring_cut_exponent);
}

void GroundTransfer::SectionRing(std::size_t k, double d, double kappa0, const TrackSection& section,
                                 std::span<Complex> out) const {
  const Impl& im = *impl_;
  im.CheckCall(k, d);
  if (!(section.half_length > section.clearance + section.taper) || !(section.taper > 0.0) ||
      !(section.clearance >= 0.0))
    throw ConfigError("ground transfer: a track section needs half_length > clearance + taper, taper > 0, clearance >= 0");
  const auto n = static_cast<long>(out.size());
  if (n == 0) return;
  const double l = im.track.sleeper_spacing;
  const long jmax = static_cast<long>(std::floor((section.half_length - section.clearance) / l));
  std::vector<double> x;
  std::vector<long> js;
  std::vector<double> w;
  for (long j = -jmax; j <= jmax; ++j) {
    const double wj = section.Weight(static_cast<double>(j) * l);
    if (wj <= 0.0) continue;
    x.push_back(static_cast<double>(j) * l);
    js.push_back(j);
    w.push_back(wj);
  }
  std::vector<Complex> g(x.size());
  SleeperGreens(k, d, x, g);
  CVec ring = CVec::Zero(n);
  for (std::size_t i = 0; i < x.size(); ++i)
    ring(((js[i] % n) + n) % n) += w[i] * g[i] * std::polar(1.0, -kappa0 * x[i]);
  fft::ComplexDft(ring, fft::Direction::kBackward);
  for (long i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = ring(i);
}

Complex GroundTransfer::Floquet(std::size_t k, double d, double kappa) const {
  const Impl& im = *impl_;
  im.CheckCall(k, d);
  const double omega = BinAngularFrequency(k, im.df);
  const double y_near = d - 0.5 * im.track.track_gauge, y_far = d + 0.5 * im.track.track_gauge;
  // Both seats' remainders from one pass over the q nodes: the kernel once a node, on the
  // panels of the farther seat, which the nearer seat's integral accepts too (every
  // distance's integral meets the tolerance). For a half-space this took 14 % of the CPU
  // time off a cold first run against seat by seat, and moved the PPV by < 1e-10
  // (docs/ground-transfer.md, "Speed").
  const Complex remainder = im.AliasSum(k, kappa, y_near, [&](double kx) {
    const double y[2] = {y_near, y_far};
    Complex w[2];
    im.greens->MixedRemainder(kx, y, omega, w);
    return w[0] + w[1];
  });
  return im.Analytic(k, kappa, y_near, y_far) + remainder;
}

void GroundTransfer::SleeperGreens(std::size_t k, double d, std::span<const double> x,
                                   std::span<Complex> out) const {
  const Impl& im = *impl_;
  im.CheckCall(k, d);
  RAILVIB_DEMAND(out.size() == x.size(), "SleeperGreens: out.size() != x.size()");
  const GreensSplit& s = im.splits[k];
  const double reach = im.Reach(k, d);
  std::vector<double> radii;
  std::vector<std::size_t> index;
  std::vector<double> weight;
  for (std::size_t i = 0; i < x.size(); ++i) {
    out[i] = 0.0;
    for (double y : {d - 0.5 * im.track.track_gauge, d + 0.5 * im.track.track_gauge}) {
      const double r = std::hypot(x[i], y);
      out[i] += s.RealSpace(r);
      const double w = im.Taper(r, reach);
      if (w > 0.0) {
        radii.push_back(r);
        index.push_back(i);
        weight.push_back(w);
      }
    }
  }
  std::vector<Complex> g(radii.size());
  im.Table().Evaluate(k, radii, g);
  for (std::size_t m = 0; m < radii.size(); ++m) out[index[m]] += weight[m] * g[m];
}

}  // namespace railvib::soil
