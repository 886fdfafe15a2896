// Boussinesq's static surface field carried along by a vertical point load moving at
// speed v (docs/ground-transfer.md): the long-range tail of every moving constant load.
//
// A load P moving along y = 0, passing x = 0 at t = 0, on the surface of a half-space
// with shear modulus mu and Poisson's ratio nu displaces the surface point (0, y) by
//   u(t) = c0 P / sqrt((v t)^2 + y^2),  c0 = (1 - nu) / (2 pi mu)   (Boussinesq 1885)
// when inertia is neglected, with velocity and Fourier transform (e^{-i omega t})
//   v_z(t) = -c0 P v^2 t / ((v t)^2 + y^2)^{3/2},
//   U(omega) = (2 c0 P / v) K0(|omega| y / v)          (G&R 3.754.2).
// The exact moving-load field tends to this one far from the load (wavenumbers -> 0:
// its first dynamic correction decays like 1/x^3 against 1/x), so subtracting its
// spectrum before an inverse FFT and adding its time history afterwards removes the
// slowly decaying 1/t^2 velocity tail that a periodic record would alias. For a layered
// soil c0 is that of the half-space under the layers (the far static field).
#pragma once

#include "railvib/core/types.hpp"
#include "railvib/soil/soil_params.hpp"

namespace railvib::soil {

class StaticMovingLoad {
 public:
  /// @pre soil validated.
  explicit StaticMovingLoad(const SoilParams& soil);

  /// U(omega) per unit load [m s/N] at offset y > 0 [m] for speed v > 0 [m/s].
  Complex DisplacementSpectrum(double speed, double y, double omega) const;
  /// v_z(t) per unit load [m/s/N], positive downward.
  double Velocity(double speed, double y, double t) const;
  /// c0 = (1 - nu)/(2 pi mu) of the deep half-space [m/N].
  double c0() const { return c0_; }

 private:
  double c0_ = 0.0;
};

}  // namespace railvib::soil
