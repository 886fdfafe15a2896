// Attenuation fits of peak particle velocity against distance (DESIGN.md
// "Optimisation (Ceres)", attenuation fit). Physics-free: vectors in, struct out.
//
// Models (d_ref > 0 the reference distance, so A is the level at d_ref):
//   power    PPV(d) = A (d / d_ref)^(-n)
//   bornitz  PPV(d) = A (d / d_ref)^(-n) exp(-alpha (d - d_ref)),  n free or fixed
//            (Bornitz 1931: geometric spreading n, material damping alpha [1/m]).
//
// The fit is in LOG SPACE: residual r_i = ln(y_i) - ln(model(d_i)), as attenuation
// fits usually are (scatter in vibration levels is multiplicative, roughly
// log-normal, and a linear fit would be dominated by the near receivers). The
// unknowns are a = ln A, n and alpha, so ln(model) is linear in them and the
// unweighted fit is ordinary linear least squares in (1, -ln(d/d_ref), -(d - d_ref));
// Ceres (dense QR, Levenberg-Marquardt) solves it and allows robust losses.
//
// Uncertainty. ceres::Covariance gives (J^T J)^-1 at the solution (DENSE_SVD, so a
// rank-deficient design, e.g. every point at one distance, is refused); it is scaled
// by the residual variance s^2 = sum_i w_i r_i^2 / (N - p), p the number of free
// parameters, w_i = rho'(r_i^2) the robust weights (1 without a loss; with a loss
// the covariance is the usual IRLS approximation). 100(1-beta)% confidence
// intervals are value -/+ t_{1-beta/2, N-p} SE (Student t). A is reported as
// exp(a) with SE_A = A SE_a (delta method) and the interval [exp(a - t SE_a),
// exp(a + t SE_a)] (asymmetric, exact for the transformed interval).
// R^2 is that of ln(y): 1 - sum r_i^2 / sum (ln y_i - mean ln y)^2.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace railvib::optimisation {

enum class AttenuationModel { kPower, kBornitz };
const char* AttenuationModelName(AttenuationModel m);  ///< "power" | "bornitz"
/// @throws ConfigError listing the accepted values.
AttenuationModel ParseAttenuationModel(const std::string& name);

enum class FitLoss { kNone, kHuber, kCauchy };
const char* FitLossName(FitLoss l);  ///< "none" | "huber" | "cauchy"
/// @throws ConfigError listing the accepted values.
FitLoss ParseFitLoss(const std::string& name);

/// Default robust-loss scale in natural-log units: residuals beyond 0.25 (a factor
/// of 1.28 on PPV, about the scatter of repeated passages) are downweighted.
inline constexpr double kDefaultLossScale = 0.25;

struct AttenuationFitSettings {
  AttenuationModel model{AttenuationModel::kPower};
  double reference_distance{1.0};          ///< d_ref [m] (> 0)
  std::optional<double> fixed_exponent{};  ///< Bornitz only: n held at this value [-]
  FitLoss loss{FitLoss::kNone};
  double loss_scale{kDefaultLossScale};    ///< robust loss scale, in ln units [-]
  double confidence{0.95};                 ///< confidence level of the intervals, in (0, 1)
};

/// One model parameter with its uncertainty.
struct FitParameter {
  std::string name{};     ///< "A", "n" or "alpha"
  std::string unit{};     ///< unit of A is the unit of y; n "-"; alpha "1/m"
  double value{};
  double std_error{};     ///< 0 if fixed
  double ci_lower{};      ///< confidence interval (value if fixed)
  double ci_upper{};
  bool fixed{};
};

struct AttenuationFitResult {
  AttenuationModel model{};
  double reference_distance{};   ///< d_ref [m]
  double amplitude{};            ///< A [unit of y]
  double exponent{};             ///< n [-]
  double attenuation{};          ///< alpha [1/m] (0 for the power model)
  /// A, n and, for Bornitz, alpha, in that order.
  std::vector<FitParameter> parameters{};
  /// Scaled covariance of the free parameters among (ln A, n, alpha), in that order.
  Eigen::MatrixXd covariance{};
  std::vector<std::string> covariance_names{};  ///< "ln_A", "n", "alpha" (free ones)
  std::vector<double> fitted{};     ///< model(d_i)
  std::vector<double> residuals{};  ///< r_i = ln y_i - ln model(d_i)
  std::vector<double> weights{};    ///< robust weights rho'(r_i^2) in [0, 1]
  double residual_std{};            ///< s = sqrt(sum w r^2 / dof) [ln units]
  double r_squared{};               ///< of ln y
  int num_points{};
  int num_free_parameters{};
  int dof{};                        ///< N - p
  double confidence{};
  double t_quantile{};              ///< t_{(1+confidence)/2, dof}
  std::string solver_report{};      ///< ceres::Solver::Summary::BriefReport()

  const FitParameter& Parameter(const std::string& name) const;  ///< @throws ConfigError
  double Evaluate(double distance) const;  ///< model(d)
};

/// Fits the model to (d_i, y_i). @throws ConfigError if sizes differ, a value is
/// not finite and > 0 (naming its index), N <= p, options are invalid or the
/// distances cannot determine the parameters; NumericalError if Ceres fails.
AttenuationFitResult FitAttenuation(const std::vector<double>& distances, const std::vector<double>& values,
                                    const AttenuationFitSettings& options = {});

/// Student t quantile: t with P(T <= t) = p for `dof` degrees of freedom (dof >= 1,
/// 0 < p < 1), by bisection on the regularised incomplete beta function.
double StudentTQuantile(double p, double dof);
/// P(T <= t) for `dof` degrees of freedom.
double StudentTCdf(double t, double dof);

/// Silences Ceres' internal log (glog: messages below FATAL, which otherwise reach
/// stderr before its InitGoogleLogging, e.g. the covariance's rank-deficiency error).
/// Every Ceres failure railvib can see is reported through its Summary or return
/// value as an exception instead. Process-wide: the CLI calls it once at start.
void SilenceCeresLogging();

}  // namespace railvib::optimisation
