#include "railvib/assessment/frequency_weighting.hpp"

#include <cmath>
#include <string>

#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/core/units.hpp"

namespace railvib::assessment {

WeightingParams WmWeighting() {
  WeightingParams w;
  w.f1 = 0.7943;     // ISO 2631-2:2003 / ISO 8041, REFERENCE-DATA.md section 5 [M]
  w.f2 = 100.0;
  w.f3 = 5.684;
  w.f4 = 5.684;
  w.q4 = 0.50;
  return w;
}

std::complex<double> WeightingResponse(const WeightingParams& w, double freq) {
  using C = std::complex<double>;
  if (freq <= 0.0) return {0.0, 0.0};
  const C s(0.0, units::HzToRadPerS(freq));
  const double q1 = 1.0 / std::sqrt(2.0);
  const double w1 = units::HzToRadPerS(w.f1), w2 = units::HzToRadPerS(w.f2);
  C h = s * s / (s * s + w1 * s / q1 + w1 * w1);
  h *= w2 * w2 / (s * s + w2 * s / q1 + w2 * w2);
  if (w.f3 > 0.0) {
    const double w3 = units::HzToRadPerS(w.f3), w4 = units::HzToRadPerS(w.f4);
    h *= (1.0 + s / w3) / (1.0 + s / (w.q4 * w4) + s * s / (w4 * w4));
  }
  if (w.f5 > 0.0) {
    const double w5 = units::HzToRadPerS(w.f5), w6 = units::HzToRadPerS(w.f6);
    h *= (1.0 + s / (w.q5 * w5) + s * s / (w5 * w5)) / (1.0 + s / (w.q6 * w6) + s * s / (w6 * w6)) *
         ((w5 / w6) * (w5 / w6));
  }
  return h;
}

double WeightingMagnitude(const WeightingParams& w, double freq) {
  return std::abs(WeightingResponse(w, freq));
}

Vec WeightVelocity(const Vec& v, double dt, const WeightingParams& w) {
  if (v.size() == 0) throw ConfigError("WeightVelocity: empty velocity history");
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw ConfigError("WeightVelocity: dt = " + std::to_string(dt) + " must be positive and finite");
  const auto pad = static_cast<std::size_t>(std::ceil(kWeightingPadSeconds / dt));
  const std::size_t n = fft::GoodFftSize(static_cast<std::size_t>(v.size()) + pad);
  Vec x = Vec::Zero(static_cast<Eigen::Index>(n));
  x.head(v.size()) = v;
  fft::OneSidedSpectrum spec = fft::ForwardFft(x, dt);
  for (Eigen::Index k = 0; k < spec.values.size(); ++k)
    spec.values(k) *= WeightingResponse(w, spec.frequency(static_cast<std::size_t>(k)));
  return fft::InverseFft(spec);
}

}  // namespace railvib::assessment
