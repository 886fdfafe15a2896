#include "railvib/optimisation/attenuation_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <ceres/ceres.h>

#include "railvib/core/error.hpp"

namespace railvib::optimisation {

namespace {

// Continued fraction of the regularised incomplete beta function (modified Lentz).
double BetaContinuedFraction(double a, double b, double x) {
  constexpr int kMaxIterations = 300;
  constexpr double kTolerance = 1e-15;  // relative change of the fraction
  constexpr double kTiny = 1e-300;      // guards the Lentz divisions
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= kMaxIterations; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < kTolerance) return h;
  }
  throw NumericalError("incomplete beta function: continued fraction did not converge");
}

// I_x(a, b).
double RegularisedIncompleteBeta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * BetaContinuedFraction(a, b, x) / a;
  return 1.0 - front * BetaContinuedFraction(b, a, 1.0 - x) / b;
}

// ln(model) - ln(y) for the parameters (a = ln A, n, alpha); fixed ones enter as
// constant parameter blocks.
struct LogResidual {
  LogResidual(double log_ratio, double offset, double log_y) : lr(log_ratio), dd(offset), ly(log_y) {}
  template <class T>
  bool operator()(const T* a, const T* n, const T* alpha, T* r) const {
    r[0] = T(ly) - (a[0] - n[0] * lr - alpha[0] * dd);
    return true;
  }
  double lr, dd, ly;  // ln(d/d_ref), d - d_ref, ln y
};

}  // namespace

double StudentTCdf(double t, double dof) {
  if (!(dof > 0.0)) throw ConfigError("Student t: degrees of freedom " + std::to_string(dof) + " must be > 0");
  const double x = dof / (dof + t * t);
  const double tail = 0.5 * RegularisedIncompleteBeta(0.5 * dof, 0.5, x);
  return t >= 0.0 ? 1.0 - tail : tail;
}

double StudentTQuantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0)) throw ConfigError("Student t quantile: p = " + std::to_string(p) + " must be in (0, 1)");
  if (p < 0.5) return -StudentTQuantile(1.0 - p, dof);
  double lo = 0.0, hi = 1.0;
  while (StudentTCdf(hi, dof) < p) hi *= 2.0;
  constexpr int kBisections = 200;  // more than enough to reach adjacent doubles
  for (int i = 0; i < kBisections && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (StudentTCdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

const char* AttenuationModelName(AttenuationModel m) { return m == AttenuationModel::kPower ? "power" : "bornitz"; }

AttenuationModel ParseAttenuationModel(const std::string& name) {
  if (name == "power") return AttenuationModel::kPower;
  if (name == "bornitz") return AttenuationModel::kBornitz;
  throw ConfigError("attenuation model '" + name + "': accepted values are power, bornitz");
}

const char* FitLossName(FitLoss l) {
  switch (l) {
    case FitLoss::kNone: return "none";
    case FitLoss::kHuber: return "huber";
    case FitLoss::kCauchy: return "cauchy";
  }
  return "?";
}

FitLoss ParseFitLoss(const std::string& name) {
  if (name == "none") return FitLoss::kNone;
  if (name == "huber") return FitLoss::kHuber;
  if (name == "cauchy") return FitLoss::kCauchy;
  throw ConfigError("loss '" + name + "': accepted values are none, huber, cauchy");
}

const FitParameter& AttenuationFitResult::Parameter(const std::string& name) const {
  for (const auto& p : parameters)
    if (p.name == name) return p;
  throw ConfigError("attenuation fit: no parameter '" + name + "' in the " + AttenuationModelName(model) + " model");
}

double AttenuationFitResult::Evaluate(double distance) const {
  return amplitude * std::pow(distance / reference_distance, -exponent) *
         std::exp(-attenuation * (distance - reference_distance));
}

namespace {

// The fit's inputs checked (lengths, ranges, the model's free parameters against the
// points and the distinct distances); returns the number of free parameters.
int CheckFitInputs(const std::vector<double>& distances, const std::vector<double>& values,
                   const AttenuationFitSettings& options) {
  const std::size_t num = distances.size();
  if (values.size() != num)
    throw ConfigError("attenuation fit: " + std::to_string(num) + " distances but " + std::to_string(values.size()) +
                      " values");
  if (!(options.reference_distance > 0.0) || !std::isfinite(options.reference_distance))
    throw ConfigError("attenuation fit: reference distance " + std::to_string(options.reference_distance) +
                      " m must be > 0");
  if (!(options.confidence > 0.0 && options.confidence < 1.0))
    throw ConfigError("attenuation fit: confidence " + std::to_string(options.confidence) + " must be in (0, 1)");
  if (options.loss != FitLoss::kNone && !(options.loss_scale > 0.0))
    throw ConfigError("attenuation fit: loss scale " + std::to_string(options.loss_scale) + " must be > 0");
  if (options.fixed_exponent && options.model != AttenuationModel::kBornitz)
    throw ConfigError("attenuation fit: a fixed exponent applies to the bornitz model only");
  for (std::size_t i = 0; i < num; ++i) {
    if (!(distances[i] > 0.0) || !std::isfinite(distances[i]))
      throw ConfigError("attenuation fit: point " + std::to_string(i + 1) + ": distance " +
                        std::to_string(distances[i]) + " must be finite and > 0 (log fit)");
    if (!(values[i] > 0.0) || !std::isfinite(values[i]))
      throw ConfigError("attenuation fit: point " + std::to_string(i + 1) + ": value " + std::to_string(values[i]) +
                        " must be finite and > 0 (log fit)");
  }
  const int num_free = 1 + (options.fixed_exponent ? 0 : 1) + (options.model == AttenuationModel::kBornitz ? 1 : 0);
  if (static_cast<int>(num) <= num_free)
    throw ConfigError("attenuation fit: " + std::to_string(num) + " points for " + std::to_string(num_free) +
                      " free parameters; need at least " + std::to_string(num_free + 1) +
                      " (one degree of freedom for the residual variance)");
  // Each free parameter needs a distance of its own (the design matrix columns 1,
  // ln(d/d_ref), d - d_ref are independent only over that many distinct distances):
  // checked here, before Ceres, whose covariance would fail on a singular design.
  {
    std::vector<double> distinct(distances);
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    if (static_cast<int>(distinct.size()) < num_free)
      throw ConfigError("attenuation fit: " + std::to_string(distinct.size()) + " distinct distance" +
                        (distinct.size() == 1 ? "" : "s") + " among the " + std::to_string(num) + " points; the " +
                        AttenuationModelName(options.model) + " model's " + std::to_string(num_free) +
                        " free parameters need at least " + std::to_string(num_free));
  }

  return num_free;
}

ceres::LossFunction* MakeLoss(const AttenuationFitSettings& options) {
  switch (options.loss) {
    case FitLoss::kNone: return nullptr;
    case FitLoss::kHuber: return new ceres::HuberLoss(options.loss_scale);
    case FitLoss::kCauchy: return new ceres::CauchyLoss(options.loss_scale);
  }
  return nullptr;
}

// Residuals, robust weights, s and R^2 of the fitted model, into res; returns s^2.
double FillResiduals(const std::vector<double>& distances, const std::vector<double>& values,
                   const AttenuationFitSettings& options, AttenuationFitResult& res) {
  const std::size_t num = distances.size();
  ceres::LossFunction* loss = MakeLoss(options);
  double sum_wr2 = 0.0, sum_r2 = 0.0, mean_ly = 0.0;
  for (double y : values) mean_ly += std::log(y);
  mean_ly /= static_cast<double>(num);
  double ss_tot = 0.0;
  for (std::size_t i = 0; i < num; ++i) {
    const double fitted = res.Evaluate(distances[i]);
    const double r = std::log(values[i]) - std::log(fitted);
    double w = 1.0;
    if (loss) {
      double rho[3];
      loss->Evaluate(r * r, rho);
      w = rho[1];
    }
    res.fitted.push_back(fitted);
    res.residuals.push_back(r);
    res.weights.push_back(w);
    sum_wr2 += w * r * r;
    sum_r2 += r * r;
    ss_tot += (std::log(values[i]) - mean_ly) * (std::log(values[i]) - mean_ly);
  }
  delete loss;
  const double s2 = sum_wr2 / res.dof;
  res.residual_std = std::sqrt(s2);
  res.r_squared = ss_tot > 0.0 ? 1.0 - sum_r2 / ss_tot : 1.0;
  res.t_quantile = StudentTQuantile(0.5 * (1.0 + options.confidence), res.dof);
  return s2;
}

// The covariance of the free parameters (scaled by s^2) and their confidence intervals.
void FillCovariance(ceres::Problem& problem, double& a, double& n, double& alpha, bool fit_n, bool fit_alpha,
                    double s2, const AttenuationFitSettings& options, std::size_t num, AttenuationFitResult& res) {
  std::vector<double*> free;
  free.push_back(&a);
  res.covariance_names.push_back("ln_A");
  if (fit_n) {
    free.push_back(&n);
    res.covariance_names.push_back("n");
  }
  if (fit_alpha) {
    free.push_back(&alpha);
    res.covariance_names.push_back("alpha");
  }
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t i = 0; i < free.size(); ++i)
    for (std::size_t j = i; j < free.size(); ++j) pairs.emplace_back(free[i], free[j]);
  if (!covariance.Compute(pairs, &problem))
    throw ConfigError("attenuation fit: the " + std::to_string(num) +
                      " distances cannot determine the parameters (singular design: too few distinct distances "
                      "for the " + std::string(AttenuationModelName(options.model)) + " model)");
  const auto m = static_cast<Eigen::Index>(free.size());
  res.covariance.resize(m, m);
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = i; j < m; ++j) {
      double c = 0.0;
      covariance.GetCovarianceBlock(free[static_cast<std::size_t>(i)], free[static_cast<std::size_t>(j)], &c);
      res.covariance(i, j) = res.covariance(j, i) = c * s2;
    }

  const double t = res.t_quantile;
  const double se_a = std::sqrt(res.covariance(0, 0));
  res.parameters.push_back({"A", "unit of y", res.amplitude, res.amplitude * se_a, std::exp(a - t * se_a),
                            std::exp(a + t * se_a), false});
  if (fit_n) {
    const double se = std::sqrt(res.covariance(1, 1));
    res.parameters.push_back({"n", "-", n, se, n - t * se, n + t * se, false});
  } else {
    res.parameters.push_back({"n", "-", n, 0.0, n, n, true});
  }
  if (fit_alpha) {
    const double se = std::sqrt(res.covariance(m - 1, m - 1));
    res.parameters.push_back({"alpha", "1/m", alpha, se, alpha - t * se, alpha + t * se, false});
  }
}

}  // namespace

AttenuationFitResult FitAttenuation(const std::vector<double>& distances, const std::vector<double>& values,
                                    const AttenuationFitSettings& options) {
  const std::size_t num = distances.size();
  const int num_free = CheckFitInputs(distances, values, options);
  const bool fit_n = !options.fixed_exponent.has_value();
  const bool fit_alpha = options.model == AttenuationModel::kBornitz;

  // Starting point: the log-log straight line through the first and last points.
  const double d_ref = options.reference_distance;
  double a = std::log(values.front()), n = options.fixed_exponent.value_or(1.0), alpha = 0.0;
  {
    const auto [imin, imax] = std::minmax_element(distances.begin(), distances.end());
    const double span = std::log(*imax / *imin);
    if (fit_n && span > 0.0)
      n = -(std::log(values[imax - distances.begin()]) - std::log(values[imin - distances.begin()])) / span;
    a = std::log(values[imin - distances.begin()]) + n * std::log(*imin / d_ref);
  }

  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::vector<ceres::ResidualBlockId> blocks;
  for (std::size_t i = 0; i < num; ++i) {
    auto* cost = new ceres::AutoDiffCostFunction<LogResidual, 1, 1, 1, 1>(
        new LogResidual(std::log(distances[i] / d_ref), distances[i] - d_ref, std::log(values[i])));
    blocks.push_back(problem.AddResidualBlock(cost, MakeLoss(options), &a, &n, &alpha));
  }
  if (!fit_n) problem.SetParameterBlockConstant(&n);
  if (!fit_alpha) problem.SetParameterBlockConstant(&alpha);

  ceres::Solver::Options so;
  // Ceres reports through the Summary; its own log would go to stderr before our message.
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-14;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable() || !std::isfinite(a) || !std::isfinite(n) || !std::isfinite(alpha))
    throw NumericalError("attenuation fit: Ceres failed: " + summary.BriefReport());

  AttenuationFitResult res;
  res.model = options.model;
  res.reference_distance = d_ref;
  res.amplitude = std::exp(a);
  res.exponent = n;
  res.attenuation = alpha;
  res.num_points = static_cast<int>(num);
  res.num_free_parameters = num_free;
  res.dof = static_cast<int>(num) - num_free;
  res.confidence = options.confidence;
  res.solver_report = summary.BriefReport();

  const double s2 = FillResiduals(distances, values, options, res);
  FillCovariance(problem, a, n, alpha, fit_n, fit_alpha, s2, options, num, res);
  return res;
}

void SilenceCeresLogging() { FLAGS_minloglevel = google::GLOG_FATAL; }

}  // namespace railvib::optimisation
