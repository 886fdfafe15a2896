// Physics-free pieces of the suspension tuning (DESIGN.md "Optimisation (Ceres)",
// suspension tuning): a bounded least-squares optimiser in log-parameters with
// finite differences, quadratic constraint penalties, and the smooth surrogate of
// the peak of a signal used by the objective.
//
// Optimiser. The unknowns are positive parameters p_j with bounds 0 < l_j <= p_j <= u_j.
// Ceres works on x_j = ln(p_j / p_j0) (p_j0 the start, clamped into the bounds), with
// the bounds ln(l_j/p_j0) <= x_j <= ln(u_j/p_j0) as Problem parameter bounds, and
// minimises 1/2 sum_i r_i(p)^2 by Levenberg-Marquardt (trust region, dense QR; bounds
// by projection). Ceres' projected LM step crawls when a bound is active on coupled
// parameters, so an active set sits on top: after a solve, each parameter at a bound
// whose cost gradient points out of the box is held there (constant block) and the
// rest re-solved, until no new parameter is held.
// Scaling: every x_j is a relative change of its parameter, so the LM region is a
// ball in x (LM diagonal fixed at 1, no Jacobi scaling). Ceres' default scales each
// x_j by its own sensitivity, so a parameter that barely moves the objective gets an
// unbounded step (issue 13's "frozen run"; .cpp). The first trust region makes the
// first step `first_step` long in the most sensitive x_j (from the gradient at the
// start); later active-set passes continue with the last radius.
// Jacobian: finite differences with a fixed ABSOLUTE step h in x (default 0.01, i.e.
// p_j e^{+-0.01}, about 1 %): in log space a fixed step is a fixed relative change of
// every parameter whatever its magnitude (N/m or kg m^2); 1 % is well above the
// round-off of the objective (deterministic to ~1e-12 relative) and small against
// its curvature (levels change by a few dB per factor of 2 in a parameter). DECISION:
// forward differences by default (n calls per Jacobian; the residuals at x are
// Ceres' own evaluation of the accepted point, cached): truncation O(h) ~ 1 % of a
// slope, which LM tolerates, and half the calls of central differences (O(h^2) ~
// 1e-4; options.central_differences); the forward difference moves the stationary
// point by O(h) in x (up to about 0.5 % in p), where the cost is within O(h^2) ~
// 1e-5 of its minimum, far below the seed-to-seed uncertainty. Measured on the
// default `railvib tune`: the same optimum to 0.3 % in the parameters with 43
// instead of 71 objective evaluations. The active-set test uses a central difference of the cost. Ceres'
// own NumericDiffCostFunction uses a step relative to |x_j|, which is 0 at the start.
// Frozen columns (optional, CheapResiduals): a tuning parameter that does not move
// the levels (k2 and d2 against the 8-80 Hz bands: the car body modes are near
// 1 Hz) still moves the constraints; its level rows of the Jacobian keep their
// start values (below frozen_column_elasticity) and only the cheap constraint rows
// are differenced again, so its column costs the modes instead of the screenings.
// The residuals themselves are always evaluated in full, so the steps Ceres accepts
// and its stopping tests are those of the true objective.
//
// Penalties. A constraint g(p) <= 0 enters as the residual sqrt(w) max(0, g(p)),
// g a RELATIVE violation (e.g. (f - f_max)/f_max), so the cost gains w g^2 / 2:
// zero inside the feasible set, continuously differentiable across its boundary.
//
// Surrogate of PPV. PPV = max_j |v_j| is not differentiable where the sample that
// attains the maximum changes (kinks as parameters move the peaks). The p-norm
//   ||v||_p = ((1/n) sum_j |v_j|^p)^(1/p)
// is smooth for p > 1, tends to max|v| as p -> infinity, and for p of order 10 is
// dominated by the few largest peaks; the objective uses it (default p = 12), the
// reports use the true PPV as well.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "railvib/core/types.hpp"

namespace railvib::optimisation {

/// Default finite-difference step in ln p: 1% relative (file comment).
inline constexpr double kDefaultLogStep = 0.01;
/// Default p of the p-norm surrogate of PPV.
inline constexpr double kDefaultPNormExponent = 12.0;

/// ((1/n) sum |v_j|^p)^(1/p), computed scaled by max|v| (no overflow).
/// @throws ConfigError if v is empty or p < 1.
double PNorm(const Vec& v, double p);

/// Relative violation of v <= limit: max(0, (v - limit)/|limit|). limit != 0.
double UpperLimitViolation(double value, double limit);
/// Relative violation of v >= limit: max(0, (limit - v)/|limit|).
double LowerLimitViolation(double value, double limit);
/// Relative violation of lower <= v <= upper (the side that is violated).
double WindowViolation(double value, double lower, double upper);

/// One positive parameter with its bounds.
struct BoundedParameter {
  std::string name{};
  double initial{};  ///< start (> 0; clamped into [lower, upper])
  double lower{};    ///< > 0
  double upper{};    ///< >= lower
};

/// r(p): fills `residuals` (size num_residuals) from the parameter values p (absolute).
/// Returns false if it cannot evaluate at p (Ceres then shrinks its step).
using ResidualFunction = std::function<bool(const std::vector<double>& p, std::vector<double>& residuals)>;

/// Residual rows that are cheap to evaluate (the constraint penalties: the modes)
/// against the expensive rest (the level terms: screenings), and a function that
/// fills only the cheap rows (the others are left as they are).
struct CheapResiduals {
  std::vector<bool> rows{};   ///< size num_residuals; true: cheap
  ResidualFunction evaluate{};
};

struct LogLeastSquaresSettings {
  double log_step{kDefaultLogStep};   ///< finite-difference step h in ln p
  /// Central differences (2 calls per free parameter and Jacobian) or forward ones
  /// (1 call: the residuals at x are Ceres' own evaluation of the point).
  bool central_differences{false};
  /// With CheapResiduals: a parameter whose expensive rows all have |d ln r_i / d x_j|
  /// below this at the start (a doubling moves them by < 0.006 dB) keeps those
  /// Jacobian entries from the start, and only its cheap rows are differenced again
  /// (header comment) [-].
  double frozen_column_elasticity{1e-3};
  int max_iterations{30};
  /// Ceres: relative cost change that ends the solve: 1e-3, i.e. 0.004 dB of the
  /// combined level, far below the seed-to-seed uncertainty of any objective (0.1 dB
  /// and more for three seeds).
  double function_tolerance{1e-3};
  double gradient_tolerance{1e-8};
  double parameter_tolerance{1e-3};   ///< Ceres: step in x = ln(p/p0) relative to |x| (0.1%)
  /// Length of the first LM step in the most sensitive ln p (0.25: a 28 % change);
  /// the initial trust region is first_step / |J'r|_inf at the start (.cpp).
  double first_step{0.25};
  bool verbose{false};                ///< Ceres progress to stdout
  /// Polled after every iteration (a ceres::IterationCallback); when it returns true the
  /// solve stops and MinimiseLogLeastSquares throws Cancelled. Empty: never polled. (The
  /// Python binding polls Ctrl-C with it.)
  std::function<bool()> cancel{};
};

/// A solve stopped by LogLeastSquaresSettings::cancel.
class Cancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LogLeastSquaresResult {
  std::vector<std::string> names{};
  std::vector<double> initial{};         ///< p at the start (after clamping)
  std::vector<double> optimum{};         ///< p at the end
  std::vector<double> lower{}, upper{};
  std::vector<bool> at_bound{};          ///< optimum within 1e-6 (relative) of a bound
  std::vector<double> initial_residuals{}, final_residuals{};
  /// dr_i/dx_j at the start by central differences: initial_jacobian[j][i] (zeros
  /// for a parameter pinned by a degenerate box).
  std::vector<std::vector<double>> initial_jacobian{};
  double initial_cost{};                 ///< 1/2 sum r^2 at the start
  double final_cost{};
  int num_iterations{};
  int num_evaluations{};                 ///< calls of the residual function
  int num_cheap_evaluations{};           ///< calls of CheapResiduals::evaluate
  std::vector<bool> frozen_columns{};    ///< parameters whose expensive Jacobian rows were frozen
  bool converged{};                      ///< Ceres reports CONVERGENCE for the last pass
  std::vector<std::string> termination{};  ///< Ceres' termination type of each active-set pass
  std::string brief_report{};            ///< ceres::Solver::Summary::BriefReport()
  std::string full_report{};
};

/// Minimises 1/2 sum r_i(p)^2 over the box (file comment). @throws ConfigError for
/// bad bounds or options; NumericalError if Ceres fails or r is not finite at the start.
LogLeastSquaresResult MinimiseLogLeastSquares(const ResidualFunction& residuals, int num_residuals,
                                              const std::vector<BoundedParameter>& parameters,
                                              const LogLeastSquaresSettings& options = {},
                                              const CheapResiduals* cheap = nullptr);

}  // namespace railvib::optimisation
