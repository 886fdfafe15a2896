// Tests of optimisation/attenuation_fit.hpp: recovery of known A, n, alpha from
// synthetic noisy data within the confidence intervals, the power-law covariance
// against closed-form linear regression, robust losses against an outlier, bad
// inputs, and the Student t quantiles.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "railvib/core/error.hpp"
#include "railvib/optimisation/attenuation_fit.hpp"

namespace opt = railvib::optimisation;
using Catch::Matchers::Contains;

namespace {

// Standard normal deviates by Box-Muller from mt19937_64 (whose output sequence is
// fixed by the standard, unlike std::normal_distribution's): the same data on
// every platform.
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    const double u1 = (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 rng_;
};

struct Data {
  std::vector<double> d, y;
};

// y = A (d/d_ref)^-n exp(-alpha (d - d_ref)) exp(sigma z), z ~ N(0, 1).
Data Synthetic(double A, double n, double alpha, double d_ref, double sigma, int num, std::uint64_t seed) {
  Data data;
  Normal z(seed);
  for (int i = 0; i < num; ++i) {
    const double d = 4.0 * std::pow(30.0, static_cast<double>(i) / (num - 1));  // 4 m .. 120 m, log-spaced
    data.d.push_back(d);
    data.y.push_back(A * std::pow(d / d_ref, -n) * std::exp(-alpha * (d - d_ref)) * std::exp(sigma * z()));
  }
  return data;
}

bool Within(const opt::FitParameter& p, double truth) { return p.ci_lower <= truth && truth <= p.ci_upper; }

}  // namespace

TEST_CASE("Student t quantiles match tables", "[optimisation][fit]") {
  // Tabulated two-sided 95% values (four decimals), and the normal limit.
  constexpr double kTable = 5e-5;  // half a unit of the table's last digit
  CHECK(opt::StudentTQuantile(0.975, 1) == Approx(12.7062).epsilon(0).margin(kTable));
  CHECK(opt::StudentTQuantile(0.975, 2) == Approx(4.3027).epsilon(0).margin(kTable));
  CHECK(opt::StudentTQuantile(0.975, 10) == Approx(2.2281).epsilon(0).margin(kTable));
  CHECK(opt::StudentTQuantile(0.975, 30) == Approx(2.0423).epsilon(0).margin(kTable));
  CHECK(opt::StudentTQuantile(0.975, 1e7) == Approx(1.9600).epsilon(0).margin(kTable));
  CHECK(opt::StudentTQuantile(0.025, 10) == Approx(-2.2281).epsilon(0).margin(kTable));
  // dof 1 is the Cauchy distribution: CDF = 1/2 + atan(t)/pi exactly.
  constexpr double kRoundOff = 1e-12;
  CHECK(opt::StudentTCdf(3.0, 1) == Approx(0.5 + std::atan(3.0) / M_PI).epsilon(kRoundOff));
}

TEST_CASE("power fit recovers A and n within their confidence intervals", "[optimisation][fit]") {
  const double A = 2e-3, n = 1.3, d_ref = 10.0;
  const Data data = Synthetic(A, n, 0.0, d_ref, 0.08, 25, 42);
  opt::AttenuationFitSettings o;
  o.reference_distance = d_ref;
  const auto fit = opt::FitAttenuation(data.d, data.y, o);
  CHECK(Within(fit.Parameter("A"), A));
  CHECK(Within(fit.Parameter("n"), n));
  // The intervals are informative, not just wide: sigma/sqrt(Sxx) ~ 0.02 here.
  constexpr double kInformativeWidth = 0.1;
  CHECK(fit.Parameter("n").ci_upper - fit.Parameter("n").ci_lower < kInformativeWidth);
  CHECK(fit.dof == 23);
  CHECK(fit.r_squared > 0.95);
  REQUIRE(fit.residuals.size() == data.d.size());
}

TEST_CASE("Bornitz fit recovers A, n and alpha within their confidence intervals", "[optimisation][fit]") {
  const double A = 1e-3, n = 0.5, alpha = 0.02, d_ref = 10.0;
  const Data data = Synthetic(A, n, alpha, d_ref, 0.03, 30, 7);
  opt::AttenuationFitSettings o;
  o.model = opt::AttenuationModel::kBornitz;
  o.reference_distance = d_ref;
  const auto fit = opt::FitAttenuation(data.d, data.y, o);
  CHECK(Within(fit.Parameter("A"), A));
  CHECK(Within(fit.Parameter("n"), n));
  CHECK(Within(fit.Parameter("alpha"), alpha));
  CHECK(fit.Parameter("alpha").std_error > 0.0);
  CHECK(fit.num_free_parameters == 3);

  SECTION("with n fixed at the truth, alpha is better determined") {
    o.fixed_exponent = n;
    const auto fixed = opt::FitAttenuation(data.d, data.y, o);
    CHECK(fixed.Parameter("n").fixed);
    CHECK(fixed.Parameter("n").value == n);
    CHECK(fixed.num_free_parameters == 2);
    CHECK(Within(fixed.Parameter("alpha"), alpha));
    CHECK(fixed.Parameter("alpha").std_error < fit.Parameter("alpha").std_error);
  }
}

TEST_CASE("power-law standard errors equal closed-form linear regression", "[optimisation][fit]") {
  const double d_ref = 10.0;
  const Data data = Synthetic(5e-4, 0.9, 0.0, d_ref, 0.2, 12, 2015);
  opt::AttenuationFitSettings o;
  o.reference_distance = d_ref;
  const auto fit = opt::FitAttenuation(data.d, data.y, o);

  // ln y = a + b x, x = ln(d/d_ref): OLS slope, intercept and their standard errors.
  const double N = static_cast<double>(data.d.size());
  double xm = 0, ym = 0;
  for (std::size_t i = 0; i < data.d.size(); ++i) {
    xm += std::log(data.d[i] / d_ref) / N;
    ym += std::log(data.y[i]) / N;
  }
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < data.d.size(); ++i) {
    const double x = std::log(data.d[i] / d_ref), y = std::log(data.y[i]);
    sxx += (x - xm) * (x - xm);
    sxy += (x - xm) * (y - ym);
  }
  const double b = sxy / sxx, a = ym - b * xm;
  double ssr = 0;
  for (std::size_t i = 0; i < data.d.size(); ++i) {
    const double r = std::log(data.y[i]) - a - b * std::log(data.d[i] / d_ref);
    ssr += r * r;
  }
  const double s2 = ssr / (N - 2);
  const double se_b = std::sqrt(s2 / sxx), se_a = std::sqrt(s2 * (1.0 / N + xm * xm / sxx));
  const double cov_ab = -s2 * xm / sxx;

  // Ceres stops at function/parameter tolerance 1e-14 on a linear problem, and the
  // covariance is an SVD of a 12x2 Jacobian: agreement to round-off times the
  // condition number (~10), far below 1e-9.
  constexpr double kLinearAlgebra = 1e-9;  // relative
  CHECK(fit.exponent == Approx(-b).epsilon(kLinearAlgebra));
  CHECK(std::log(fit.amplitude) == Approx(a).epsilon(kLinearAlgebra));
  CHECK(fit.Parameter("n").std_error == Approx(se_b).epsilon(kLinearAlgebra));
  CHECK(std::sqrt(fit.covariance(0, 0)) == Approx(se_a).epsilon(kLinearAlgebra));
  // (ln A, n) = (a, -b): cov(ln A, n) = -cov(a, b).
  CHECK(fit.covariance(0, 1) == Approx(-cov_ab).epsilon(kLinearAlgebra));
  CHECK(fit.residual_std == Approx(std::sqrt(s2)).epsilon(kLinearAlgebra));
  const double t = opt::StudentTQuantile(0.975, N - 2);
  CHECK(fit.Parameter("n").ci_upper == Approx(-b + t * se_b).epsilon(kLinearAlgebra));
  CHECK(fit.Parameter("A").ci_lower == Approx(std::exp(a - t * se_a)).epsilon(kLinearAlgebra));
}

TEST_CASE("robust losses downweight an outlier", "[optimisation][fit]") {
  const double n = 1.0, d_ref = 10.0;
  Data data = Synthetic(1e-3, n, 0.0, d_ref, 0.02, 15, 99);
  const std::size_t outlier = 12;  // a far receiver, where it pulls the slope most
  data.y[outlier] *= 5.0;          // ln 5 = 1.6, 80 sigma
  opt::AttenuationFitSettings o;
  o.reference_distance = d_ref;
  const auto plain = opt::FitAttenuation(data.d, data.y, o);
  const double plain_error = std::abs(plain.exponent - n);
  REQUIRE(plain_error > 0.05);  // the outlier does bias the least-squares fit

  for (auto loss : {opt::FitLoss::kHuber, opt::FitLoss::kCauchy}) {
    o.loss = loss;
    const auto robust = opt::FitAttenuation(data.d, data.y, o);
    INFO(opt::FitLossName(loss));
    CHECK(std::abs(robust.exponent - n) < plain_error / 5.0);
    // Huber weight = scale/|r| = 0.25/1.6; Cauchy 1/(1 + (r/scale)^2): both well below 1/2.
    CHECK(robust.weights[outlier] < 0.2);
    for (std::size_t i = 0; i < data.y.size(); ++i)
      if (i != outlier) CHECK(robust.weights[i] > 0.9);
  }
}

TEST_CASE("bad inputs to the attenuation fit give clear errors", "[optimisation][fit]") {
  const std::vector<double> d{5, 10, 20, 40}, y{4e-4, 2e-4, 1e-4, 5e-5};
  SECTION("fewer points than parameters") {
    opt::AttenuationFitSettings o;
    o.model = opt::AttenuationModel::kBornitz;
    CHECK_THROWS_WITH(opt::FitAttenuation({5, 10, 20}, {4e-4, 2e-4, 1e-4}, o),
                      Contains("3 points for 3 free parameters") && Contains("need at least 4"));
    CHECK_THROWS_WITH(opt::FitAttenuation({5, 10}, {4e-4, 2e-4}), Contains("need at least 3"));
  }
  SECTION("non-positive values for a log fit, naming the point") {
    CHECK_THROWS_WITH(opt::FitAttenuation(d, {4e-4, 2e-4, 0.0, 5e-5}),
                      Contains("point 3") && Contains("must be finite and > 0"));
    CHECK_THROWS_WITH(opt::FitAttenuation({5, -10, 20, 40}, y), Contains("point 2: distance"));
  }
  SECTION("a design that cannot determine the parameters") {
    CHECK_THROWS_AS(opt::FitAttenuation({10, 10, 10, 10}, y), railvib::ConfigError);
  }
  SECTION("sizes and options") {
    CHECK_THROWS_WITH(opt::FitAttenuation(d, {1, 2}), Contains("4 distances but 2 values"));
    opt::AttenuationFitSettings o;
    o.fixed_exponent = 1.0;
    CHECK_THROWS_WITH(opt::FitAttenuation(d, y, o), Contains("bornitz model only"));
    CHECK_THROWS_WITH(opt::ParseFitLoss("l1"), Contains("none, huber, cauchy"));
    CHECK_THROWS_WITH(opt::ParseAttenuationModel("exp"), Contains("power, bornitz"));
  }
}
