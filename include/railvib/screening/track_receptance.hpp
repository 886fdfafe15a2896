// Track receptance at fixed points of the rail: H_ij(s) = w(x_i) / F(x_j) [m/N]
// for a vertical point force F on the rail at x_j (positive downward), from the
// FE track (track/track_model.hpp) of a finite length with free ends, solved at
// complex s (s = i omega for harmonic response; complex s for the coupled
// eigen-analysis) as (K + s C + s^2 M) q = f with the banded LU.
//
// Truncation: the track is long enough that its ends do not matter, and waves
// that reach them are absorbed: over the last kAbsorberFraction of the length at
// each end the rail gets mass-proportional damping c(x) = alpha(x) m_node that
// grows quadratically from 0 to kAbsorberRate towards the end (a graded
// absorbing layer; its gradual growth keeps its own reflection small). The
// absorbers sit where the static response of a central load has decayed, so the
// receptance at the centre is that of an infinite track; the convergence with
// the number of sleepers is checked in tests/integration/screening/test_track_receptance.cpp.
#pragma once

#include <vector>

#include "railvib/core/banded_solver.hpp"
#include "railvib/core/types.hpp"
#include "railvib/track/track_model.hpp"

namespace railvib::screening {

class TrackReceptance {
 public:
  static constexpr int kDefaultNumSleepers = 61;
  /// Fraction of the track length taken by each end absorber [-].
  static constexpr double kAbsorberFraction = 0.3;
  /// Mass-proportional damping rate at the very end of the absorber [1/s].
  static constexpr double kAbsorberRate = 4000.0;

  explicit TrackReceptance(const track::TrackParams& params, int num_sleepers = kDefaultNumSleepers);

  const track::TrackModel& model() const { return model_; }
  /// x of the middle sleeper [m]; fixed points are best placed near it.
  double centre() const { return model_.sleeper_position(model_.num_sleepers() / 2); }

  /// Receptance matrix between rail points x (size n x n) [m/N] at complex s [1/s].
  /// Not thread-safe (reuses an internal workspace). @throws NumericalError.
  CMat Evaluate(Complex s, const std::vector<double>& x) const;

  /// Full DOF response to unit forces at rail points x (one column per point).
  CMat Response(Complex s, const std::vector<double>& x) const;

  /// Static response (s = 0) to a force F at x: all DOFs [m].
  Vec StaticResponse(double x, double force) const;

 private:
  void Assemble(Complex s) const;
  struct Entry {
    int i, j;
    double k, c, m;
  };
  track::TrackModel model_;
  std::vector<Entry> entries_;
  mutable BandedLU lu_;
};

}  // namespace railvib::screening
