// Statistics of an uncertainty study's samples (`railvib assess`, issue 19): the summary
// of a metric over the samples, the probability that a criterion is exceeded with its
// sampling error, and the ranking of the inputs by their share of the variance.
//
// Summary. Mean; sample standard deviation (n - 1); percentiles by linear interpolation
// between order statistics (Hyndman and Fan 1996, definition 7, the default of R and
// NumPy): with x_(1) <= ... <= x_(n) and h = (n - 1) q, P_q = x_(⌊h⌋+1) + (h - ⌊h⌋)
// (x_(⌊h⌋+2) - x_(⌊h⌋+1)); and the statistical maximum mean + 1.8 sd, NS 8176:2005's
// v_w,95 (assessment/ns8176.hpp) when the metric is v_w,max.
//
// Exceedance. p̂ = k / n of the samples whose criterion fails; its standard error is the
// binomial sqrt(p̂ (1 - p̂) / n). For Monte Carlo that is the estimator's standard
// error. For a Latin hypercube of n points the variance of the sample mean of any
// square-integrable function is at most n/(n - 1) times Monte Carlo's with n points
// (Owen 1997, SIAM J. Numer. Anal. 34: "never worse than Monte Carlo with n - 1
// points"), so sqrt(n/(n - 1)) times the binomial value is reported: an upper bound
// (the true LHS error is usually smaller; it is not estimated from one design).
//
// Ranking. Standardised regression coefficients (SRC; Saltelli et al. 2008, "Global
// sensitivity analysis: the primer", section 1.2.5): the least-squares fit of
// y = ln(metric) (or the level itself for a metric in dB) on the inputs x_j (ln x_j for
// inputs that are positive in every sample), both standardised to zero mean and unit
// variance; SRC_j = b_j sd(x_j) / sd(y). For independent inputs and a model linear in
// them, SRC_j² is input j's share of the variance of y and Σ SRC_j² = R² (reported):
// 1 - R² is what the linear fit does not explain (the unevenness seed's random part,
// interactions, non-linearity). The SRC of a log-log fit is the elasticity d ln A / d ln p
// times sd(ln p) / sd(ln A): the first-order estimate the issue asks for, taken from the
// samples rather than from extra finite-difference runs.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "railvib/assessment/uncertainty_sampling.hpp"

namespace railvib::assessment {

/// Percentile q in [0, 1] of `sorted` (ascending, non-empty), definition 7 (file comment).
double Percentile(const std::vector<double>& sorted, double q);

struct SampleSummary {
  std::size_t n{};
  double mean{};
  double std_dev{};             ///< sample standard deviation (n - 1); 0 for n = 1
  double min{}, max{};
  double p05{}, p50{}, p95{};   ///< percentiles 5, 50, 95 (file comment)
  double statistical_maximum{}; ///< mean + 1.8 std_dev (NS 8176 v_w,95 for v_w,max)
};
/// @throws ConfigError if `x` is empty; NumericalError on a non-finite value.
SampleSummary Summarise(const std::vector<double>& x);

struct ExceedanceEstimate {
  std::size_t n{};
  std::size_t exceeded{};
  double probability{};  ///< k / n
  double std_error{};    ///< sqrt(p (1 - p) / n), times sqrt(n / (n - 1)) for LHS (file comment)
};
/// @param exceeded one flag per sample. @throws ConfigError if empty.
ExceedanceEstimate EstimateExceedance(const std::vector<char>& exceeded, SamplingMethod method);

struct RegressionRanking {
  bool valid{};                     ///< false: too few samples, or y does not vary
  std::string note{};               ///< why not valid
  std::vector<double> coefficients; ///< SRC_j, one per column (0 for a constant column)
  std::vector<double> shares;       ///< SRC_j² (file comment)
  double r_squared{};
};
/// SRC of y on the columns x[j] (each of y's length), file comment. The caller takes the
/// logarithms. Needs n >= k + 2 samples for k varying columns.
RegressionRanking StandardisedRegression(const std::vector<std::vector<double>>& x, const std::vector<double>& y);

// ---- first-order estimate from elasticities (issue 19: "the elasticities from
// `sensitivity` weighted by the input spread")
//
// With y > 0 a metric, x_j the inputs with means μ_j and standard deviations σ_j, and
// e_j = ∂ln y/∂ln x_j at the means (the elasticity), the first-order (delta-method)
// expansion ln y ≈ ln y(μ) + Σ_j e_j (x_j - μ_j)/μ_j gives, for independent inputs,
//   E[y] ≈ y(μ),   Var(ln y) ≈ Var(y)/y(μ)² ≈ Σ_j (e_j c_j)²,   c_j = σ_j/|μ_j| (CoV),
// and input j's first-order share of the variance s_j = (e_j c_j)² / Σ_k (e_k c_k)².
// The neglected terms are of relative order c² (the curvature of ln y in ln x) and the
// inputs without an elasticity (seeds, discrete inputs): what the first order does not
// explain shows as the gap between its sd and the sampled one.

/// e = (ln y₊ - ln y₋) / (2 h): the central difference in ln x with y₊ = y(μ e^h),
/// y₋ = y(μ e^-h) (as optimisation/sensitivity.hpp). NaN unless both are > 0 and finite.
double CentralElasticity(double y_plus, double y_minus, double step);

struct FirstOrderEstimate {
  bool valid{};                 ///< false: no input with an elasticity, or Σ (e c)² = 0
  std::string note{};           ///< why not valid
  std::vector<double> shares;   ///< s_j; 0 for an input without an elasticity
  std::vector<double> terms;    ///< (e_j c_j)²; 0 without an elasticity [-]
  double relative_std{};        ///< √Σ (e_j c_j)²: the first-order sd of ln y (of y / y(μ)) [-]
};
/// The first-order estimate (comment above). @param elasticity e_j, NaN for an input
/// without one; @param cov c_j. @throws InternalError on different lengths.
FirstOrderEstimate FirstOrderShares(const std::vector<double>& elasticity, const std::vector<double>& cov);

}  // namespace railvib::assessment
