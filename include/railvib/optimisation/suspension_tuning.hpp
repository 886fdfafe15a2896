// Physics-free pieces of the suspension tuning (DESIGN.md "Optimisation (Ceres)",
// suspension tuning): a bounded least-squares optimiser in log-parameters with
// central finite differences, quadratic constraint penalties, and the smooth
// surrogate of the peak of a signal used by the objective.
//
// Optimiser. The unknowns are positive parameters p_j with bounds 0 < l_j <= p_j <= u_j.
// Ceres works on x_j = ln(p_j / p_j0) (p_j0 the start, clamped into the bounds), with
// the bounds ln(l_j/p_j0) <= x_j <= ln(u_j/p_j0) as Problem parameter bounds, and
// minimises 1/2 sum_i r_i(p)^2 by Levenberg-Marquardt (trust region, dense QR; bounds
// by projection). Ceres' projected LM step crawls when a bound is active on coupled
// parameters, so an active set sits on top: after a solve, each parameter at a bound
// whose cost gradient points out of the box is held there (constant block) and the
// rest re-solved, until no new parameter is held. The Jacobian is by CENTRAL differences with a fixed ABSOLUTE step h
// in x (default 0.01, i.e. p_j (1 -/+ 1%)): in log space a fixed step is a fixed
// relative change of every parameter whatever its magnitude (N/m or kg m^2), 1% is
// well above the round-off of the objective (deterministic to ~1e-12 relative) and
// small against its curvature (levels change by a few % per factor of 2 in a
// parameter), so the truncation error O(h^2) ~ 1e-4 relative. Ceres' own
// NumericDiffCostFunction uses a step relative to |x_j|, which is 0 at the start.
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

/// Default central-difference step in ln p: 1% relative (file comment).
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

struct LogLeastSquaresOptions {
  double log_step{kDefaultLogStep};   ///< central-difference step h in ln p
  int max_iterations{15};
  double function_tolerance{1e-4};    ///< Ceres: relative cost change (levels move by a few % in all)
  double gradient_tolerance{1e-8};
  double parameter_tolerance{1e-3};   ///< Ceres: step in x = ln(p/p0) relative to |x| (0.1%)
  double initial_trust_region_radius{0.25};  ///< LM 1/mu: first steps of order 0.25 in ln p
  bool verbose{false};                ///< Ceres progress to stdout
  /// Polled after every iteration (a ceres::IterationCallback); when it returns true the
  /// solve stops and MinimiseLogLeastSquares throws Cancelled. Empty: never polled. (The
  /// Python binding polls Ctrl-C with it.)
  std::function<bool()> cancel{};
};

/// A solve stopped by LogLeastSquaresOptions::cancel.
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
  double initial_cost{};                 ///< 1/2 sum r^2 at the start
  double final_cost{};
  int num_iterations{};
  int num_evaluations{};                 ///< calls of the residual function
  bool converged{};                      ///< Ceres reports CONVERGENCE
  std::string brief_report{};            ///< ceres::Solver::Summary::BriefReport()
  std::string full_report{};
};

/// Minimises 1/2 sum r_i(p)^2 over the box (file comment). @throws ConfigError for
/// bad bounds or options; NumericalError if Ceres fails or r is not finite at the start.
LogLeastSquaresResult MinimiseLogLeastSquares(const ResidualFunction& residuals, int num_residuals,
                                              const std::vector<BoundedParameter>& parameters,
                                              const LogLeastSquaresOptions& options = {});

}  // namespace railvib::optimisation
