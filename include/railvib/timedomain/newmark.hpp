// Newmark average-acceleration integrator (gamma = 1/2, beta = 1/4; the
// trapezoidal rule) for M q'' + C q' + K q = f(t, q), the verification path's
// time stepper (DESIGN.md "The verification path").
//
// Step n -> n+1 with time step dt (constant):
//   q_{n+1}   = q_n + dt q'_n + dt^2/4 (q''_n + q''_{n+1}),
//   q'_{n+1}  = q'_n + dt/2 (q''_n + q''_{n+1}),
//   A q_{n+1} = f_{n+1} + h_n,   A = K + (2/dt) C + (4/dt^2) M   (constant),
//   h_n       = M (4/dt^2 q_n + 4/dt q'_n + q''_n) + C (2/dt q_n + q'_n).
// A is assembled once into banded storage and factorised once (real banded LU
// without pivoting, split at a separator so that a large system's solve runs on two
// threads: core/split_banded_lu.hpp; A is symmetric positive definite for M > 0,
// C, K >= 0, and a pivot below kPivotTolerance times the largest diagonal is a
// NumericalError).
// A nonlinear force (the Hertz contacts) is handled by the caller through
// PrepareStep() / SolveEffective() / Advance(): Newton on the few contact
// unknowns with the point compliances b^T A^{-1} b (a Schur complement on the
// contact DOFs, timedomain/train_track_run.hpp), so no refactorisation is ever
// needed. StepNonlinear() is a generic full Newton for small systems (tests).
//
// The method is unconditionally stable and second-order accurate, with no
// numerical damping. Energy: averaging the equation of motion over the step and
// multiplying by q_{n+1} - q_n = dt (q'_n + q'_{n+1})/2 gives the exact discrete
// balance
//   dT + dU + dt v_avg^T C v_avg = (q_{n+1} - q_n)^T (f_n + f_{n+1}) / 2,
// T = q'^T M q'/2, U = q^T K q/2, v_avg = (q'_n + q'_{n+1})/2; the integrator
// accumulates the dissipated energy and the work of f so that callers can check
// it (a safeguard against a corrupted state).
#pragma once

#include <functional>
#include <vector>

#include "railvib/core/banded_solver.hpp"
#include "railvib/core/split_banded_lu.hpp"
#include "railvib/core/types.hpp"

namespace railvib::timedomain {

/// The core banded LU (core/banded_solver.hpp), real.
using railvib::RealBandedLU;

/// Half-bandwidth max |i - j| over the nonzeros of a sparse matrix.
int HalfBandwidth(const SpMat& a);

class NewmarkIntegrator {
 public:
  /// @param mass, damping, stiffness: M, C, K (square, same size, symmetric).
  /// @param dt time step [s] > 0.
  /// @param num_threads threads of each solve with A: 1, or 2 for a large system (the
  ///        results are bit-identical either way).
  /// @throws ConfigError on bad sizes or dt; NumericalError if A is not factorisable.
  NewmarkIntegrator(SpMat mass, SpMat damping, SpMat stiffness, double dt, int num_threads = 1);

  int size() const { return static_cast<int>(q_.size()); }
  double dt() const { return dt_; }
  double time() const { return time_; }
  const Vec& q() const { return q_; }
  const Vec& q_dot() const { return q_dot_; }
  const Vec& q_ddot() const { return q_ddot_; }
  const SpMat& mass_matrix() const { return m_; }
  const SpMat& damping_matrix() const { return c_; }
  const SpMat& stiffness_matrix() const { return k_; }

  /// Sets the state at time t; q'' from M q'' = f - C q' - K q (f: the force at t).
  /// Resets the energy ledger (work and dissipation to 0).
  void Initialize(double t, const Vec& q, const Vec& q_dot, const Vec& force);

  /// Computes h_n (file comment) for the step from the current state.
  void PrepareStep();
  /// h_n of the last PrepareStep().
  const Vec& history() const { return history_; }
  /// x <- A^{-1} x (in place).
  void SolveEffective(Vec& x) const { lu_.Solve(x); }
  /// b^T A^{-1} b for a vector b (one solve) [m/N for a unit force direction].
  double Compliance(const Vec& b) const;
  /// Entry (A^{-1})_{ij} column j: A^{-1} e_j (one solve).
  Vec InverseColumn(int j) const;

  /// Accepts q_{n+1} (which must solve A q = f_{n+1} + h_n for the energy ledger
  /// to balance), updates q', q'', the time and the ledger with f_{n+1} = force.
  void Advance(const Vec& q_next, const Vec& force_next);

  /// One linear step: q_{n+1} = A^{-1}(f_{n+1} + h_n), then Advance.
  void Step(const Vec& force_next);

  /// A nonlinear force f(q) and its Jacobian df/dq at q (dense, size n x n).
  using NonlinearForce = std::function<void(const Vec& q, Vec& force, Mat& jacobian)>;
  /// One step with f_{n+1} = f_ext + f(q_{n+1}), by full Newton on
  /// (A - J) dq = f_ext + f(q) + h_n - A q until |dq|_inf <= tolerance (absolute, [m]).
  /// Dense; meant for small systems. @returns Newton iterations used.
  /// @throws NumericalError if not converged within max_iterations.
  int StepNonlinear(const Vec& force_ext_next, const NonlinearForce& nonlinear, double tolerance,
                    int max_iterations = 50);

  /// T = q'^T M q' / 2 [J].
  double KineticEnergy() const;
  /// U = q^T K q / 2 [J].
  double StrainEnergy() const;
  /// Sum over the steps of dt v_avg^T C v_avg [J].
  double dissipated_energy() const { return dissipated_; }
  /// Sum over the steps of (q_{n+1} - q_n)^T (f_n + f_{n+1}) / 2 [J].
  double external_work() const { return work_; }
  /// The force of the last Advance (f_n) [N].
  const Vec& force() const { return force_; }

 private:
  SpMat m_, c_, k_;
  double dt_;
  double time_ = 0.0;
  SplitBandedLU lu_;
  Vec q_, q_dot_, q_ddot_, force_, history_;
  Vec scratch_, v_avg_, cv_;  // work space (no allocation per step)
  double dissipated_ = 0.0, work_ = 0.0;
};

}  // namespace railvib::timedomain
