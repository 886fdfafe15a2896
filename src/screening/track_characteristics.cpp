#include "railvib/screening/track_characteristics.hpp"

#include <cmath>

#include "railvib/core/units.hpp"

namespace railvib::screening {

TrackStatics ComputeTrackStatics(const TrackReceptance& track, double wheel_load) {
  const auto& m = track.model();
  const double x_sleeper = track.centre();
  const double x_mid = x_sleeper + 0.5 * m.params().support.sleeper_spacing;
  TrackStatics s;
  s.wheel_load = wheel_load;
  const Vec u_mid = track.StaticResponse(x_mid, wheel_load);
  const Vec u_sl = track.StaticResponse(x_sleeper, wheel_load);
  const track::RailPoint pm = m.Locate(x_mid), ps = m.Locate(x_sleeper);
  for (int k = 0; k < 4; ++k) {
    s.deflection_midspan += pm.weights[k] * u_mid(pm.dofs[k]);
    s.deflection_above_sleeper += ps.weights[k] * u_sl(ps.dofs[k]);
  }
  s.stiffness_midspan = wheel_load / s.deflection_midspan;
  s.stiffness_above_sleeper = wheel_load / s.deflection_above_sleeper;
  for (int j = 0; j < m.num_sleepers(); ++j) {
    const double f = m.BallastStiffness(j) * (u_sl(m.sleeper_dof(j)) - u_sl(m.foundation_dof(j)));
    s.max_ballast_force_share = std::max(s.max_ballast_force_share, f / wheel_load);
  }
  return s;
}

double PinnedPinnedFrequency(const track::TrackParams& p) {
  const double l = p.support.sleeper_spacing;
  return std::pow(units::kPi / l, 2) * std::sqrt(track::RailBendingStiffness(p.rail) / track::RailMassPerLength(p.rail)) /
         units::kTwoPi;
}

std::vector<ReceptanceFeature> FindReceptanceFeatures(const TrackReceptance& track,
                                                      const std::vector<double>& freq) {
  const double x_sleeper = track.centre();
  const double x_mid = x_sleeper + 0.5 * track.model().params().support.sleeper_spacing;
  std::vector<double> a_sl(freq.size()), a_mid(freq.size());
  for (std::size_t k = 0; k < freq.size(); ++k) {
    const CMat h = track.Evaluate(Complex(0.0, units::HzToRadPerS(freq[k])), {x_sleeper, x_mid});
    a_sl[k] = std::abs(h(0, 0));
    a_mid[k] = std::abs(h(1, 1));
  }
  std::vector<ReceptanceFeature> out;
  auto scan = [&](const std::vector<double>& a, const char* where) {
    std::vector<ReceptanceFeature> found;
    for (std::size_t k = 1; k + 1 < a.size(); ++k) {
      const bool peak = a[k] > a[k - 1] && a[k] >= a[k + 1];
      const bool trough = a[k] < a[k - 1] && a[k] <= a[k + 1];
      if (!peak && !trough) continue;
      // Parabola through (k-1, k, k+1) in log magnitude.
      const double y0 = std::log(a[k - 1]), y1 = std::log(a[k]), y2 = std::log(a[k + 1]);
      const double denom = y0 - 2.0 * y1 + y2;
      const double shift = std::abs(denom) > 0.0 ? 0.5 * (y0 - y2) / denom : 0.0;
      const double df = freq[k + 1] - freq[k];
      found.push_back({where, peak ? "peak" : "trough", freq[k] + shift * df,
                       std::exp(y1 - 0.25 * (y0 - y2) * shift)});
    }
    // Keep the features that stand out from their neighbours: a peak at least
    // kProminence times the higher of the adjacent troughs (and conversely);
    // this drops the small ripple left by the truncated track near its cut-off.
    constexpr double kProminence = 1.02;  // magnitude ratio [-]
    for (std::size_t i = 0; i < found.size(); ++i) {
      const double m = found[i].magnitude;
      const double left = i > 0 ? found[i - 1].magnitude : a.front();
      const double right = i + 1 < found.size() ? found[i + 1].magnitude : a.back();
      const bool keep = found[i].kind == "peak" ? m > kProminence * std::max(left, right)
                                                : m * kProminence < std::min(left, right);
      if (keep) out.push_back(found[i]);
    }
  };
  scan(a_sl, "above sleeper");
  scan(a_mid, "midspan");
  return out;
}

}  // namespace railvib::screening
