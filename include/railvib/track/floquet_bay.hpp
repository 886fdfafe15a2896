// Steady response of the infinite, periodically supported track to a moving
// load, by one sleeper bay with Floquet (Bloch) periodicity.
//
// A vertical load g e^{i Omega t} moving at speed v along the rail,
// p(x, t) = g e^{i Omega t} delta(x - v t), has at a fixed point the temporal
// Fourier transform p(x, omega) = (g / v) e^{-i kappa x}, kappa = (omega - Omega)/v.
// The track is invariant under a shift by one bay L, so its response at
// frequency omega to that load is Floquet-periodic: u(x + L) = e^{-i kappa L} u(x).
// One bay [0, L) (rail nodes 0..N_n-1, the sleeper and foundation mass at node 0)
// with node N_n identified with e^{-i kappa L} x node 0 and the foundation
// coupling closing on the neighbours' e^{-/+ i kappa L} z_f gives it exactly:
// D_red = T^H D T, f_red = T^H f (Bloch reduction), a (2 N_n + 2)-DOF complex
// solve. The consistent nodal loads of (1/v) e^{-i kappa x} are integrated by
// 4-point Gauss quadrature per element (exact to ~1e-10 for |kappa| l < 1).
//
// Outputs are per unit load amplitude g = 1 and include the 1/v factor: the
// ballast force at sleeper j (x_j = j L) is ballast_force * e^{-i kappa x_j}.
// Conventions of track/track_model.hpp (z downward, one rail, per rail seat).
#pragma once

#include <span>

#include "railvib/core/types.hpp"
#include "railvib/track/track_params.hpp"

namespace railvib::track {

struct FloquetResponse {
  Complex ballast_force;      ///< F_0 = (k_b + i omega d_b)(z_s - z_f) at the sleeper at x = 0 [N s] per (N s/m ...)
  Complex rail_at_sleeper;    ///< rail deflection above the sleeper at x = 0 [m s/N ...]
  Complex rail_at_midspan;    ///< rail deflection at x = L/2
};

class FloquetBay {
 public:
  explicit FloquetBay(const TrackParams& params);

  /// Response at frequency omega [rad/s] to the moving unit load with
  /// wavenumber kappa [rad/m] at speed v [m/s]. @throws NumericalError if singular.
  FloquetResponse Solve(double kappa, double omega, double speed) const;
  /// out[m] = Solve(kappas[m], omega, speed) for every m, the same values, with what does
  /// not depend on kappa (the bay's elements but its last, the supports) assembled once.
  /// @pre out.size() == kappas.size().
  void SolveMany(double omega, double speed, std::span<const double> kappas, std::span<FloquetResponse> out) const;

  const TrackParams& params() const { return params_; }

 private:
  TrackParams params_;
  Mat ke_, me_;                 // rail element matrices
  std::vector<double> gauss_x_, gauss_w_;
  std::vector<Eigen::Vector4d> gauss_n_;  // Hermite shapes at the Gauss points
};

}  // namespace railvib::track
