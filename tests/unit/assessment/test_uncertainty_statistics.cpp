// The statistics of `railvib assess` (assessment/uncertainty_statistics.hpp) against
// closed forms: percentiles (Hyndman-Fan 7), mean, sd and mean + 1.8 sd; the exceedance
// probability and its binomial standard error on a known case, and the error's coverage;
// the standardised regression coefficients of an exactly linear model.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "railvib/assessment/uncertainty_statistics.hpp"
#include "railvib/core/error.hpp"

using namespace railvib;
using namespace railvib::assessment;

namespace {
// Closed forms evaluated in double: round-off of a few operations.
constexpr double kRoundOff = 1e-14;
}  // namespace

TEST_CASE("Percentiles, mean, sd and mean + 1.8 sd against closed forms", "[assessment][uncertainty]") {
  const std::vector<double> x{5.0, 1.0, 4.0, 2.0, 3.0};
  const SampleSummary s = Summarise(x);
  // h = (n - 1) q: q = 0.05 -> h = 0.2 -> 1 + 0.2 (2 - 1) = 1.2; q = 0.95 -> h = 3.8 -> 4.8.
  CHECK(s.p05 == Approx(1.2).epsilon(kRoundOff));
  CHECK(s.p50 == Approx(3.0).epsilon(kRoundOff));
  CHECK(s.p95 == Approx(4.8).epsilon(kRoundOff));
  CHECK(s.min == 1.0);
  CHECK(s.max == 5.0);
  const SampleSummary t = Summarise({2, 4, 4, 4, 5, 5, 7, 9});
  CHECK(t.mean == Approx(5.0).epsilon(kRoundOff));
  CHECK(t.std_dev == Approx(std::sqrt(32.0 / 7.0)).epsilon(kRoundOff));
  CHECK(t.statistical_maximum == Approx(5.0 + 1.8 * std::sqrt(32.0 / 7.0)).epsilon(kRoundOff));
  const SampleSummary one = Summarise({3.0});
  CHECK(one.std_dev == 0.0);
  CHECK(one.p05 == 3.0);
  CHECK(one.p95 == 3.0);
  CHECK_THROWS_AS(Summarise({}), ConfigError);
  CHECK_THROWS_AS(Summarise({1.0, std::nan("")}), NumericalError);
}

TEST_CASE("Exceedance probability and its binomial standard error on a known case, and the error's coverage",
          "[assessment][uncertainty]") {
  // P(U > 0.9) = 0.1 for U uniform on (0, 1).
  constexpr double kP = 0.1;
  const std::size_t n = 4000;
  const UnitDesign d(SamplingMethod::kMonteCarlo, n, 1, 31);
  std::vector<char> ex;
  for (std::size_t i = 0; i < n; ++i) ex.push_back(d.At(i, 0) > 0.9 ? 1 : 0);
  const ExceedanceEstimate e = EstimateExceedance(ex, SamplingMethod::kMonteCarlo);
  CHECK(e.n == n);
  CHECK(e.std_error == Approx(std::sqrt(e.probability * (1 - e.probability) / n)).epsilon(kRoundOff));
  // Within 4 standard errors (fixed seed; a false failure would have probability 6e-5).
  CHECK(std::abs(e.probability - kP) <= 4.0 * e.std_error);
  // Coverage: over 400 independent studies of 200 samples, |p - 0.1| <= 1.96 SE in about
  // 95 % of them (the normal approximation at n p = 20; within 4 binomial SEs of the
  // fraction: 4 sqrt(0.95 0.05 / 400) = 0.044).
  int covered = 0;
  constexpr int kStudies = 400;
  for (int s = 0; s < kStudies; ++s) {
    const UnitDesign ds(SamplingMethod::kMonteCarlo, 200, 1, 1000 + static_cast<std::uint64_t>(s));
    std::vector<char> f;
    for (std::size_t i = 0; i < 200; ++i) f.push_back(ds.At(i, 0) > 0.9 ? 1 : 0);
    const auto es = EstimateExceedance(f, SamplingMethod::kMonteCarlo);
    covered += std::abs(es.probability - kP) <= 1.96 * es.std_error ? 1 : 0;
  }
  const double coverage = static_cast<double>(covered) / kStudies;
  INFO("coverage " << coverage);
  CHECK(std::abs(coverage - 0.95) <= 0.044);
  // The Latin hypercube's bound: sqrt(n / (n - 1)) times the binomial value.
  const ExceedanceEstimate l = EstimateExceedance({1, 0, 0, 1}, SamplingMethod::kLatinHypercube);
  CHECK(l.probability == 0.5);
  CHECK(l.std_error == Approx(std::sqrt(0.25 / 4.0 * 4.0 / 3.0)).epsilon(kRoundOff));
  CHECK_THROWS_AS(EstimateExceedance({}, SamplingMethod::kMonteCarlo), ConfigError);
}

TEST_CASE("Standardised regression coefficients of an exactly linear model: b_j sd(x_j) / sd(y), R^2 = 1",
          "[assessment][uncertainty]") {
  const std::size_t n = 50;
  const UnitDesign d(SamplingMethod::kLatinHypercube, n, 3, 8);
  std::vector<std::vector<double>> x(3);
  std::vector<double> y;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < 3; ++j) x[j].push_back(StandardNormalQuantile(d.At(i, j)));
    y.push_back(2.0 * x[0].back() - 0.5 * x[1].back() + 0.0 * x[2].back() + 7.0);
  }
  auto sd = [](const std::vector<double>& v) {
    double m = 0.0;
    for (double a : v) m += a;
    m /= static_cast<double>(v.size());
    double s = 0.0;
    for (double a : v) s += (a - m) * (a - m);
    return std::sqrt(s / static_cast<double>(v.size() - 1));
  };
  const auto r = StandardisedRegression(x, y);
  REQUIRE(r.valid);
  // An exact fit: only the least-squares solve's round-off.
  constexpr double kSolve = 1e-10;
  CHECK(r.r_squared == Approx(1.0).epsilon(kSolve));
  CHECK(r.coefficients[0] == Approx(2.0 * sd(x[0]) / sd(y)).epsilon(kSolve));
  CHECK(r.coefficients[1] == Approx(-0.5 * sd(x[1]) / sd(y)).epsilon(kSolve));
  CHECK(r.coefficients[2] == Approx(0.0).margin(kSolve));
  CHECK(r.shares[0] > r.shares[1]);
  // Too few samples for three inputs; a constant metric.
  const auto few = StandardisedRegression({{1, 2, 3, 4}, {4, 1, 3, 2}, {2, 2, 1, 1}}, {1, 2, 3, 5});
  CHECK(!few.valid);
  CHECK(few.note.find("too few samples") != std::string::npos);
  const auto flat = StandardisedRegression({{1, 2, 3, 4, 5}}, {2, 2, 2, 2, 2});
  CHECK(!flat.valid);
}

TEST_CASE("First-order shares: a power law's elasticities are its exponents, and its shares (e c)² / Σ (e c)²",
          "[assessment][uncertainty]") {
  // y = A x1^a x2^b x3^c: ln y is linear in ln x, so the central difference in ln x is
  // exact up to round-off (of ln y ~ 10, ~1e-15, over 2h = 0.02: ~1e-13).
  constexpr double kDifferenceRoundOff = 1e-12;
  constexpr double a = 0.8, b = -0.3, c = 2.0;
  auto y = [&](double x1, double x2, double x3) { return 7.0 * std::pow(x1, a) * std::pow(x2, b) * std::pow(x3, c); };
  const double x1 = 2e6, x2 = 1800.0, x3 = 1.0, h = 0.01;
  const double e1 = CentralElasticity(y(x1 * std::exp(h), x2, x3), y(x1 * std::exp(-h), x2, x3), h);
  const double e2 = CentralElasticity(y(x1, x2 * std::exp(h), x3), y(x1, x2 * std::exp(-h), x3), h);
  const double e3 = CentralElasticity(y(x1, x2, x3 * std::exp(h)), y(x1, x2, x3 * std::exp(-h)), h);
  CHECK(e1 == Approx(a).margin(kDifferenceRoundOff));
  CHECK(e2 == Approx(b).margin(kDifferenceRoundOff));
  CHECK(e3 == Approx(c).margin(kDifferenceRoundOff));
  CHECK(std::isnan(CentralElasticity(0.0, 1.0, h)));  // ln 0: no elasticity
  CHECK(std::isnan(CentralElasticity(1.0, -1.0, h)));
  // CoVs 10 %, 20 %, 1 %: terms (0.08)², (0.06)², (0.02)² = 0.0064, 0.0036, 0.0004, total 0.0104.
  const auto f = FirstOrderShares({a, b, c, std::nan("")}, {0.1, 0.2, 0.01, 0.5});
  REQUIRE(f.valid);
  CHECK(f.relative_std == Approx(std::sqrt(0.0104)).epsilon(kRoundOff));
  CHECK(f.shares[0] == Approx(0.0064 / 0.0104).epsilon(kRoundOff));
  CHECK(f.shares[1] == Approx(0.0036 / 0.0104).epsilon(kRoundOff));
  CHECK(f.shares[2] == Approx(0.0004 / 0.0104).epsilon(kRoundOff));
  CHECK(f.shares[3] == 0.0);  // the input without an elasticity (a seed) has no share
  CHECK(f.terms[3] == 0.0);
  const auto none = FirstOrderShares({std::nan("")}, {0.1});
  CHECK_FALSE(none.valid);
  CHECK(none.note.find("no input has an elasticity") != std::string::npos);
  CHECK_FALSE(FirstOrderShares({0.0, 0.0}, {0.1, 0.1}).valid);
  CHECK_THROWS_AS(FirstOrderShares({1.0}, {}), InternalError);
}
