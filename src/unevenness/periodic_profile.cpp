#include "railvib/unevenness/periodic_profile.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/core/units.hpp"

namespace railvib::unevenness {

double LineFrequencyHz(const SpectralLine& line, double speed) {
  return speed * line.wavenumber / units::kTwoPi;
}

Complex LineComplexAmplitude(const SpectralLine& line, double wheel_position) {
  return std::polar(line.amplitude, line.phase + line.wavenumber * wheel_position);
}

std::pair<std::int64_t, std::int64_t> BandLineIndices(double period, double min_wavelength, double max_wavelength) {
  const double step = units::kTwoPi / period;
  // Lines on the band's ends are kept despite round-off in the ratios.
  constexpr double kEndSlack = 1e-9;  // relative
  const auto k_min =
      static_cast<std::int64_t>(std::ceil(units::kTwoPi / max_wavelength / step * (1.0 - kEndSlack)));
  const auto k_max =
      static_cast<std::int64_t>(std::floor(units::kTwoPi / min_wavelength / step * (1.0 + kEndSlack)));
  return {std::max<std::int64_t>(k_min, 1), k_max};
}

std::size_t ProfileGridSize(double period, double min_wavelength) {
  const auto n = static_cast<std::size_t>(std::ceil(kProfileSamplesPerMinWavelength * period / min_wavelength));
  return 2 * fft::GoodFftSize((n + 1) / 2);
}

PeriodicProfile::PeriodicProfile(double period, std::int64_t first_index, const std::vector<double>& amplitudes,
                                 const std::vector<double>& phases) {
  if (!(period > 0.0) || !std::isfinite(period)) {
    std::ostringstream m;
    m << "periodic profile: period " << period << " m must be positive and finite";
    throw ConfigError(m.str());
  }
  if (first_index < 1) throw ConfigError("periodic profile: first line index " + std::to_string(first_index) + " < 1");
  if (amplitudes.size() != phases.size())
    throw ConfigError("periodic profile: " + std::to_string(amplitudes.size()) + " amplitudes but " +
                      std::to_string(phases.size()) + " phases");
  wavenumber_step_ = units::kTwoPi / period;
  first_index_ = first_index;
  for (std::size_t i = 0; i < amplitudes.size(); ++i) {
    if (!(amplitudes[i] >= 0.0) || !std::isfinite(amplitudes[i]) || !std::isfinite(phases[i])) {
      std::ostringstream m;
      m << "periodic profile: line " << first_index + static_cast<std::int64_t>(i) << " has amplitude "
        << amplitudes[i] << " m and phase " << phases[i] << " rad (need a finite amplitude >= 0 and a finite phase)";
      throw ConfigError(m.str());
    }
    lines_.push_back({static_cast<double>(first_index + static_cast<std::int64_t>(i)) * wavenumber_step_,
                      amplitudes[i], phases[i]});
  }
}

PeriodicProfile PeriodicProfile::FromPeriodSamples(double period, double x0, const Vec& samples, std::int64_t k_min,
                                                   std::int64_t k_max) {
  const auto m = static_cast<std::int64_t>(samples.size());
  if (m < 2) throw ConfigError("periodic profile: one period needs at least 2 samples");
  if (k_min < 1 || (k_max >= k_min && 2 * k_max >= m))
    throw ConfigError("periodic profile: lines " + std::to_string(k_min) + " .. " + std::to_string(k_max) +
                      " cannot be taken from " + std::to_string(m) + " samples per period (need 1 <= k_min and "
                      "k_max < M/2)");
  if (k_max < k_min) {
    PeriodicProfile flat;
    flat.wavenumber_step_ = units::kTwoPi / period;
    flat.first_index_ = k_min;
    return flat;
  }
  const double dx = period / static_cast<double>(m);
  const fft::OneSidedSpectrum s = fft::ForwardFft(samples, dx);
  const double step = units::kTwoPi / period;
  std::vector<double> amplitude, phase;
  for (std::int64_t k = k_min; k <= k_max; ++k) {
    // h_j = (1/L) Σ_k X_k e^{i 2π jk/M} (fft.hpp, df = 1/L): the pair ±k gives
    // (2/L) |X_k| cos(2π k j/M + arg X_k), and 2π k j/M = k Δφ (x_j - x_0).
    const Complex xk = s.values[static_cast<Eigen::Index>(k)];
    amplitude.push_back(2.0 * std::abs(xk) / period);
    phase.push_back(std::remainder(std::arg(xk) - static_cast<double>(k) * step * x0, units::kTwoPi));
  }
  return PeriodicProfile(period, k_min, amplitude, phase);
}

double PeriodicProfile::Evaluate(double x) const {
  double h = 0.0;
  for (const auto& line : lines_) h += line.amplitude * std::cos(line.wavenumber * x + line.phase);
  return h;
}

Vec PeriodicProfile::Evaluate(const Vec& x) const {
  Vec h(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) h[i] = Evaluate(x[i]);
  return h;
}

Vec PeriodicProfile::Sample(double x0, double dx, std::size_t num_points) const {
  Vec h = Vec::Zero(static_cast<Eigen::Index>(num_points));
  // Per line, c_j = a e^{i(w (x0 + j dx) + φ)} by c_{j+1} = c_j e^{i w dx}; restarted
  // from std::polar every kRestart points so the round-off drift stays ~1e-13.
  constexpr std::size_t kRestart = 1024;
  for (const auto& line : lines_) {
    const Complex rotation = std::polar(1.0, line.wavenumber * dx);
    Complex c{};
    for (std::size_t j = 0; j < num_points; ++j) {
      if (j % kRestart == 0)
        c = std::polar(line.amplitude, line.wavenumber * (x0 + static_cast<double>(j) * dx) + line.phase);
      h[static_cast<Eigen::Index>(j)] += c.real();
      c *= rotation;
    }
  }
  return h;
}

Vec PeriodicProfile::SamplePeriod(std::size_t num_points) const {
  if (lines_.empty()) return Vec::Zero(static_cast<Eigen::Index>(num_points));
  const auto k_max = static_cast<std::size_t>(last_index());
  if (num_points <= 2 * k_max)
    throw ConfigError("PeriodicProfile::SamplePeriod: " + std::to_string(num_points) +
                      " points per period cannot represent line k_max = " + std::to_string(k_max) +
                      "; need more than " + std::to_string(2 * k_max));
  // x_j = df Σ X_k e^{i 2π jk/M} over the Hermitian extension (fft.hpp) with
  // "dt" = dx = L_p/M and df = 1/L_p: bin k contributes 2 df Re(X_k e^{i 2π jk/M}),
  // which equals a_k cos(k Δφ x_j + φ_k) for X_k = a_k e^{iφ_k} / (2 df).
  fft::OneSidedSpectrum s;
  s.num_samples = num_points;
  s.dt = period() / static_cast<double>(num_points);
  s.values = CVec::Zero(static_cast<Eigen::Index>(fft::NumOneSidedBins(num_points)));
  const double df = 1.0 / period();
  for (std::size_t i = 0; i < lines_.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(first_index_ + static_cast<std::int64_t>(i));
    s.values[k] = std::polar(lines_[i].amplitude, lines_[i].phase) / (2.0 * df);
  }
  return fft::InverseFft(s);
}

double PeriodicProfile::Variance() const {
  double sum = 0.0;
  for (const auto& line : lines_) sum += 0.5 * line.amplitude * line.amplitude;
  return sum;
}

double PeriodicProfile::period() const {
  return wavenumber_step_ > 0.0 ? units::kTwoPi / wavenumber_step_ : 0.0;
}

}  // namespace railvib::unevenness
