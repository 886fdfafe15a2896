#include "railvib/core/bands.hpp"

#include <array>
#include <cmath>
#include <sstream>

#include "railvib/core/error.hpp"

namespace railvib::bands {
namespace {

// R10 nominal mantissas of the base-10 one-third-octave series (IEC 61260-1 Annex E).
constexpr std::array<double, 10> kNominalMantissa = {1.0, 1.25, 1.6, 2.0, 2.5,
                                                     3.15, 4.0, 5.0, 6.3, 8.0};
constexpr int kMinIndex = -60;
constexpr int kMaxIndex = 20;

int FloorDiv10(int x) { return x >= 0 ? x / 10 : -((-x + 9) / 10); }

}  // namespace

ThirdOctaveBand ThirdOctaveBandOf(int index) {
  if (index < kMinIndex || index > kMaxIndex)
    throw ConfigError("one-third-octave band index " + std::to_string(index) +
                      " is outside the supported range [" + std::to_string(kMinIndex) + ", " +
                      std::to_string(kMaxIndex) + "]");
  ThirdOctaveBand b;
  b.index = index;
  b.center = 1000.0 * std::pow(10.0, index / 10.0);
  b.lower = b.center * std::pow(10.0, -1.0 / 20.0);
  b.upper = b.center * std::pow(10.0, 1.0 / 20.0);
  const int decade = FloorDiv10(index);
  const int mantissa = index - 10 * decade;
  b.nominal = kNominalMantissa[static_cast<std::size_t>(mantissa)] * std::pow(10.0, decade + 3);
  std::ostringstream s;
  s.precision(6);
  s << b.nominal;
  b.label = s.str();
  return b;
}

int ThirdOctaveIndexOfNominal(double nominal_freq) {
  constexpr double kLabelMatchTolerance = 1e-6;  // relative; labels have <= 3 digits
  if (nominal_freq > 0.0 && std::isfinite(nominal_freq)) {
    const int guess = static_cast<int>(std::lround(10.0 * std::log10(nominal_freq / 1000.0)));
    for (int x = guess - 1; x <= guess + 1; ++x) {
      if (x < kMinIndex || x > kMaxIndex) continue;
      const double nominal = ThirdOctaveBandOf(x).nominal;
      if (std::abs(nominal - nominal_freq) <= kLabelMatchTolerance * nominal) return x;
    }
  }
  std::ostringstream s;
  s << "frequency " << nominal_freq
    << " Hz is not a nominal one-third-octave mid-band frequency (1, 1.25, 1.6, 2, 2.5, "
       "3.15, 4, 5, 6.3, 8 times a power of ten)";
  throw ConfigError(s.str());
}

std::vector<ThirdOctaveBand> ThirdOctaveBands(double min_nominal, double max_nominal) {
  const int lo = ThirdOctaveIndexOfNominal(min_nominal);
  const int hi = ThirdOctaveIndexOfNominal(max_nominal);
  if (lo > hi) {
    std::ostringstream s;
    s << "one-third-octave range: lower band " << min_nominal << " Hz is above upper band "
      << max_nominal << " Hz";
    throw ConfigError(s.str());
  }
  std::vector<ThirdOctaveBand> bands;
  for (int x = lo; x <= hi; ++x) bands.push_back(ThirdOctaveBandOf(x));
  return bands;
}

Vec BandEnergies(const fft::OneSidedSpectrum& spectrum, const std::vector<ThirdOctaveBand>& bands) {
  const double df = fft::FrequencyStep(spectrum.num_samples, spectrum.dt);
  const auto num_bins = spectrum.values.size();
  Vec energy = Vec::Zero(static_cast<Eigen::Index>(bands.size()));
  for (std::size_t b = 0; b < bands.size(); ++b) {
    // Bins with f_1 <= k df < f_2.
    const auto k_lo = static_cast<Eigen::Index>(std::ceil(bands[b].lower / df));
    double sum = 0.0;
    for (Eigen::Index k = std::max<Eigen::Index>(k_lo - 1, 0); k < num_bins; ++k) {
      const double f = static_cast<double>(k) * df;
      if (f < bands[b].lower) continue;     // guards ceil() rounding
      if (f >= bands[b].upper) break;
      sum += fft::OneSidedWeight(static_cast<std::size_t>(k), spectrum.num_samples) *
             std::norm(spectrum.values[k]);
    }
    energy[static_cast<Eigen::Index>(b)] = sum * df;
  }
  return energy;
}

Vec BandRms(const fft::OneSidedSpectrum& spectrum, const std::vector<ThirdOctaveBand>& bands) {
  const double duration = static_cast<double>(spectrum.num_samples) * spectrum.dt;
  return (BandEnergies(spectrum, bands) / duration).cwiseSqrt();
}

}  // namespace railvib::bands
