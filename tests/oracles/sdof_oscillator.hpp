// Closed-form single-DOF oscillator, the oracle of the Newmark integrator:
//   m x'' + c x' + k x = F0 cos(Omega t),  x(0) = x0, x'(0) = v0,
// underdamped (zeta = c / (2 sqrt(k m)) < 1). With omega_n = sqrt(k/m) and
// omega_d = omega_n sqrt(1 - zeta^2), the solution is the steady harmonic
//   x_p(t) = X cos(Omega t - phi),  X = F0 / sqrt((k - m Omega^2)^2 + (c Omega)^2),
//   phi = atan2(c Omega, k - m Omega^2),
// plus the free decay
//   x_h(t) = e^{-zeta omega_n t} (A cos(omega_d t) + B sin(omega_d t)),
//   A = x0 - x_p(0),  B = (v0 - x_p'(0) + zeta omega_n A) / omega_d
// (any vibration textbook, e.g. Rao, "Mechanical Vibrations", sections 2.6 and 3.4).
// Omega = 0 gives a constant force F0 (a step load), F0 = 0 the free vibration.
#pragma once

#include <cmath>

namespace railvib::oracles {

class SdofOscillator {
 public:
  /// @param mass m [kg] > 0, damping c [N s/m] >= 0, stiffness k [N/m] > 0, zeta < 1.
  SdofOscillator(double mass, double damping, double stiffness) : m_(mass), c_(damping), k_(stiffness) {
    wn_ = std::sqrt(k_ / m_);
    zeta_ = c_ / (2.0 * std::sqrt(k_ * m_));
    wd_ = wn_ * std::sqrt(1.0 - zeta_ * zeta_);
  }

  double natural_frequency() const { return wn_; }  ///< omega_n [rad/s]
  double damping_ratio() const { return zeta_; }    ///< zeta [-]

  /// Sets the load F0 cos(Omega t) [N, rad/s] and the initial state x0 [m], v0 [m/s].
  void SetCase(double force_amplitude, double forcing_omega, double x0, double v0) {
    f0_ = force_amplitude;
    w_ = forcing_omega;
    const double re = k_ - m_ * w_ * w_, im = c_ * w_;
    amp_ = f0_ / std::sqrt(re * re + im * im);
    phi_ = std::atan2(im, re);
    a_ = x0 - Particular(0.0);
    b_ = (v0 - ParticularVelocity(0.0) + zeta_ * wn_ * a_) / wd_;
  }

  /// x(t) [m].
  double Displacement(double t) const {
    return std::exp(-zeta_ * wn_ * t) * (a_ * std::cos(wd_ * t) + b_ * std::sin(wd_ * t)) + Particular(t);
  }
  /// x'(t) [m/s].
  double Velocity(double t) const {
    const double e = std::exp(-zeta_ * wn_ * t), cs = std::cos(wd_ * t), sn = std::sin(wd_ * t);
    return e * (-zeta_ * wn_ * (a_ * cs + b_ * sn) + wd_ * (-a_ * sn + b_ * cs)) + ParticularVelocity(t);
  }
  /// The load F(t) [N].
  double Force(double t) const { return f0_ * std::cos(w_ * t); }

 private:
  double Particular(double t) const { return amp_ * std::cos(w_ * t - phi_); }
  double ParticularVelocity(double t) const { return -amp_ * w_ * std::sin(w_ * t - phi_); }
  double m_, c_, k_, wn_, zeta_, wd_;
  double f0_ = 0.0, w_ = 0.0, amp_ = 0.0, phi_ = 0.0, a_ = 0.0, b_ = 0.0;
};

}  // namespace railvib::oracles
