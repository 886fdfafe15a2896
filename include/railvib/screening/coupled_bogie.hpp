// One bogie coupled with the track through the linearised Hertz contact:
// the vehicle part of the screening, and the eigen-analysis and FRFs of
// `railvib modes` and `railvib receptance` ([Kouroussis2015] Table 2, Figs. 5-6).
//
// The track enters through its receptance at the two contact points, R_t(s)
// (2x2, screening/track_receptance.hpp), in series with the contact springs:
// the wheels see the support stiffness K_w(s) = (R_t(s) + I / k_H)^(-1), so the
// coupled dynamic stiffness of the vehicle DOFs is
//   D(s) = M s^2 + C s + K + P^T K_w(s) P,   P = selection of the wheel DOFs.
// Its roots D(s) q = 0 are the vehicle modes coupled with the track. Because
// K_w depends on s, this is a nonlinear eigenproblem: each root is found by a
// secant iteration on s = lambda(s), where lambda(s) is the eigenvalue of the
// linear problem with K_w frozen at s that is nearest s (kModeTolerance).
//
// Mode tracking. The five modes are five SLOTS made at the start, from the
// problem with the track frozen at its static stiffness (real, so its ten roots
// are conjugate pairs and real roots): one slot per conjugate pair, and the real
// roots paired by the similarity of their energy shares. Each slot's roots are
// refined and the slot always gives one mode, so that a parameter set anywhere in
// a tuning box gives five modes:
//  - a pair of real roots that leaves the real axis becomes an oscillatory mode;
//  - an oscillatory root that reaches the real axis becomes an overdamped mode,
//    its second real root refined from the conjugate start;
//  - two real roots that coincide are a critically damped mode (coalesced);
//  - two slots that reach the same root (one iteration jumped to another mode)
//    keep the root for the slot whose shape stayed closer to its start; the other
//    falls back to its frozen estimate with converged = false.
// Modes are labelled from the kinetic energy of their shape q: shares of
// m_c|z_c|^2, m_b|z_b|^2, I_b|theta|^2, m_w|z_1 + z_2|^2/2 (axle hop in phase)
// and m_w|z_1 - z_2|^2/2 (anti-phase), assigned one label per mode so that the
// total share is largest: labels follow the shapes, so modes that swap their
// frequency order keep their labels (label_share says how clear the label is). An
// overdamped mode is a pair of real roots (lambda_a, lambda_b): f0 =
// sqrt(lambda_a lambda_b)/2pi, zeta = -(lambda_a + lambda_b) / (2 sqrt(lambda_a
// lambda_b)) >= 1.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "railvib/core/types.hpp"
#include "railvib/screening/track_receptance.hpp"
#include "railvib/vehicle/bogie_model.hpp"

namespace railvib::screening {

using BogieCMatrix = Eigen::Matrix<Complex, vehicle::kNumBogieDofs, vehicle::kNumBogieDofs>;
using BogieCVector = Eigen::Matrix<Complex, vehicle::kNumBogieDofs, 1>;

enum class ModeLabel : int {
  kCarBodyBounce = 0,
  kBogieBounce,
  kBogiePitch,
  kAxleHopInPhase,
  kAxleHopAntiPhase,
  kNumLabels
};
const char* ModeLabelName(ModeLabel l);

/// How the roots of a mode lie (header comment, "Mode tracking").
enum class ModeKind : int {
  kOscillatory = 0,   ///< a complex conjugate pair
  kOverdamped,        ///< two distinct real roots
  kCriticallyDamped   ///< two coalesced real roots (zeta = 1)
};
const char* ModeKindName(ModeKind k);  ///< "oscillatory" | "overdamped" | "critically damped"

struct CoupledMode {
  ModeLabel label{};
  ModeKind kind{};
  double label_share{};    ///< energy share of the label's DOF group in this mode [-] (1: pure)
  double f0{};             ///< undamped natural frequency |lambda| / 2pi [Hz]
  double damping_ratio{};  ///< zeta = -Re(lambda) / |lambda|, or the overdamped formula
  bool overdamped{};       ///< kind != kOscillatory
  Complex eigenvalue{};    ///< lambda [1/s] (Im >= 0); for overdamped, the slower root
  std::array<double, 5> energy_share{};  ///< kinetic energy shares, in ModeLabel order
  bool converged{};        ///< the nonlinear iteration met its tolerance
};

class CoupledBogie {
 public:
  /// @param track  nullptr for a rigid rail (the wheels rest on the contact springs only).
  /// @param front_wheel_x rail position of the front wheel [m] on the track model.
  CoupledBogie(const vehicle::BogieModel& bogie, double hertz_coefficient,
               const TrackReceptance* track, double front_wheel_x);

  const vehicle::BogieModel& bogie() const { return bogie_; }
  /// Linearised contact stiffness k_H at the static wheel load [N/m].
  double contact_stiffness() const { return k_h_; }
  std::array<double, 2> wheel_positions() const { return x_; }

  /// Track receptance at the contact points, 2x2 [m/N] (zero for a rigid rail).
  Eigen::Matrix2cd TrackAtWheels(Complex s) const;
  /// K_w(s) = (R_t(s) + I/k_H)^(-1) [N/m].
  Eigen::Matrix2cd WheelSupportStiffness(Complex s) const;
  /// D(s) of the header comment.
  BogieCMatrix DynamicStiffness(Complex s) const;
  /// Vehicle DOF response to a unit vertical force on wheelset `wheel` (0 or 1) [m/N].
  BogieCVector ResponseToWheelForce(Complex s, int wheel) const;
  /// The same, given the track receptance at the contact points R_t(s) (2x2).
  BogieCVector ResponseToWheelForce(Complex s, int wheel, const Eigen::Matrix2cd& track_at_wheels) const;
  /// K_w(s) from a given R_t(s).
  Eigen::Matrix2cd WheelSupportStiffness(const Eigen::Matrix2cd& track_at_wheels) const;

  /// The five vehicle modes, in ModeLabel order.
  std::vector<CoupledMode> Modes() const;

 private:
  BogieCMatrix DynamicStiffnessWith(Complex s, const Eigen::Matrix2cd& kw) const;
  vehicle::BogieModel bogie_;
  double k_h_;
  const TrackReceptance* track_;
  std::array<double, 2> x_;
};

}  // namespace railvib::screening
