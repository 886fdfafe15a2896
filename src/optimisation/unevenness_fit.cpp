#include "railvib/optimisation/unevenness_fit.hpp"

#include <array>
#include <cmath>

#include <ceres/ceres.h>

#include "railvib/core/error.hpp"
#include "railvib/unevenness/rail_psd.hpp"

namespace railvib::optimisation {

double Digamma(double x) {
  double r = 0.0;
  for (; x < 10.0; x += 1.0) r -= 1.0 / x;
  const double f = 1.0 / (x * x);
  return r + std::log(x) - 0.5 / x - f * (1.0 / 12 - f * (1.0 / 120 - f * (1.0 / 252 - f * (1.0 / 240 - f / 132))));
}

double Trigamma(double x) {
  double r = 0.0;
  for (; x < 10.0; x += 1.0) r += 1.0 / (x * x);
  const double f = 1.0 / (x * x);
  return r + 1.0 / x + 0.5 * f +
         (1.0 / x) * f * (1.0 / 6 - f * (1.0 / 30 - f * (1.0 / 42 - f * (1.0 / 30 - f * 5.0 / 66))));
}

namespace {

constexpr std::array<double, 4> kGaussNodes = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                               0.9602898564975363};
constexpr std::array<double, 4> kGaussWeights = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                                 0.1012285362903763};

enum class Law { kGargDukkipati, kFra };

// The law at φ from θ = (ln p0, ln p1, ln p2) (file comment).
template <typename T>
T LawPsd(Law law, const T* theta, double phi) {
  using std::exp;
  const T p = T(phi);
  if (law == Law::kGargDukkipati) return unevenness::GargDukkipatiPsd(p, exp(theta[0]), exp(theta[1]), exp(theta[2]));
  return unevenness::FraPsd(p, exp(theta[0]), exp(theta[1]), exp(theta[2]));
}

// ∫ H dφ / (hi - lo) by 8-point Gauss-Legendre in ln φ.
template <typename T>
T BandMean(Law law, const T* theta, double lo, double hi) {
  const double s_lo = std::log(lo), s_hi = std::log(hi), h = s_hi - s_lo, mid = 0.5 * (s_lo + s_hi);
  T sum(0.0);
  for (std::size_t g = 0; g < kGaussNodes.size(); ++g)
    for (double sign : {-1.0, 1.0}) {
      const double phi = std::exp(mid + sign * kGaussNodes[g] * h / 2);
      sum += kGaussWeights[g] * LawPsd(law, theta, phi) * phi;
    }
  return sum * (h / 2) / (hi - lo);
}

struct BandResidual {
  Law law;
  double lo, hi, log_target, inv_sigma;
  template <typename T>
  bool operator()(const T* theta, T* r) const {
    using std::log;
    r[0] = (T(log_target) - log(BandMean(law, theta, lo, hi))) * inv_sigma;
    return true;
  }
};

struct PriorResidual {
  int index;
  double log_start;
  template <typename T>
  bool operator()(const T* theta, T* r) const {
    r[0] = (theta[index] - T(log_start)) / std::log(kPriorFactor);
    return true;
  }
};

// One band of the fit: its wavenumbers [rad/m], the bias-corrected log of its measured mean
// PSD and the inverse of the log's standard deviation.
struct Datum {
  double lo, hi, log_target, inv_sigma;
};

// The third-octave wavelength bands that hold PSD data: the fit's data, and the result's
// bands with the measured and the start law's mean PSD.
std::vector<Datum> BandData(const unevenness::ProfilePsdEstimate& psd, Law law, const std::array<double, 3>& theta0,
                            double min_wavelength, double max_wavelength, UnevennessFitResult& res) {
  std::vector<Datum> data;
  for (const auto& b : unevenness::ThirdOctaveWavelengthBands(min_wavelength, max_wavelength)) {
    const double lo = b.min_wavenumber(), hi = b.max_wavenumber();
    const double variance = unevenness::BandVariance(psd, lo, hi);
    const double nu = unevenness::BandDegreesOfFreedom(psd, lo, hi);
    if (!(variance > 0.0) || !(nu > 0.0)) continue;
    UnevennessFitBand fb;
    fb.band = b;
    fb.measured_mean_psd = variance / (hi - lo);
    fb.degrees_of_freedom = nu;
    fb.start_mean_psd = BandMean(law, theta0.data(), lo, hi);
    res.bands.push_back(fb);
    const double bias = Digamma(0.5 * nu) - std::log(0.5 * nu);
    data.push_back({lo, hi, std::log(fb.measured_mean_psd) - bias, 1.0 / std::sqrt(Trigamma(0.5 * nu))});
  }
  return data;
}

// The weighted log-space least squares of the law over the bands, with the priors on the
// cut-offs (FRA: k held), from theta; theta ends at the solution. Returns Ceres' brief report.
std::string SolveLaw(Law law, const std::vector<Datum>& data, const std::array<double, 3>& theta0,
                     std::array<double, 3>& theta) {
  ceres::Problem problem;
  for (const auto& d : data)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<BandResidual, 1, 3>(
                                 new BandResidual{law, d.lo, d.hi, d.log_target, d.inv_sigma}),
                             nullptr, theta.data());
  if (law == Law::kGargDukkipati) {
    for (int i : {1, 2})
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PriorResidual, 1, 3>(new PriorResidual{i, theta0[static_cast<std::size_t>(i)]}),
          nullptr, theta.data());
  } else {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PriorResidual, 1, 3>(new PriorResidual{1, theta0[1]}), nullptr, theta.data());
    problem.SetManifold(theta.data(), new ceres::SubsetManifold(3, {2}));  // k held
  }
  ceres::Solver::Options so;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  for (double t : theta)
    if (!std::isfinite(t) || !summary.IsSolutionUsable())
      throw NumericalError("unevenness fit: Ceres failed: " + summary.BriefReport());
  return summary.BriefReport();
}

// The fitted law's parameters into res.params (the start's, with the fitted ones replaced).
void SetFittedParams(Law law, const std::array<double, 3>& theta, UnevennessFitResult& res) {
  if (law == Law::kFra) {
    res.params.fra_roughness = std::exp(theta[0]);
    res.params.fra_cutoff = std::exp(theta[1]);
    res.fitted_keys = {"fra_roughness_m2_rad_per_m", "fra_cutoff_rad_per_m"};
  } else {
    res.params.roughness_constant = std::exp(theta[0]);
    res.params.cutoff_1 = std::exp(theta[1]);
    res.params.cutoff_2 = std::exp(theta[2]);
    res.fitted_keys = {"roughness_constant_m", "cutoff_1_rad_per_m", "cutoff_2_rad_per_m"};
  }
}

}  // namespace

UnevennessFitResult FitUnevennessPsd(const unevenness::ProfilePsdEstimate& psd,
                                     const unevenness::UnevennessParams& start_in, double min_wavelength,
                                     double max_wavelength) {
  unevenness::UnevennessParams start = start_in;
  if (start.psd_model == "none") {
    const unevenness::UnevennessParams paper;  // the paper's medium class, with the start's band
    start.psd_model = paper.psd_model;
    start.roughness_constant = paper.roughness_constant;
    start.cutoff_1 = paper.cutoff_1;
    start.cutoff_2 = paper.cutoff_2;
  }
  const Law law = start.psd_model == "fra" ? Law::kFra : Law::kGargDukkipati;
  std::array<double, 3> theta = law == Law::kFra
                                    ? std::array<double, 3>{std::log(start.fra_roughness), std::log(start.fra_cutoff),
                                                            std::log(start.fra_scale)}
                                    : std::array<double, 3>{std::log(start.roughness_constant),
                                                            std::log(start.cutoff_1), std::log(start.cutoff_2)};
  const std::array<double, 3> theta0 = theta;

  UnevennessFitResult res;
  const std::vector<Datum> data = BandData(psd, law, theta0, min_wavelength, max_wavelength, res);
  const std::size_t num_free = law == Law::kFra ? 2 : 3;
  if (data.size() < num_free + 1)
    throw ConfigError("unevenness fit: " + std::to_string(data.size()) + " wavelength bands hold PSD data, but the " +
                      start.psd_model + " law has " + std::to_string(num_free) +
                      " parameters: need at least one more band (a longer or finer profile)");

  // Start: the law's level matched to the data (the mean log ratio).
  double shift = 0.0;
  for (const auto& d : data) shift += d.log_target - std::log(BandMean(law, theta.data(), d.lo, d.hi));
  theta[0] += shift / static_cast<double>(data.size());

  res.solver_report = SolveLaw(law, data, theta0, theta);

  res.params = start;
  SetFittedParams(law, theta, res);
  double sum_r2 = 0.0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    res.bands[i].fitted_mean_psd = BandMean(law, theta.data(), data[i].lo, data[i].hi);
    const double r = (data[i].log_target - std::log(res.bands[i].fitted_mean_psd)) * data[i].inv_sigma;
    sum_r2 += r * r;
  }
  res.rms_weighted_residual = std::sqrt(sum_r2 / static_cast<double>(data.size()));
  return res;
}

}  // namespace railvib::optimisation
