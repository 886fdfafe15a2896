// Closed-form oracles for a rail on a continuous elastic (Winkler) foundation.
//
// Static point load P on an infinite Euler-Bernoulli beam (EI) on a Winkler
// foundation of modulus k [N/m^2] (Zimmermann 1888; Hetenyi 1946, "Beams on
// Elastic Foundation", ch. III):
//   beta = (k / (4 EI))^(1/4),
//   w(x) = P beta / (2 k) exp(-beta |x|) (cos beta|x| + sin beta|x|).
#pragma once

#include <cmath>

namespace railvib::oracles {

class WinklerBeamStatic {
 public:
  WinklerBeamStatic(double bending_stiffness, double foundation_modulus)
      : ei_(bending_stiffness), k_(foundation_modulus), beta_(std::pow(k_ / (4.0 * ei_), 0.25)) {}

  double beta() const { return beta_; }
  /// Deflection [m] at distance x [m] from a load P [N].
  double Deflection(double x, double load) const {
    const double bx = beta_ * std::abs(x);
    return load * beta_ / (2.0 * k_) * std::exp(-bx) * (std::cos(bx) + std::sin(bx));
  }

 private:
  double ei_, k_, beta_;
};

}  // namespace railvib::oracles
