// Characteristics of the track alone: its static deflection under a wheel load,
// the stiffness the wheel sees, and the resonances visible in its receptance,
// among them the pinned-pinned resonance of the rail between sleepers.
#pragma once

#include <string>
#include <vector>

#include "railvib/screening/track_receptance.hpp"

namespace railvib::screening {

struct TrackStatics {
  double wheel_load{};             ///< P [N]
  double deflection_midspan{};     ///< rail deflection under P applied at midspan [m]
  double deflection_above_sleeper{};  ///< rail deflection under P applied above a sleeper [m]
  double stiffness_midspan{};      ///< P / deflection [N/m]
  double stiffness_above_sleeper{};
  double max_ballast_force_share{};  ///< largest ballast force / P (load above a sleeper)
};

/// A local extremum of |H(f)|.
struct ReceptanceFeature {
  std::string where;   ///< "above sleeper" or "midspan"
  std::string kind;    ///< "peak" or "trough"
  double freq{};       ///< [Hz]
  double magnitude{};  ///< |H| [m/N]
};

TrackStatics ComputeTrackStatics(const TrackReceptance& track, double wheel_load);

/// Pinned-pinned frequency of an Euler-Bernoulli rail over spans L:
/// f = (pi / L)^2 sqrt(E I / (rho A)) / (2 pi) [Hz].
double PinnedPinnedFrequency(const track::TrackParams& p);

/// Peaks and troughs of |H| above a sleeper and at midspan on the grid freq [Hz]
/// (refined by a parabola through the three grid points around each extremum).
std::vector<ReceptanceFeature> FindReceptanceFeatures(const TrackReceptance& track,
                                                      const std::vector<double>& freq);

}  // namespace railvib::screening
