// Shared soils for the soil tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "railvib/soil/ground_transfer.hpp"
#include "railvib/soil/soil_params.hpp"

namespace railvib::soil::test {

/// Mevergnies soil of [Kouroussis2015] Table 4 (REFERENCE-DATA.md section 0).
inline SoilParams Mevergnies() {
  SoilParams s;
  s.damping_model = "viscous";
  s.half_space.young_modulus = 129e6;
  s.half_space.density = 1600.0;
  s.half_space.poisson_ratio = 0.3;
  s.half_space.viscous_damping = 4e-4;
  return s;
}

/// The layered test site's soil (presets/sites/mevergnies_layered.toml): a 3 m layer with
/// c_S = 105 m/s over the Mevergnies half-space (c_S = 176 m/s), viscous damping.
inline SoilParams SoftOverStiff() {
  SoilParams s = Mevergnies();
  SoilLayerParams l;
  l.thickness = 3.0;
  l.young_modulus = 50e6;
  l.density = 1700.0;
  l.poisson_ratio = 0.33;
  l.viscous_damping = 4e-4;
  s.layers.push_back(l);
  return s;
}

/// Hysteretic material with shear modulus mu [Pa], density 1600 kg/m^3, nu = 0.3.
inline SoilLayerParams Hysteretic(double mu, double xi, double thickness = 0.0) {
  SoilLayerParams l;
  l.thickness = thickness;
  l.poisson_ratio = 0.3;
  l.young_modulus = 2.0 * mu * (1.0 + l.poisson_ratio);
  l.density = 1600.0;
  l.hysteretic_damping_ratio = xi;
  return l;
}

/// Ground transfers of `soil` with the remainder's reach (remainder_reach and
/// remainder_reach_wavelengths) at 1, 2 and 4 times the default: the reach-convergence
/// tests of the half-space (test_ground_transfer.cpp) and of layers (test_layered_transfer.cpp).
inline std::vector<GroundTransfer> ReachLadder(const SoilParams& soil, const TrackFootprint& track, double df,
                                               std::size_t num_freqs, double max_receiver_distance_m) {
  std::vector<GroundTransfer> reaches;
  for (double scale : {1.0, 2.0, 4.0}) {
    GroundTransferSettings s;
    s.remainder_reach *= scale;
    s.remainder_reach_wavelengths *= scale;
    s.max_receiver_distance = max_receiver_distance_m;
    reaches.emplace_back(soil, track, df, num_freqs, s);
  }
  return reaches;
}

/// The FloquetRing W at bin k, distance d and kappa_0 = -pi/L over `ring` lines for each
/// transfer of a ReachLadder: the largest |W| at the longest reach, and the largest changes
/// from the first reach to the second and from the second to the third.
struct ReachChange {
  double peak = 0.0, first = 0.0, second = 0.0;
};
inline ReachChange RingReachChange(const std::vector<GroundTransfer>& reaches, std::size_t k, double d, int ring) {
  std::vector<std::vector<Complex>> w(3, std::vector<Complex>(static_cast<std::size_t>(ring)));
  const double kappa0 = -std::numbers::pi / reaches.front().track().sleeper_spacing;
  for (std::size_t i = 0; i < 3; ++i) reaches[i].FloquetRing(k, d, kappa0, w[i]);
  ReachChange c;
  for (std::size_t i = 0; i < w[0].size(); ++i) {
    c.peak = std::max(c.peak, std::abs(w[2][i]));
    c.first = std::max(c.first, std::abs(w[0][i] - w[1][i]));
    c.second = std::max(c.second, std::abs(w[1][i] - w[2][i]));
  }
  return c;
}

}  // namespace railvib::soil::test
