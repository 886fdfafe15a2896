// Finite-element model of a straight track section ([Kouroussis2015] section 2.2,
// Fig. 2): Euler-Bernoulli rail (N_n Hermite elements per sleeper bay) on
// railpads (k_p, d_p), rigid sleepers (m), ballast (k_b, d_b) and the coupled
// lumped-mass foundation (m_f; k_f, d_f to the fixed ground; k_c, d_c between
// adjacent foundation masses). One rail line, values per rail seat.
//
// Frame: x along the track [m], sleeper j at x_j = j L, j = 0..num_sleepers-1,
// the rail spanning [x_0, x_last]; all vertical DOFs positive DOWNWARD (paper
// Eq. (2)); theta = dw/dx. The rail ends are free. The track's self-weight is
// not modelled: displacements are measured from the unloaded track.
//
// DOF numbering is node by node (rail w, theta; then, at a sleeper node, the
// sleeper z_s and the foundation z_f), so every matrix is banded with a
// half-bandwidth of 2 N_n + 2 (BandedLU).
//
// Support scaling: each sleeper's pad and ballast stiffness and damping can be
// multiplied by a factor (time-domain transition zones; the factor must be > 0).
#pragma once

#include <vector>

#include "railvib/core/types.hpp"
#include "railvib/track/track_params.hpp"

namespace railvib::track {

/// Where a point on the rail sits in the mesh: its element's 4 DOFs and the
/// Hermite weights, so w(x) = sum weights[k] * q[dofs[k]].
struct RailPoint {
  int dofs[4]{};
  Eigen::Vector4d weights = Eigen::Vector4d::Zero();
};

class TrackModel {
 public:
  /// @param num_sleepers number of sleepers (>= 2); the rail spans num_sleepers-1 bays.
  /// @param support_scale per-sleeper factor on the pad and ballast (empty: all 1).
  /// @pre params validated.
  TrackModel(const TrackParams& params, int num_sleepers, std::vector<double> support_scale = {});

  int num_dofs() const { return num_dofs_; }
  int num_sleepers() const { return num_sleepers_; }
  int num_rail_nodes() const { return num_rail_nodes_; }
  int half_bandwidth() const { return 2 * params_.elements_per_bay + 2; }
  double length() const { return (num_sleepers_ - 1) * params_.support.sleeper_spacing; }
  double sleeper_position(int j) const { return j * params_.support.sleeper_spacing; }
  const TrackParams& params() const { return params_; }

  int rail_w_dof(int node) const { return rail_dof_[node]; }
  int rail_theta_dof(int node) const { return rail_dof_[node] + 1; }
  int sleeper_dof(int j) const { return sleeper_dof_[j]; }
  int foundation_dof(int j) const { return sleeper_dof_[j] + 1; }
  /// Rail node index of sleeper j.
  int sleeper_node(int j) const { return j * params_.elements_per_bay; }

  const SpMat& mass_matrix() const { return mass_; }
  const SpMat& damping_matrix() const { return damping_; }
  const SpMat& stiffness_matrix() const { return stiffness_; }

  /// The element and Hermite weights of rail position x. @pre 0 <= x <= length().
  RailPoint Locate(double x) const;

  /// Ballast force on the foundation at sleeper j, Eq. (5):
  /// F_j = k_b (z_s - z_f) + d_b (z_s' - z_f') [N], positive downward (what the
  /// soil receives, through the foundation mass).
  double BallastStiffness(int j) const;
  double BallastDamping(int j) const;

 private:
  TrackParams params_;
  int num_sleepers_;
  int num_rail_nodes_;
  int num_dofs_;
  std::vector<int> rail_dof_;
  std::vector<int> sleeper_dof_;
  std::vector<double> scale_;
  SpMat mass_, damping_, stiffness_;
};

}  // namespace railvib::track
