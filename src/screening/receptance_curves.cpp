#include "railvib/screening/receptance_curves.hpp"

#include "railvib/core/units.hpp"

namespace railvib::screening {

ReceptanceCurves ComputeReceptanceCurves(const CoupledBogie& coupled, const TrackReceptance& track,
                                         double sleeper_x, const std::vector<double>& freq) {
  using vehicle::BogieDof;
  using vehicle::Index;
  const auto n = static_cast<Eigen::Index>(freq.size());
  ReceptanceCurves out;
  out.freq = freq;
  out.wheel.resize(n);
  out.car_body.resize(n);
  out.bogie.resize(n);
  out.track_above_sleeper.resize(n);
  out.track_midspan.resize(n);
  const auto xw = coupled.wheel_positions();
  const std::vector<double> points = {xw[0], xw[1], sleeper_x};
  for (Eigen::Index k = 0; k < n; ++k) {
    const Complex s(0.0, units::HzToRadPerS(freq[static_cast<std::size_t>(k)]));
    const CMat h = track.Evaluate(s, points);  // one factorisation for all three points
    const BogieCVector q = coupled.ResponseToWheelForce(s, 0, h.topLeftCorner<2, 2>());
    out.wheel(k) = q(Index(BogieDof::kWheel1));
    out.car_body(k) = q(Index(BogieDof::kCarBody));
    out.bogie(k) = q(Index(BogieDof::kBogie));
    out.track_midspan(k) = h(0, 0);
    out.track_above_sleeper(k) = h(2, 2);
  }
  return out;
}

}  // namespace railvib::screening
