// Closed-form oracle: Lamb's problem for a suddenly applied vertical point load,
// surface vertical displacement, Poisson's ratio 1/4 (Pekeris 1955, "The seismic surface
// pulse", Proc. Natl. Acad. Sci. 41, 469-480, Eq. for the vertical component; also
// Kausel, Fundamental Solutions in Elastodynamics, 2006, section 10.2).
//
// Load P H(t) at the origin, pointing into the half-space; receiver at distance r.
// Dimensionless time tau = c_S t / r. Arrivals: P at tau_P = 1/sqrt(3), S at tau_S = 1,
// Rayleigh at tau_R = gamma = sqrt(3 + sqrt(3)) / 2 = 1.08766. With w = P/(pi mu r) W(tau)
// (positive in the load direction):
//   tau < 1/sqrt3:        W = 0
//   1/sqrt3 < tau < 1:    W = (1/32) [6 - sqrt(3/(tau^2 - 1/4))
//                                     - sqrt((3 sqrt3 + 5)/(gamma^2 - tau^2))
//                                     + sqrt((3 sqrt3 - 5)/(tau^2 - (3 - sqrt3)/4))]
//   1 < tau < gamma:      W = (1/16) [6 - sqrt((3 sqrt3 + 5)/(gamma^2 - tau^2))]
//   tau > gamma:          W = 3/8   (the static Boussinesq value (1 - nu)/2 for nu = 1/4)
// W is continuous at tau_P (0) and tau_S, and -> -inf as tau -> gamma from below
// (the Rayleigh pulse). Header-only; tested in tests/unit/soil/test_oracles.cpp.
#pragma once

#include <cmath>
#include <numbers>

namespace railvib::oracles {

class LambPekeris {
 public:
  static constexpr double kPoissonRatio = 0.25;

  /// @param shear_modulus mu [Pa], @param shear_speed c_S [m/s].
  LambPekeris(double shear_modulus, double shear_speed) : mu_(shear_modulus), cs_(shear_speed) {}

  static double TauP() { return 1.0 / std::sqrt(3.0); }
  static double TauS() { return 1.0; }
  static double TauR() { return 0.5 * std::sqrt(3.0 + std::sqrt(3.0)); }

  /// Dimensionless displacement W(tau) (see the file comment).
  static double W(double tau) {
    const double s3 = std::sqrt(3.0);
    const double g2 = TauR() * TauR();
    const double t2 = tau * tau;
    if (tau <= TauP()) return 0.0;
    if (tau < 1.0)
      return (6.0 - std::sqrt(3.0 / (t2 - 0.25)) - std::sqrt((3.0 * s3 + 5.0) / (g2 - t2)) +
              std::sqrt((3.0 * s3 - 5.0) / (t2 - (3.0 - s3) / 4.0))) /
             32.0;
    if (tau < TauR()) return (6.0 - std::sqrt((3.0 * s3 + 5.0) / (g2 - t2))) / 16.0;
    return 3.0 / 8.0;
  }

  /// Step response u(r, t) per unit load [m/N].
  double StepResponse(double r, double t) const {
    return W(cs_ * t / r) / (std::numbers::pi * mu_ * r);
  }

 private:
  double mu_, cs_;
};

}  // namespace railvib::oracles
