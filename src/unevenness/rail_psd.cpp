#include "railvib/unevenness/rail_psd.hpp"

#include <array>
#include <cmath>
#include <sstream>

#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"

namespace railvib::unevenness {
namespace {

// 8-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 4> kGaussNodes = {0.1834346424956498, 0.5255324099163290,
                                               0.7966664774136267, 0.9602898564975363};
constexpr std::array<double, 4> kGaussWeights = {0.3626837833783620, 0.3137066458778873,
                                                 0.2223810344533745, 0.1012285362903763};

// ∫ H(φ) dφ over [lo, hi] with φ = e^s, dφ = φ ds, on `num_panels` equal panels in s.
double GaussLogIntegral(const UnevennessParams& p, double lo, double hi, int num_panels) {
  const double s_lo = std::log(lo), s_hi = std::log(hi);
  const double h = (s_hi - s_lo) / num_panels;
  double sum = 0.0;
  for (int i = 0; i < num_panels; ++i) {
    const double mid = s_lo + (i + 0.5) * h;
    for (std::size_t g = 0; g < kGaussNodes.size(); ++g)
      for (double sign : {-1.0, 1.0}) {
        const double phi = std::exp(mid + sign * kGaussNodes[g] * h / 2);
        sum += kGaussWeights[g] * RailPsd(p, phi) * phi;
      }
  }
  return sum * h / 2;
}

}  // namespace

double RailPsd(const UnevennessParams& p, double wavenumber) {
  if (p.psd_model == "garg_dukkipati")
    return GargDukkipatiPsd(wavenumber, p.roughness_constant, p.cutoff_1, p.cutoff_2);
  if (p.psd_model == "fra") return FraPsd(wavenumber, p.fra_roughness, p.fra_cutoff, p.fra_scale);
  if (p.psd_model == "none") return 0.0;
  throw ConfigError("unevenness psd_model \"" + p.psd_model +
                    "\" is not one of the accepted values: \"garg_dukkipati\", \"fra\", \"none\"");
}

double WheelUnevennessPsd(const UnevennessParams& p, double speed, double freq) {
  if (!(speed > 0.0)) throw ConfigError("WheelUnevennessPsd: speed must be positive");
  if (p.psd_model == "none") return 0.0;
  const double wavenumber = units::kTwoPi * freq / speed;
  if (wavenumber < MinWavenumber(p) || wavenumber > MaxWavenumber(p)) return 0.0;
  return units::kTwoPi / speed * RailPsd(p, wavenumber);
}

double UnevennessVariance(const UnevennessParams& p, double min_wavenumber,
                          double max_wavenumber) {
  if (!(min_wavenumber > 0.0) || !(max_wavenumber >= min_wavenumber) ||
      !std::isfinite(max_wavenumber)) {
    std::ostringstream s;
    s << "UnevennessVariance: wavenumber band [" << min_wavenumber << ", " << max_wavenumber
      << "] rad/m must satisfy 0 < min <= max < inf";
    throw ConfigError(s.str());
  }
  if (p.psd_model == "none" || min_wavenumber == max_wavenumber) return 0.0;
  constexpr double kRelativeConvergence = 1e-14;
  constexpr int kMaxPanels = 1 << 16;
  double previous = GaussLogIntegral(p, min_wavenumber, max_wavenumber, 4);
  for (int panels = 8; panels <= kMaxPanels; panels *= 2) {
    const double current = GaussLogIntegral(p, min_wavenumber, max_wavenumber, panels);
    if (std::abs(current - previous) <= kRelativeConvergence * std::abs(current)) return current;
    previous = current;
  }
  throw NumericalError("UnevennessVariance: quadrature did not converge");
}

double UnevennessVariance(const UnevennessParams& p) {
  if (p.psd_model == "none") return 0.0;
  return UnevennessVariance(p, MinWavenumber(p), MaxWavenumber(p));
}

double UnevennessRms(const UnevennessParams& p) { return std::sqrt(UnevennessVariance(p)); }

}  // namespace railvib::unevenness
