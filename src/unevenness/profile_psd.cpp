#include "railvib/unevenness/profile_psd.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "railvib/core/bands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/core/units.hpp"

namespace railvib::unevenness {

namespace {
// Bin correlations below this are dropped from the band sums (Hann: r_3 = 0 exactly).
constexpr double kNegligibleCorrelation = 1e-12;
}  // namespace

ProfilePsdEstimate WelchPsd(const Vec& h, double dx, const WelchSettings& st) {
  const auto num = static_cast<std::size_t>(h.size());
  const std::size_t n = st.segment_samples;
  if (!(dx > 0.0) || !std::isfinite(dx)) throw ConfigError("Welch PSD: sample spacing must be positive and finite");
  if (n < 16 || n > num) {
    std::ostringstream m;
    m << "Welch PSD: segment of " << n << " samples is outside the allowed range [16, " << num
      << "] (the number of samples)";
    throw ConfigError(m.str());
  }
  if (!(st.overlap >= 0.0) || !(st.overlap <= 0.9)) {
    std::ostringstream m;
    m << "Welch PSD: overlap " << st.overlap << " is outside the allowed range [0, 0.9]";
    throw ConfigError(m.str());
  }
  const std::size_t step = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(n * (1.0 - st.overlap))));
  Vec w(static_cast<Eigen::Index>(n));
  for (std::size_t j = 0; j < n; ++j) w[static_cast<Eigen::Index>(j)] = 0.5 * (1.0 - std::cos(units::kTwoPi * j / n));
  const double sum_w2 = w.squaredNorm();

  ProfilePsdEstimate e;
  e.dx = dx;
  e.segment_samples = n;
  e.wavenumber_step = units::kTwoPi / (static_cast<double>(n) * dx);
  const std::size_t bins = n / 2;
  e.psd.assign(bins, 0.0);
  for (std::size_t k = 1; k <= bins; ++k) e.wavenumber.push_back(static_cast<double>(k) * e.wavenumber_step);
  // The least-squares line of a segment: h ≈ a + b (j - (n-1)/2).
  const double centre = 0.5 * static_cast<double>(n - 1);
  double sum_t2 = 0.0;
  for (std::size_t j = 0; j < n; ++j) sum_t2 += (j - centre) * (j - centre);
  for (std::size_t start = 0; start + n <= num; start += step) {
    const Vec seg = h.segment(static_cast<Eigen::Index>(start), static_cast<Eigen::Index>(n));
    const double a = seg.mean();
    double b = 0.0;
    for (std::size_t j = 0; j < n; ++j) b += (j - centre) * seg[static_cast<Eigen::Index>(j)];
    b /= sum_t2;
    Vec y(static_cast<Eigen::Index>(n));
    for (std::size_t j = 0; j < n; ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      y[i] = w[i] * (seg[i] - a - b * (j - centre));
    }
    const fft::OneSidedSpectrum s = fft::ForwardFft(y, dx);
    for (std::size_t k = 1; k <= bins; ++k) {
      const double c = fft::OneSidedWeight(k, n);
      e.psd[k - 1] += c * std::norm(s.values[static_cast<Eigen::Index>(k)]) / (units::kTwoPi * dx * sum_w2);
    }
    ++e.num_segments;
  }
  for (double& p : e.psd) p /= static_cast<double>(e.num_segments);

  // Degrees of freedom (Welch 1967 eq. 10) and the bins' correlations.
  const auto big_k = static_cast<double>(e.num_segments);
  double denominator = 1.0;
  for (std::size_t m = 1; m < e.num_segments && m * step < n; ++m) {
    double cross = 0.0;
    for (std::size_t j = 0; j + m * step < n; ++j)
      cross += w[static_cast<Eigen::Index>(j)] * w[static_cast<Eigen::Index>(j + m * step)];
    const double rho = (cross / sum_w2) * (cross / sum_w2);
    denominator += 2.0 * (1.0 - static_cast<double>(m) / big_k) * rho;
  }
  e.degrees_of_freedom = 2.0 * big_k / denominator;
  for (std::size_t d = 0; d < n / 2; ++d) {
    Complex sum{0.0, 0.0};
    for (std::size_t j = 0; j < n; ++j)
      sum += w[static_cast<Eigen::Index>(j)] * w[static_cast<Eigen::Index>(j)] *
             std::polar(1.0, -units::kTwoPi * static_cast<double>(j * d % n) / static_cast<double>(n));
    const double r = std::norm(sum) / (sum_w2 * sum_w2);
    if (r < kNegligibleCorrelation) break;
    e.bin_correlation.push_back(r);
  }
  return e;
}

namespace {
// Width of bin k's cell [φ_k - Δφ/2, φ_k + Δφ/2] inside [lo, hi].
double CellOverlap(const ProfilePsdEstimate& e, std::size_t k, double lo, double hi) {
  const double a = e.wavenumber[k] - 0.5 * e.wavenumber_step, b = e.wavenumber[k] + 0.5 * e.wavenumber_step;
  return std::max(0.0, std::min(b, hi) - std::max(a, lo));
}
}  // namespace

double BandVariance(const ProfilePsdEstimate& e, double lo, double hi) {
  double v = 0.0;
  for (std::size_t k = 0; k < e.psd.size(); ++k) v += e.psd[k] * CellOverlap(e, k, lo, hi);
  return v;
}

double BandDegreesOfFreedom(const ProfilePsdEstimate& e, double lo, double hi) {
  std::vector<std::pair<std::size_t, double>> terms;  // (bin, c_i H_i)
  for (std::size_t k = 0; k < e.psd.size(); ++k) {
    const double c = CellOverlap(e, k, lo, hi);
    if (c > 0.0) terms.emplace_back(k, c * e.psd[k]);
  }
  double sum = 0.0, var = 0.0;
  for (const auto& [i, ti] : terms) {
    sum += ti;
    for (const auto& [l, tl] : terms) {
      const std::size_t d = i > l ? i - l : l - i;
      if (d < e.bin_correlation.size()) var += ti * tl * e.bin_correlation[d];
    }
  }
  return var > 0.0 ? e.degrees_of_freedom * sum * sum / var : 0.0;
}

double WavelengthBand::min_wavenumber() const { return units::kTwoPi / longest; }
double WavelengthBand::max_wavenumber() const { return units::kTwoPi / shortest; }

std::vector<WavelengthBand> ThirdOctaveWavelengthBands(double min_wavelength, double max_wavelength) {
  if (!(min_wavelength >= 1e-3) || !(max_wavelength > min_wavelength) || !(max_wavelength <= 1e5)) {
    std::ostringstream m;
    m << "wavelength bands " << min_wavelength << " .. " << max_wavelength
      << " m: need 1 mm <= shortest < longest <= 100 km";
    throw ConfigError(m.str());
  }
  constexpr double kEndSlack = 1e-9;  // relative, so that 0.1 m and 10 m are centres
  const int x_lo = static_cast<int>(std::ceil(10.0 * std::log10(min_wavelength) - kEndSlack));
  const int x_hi = static_cast<int>(std::floor(10.0 * std::log10(max_wavelength) + kEndSlack));
  std::vector<WavelengthBand> out;
  for (int x = x_hi; x >= x_lo; --x) {
    // The IEC band of index x - 30 has f_m = 1000 · 10^((x-30)/10) = 10^(x/10): its
    // nominal label is the R10 number of λ_m in metres.
    const bands::ThirdOctaveBand b = bands::ThirdOctaveBandOf(x - 30);
    WavelengthBand w;
    w.index = x;
    w.centre = b.center;
    w.shortest = b.lower;
    w.longest = b.upper;
    w.nominal = b.nominal;
    w.label = b.label;
    out.push_back(w);
  }
  return out;
}

}  // namespace railvib::unevenness
