// Hertz wheel/rail contact ([Kouroussis2015] Eq. (2)).
//
// Compression delta = z_w - z_r - h [m] (all positive downward, so delta > 0
// when the wheel presses into the rail): F = K_Hz delta^(3/2) for delta > 0, and
// F = 0 otherwise (loss of contact). The linearised contact stiffness at the
// static wheel load P is k_H = dF/ddelta = 1.5 K_Hz^(2/3) P^(1/3).
//
// K_Hz from the wheel radius, after Jenkins et al. (1974), "The effect of track
// and vehicle parameters on wheel/rail vertical dynamic forces", Railway Eng. J.
// 3(1): static compression delta = G P^(2/3), G = 3.86e-8 R^(-0.115) m/N^(2/3)
// (R in m, worn wheel profile on a rail head), so K_Hz = G^(-3/2).
#pragma once

#include <cmath>

namespace railvib::contact {

/// Hertz contact force [N] for compression delta [m]; 0 without contact.
/// Scalar-templated so Ceres can differentiate it.
template <typename T>
T HertzForce(const T& delta, double hertz_coefficient) {
  using std::pow;
  using std::sqrt;
  if (delta <= T(0.0)) return T(0.0);
  return hertz_coefficient * delta * sqrt(delta);
}

/// dF/ddelta [N/m] of the Hertz law at compression delta [m].
inline double HertzTangentStiffness(double delta, double hertz_coefficient) {
  return delta > 0.0 ? 1.5 * hertz_coefficient * std::sqrt(delta) : 0.0;
}

/// Compression [m] under a static force P [N]: delta = (P / K_Hz)^(2/3).
inline double HertzStaticCompression(double force, double hertz_coefficient) {
  return std::cbrt((force / hertz_coefficient) * (force / hertz_coefficient));
}

/// Linearised contact stiffness k_H = 1.5 K_Hz^(2/3) P^(1/3) [N/m] at load P [N].
inline double LinearisedHertzStiffness(double static_force, double hertz_coefficient) {
  return 1.5 * std::cbrt(hertz_coefficient * hertz_coefficient) * std::cbrt(static_force);
}

/// The compliance of wheels on their supports in series with their linearised contact
/// springs, C + I / k_H [m/N] (each wheel's own spring on the diagonal; [Kouroussis2015]
/// Eq. (2) linearised): inverted, the wheels' support stiffness (R_t + I/k_H)^(-1) of
/// screening/coupled_bogie.hpp, and with the vehicle's receptance C_v in C the
/// screening's (C_v + C_t + C_H)^(-1) (screening.hpp). `Matrix`: a square Eigen matrix.
template <typename Matrix>
Matrix AddContactCompliance(Matrix compliance, double contact_stiffness) {
  for (decltype(compliance.rows()) i = 0; i < compliance.rows(); ++i) compliance(i, i) += 1.0 / contact_stiffness;
  return compliance;
}

/// K_Hz [N/m^1.5] from the wheel radius [m] (Jenkins et al. 1974).
inline double JenkinsHertzCoefficient(double wheel_radius) {
  const double g = 3.86e-8 * std::pow(wheel_radius, -0.115);
  return std::pow(g, -1.5);
}

}  // namespace railvib::contact
