// Steady-state response of an infinite Euler-Bernoulli beam on a continuous
// viscoelastic (Winkler) foundation to a moving load (Fryba, "Vibration of
// Solids and Structures under Moving Loads", 1972, ch. 6), in the frequency
// domain at a fixed point x = 0:
//   p(x, t) = g e^{i Omega t} delta(x - v t)  ->  p(x, omega) = (g/v) e^{-i kappa x},
//   kappa = (omega - Omega)/v, and the translation-invariant beam answers
//   w(0, omega) = (g/v) / (EI kappa^4 + k - m omega^2 + i omega c).
#pragma once

#include <complex>

namespace railvib::oracles {

class MovingLoadWinklerBeam {
 public:
  /// @param ei EI [N m^2]; @param k foundation modulus [N/m^2]; @param c damping [N s/m^2];
  /// @param m mass per length [kg/m].
  MovingLoadWinklerBeam(double ei, double k, double c, double m) : ei_(ei), k_(k), c_(c), m_(m) {}

  /// w(x = 0, omega) per unit load amplitude [m s/N... i.e. m/(N Hz)].
  std::complex<double> Deflection(double omega, double load_omega, double speed) const {
    const double kappa = (omega - load_omega) / speed;
    const double k4 = kappa * kappa * kappa * kappa;
    return (1.0 / speed) / std::complex<double>(ei_ * k4 + k_ - m_ * omega * omega, omega * c_);
  }

 private:
  double ei_, k_, c_, m_;
};

}  // namespace railvib::oracles
