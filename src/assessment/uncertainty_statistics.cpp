#include "railvib/assessment/uncertainty_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "railvib/assessment/ns8176.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/types.hpp"

namespace railvib::assessment {
namespace {

double Mean(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double StdDev(const std::vector<double>& x, double mean) {
  if (x.size() < 2) return 0.0;
  double s = 0.0;
  for (double v : x) s += (v - mean) * (v - mean);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

}  // namespace

double Percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) throw ConfigError("percentile of no samples");
  const double h = static_cast<double>(sorted.size() - 1) * std::clamp(q, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}

SampleSummary Summarise(const std::vector<double>& x) {
  if (x.empty()) throw ConfigError("statistics of no samples");
  for (double v : x)
    if (!std::isfinite(v)) throw NumericalError("a non-finite sample value in the statistics");
  SampleSummary s;
  s.n = x.size();
  s.mean = Mean(x);
  s.std_dev = StdDev(x, s.mean);
  std::vector<double> sorted = x;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  s.p05 = Percentile(sorted, 0.05);
  s.p50 = Percentile(sorted, 0.50);
  s.p95 = Percentile(sorted, 0.95);
  s.statistical_maximum = s.mean + kNs8176SigmaFactor * s.std_dev;
  return s;
}

ExceedanceEstimate EstimateExceedance(const std::vector<char>& exceeded, SamplingMethod method) {
  if (exceeded.empty()) throw ConfigError("exceedance of no samples");
  ExceedanceEstimate e;
  e.n = exceeded.size();
  for (char f : exceeded) e.exceeded += f ? 1 : 0;
  e.probability = static_cast<double>(e.exceeded) / static_cast<double>(e.n);
  e.std_error = std::sqrt(e.probability * (1.0 - e.probability) / static_cast<double>(e.n));
  if (method == SamplingMethod::kLatinHypercube && e.n > 1)
    e.std_error *= std::sqrt(static_cast<double>(e.n) / static_cast<double>(e.n - 1));
  return e;
}

RegressionRanking StandardisedRegression(const std::vector<std::vector<double>>& x, const std::vector<double>& y) {
  RegressionRanking r;
  r.coefficients.assign(x.size(), 0.0);
  r.shares.assign(x.size(), 0.0);
  const std::size_t n = y.size();
  const double y_mean = Mean(y), y_sd = StdDev(y, y_mean);
  if (!(y_sd > 0.0)) {
    r.note = "the metric is the same in every sample";
    return r;
  }
  std::vector<std::size_t> varying;
  std::vector<double> means(x.size()), sds(x.size());
  for (std::size_t j = 0; j < x.size(); ++j) {
    if (x[j].size() != n) throw InternalError("regression column of another length");
    means[j] = Mean(x[j]);
    sds[j] = StdDev(x[j], means[j]);
    if (sds[j] > 0.0) varying.push_back(j);
  }
  if (varying.empty()) {
    r.note = "no input varies";
    return r;
  }
  if (n < varying.size() + 2) {
    r.note = "too few samples for the regression (" + std::to_string(n) + " for " + std::to_string(varying.size()) +
             " varying inputs: at least " + std::to_string(varying.size() + 2) + ")";
    return r;
  }
  Mat a(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(varying.size()));
  Vec b(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    b(static_cast<Eigen::Index>(i)) = (y[i] - y_mean) / y_sd;
    for (std::size_t c = 0; c < varying.size(); ++c) {
      const std::size_t j = varying[c];
      a(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c)) = (x[j][i] - means[j]) / sds[j];
    }
  }
  const Vec src = a.colPivHouseholderQr().solve(b);
  const Vec residual = b - a * src;
  r.r_squared = 1.0 - residual.squaredNorm() / b.squaredNorm();
  for (std::size_t c = 0; c < varying.size(); ++c) {
    r.coefficients[varying[c]] = src(static_cast<Eigen::Index>(c));
    r.shares[varying[c]] = src(static_cast<Eigen::Index>(c)) * src(static_cast<Eigen::Index>(c));
  }
  r.valid = src.allFinite();
  if (!r.valid) r.note = "the regression is singular (inputs that move together)";
  return r;
}

double CentralElasticity(double y_plus, double y_minus, double step) {
  if (!(y_plus > 0.0 && y_minus > 0.0 && std::isfinite(y_plus) && std::isfinite(y_minus) && step > 0.0))
    return std::numeric_limits<double>::quiet_NaN();
  return (std::log(y_plus) - std::log(y_minus)) / (2.0 * step);
}

FirstOrderEstimate FirstOrderShares(const std::vector<double>& elasticity, const std::vector<double>& cov) {
  if (elasticity.size() != cov.size()) throw InternalError("first-order shares: one CoV per elasticity");
  FirstOrderEstimate f;
  f.shares.assign(elasticity.size(), 0.0);
  f.terms.assign(elasticity.size(), 0.0);
  double total = 0.0;
  bool any = false;
  for (std::size_t j = 0; j < elasticity.size(); ++j) {
    if (!std::isfinite(elasticity[j]) || !std::isfinite(cov[j])) continue;
    any = true;
    f.terms[j] = elasticity[j] * cov[j] * elasticity[j] * cov[j];
    total += f.terms[j];
  }
  f.relative_std = std::sqrt(total);
  if (!any) {
    f.note = "no input has an elasticity (seeds and discrete inputs have none)";
    return f;
  }
  if (!(total > 0.0)) {
    f.note = "every elasticity times CoV is 0";
    return f;
  }
  for (std::size_t j = 0; j < elasticity.size(); ++j) f.shares[j] = f.terms[j] / total;
  f.valid = true;
  return f;
}

}  // namespace railvib::assessment
