// Closed-form oracle: Boussinesq (1885), static vertical surface displacement of a
// homogeneous elastic half-space under a vertical surface point load P:
//   w(r) = P (1 - nu) / (2 pi mu r),  mu = E / (2 (1 + nu))
// (e.g. Johnson, Contact Mechanics, 1985, Eq. 3.22a with z = 0), positive in the load
// direction. Header-only; tested in tests/unit/soil/test_oracles.cpp.
#pragma once

#include <numbers>

namespace railvib::oracles {

class Boussinesq {
 public:
  /// @param young_modulus E [Pa] > 0, @param poisson_ratio nu [-] in [0, 0.5).
  Boussinesq(double young_modulus, double poisson_ratio)
      : mu_(young_modulus / (2.0 * (1.0 + poisson_ratio))), nu_(poisson_ratio) {}

  /// Surface flexibility w/P at distance r [m] > 0 [m/N].
  double SurfaceFlexibility(double r) const {
    return (1.0 - nu_) / (2.0 * std::numbers::pi * mu_ * r);
  }
  double shear_modulus() const { return mu_; }

 private:
  double mu_, nu_;
};

}  // namespace railvib::oracles
