// Linear 2-D bogie model, one-rail half model ([Kouroussis2015] section 2.1,
// Eq. (1)): a half car body m_c on the secondary suspension (k2, d2), a bogie
// frame (m_b, I_b) and two wheelsets m_w on the primary suspension (k1, d1) at
// -/+ L_a/2 from the bogie centre (front wheelset first).
//
// DOFs (BogieDof): z_c, z_b, theta_b, z_w1, z_w2; z positive DOWNWARD (paper
// Eq. (2)); theta_b positive when the rear end goes down, so the bogie point
// above wheelset i moves by z_b + s_i theta_b with s_1 = -L_a/2, s_2 = +L_a/2.
//
// Half model (DESIGN.md): every mass, inertia, stiffness and damping of the
// whole-bogie parameters (Table 1) is halved here, and so is the static load:
// each wheel carries P = N/2 = g (m_c + m_b + 2 m_w) / 4.
#pragma once

#include <array>
#include <string>

#include <Eigen/Dense>

#include "railvib/vehicle/vehicle_params.hpp"

namespace railvib::vehicle {

enum class BogieDof : int { kCarBody = 0, kBogie, kBogiePitch, kWheel1, kWheel2, kNumDofs };
inline constexpr int kNumBogieDofs = static_cast<int>(BogieDof::kNumDofs);
inline constexpr int Index(BogieDof d) { return static_cast<int>(d); }

using BogieMatrix = Eigen::Matrix<double, kNumBogieDofs, kNumBogieDofs>;
using BogieVector = Eigen::Matrix<double, kNumBogieDofs, 1>;

class BogieModel {
 public:
  BogieModel(const BogieTypeParams& type, double axle_spacing);

  const BogieMatrix& mass_matrix() const { return mass_; }
  const BogieMatrix& damping_matrix() const { return damping_; }
  const BogieMatrix& stiffness_matrix() const { return stiffness_; }
  /// Gravity loads g * diag(M) on the translational DOFs [N] (downward positive).
  const BogieVector& gravity_force() const { return gravity_; }
  /// Longitudinal offsets of the wheelsets from the bogie centre [m]: -L_a/2, +L_a/2.
  std::array<double, 2> wheel_offsets() const { return {-0.5 * axle_spacing_, 0.5 * axle_spacing_}; }
  double axle_spacing() const { return axle_spacing_; }
  /// Static contact force per wheel in the half model, P = N/2 [N].
  double static_wheel_load() const;
  const BogieTypeParams& params() const { return type_; }

  /// The vehicle's receptance at its two wheels (wheel 1, wheel 2), (D^-1)_ww of the
  /// dynamic stiffness D = K + i omega C - omega^2 M, at angular frequency omega
  /// [rad/s] > 0 [m/N]: the Schur complement on the body DOFs b (car body, bogie
  /// bounce and pitch), (D_ww - D_wb D_bb^-1 D_bw)^-1, three times faster than a
  /// 5x5 LU (the screening calls it once per unevenness line). D_bb, the bodies on
  /// clamped wheels, is regular for omega > 0 when the suspension is damped; where it
  /// is numerically singular (an undamped suspension at a clamped-wheel resonance)
  /// the 5x5 LU solves instead.
  Eigen::Matrix2cd WheelReceptance(double omega) const;

  /// Human-readable DOF names, for reports.
  static const char* DofName(int i);

 private:
  BogieTypeParams type_;
  double axle_spacing_;
  BogieMatrix mass_, damping_, stiffness_;
  BogieVector gravity_;
};

/// K_Hz of a vehicle's contact for one of its bogie types [N/m^1.5].
double HertzCoefficient(const ContactParams& contact, const BogieTypeParams& type);

/// The linearised contact stiffness k_H [N/m] of a bogie's wheels at their static load
/// P = N/2 (static_wheel_load): contact::LinearisedHertzStiffness, k_H = 3/2 K_Hz^(2/3)
/// P^(1/3) ([Kouroussis2015] Eq. (2) linearised), with the Hertz coefficient K_Hz given
/// or (second form) the vehicle contact's for the bogie's type (HertzCoefficient).
double ContactStiffness(const BogieModel& bogie, double hertz_coefficient);
double ContactStiffness(const ContactParams& contact, const BogieModel& bogie);

}  // namespace railvib::vehicle
