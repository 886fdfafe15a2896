#include "railvib/optimisation/suspension_tuning.hpp"

#include <algorithm>
#include <cmath>

#include <ceres/ceres.h>

#include "railvib/core/error.hpp"
#include "railvib/core/indicators.hpp"

namespace railvib::optimisation {

double PNorm(const Vec& v, double p) { return indicators::PNorm(v, p); }

double UpperLimitViolation(double value, double limit) { return std::max(0.0, (value - limit) / std::abs(limit)); }
double LowerLimitViolation(double value, double limit) { return std::max(0.0, (limit - value) / std::abs(limit)); }
double WindowViolation(double value, double lower, double upper) {
  return value < lower ? LowerLimitViolation(value, lower) : UpperLimitViolation(value, upper);
}

namespace {

// Bounds of the first trust-region radius of a pass (1/mu of LM) [-]: a first step
// between 1e-3 x and 1e3 x first_step for gradients from 1e3 to 1e-3.
constexpr double kMinFirstRadius = 1e-3;
constexpr double kMaxFirstRadius = 1e3;

// Residuals of x = ln(p/p0), one parameter block of size 1 per parameter, with a
// central-difference Jacobian of step h in x; Ceres passes no Jacobian for blocks
// held constant, so those cost no evaluations.
class LogCentralDiffCost final : public ceres::CostFunction {
 public:
  LogCentralDiffCost(const ResidualFunction& f, int num_residuals, std::vector<double> p0, double h, bool central,
                     const CheapResiduals* cheap, int* count, int* cheap_count)
      : f_(f), p0_(std::move(p0)), h_(h), central_(central), cheap_(cheap), count_(count), cheap_count_(cheap_count) {
    set_num_residuals(num_residuals);
    for (std::size_t j = 0; j < p0_.size(); ++j) mutable_parameter_block_sizes()->push_back(1);
    frozen_.assign(p0_.size(), false);
  }

  // Columns j with frozen[j]: from now on only their cheap rows are differenced (by
  // cheap_->evaluate), the expensive rows keep the values in `columns`.
  void Freeze(const std::vector<bool>& frozen, const std::vector<std::vector<double>>& columns) {
    frozen_ = frozen;
    frozen_columns_ = columns;
  }

  // Ceres evaluates the residuals of a candidate and, once it accepts it, the Jacobian
  // at the same point: the last few points are cached (bitwise-equal x), so a point
  // costs one residual call plus 2 per free parameter.
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const std::size_t n = p0_.size(), m = static_cast<std::size_t>(num_residuals());
    std::vector<double> x(n);
    for (std::size_t j = 0; j < n; ++j) x[j] = parameters[j][0];
    Entry* hit = nullptr;
    for (auto& e : cache_)
      if (e.x == x) hit = &e;
    if (hit && jacobians) {
      for (std::size_t j = 0; j < n && hit; ++j)
        if (jacobians[j] && !hit->has_column[j]) hit = nullptr;
    }
    if (hit == nullptr) {
      Entry e;
      e.x = x;
      e.r.resize(m);
      e.jacobian.assign(n, std::vector<double>(m, 0.0));
      e.has_column.assign(n, false);
      if (!Call(x, e.r)) return false;
      if (jacobians) {
        std::vector<double> rp(m), rm(m);
        for (std::size_t j = 0; j < n; ++j) {
          if (jacobians[j] == nullptr) continue;
          if (frozen_[j]) {
            std::vector<double> xp = x;
            xp[j] += h_;
            rp = e.r;
            if (!CallCheap(xp, rp)) return false;
            for (std::size_t i = 0; i < m; ++i)
              e.jacobian[j][i] = cheap_->rows[i] ? (rp[i] - e.r[i]) / h_ : frozen_columns_[j][i];
          } else if (central_) {
            if (!Derivative(x, j, rp, rm)) return false;
            for (std::size_t i = 0; i < m; ++i) e.jacobian[j][i] = (rp[i] - rm[i]) / (2.0 * h_);
          } else {
            std::vector<double> xp = x;
            xp[j] += h_;
            if (!Call(xp, rp)) return false;
            for (std::size_t i = 0; i < m; ++i) e.jacobian[j][i] = (rp[i] - e.r[i]) / h_;
          }
          e.has_column[j] = true;
        }
      }
      constexpr std::size_t kCacheSize = 4;
      if (cache_.size() == kCacheSize) cache_.erase(cache_.begin());
      cache_.push_back(std::move(e));
      hit = &cache_.back();
    }
    std::copy(hit->r.begin(), hit->r.end(), residuals);
    if (jacobians)
      for (std::size_t j = 0; j < n; ++j)
        if (jacobians[j]) std::copy(hit->jacobian[j].begin(), hit->jacobian[j].end(), jacobians[j]);
    return true;
  }

  // d(1/2 |r|^2)/dx_j at x by central differences.
  bool CostGradient(const std::vector<double>& x, std::size_t j, double* g) const {
    const std::size_t m = static_cast<std::size_t>(num_residuals());
    std::vector<double> rp(m), rm(m);
    if (!Derivative(x, j, rp, rm)) return false;
    double cp = 0.0, cm = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      cp += 0.5 * rp[i] * rp[i];
      cm += 0.5 * rm[i] * rm[i];
    }
    *g = (cp - cm) / (2.0 * h_);
    return true;
  }

 private:
  bool Derivative(const std::vector<double>& x, std::size_t j, std::vector<double>& rp, std::vector<double>& rm) const {
    std::vector<double> xp = x, xm = x;
    xp[j] += h_;
    xm[j] -= h_;
    return Call(xp, rp) && Call(xm, rm);
  }
  bool Call(const std::vector<double>& x, std::vector<double>& r) const {
    std::vector<double> p(x.size());
    for (std::size_t j = 0; j < x.size(); ++j) p[j] = p0_[j] * std::exp(x[j]);
    ++*count_;
    if (!f_(p, r)) return false;
    for (double v : r)
      if (!std::isfinite(v)) return false;
    return true;
  }
  bool CallCheap(const std::vector<double>& x, std::vector<double>& r) const {
    std::vector<double> p(x.size());
    for (std::size_t j = 0; j < x.size(); ++j) p[j] = p0_[j] * std::exp(x[j]);
    ++*cheap_count_;
    if (!cheap_->evaluate(p, r)) return false;
    for (double v : r)
      if (!std::isfinite(v)) return false;
    return true;
  }
  struct Entry {
    std::vector<double> x, r;
    std::vector<std::vector<double>> jacobian;  // columns
    std::vector<bool> has_column;
  };
  mutable std::vector<Entry> cache_;
  const ResidualFunction& f_;
  std::vector<double> p0_;
  double h_;
  bool central_;
  const CheapResiduals* cheap_;
  int* count_;
  int* cheap_count_;
  std::vector<bool> frozen_;
  std::vector<std::vector<double>> frozen_columns_;
};

}  // namespace

namespace {

// options.cancel, polled after every iteration: SOLVER_ABORT stops Ceres at once.
struct CancelCallback : ceres::IterationCallback {
  const std::function<bool()>* cancel = nullptr;
  bool cancelled = false;
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (!cancelled && (*cancel)()) cancelled = true;
    return cancelled ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }
};

// The start point p0 (each initial value clamped into its bounds) and the names and
// bounds into res, after the inputs are checked.
std::vector<double> StartPoint(int num_residuals, const std::vector<BoundedParameter>& parameters,
                               const LogLeastSquaresSettings& options, const CheapResiduals* cheap,
                               LogLeastSquaresResult& res) {
  if (cheap && cheap->rows.size() != static_cast<std::size_t>(num_residuals))
    throw ConfigError("tuning: the cheap-row mask has " + std::to_string(cheap->rows.size()) + " entries for " +
                      std::to_string(num_residuals) + " residuals");
  if (parameters.empty()) throw ConfigError("tuning: no parameters to optimise");
  if (num_residuals < 1) throw ConfigError("tuning: no residuals");
  if (!(options.log_step > 0.0 && options.log_step < 0.5))
    throw ConfigError("tuning: finite-difference step " + std::to_string(options.log_step) + " must be in (0, 0.5)");
  std::vector<double> p0;
  for (const auto& q : parameters) {
    if (!(q.lower > 0.0) || !(q.upper >= q.lower) || !std::isfinite(q.upper))
      throw ConfigError("tuning: parameter " + q.name + ": bounds [" + std::to_string(q.lower) + ", " +
                        std::to_string(q.upper) + "] must satisfy 0 < lower <= upper < inf (log parameters)");
    if (!(q.initial > 0.0))
      throw ConfigError("tuning: parameter " + q.name + ": start value " + std::to_string(q.initial) +
                        " must be > 0 (log parameters)");
    p0.push_back(std::clamp(q.initial, q.lower, q.upper));
    res.names.push_back(q.name);
    res.lower.push_back(q.lower);
    res.upper.push_back(q.upper);
  }
  res.initial = p0;
  return p0;
}

// Levenberg-Marquardt in x = ln(p/p0), with the choices explained here.
ceres::Solver::Options SolverOptions(const LogLeastSquaresSettings& options) {
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.minimizer_progress_to_stdout = options.verbose;
  so.logging_type = options.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  so.num_threads = 1;
  // Ceres 2.1 follows each trust-region step of a bounded problem by a projected
  // Armijo line search; with the default CUBIC interpolation it evaluates the
  // Jacobian (2n objective calls) at every trial point (70 of 85 s of a 4-parameter
  // tune). QUADRATIC interpolation needs only the cost at trial points.
  so.line_search_interpolation_type = ceres::QUADRATIC;
  // No line search at all: Ceres tests its function tolerance on the line-searched
  // candidate, and where a step runs into a stiff constraint penalty the quadratic
  // interpolation shrinks it to almost nothing, so the solve ends with CONVERGENCE
  // at the start (issue 13; measured on a k1 tune against a car body limit). Without
  // it a bad step is rejected and the trust region shrinks, as in plain LM.
  so.max_num_line_search_step_size_iterations = 0;
  // The trust region is a ball in x = ln(p/p0): every x_j is a relative change of
  // its parameter, so they share one natural scale. Ceres' default (Jacobi scaling
  // and the LM diagonal diag(J'J) clamped at 1e-6) regularises a parameter by its
  // own sensitivity: one that barely moves the objective (k2 against a running rms)
  // gets an unbounded step, is thrown against a bound into a constraint penalty, the
  // projected line search shrinks the step to nothing, and Ceres' function-tolerance
  // test then reports CONVERGENCE after one iteration (issue 13, "frozen run").
  so.jacobi_scaling = false;
  so.min_lm_diagonal = 1.0;
  so.max_lm_diagonal = 1.0;
  return so;
}

// The first trust region from the gradient g = J' r at the start: with the LM
// diagonal fixed at 1 the step is about R g for small J, so R = first_step / |g|_inf
// makes the first step first_step long in the most sensitive ln p (a fixed R would
// crawl for a flat objective and jump for a steep one). This Jacobian is the one
// Ceres asks for first (the cost function's cache), so it costs no extra calls.
double FirstTrustRegion(LogCentralDiffCost& cost, const std::vector<double>& x, const std::vector<bool>& held,
                        int num_residuals, const LogLeastSquaresSettings& options, const CheapResiduals* cheap,
                        LogLeastSquaresResult& res) {
  const std::size_t n = x.size();
  double radius = options.first_step;
  const std::size_t m = static_cast<std::size_t>(num_residuals);
  std::vector<double> r0(m);
  std::vector<std::vector<double>> columns(n, std::vector<double>(m, 0.0));
  std::vector<const double*> xs(n);
  std::vector<double*> jac(n, nullptr);
  for (std::size_t j = 0; j < n; ++j) {
    xs[j] = &x[j];
    if (!held[j]) jac[j] = columns[j].data();
  }
  if (cost.Evaluate(xs.data(), r0.data(), jac.data())) {
    double g_max = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      if (held[j]) continue;
      double g = 0.0;
      for (std::size_t i = 0; i < m; ++i) g += columns[j][i] * r0[i];
      g_max = std::max(g_max, std::abs(g));
    }
    if (g_max > 0.0) radius = options.first_step / g_max;
    res.initial_jacobian = columns;
    // Columns whose expensive rows barely respond (header comment): freeze them.
    res.frozen_columns.assign(n, false);
    if (cheap) {
      for (std::size_t j = 0; j < n; ++j) {
        if (held[j]) continue;
        double largest = 0.0;
        bool any = false;
        for (std::size_t i = 0; i < m; ++i)
          if (!cheap->rows[i] && r0[i] != 0.0) {
            largest = std::max(largest, std::abs(columns[j][i] / r0[i]));
            any = true;
          }
        res.frozen_columns[j] = any && largest < options.frozen_column_elasticity;
      }
      cost.Freeze(res.frozen_columns, columns);
    }
  }
  return std::clamp(radius, kMinFirstRadius, kMaxFirstRadius);
}


// Active set on top of Ceres' bounds. Ceres projects the unconstrained LM step onto
// the box, which crawls (tiny trust-region ratios) when a bound is active and the
// parameters are coupled; so after each solve, every free parameter at a bound whose
// cost gradient points out of the box is held there and the rest is re-solved, until
// no new parameter is held (at most n + 1 solves; those after the first start at
// the previous optimum).
ceres::Solver::Summary ActiveSetSolve(ceres::Problem& problem, ceres::Solver::Options& so, LogCentralDiffCost& cost,
                                      std::vector<double>& x, const std::vector<double>& lo,
                                      const std::vector<double>& hi, std::vector<bool>& held,
                                      const CancelCallback& cancel_callback, LogLeastSquaresResult& res) {
  const std::size_t n = x.size();
  ceres::Solver::Summary summary;
  for (std::size_t pass = 0; pass <= n; ++pass) {
    ceres::Solve(so, &problem, &summary);
    if (cancel_callback.cancelled) throw Cancelled("tuning: cancelled");
    // The next pass goes on with the trust region this one ended with.
    if (!summary.iterations.empty())
      so.initial_trust_region_radius =
          std::clamp(summary.iterations.back().trust_region_radius, kMinFirstRadius, kMaxFirstRadius);
    res.termination.push_back(ceres::TerminationTypeToString(summary.termination_type));
    if (!summary.IsSolutionUsable()) throw NumericalError("tuning: Ceres failed: " + summary.BriefReport());
    res.num_iterations += static_cast<int>(summary.iterations.size()) - 1;
    res.full_report += (pass ? "\n--- active-set pass " + std::to_string(pass) + " ---\n" : "") + summary.FullReport();
    bool newly_held = false;
    for (std::size_t j = 0; j < n; ++j) {
      if (held[j]) continue;
      const double tol = 1e-6 * std::max(1.0, hi[j] - lo[j]);
      const bool at_lo = x[j] <= lo[j] + tol, at_hi = x[j] >= hi[j] - tol;
      if (!at_lo && !at_hi) continue;
      double g = 0.0;
      if (!cost.CostGradient(x, j, &g)) continue;
      if ((at_lo && g > 0.0) || (at_hi && g < 0.0)) {
        x[j] = at_lo ? lo[j] : hi[j];
        problem.SetParameterBlockConstant(&x[j]);
        held[j] = true;
        newly_held = true;
      }
    }
    if (!newly_held) break;
    if (std::all_of(held.begin(), held.end(), [](bool b) { return b; })) break;
  }

  return summary;
}

}  // namespace

LogLeastSquaresResult MinimiseLogLeastSquares(const ResidualFunction& residuals, int num_residuals,
                                              const std::vector<BoundedParameter>& parameters,
                                              const LogLeastSquaresSettings& options, const CheapResiduals* cheap) {
  LogLeastSquaresResult res;
  const std::vector<double> p0 = StartPoint(num_residuals, parameters, options, cheap, res);
  const std::size_t n = p0.size();

  int count = 0, cheap_count = 0;
  std::vector<double> x(n, 0.0), lo(n), hi(n);
  ceres::Problem problem;
  auto* cost = new LogCentralDiffCost(residuals, num_residuals, p0, options.log_step, options.central_differences, cheap,
                                      &count, &cheap_count);
  std::vector<double*> blocks;
  for (auto& xj : x) blocks.push_back(&xj);
  problem.AddResidualBlock(cost, nullptr, blocks);
  std::vector<bool> held(n, false);
  for (std::size_t j = 0; j < n; ++j) {
    lo[j] = std::log(parameters[j].lower / p0[j]);
    hi[j] = std::log(parameters[j].upper / p0[j]);
    if (hi[j] - lo[j] < 1e-12) {  // a degenerate box pins the parameter
      problem.SetParameterBlockConstant(&x[j]);
      held[j] = true;
    } else {
      problem.SetParameterLowerBound(&x[j], 0, lo[j]);
      problem.SetParameterUpperBound(&x[j], 0, hi[j]);
    }
  }

  res.initial_residuals.assign(static_cast<std::size_t>(num_residuals), 0.0);
  ++count;
  if (!residuals(p0, res.initial_residuals))
    throw NumericalError("tuning: the objective cannot be evaluated at the start point");
  for (double r : res.initial_residuals)
    if (!std::isfinite(r)) throw NumericalError("tuning: the objective is not finite at the start point");
  for (double r : res.initial_residuals) res.initial_cost += 0.5 * r * r;

  ceres::Solver::Options so = SolverOptions(options);
  CancelCallback cancel_callback;
  cancel_callback.cancel = &options.cancel;
  if (options.cancel) so.callbacks.push_back(&cancel_callback);
  so.initial_trust_region_radius = FirstTrustRegion(*cost, x, held, num_residuals, options, cheap, res);
  const ceres::Solver::Summary summary = ActiveSetSolve(problem, so, *cost, x, lo, hi, held, cancel_callback, res);

  res.brief_report = summary.BriefReport();
  res.converged = summary.termination_type == ceres::CONVERGENCE;
  for (std::size_t j = 0; j < n; ++j) {
    res.optimum.push_back(p0[j] * std::exp(x[j]));
    constexpr double kAtBound = 1e-6;  // relative
    res.at_bound.push_back(res.optimum[j] <= res.lower[j] * (1 + kAtBound) ||
                           res.optimum[j] >= res.upper[j] * (1 - kAtBound));
  }
  res.final_residuals.assign(static_cast<std::size_t>(num_residuals), 0.0);
  ++count;
  if (!residuals(res.optimum, res.final_residuals))
    throw NumericalError("tuning: the objective cannot be evaluated at the optimum");
  for (double r : res.final_residuals) res.final_cost += 0.5 * r * r;
  res.num_evaluations = count;
  res.num_cheap_evaluations = cheap_count;
  return res;
}

}  // namespace railvib::optimisation
