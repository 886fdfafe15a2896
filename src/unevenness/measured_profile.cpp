#include "railvib/unevenness/measured_profile.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <sstream>

#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/core/units.hpp"

namespace railvib::unevenness {

MeasuredProfile::MeasuredProfile(std::vector<double> x, std::vector<double> h)
    : x_(std::move(x)), h_(std::move(h)) {
  if (x_.size() != h_.size())
    throw ConfigError("measured profile: " + std::to_string(x_.size()) + " positions but " +
                      std::to_string(h_.size()) + " heights");
  if (x_.size() < 2) throw ConfigError("measured profile: needs at least 2 samples");
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (!std::isfinite(x_[i]) || !std::isfinite(h_[i])) {
      std::ostringstream s;
      s << "measured profile: sample " << i << " (x = " << x_[i] << " m, h = " << h_[i]
        << " m) is not finite";
      throw ConfigError(s.str());
    }
    if (i > 0 && !(x_[i] > x_[i - 1])) {
      std::ostringstream s;
      s.precision(10);
      s << "measured profile: positions must increase strictly, but x[" << i << "] = " << x_[i]
        << " m follows x[" << i - 1 << "] = " << x_[i - 1] << " m";
      throw ConfigError(s.str());
    }
  }
}

double MeasuredProfile::Evaluate(double x) const {
  if (!(x >= x_.front() && x <= x_.back())) {
    std::ostringstream s;
    s.precision(10);
    s << "measured profile: x = " << x << " m is outside the measured range [" << x_.front()
      << ", " << x_.back() << "] m";
    throw ConfigError(s.str());
  }
  auto it = std::upper_bound(x_.begin(), x_.end(), x);
  if (it == x_.end()) return h_.back();
  const auto i = static_cast<std::size_t>(it - x_.begin());  // x_[i-1] <= x < x_[i]
  const double w = (x - x_[i - 1]) / (x_[i] - x_[i - 1]);
  return (1.0 - w) * h_[i - 1] + w * h_[i];
}

std::vector<SpectralLine> MeasuredProfile::SpectralLines(double dx, double min_wavelength,
                                                         double max_wavelength) const {
  if (!(min_wavelength > 0.0 && max_wavelength > min_wavelength))
    throw ConfigError("measured profile spectral lines: need 0 < min_wavelength < max_wavelength");
  if (!(dx > 0.0 && dx <= 0.5 * min_wavelength))
    throw ConfigError("measured profile spectral lines: resampling step dx = " +
                      std::to_string(dx) + " m must be in (0, min_wavelength/2]");
  // Round-off slack so that a record of exactly (N-1) dx keeps its last sample.
  constexpr double kGridSlack = 1e-9;  // [-], fraction of dx
  const auto n =
      static_cast<std::size_t>(std::floor((x_max() - x_min()) / dx + kGridSlack)) + 1;
  Vec samples(static_cast<Eigen::Index>(n));
  for (std::size_t j = 0; j < n; ++j)
    samples[static_cast<Eigen::Index>(j)] =
        Evaluate(std::min(x_min() + static_cast<double>(j) * dx, x_max()));
  const fft::OneSidedSpectrum s = fft::ForwardFft(samples, dx);
  const double length = static_cast<double>(n) * dx;
  const double step = units::kTwoPi / length;
  std::vector<SpectralLine> lines;
  for (Eigen::Index k = 1; k < s.values.size(); ++k) {
    const double wavenumber = static_cast<double>(k) * step;
    // Lines on the band's ends are kept despite round-off.
    constexpr double kEndSlack = 1e-9;  // relative
    if (wavenumber < units::kTwoPi / max_wavelength * (1.0 - kEndSlack) ||
        wavenumber > units::kTwoPi / min_wavelength * (1.0 + kEndSlack))
      continue;
    // h_j = df Σ X_k e^{i 2π jk/N} (fft.hpp), df = 1/L: a pair ±k gives
    // (w_k/L) |X_k| cos(2π k (x - x_min)/L + arg X_k), w_k = 2 (1 at Nyquist).
    SpectralLine line;
    line.wavenumber = wavenumber;
    line.amplitude = fft::OneSidedWeight(static_cast<std::size_t>(k), n) * std::abs(s.values[k]) /
                     length;
    line.phase = std::remainder(std::arg(s.values[k]) - wavenumber * x_min(), units::kTwoPi);
    lines.push_back(line);
  }
  return lines;
}


namespace {

std::string Metres(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v << " m";
  return s.str();
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The conditioning's own bounds: period, band and span.
void CheckConditioning(const ProfileConditioning& c) {
  const double lp = c.period;
  if (!(lp > 0.0) || !(c.min_wavelength > 0.0) || !(c.max_wavelength > c.min_wavelength) ||
      !(c.max_wavelength <= 0.5 * lp) || !std::isfinite(c.origin) || !(c.needed_end > c.needed_begin)) {
    std::ostringstream m;
    m << "measured profile conditioning: need period > 0, 0 < min_wavelength < max_wavelength <= period/2 and "
         "needed_begin < needed_end; got period "
      << Metres(lp) << ", band " << Metres(c.min_wavelength) << " .. " << Metres(c.max_wavelength) << ", span "
      << Metres(c.needed_begin) << " .. " << Metres(c.needed_end);
    throw ConfigError(m.str());
  }
}

// Whether the record, with the taper, covers the span the passage needs (else a
// ConfigError); a note when it extends beyond the period.
void CheckCoverage(const ProfileConditioning& c, ConditionedProfile& out, double r0, double r1, double half,
                   double slack, double taper, double inner_begin, double inner_end) {
  if (c.needed_begin < inner_begin - slack || c.needed_end > inner_end + slack) {
    std::ostringstream msg;
    msg << "the measured profile covers track x = " << Metres(r0) << " .. " << Metres(r1) << " (x_m - origin, origin "
        << Metres(c.origin) << "), but the passage needs x = " << Metres(c.needed_begin) << " .. "
        << Metres(c.needed_end)
        << (out.tapered ? " and " + Metres(taper) + " beyond each end for the taper to zero" : std::string())
        << ": a record of at least " << Metres(c.needed_end - c.needed_begin + (out.tapered ? 2.0 * taper : 0.0))
        << " placed over it";
    throw ConfigError(msg.str());
  }
  if (!c.repeat && (r0 < -half - slack || r1 > half + slack))
    out.notes.push_back("the record extends beyond the profile period x = " + Metres(-half) + " .. " + Metres(half) +
                        " (track coordinates): only that period of it is used");
}

// The record's resolution: the shortest wavelength it resolves is twice its median spacing.
// Sets out.median_spacing and the band of out; a record too coarse for the band is an error.
void ResolveBand(const MeasuredProfile& record, const ProfileConditioning& c, ConditionedProfile& out) {
  std::vector<double> spacing;
  for (std::size_t i = 1; i < record.x().size(); ++i) spacing.push_back(record.x()[i] - record.x()[i - 1]);
  out.median_spacing = Median(spacing);
  out.min_wavelength = c.min_wavelength;
  out.max_wavelength = c.max_wavelength;
  constexpr double kSpacingSlack = 1e-9;  // relative: a spacing of exactly λ_min/2 resolves λ_min
  if (2.0 * out.median_spacing > c.min_wavelength * (1.0 + kSpacingSlack)) {
    out.min_wavelength = 2.0 * out.median_spacing;
    if (!(out.min_wavelength < c.max_wavelength))
      throw ConfigError("the measured profile's median sample spacing " + Metres(out.median_spacing) +
                        " resolves no wavelength of the band " + Metres(c.min_wavelength) + " .. " +
                        Metres(c.max_wavelength) + " (the shortest it resolves is twice the spacing)");
    out.notes.push_back("the record's median sample spacing " + Metres(out.median_spacing) +
                        " resolves wavelengths down to " + Metres(out.min_wavelength) + ", not " +
                        Metres(c.min_wavelength) + ": the band " + Metres(c.min_wavelength) + " .. " +
                        Metres(out.min_wavelength) + " is left empty");
  }
}

// x_j = -L_p/2 + j dx: the tool's grid over one period.
double GridX(double half, double dx, std::int64_t j) { return -half + static_cast<double>(j) * dx; }

// 3. Samples on the grid over U = [out.used_begin, out.used_end], the end-matching line and
// the mean removed; `inside` gets the grid points in U. Sets out.trend_slope and out.mean_removed.
Vec GridSamples(const std::function<double(double)>& value, std::int64_t m, double half, double dx,
                ConditionedProfile& out, std::vector<std::int64_t>& inside) {
  const double u0 = out.used_begin, u1 = out.used_end;
  const double e0 = value(u0), e1 = value(u1);
  out.trend_slope = (e1 - e0) / (u1 - u0);
  Vec samples = Vec::Zero(m);
  for (std::int64_t j = 0; j < m; ++j) {
    const double x = GridX(half, dx, j);
    if (x < u0 - 1e-9 * dx || x > u1 + 1e-9 * dx) continue;
    samples[j] = value(x) - (e0 + out.trend_slope * (x - u0));
    inside.push_back(j);
  }
  if (inside.empty()) throw ConfigError("the measured profile covers no point of the profile grid");
  double mean = 0.0, raw_mean = 0.0;
  for (std::int64_t j : inside) {
    mean += samples[j];
    raw_mean += value(GridX(half, dx, j));
  }
  mean /= static_cast<double>(inside.size());
  out.mean_removed = raw_mean / static_cast<double>(inside.size());  // the record's mean level over U
  for (std::int64_t j : inside) samples[j] -= mean;
  return samples;
}

// 4. Taper to zero over `taper` at the ends of a stretch shorter than the period.
void TaperEnds(Vec& samples, const std::vector<std::int64_t>& inside, double half, double dx, double u0,
              double u1, double taper) {
  for (std::int64_t j : inside) {
    const double x = GridX(half, dx, j);
    const double from_end = std::min(x - u0, u1 - x);
    if (from_end < taper) samples[j] *= 0.5 * (1.0 - std::cos(std::numbers::pi * std::max(0.0, from_end) / taper));
  }
}

}  // namespace

ConditionedProfile ConditionProfile(const MeasuredProfile& record, const ProfileConditioning& c) {
  const double lp = c.period;
  CheckConditioning(c);
  ConditionedProfile out;
  const double half = 0.5 * lp;
  if (c.needed_begin < -half || c.needed_end > half)
    throw ConfigError("the passage needs track x = " + Metres(c.needed_begin) + " .. " + Metres(c.needed_end) +
                      ", beyond one profile period (" + Metres(lp) + ", x = " + Metres(-half) + " .. " +
                      Metres(half) + "): a measured profile would repeat within it");

  // The tool's grid over one period, closed: x_j = -L_p/2 + j dx, j = 0 .. M.
  const auto m = static_cast<std::int64_t>(ProfileGridSize(lp, c.min_wavelength));
  const double dx = lp / static_cast<double>(m);
  // Round-off slack when comparing a record's end with the window's (a fraction of dx).
  const double slack = 0.5 * dx;

  // 1-2. The record in track coordinates, and the stretch U of the window it covers.
  const double r0 = record.x_min() - c.origin, r1 = record.x_max() - c.origin;
  const double record_length = r1 - r0;
  auto record_at = [&](double x) {  // x in track coordinates, inside [r0, r1]
    return record.Evaluate(std::clamp(x + c.origin, record.x_min(), record.x_max()));
  };
  const double taper = c.max_wavelength;
  std::function<double(double)> value;
  if (c.repeat) {
    // End-match the record on its own ends, so that the repetitions join continuously.
    const double h0 = record_at(r0), h1 = record_at(r1);
    value = [&, h0, h1](double x) {
      double u = std::fmod(x - r0, record_length);
      if (u < 0.0) u += record_length;
      return record_at(r0 + u) - (h0 + (h1 - h0) * u / record_length);
    };
    out.used_begin = -half;
    out.used_end = half;
    out.repeats = lp / record_length;
  } else {
    value = record_at;
    out.used_begin = std::max(r0, -half);
    out.used_end = std::min(r1, half);
  }
  const bool whole = out.used_begin <= -half + slack && out.used_end >= half - slack;
  if (whole) {
    out.used_begin = -half;
    out.used_end = half;
  }
  out.tapered = !whole;
  const double inner_begin = out.tapered ? out.used_begin + taper : out.used_begin;
  const double inner_end = out.tapered ? out.used_end - taper : out.used_end;
  CheckCoverage(c, out, r0, r1, half, slack, taper, inner_begin, inner_end);

  ResolveBand(record, c, out);

  // 3. Samples on the grid over U, the end-matching line and the mean removed.
  const double u0 = out.used_begin, u1 = out.used_end;
  std::vector<std::int64_t> inside;
  Vec samples = GridSamples(value, m, half, dx, out, inside);

  // 4. Taper to zero at the ends of a stretch shorter than the period.
  if (out.tapered) TaperEnds(samples, inside, half, dx, u0, u1, taper);

  // 5. The band's lines of one period.
  const auto [k_min, k_max] = BandLineIndices(lp, out.min_wavelength, out.max_wavelength);
  out.profile = PeriodicProfile::FromPeriodSamples(lp, -half, samples, k_min, k_max);
  return out;
}

}  // namespace railvib::unevenness
