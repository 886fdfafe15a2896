// The sampling of `railvib assess` (assessment/uncertainty_sampling.hpp): each
// distribution's moments within their sampling error at a fixed seed, truncation bounds
// respected and the truncated normal's closed-form mean, the Latin hypercube's one sample
// per stratum, the inverse normal CDF against known values, the design's independence of
// its size for Monte Carlo, and the validation messages.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "railvib/assessment/uncertainty_sampling.hpp"
#include "railvib/core/error.hpp"

using namespace railvib;
using namespace railvib::assessment;

namespace {

// Moments are checked within this many standard errors: a fixed seed, so the test is
// deterministic; a correct sampler is off by more than 4 SE with probability 6e-5 per
// check, a sampler with a bias of a few percent fails every time at these N.
constexpr double kSigmas = 4.0;
constexpr std::size_t kN = 20000;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> Draw(const Distribution& d, SamplingMethod m, std::size_t n, std::uint64_t seed) {
  const UnitDesign design(m, n, 1, seed);
  std::vector<double> x;
  for (std::size_t i = 0; i < n; ++i) x.push_back(Quantile(d, design.At(i, 0)));
  return x;
}

struct SampleMoments {
  double mean, var, se_mean, se_var;
};
SampleMoments MomentsOf(const std::vector<double>& x) {
  const double n = static_cast<double>(x.size());
  double m = 0.0;
  for (double v : x) m += v;
  m /= n;
  double m2 = 0.0, m4 = 0.0;
  for (double v : x) {
    m2 += (v - m) * (v - m);
    m4 += std::pow(v - m, 4);
  }
  const double var = m2 / (n - 1.0);
  m4 /= n;
  // SE of the sample variance from the sample fourth central moment.
  return {m, var, std::sqrt(var / n), std::sqrt(std::max(0.0, m4 - var * var) / n)};
}

void CheckMoments(const Distribution& d, double mean, double var, SamplingMethod method) {
  const SampleMoments m = MomentsOf(Draw(d, method, kN, 12345));
  INFO("mean " << m.mean << " (expected " << mean << ", SE " << m.se_mean << "), var " << m.var << " (expected "
               << var << ", SE " << m.se_var << ")");
  CHECK(std::abs(m.mean - mean) <= kSigmas * m.se_mean);
  CHECK(std::abs(m.var - var) <= kSigmas * m.se_var);
}

Distribution Normal(double mean, double sd) {
  Distribution d;
  d.kind = DistributionKind::kNormal;
  d.mean = mean;
  d.sd = sd;
  return d;
}

}  // namespace

TEST_CASE("Each distribution's mean and variance within their sampling error (Monte Carlo, fixed seed)",
          "[assessment][uncertainty]") {
  CheckMoments(Normal(129e6, 19e6), 129e6, 19e6 * 19e6, SamplingMethod::kMonteCarlo);
  Distribution ln;
  ln.kind = DistributionKind::kLognormal;
  ln.mean = 2020.0;
  ln.sd = 300.0;  // the arithmetic mean and sd are the parameters
  CheckMoments(ln, 2020.0, 300.0 * 300.0, SamplingMethod::kMonteCarlo);
  Distribution u;
  u.kind = DistributionKind::kUniform;
  u.low = 0.5;
  u.high = 1.5;
  CheckMoments(u, 1.0, 1.0 / 12.0, SamplingMethod::kMonteCarlo);
  Distribution k;
  k.kind = DistributionKind::kDiscrete;
  k.values = {1.0, 2.0, 5.0};
  k.weights = {1.0, 1.0, 2.0};  // P = 1/4, 1/4, 1/2
  const double km = 0.25 * 1 + 0.25 * 2 + 0.5 * 5, kv = 0.25 * 1 + 0.25 * 4 + 0.5 * 25 - km * km;
  CheckMoments(k, km, kv, SamplingMethod::kMonteCarlo);
  Distribution ui;
  ui.kind = DistributionKind::kUniformInteger;
  ui.low = 1;
  ui.high = 6;  // a die: mean 3.5, variance 35/12
  CheckMoments(ui, 3.5, 35.0 / 12.0, SamplingMethod::kMonteCarlo);
  // The Latin hypercube's estimates are at least as good.
  CheckMoments(Normal(0.0, 1.0), 0.0, 1.0, SamplingMethod::kLatinHypercube);
  CheckMoments(ln, 2020.0, 300.0 * 300.0, SamplingMethod::kLatinHypercube);
}

TEST_CASE("Truncation: every draw inside the bounds, and the truncated normal's closed-form mean",
          "[assessment][uncertainty]") {
  Distribution d = Normal(10.0, 2.0);
  d.lower_bound = 9.0;   // alpha = -0.5
  d.upper_bound = 14.0;  // beta = 2
  Validate(d, "test");
  const auto x = Draw(d, SamplingMethod::kMonteCarlo, kN, 7);
  CHECK(*std::min_element(x.begin(), x.end()) >= 9.0);
  CHECK(*std::max_element(x.begin(), x.end()) <= 14.0);
  // E[X | a <= X <= b] = mu + sigma (phi(alpha) - phi(beta)) / (Phi(beta) - Phi(alpha)).
  auto phi = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI); };
  const double z = StandardNormalCdf(2.0) - StandardNormalCdf(-0.5);
  const double mean = 10.0 + 2.0 * (phi(-0.5) - phi(2.0)) / z;
  const SampleMoments m = MomentsOf(x);
  CHECK(std::abs(m.mean - mean) <= kSigmas * m.se_mean);
  // The lognormal, uniform and discrete ones too.
  Distribution ln;
  ln.kind = DistributionKind::kLognormal;
  ln.mean = 1.0;
  ln.sd = 0.5;
  ln.lower_bound = 0.8;
  ln.upper_bound = 1.2;
  for (double v : Draw(ln, SamplingMethod::kLatinHypercube, 1000, 3)) {
    CHECK(v >= 0.8);
    CHECK(v <= 1.2);
  }
  Distribution k;
  k.kind = DistributionKind::kDiscrete;
  k.values = {1.0, 2.0, 3.0, 4.0};
  k.lower_bound = 1.5;
  k.upper_bound = 3.5;
  std::set<double> seen;
  for (double v : Draw(k, SamplingMethod::kMonteCarlo, 1000, 3)) seen.insert(v);
  CHECK(seen == std::set<double>{2.0, 3.0});
}

TEST_CASE("Latin hypercube: exactly one sample per stratum per input, and the permutations differ between inputs",
          "[assessment][uncertainty]") {
  for (std::size_t n : {1u, 2u, 97u, 1000u}) {
    const UnitDesign design(SamplingMethod::kLatinHypercube, n, 3, 2026);
    for (std::size_t j = 0; j < 3; ++j) {
      std::vector<int> count(n, 0);
      for (std::size_t i = 0; i < n; ++i) {
        const double u = design.At(i, j);
        REQUIRE(u > 0.0);
        REQUIRE(u < 1.0);
        const auto stratum = static_cast<std::size_t>(std::floor(u * static_cast<double>(n)));
        CHECK(stratum == design.Stratum(i, j));
        ++count[std::min(stratum, n - 1)];
      }
      CHECK(std::all_of(count.begin(), count.end(), [](int c) { return c == 1; }));
    }
    if (n >= 97) {
      int same = 0;
      for (std::size_t i = 0; i < n; ++i) same += design.Stratum(i, 0) == design.Stratum(i, 1) ? 1 : 0;
      CHECK(same < static_cast<int>(n / 10));  // independent permutations: about 1 coincidence expected
    }
  }
}

TEST_CASE("Designs are pure functions of (seed, sample, input): reproducible, and Monte Carlo rows do not depend on N",
          "[assessment][uncertainty]") {
  const UnitDesign a(SamplingMethod::kMonteCarlo, 10, 4, 99), b(SamplingMethod::kMonteCarlo, 50, 4, 99),
      c(SamplingMethod::kMonteCarlo, 10, 4, 100);
  int differ = 0;
  for (std::size_t i = 0; i < 10; ++i)
    for (std::size_t j = 0; j < 4; ++j) {
      CHECK(a.At(i, j) == b.At(i, j));  // bit for bit
      differ += a.At(i, j) != c.At(i, j) ? 1 : 0;
    }
  CHECK(differ == 40);
  const UnitDesign l1(SamplingMethod::kLatinHypercube, 64, 2, 5), l2(SamplingMethod::kLatinHypercube, 64, 2, 5);
  for (std::size_t i = 0; i < 64; ++i) CHECK(l1.At(i, 1) == l2.At(i, 1));
  CHECK(CounterUniform(1, 2, 3, 0) == CounterUniform(1, 2, 3, 0));
  CHECK(CounterUniform(1, 2, 3, 0) != CounterUniform(1, 3, 2, 0));
}

TEST_CASE("The inverse normal CDF against tabulated values, and Phi(Phi^-1(p)) = p", "[assessment][uncertainty]") {
  // Known quantiles (Python statistics.NormalDist.inv_cdf, Wichura AS241: ~1e-16).
  constexpr double kTabulated = 2e-15;
  CHECK(StandardNormalQuantile(0.975) == Approx(1.9599639845400536).epsilon(kTabulated));
  CHECK(StandardNormalQuantile(0.95) == Approx(1.6448536269514715).epsilon(kTabulated));
  CHECK(StandardNormalQuantile(0.5) == Approx(0.0).margin(1e-16));
  CHECK(StandardNormalQuantile(1e-10) == Approx(-6.361340902404056).epsilon(1e-13));
  // Round trip in p where the CDF resolves it (p <= 0.5: no cancellation in 1 - p).
  constexpr double kRoundTrip = 1e-13;
  for (double p : {1e-300, 1e-12, 1e-4, 0.02, 0.02425, 0.1, 0.3, 0.5})
    CHECK(StandardNormalCdf(StandardNormalQuantile(p)) == Approx(p).epsilon(kRoundTrip));
}

TEST_CASE("Bad distributions are refused naming the input, the field, the value and the range",
          "[assessment][uncertainty]") {
  auto message = [](const Distribution& d) {
    try {
      Validate(d, "study.toml: input[1] (key)");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  using Catch::Matchers::Contains;
  CHECK_THAT(message(Normal(1.0, -1.0)), Contains("study.toml: input[1] (key)") && Contains("'sd' = -1") &&
                                             Contains("[0, inf)"));
  Distribution ln;
  ln.kind = DistributionKind::kLognormal;
  ln.mean = -3.0;
  ln.sd = 1.0;
  CHECK_THAT(message(ln), Contains("'mean' = -3") && Contains("(0, inf)"));
  ln.mean = 3.0;
  ln.upper_bound = -1.0;
  ln.lower_bound = -2.0;
  CHECK_THAT(message(ln), Contains("bounds[1]") && Contains("positive"));
  Distribution out = Normal(0.0, 1.0);
  out.lower_bound = 40.0;
  out.upper_bound = 50.0;
  CHECK_THAT(message(out), Contains("exclude its support"));
  Distribution order = Normal(0.0, 1.0);
  order.lower_bound = 2.0;
  order.upper_bound = 1.0;
  CHECK_THAT(message(order), Contains("bounds[1]"));
  Distribution u;
  u.kind = DistributionKind::kUniform;
  u.low = 2.0;
  u.high = 1.0;
  CHECK_THAT(message(u), Contains("'high' = 1") && Contains("[2, inf)"));
  Distribution k;
  k.kind = DistributionKind::kDiscrete;
  CHECK_THAT(message(k), Contains("'values' is empty"));
  k.values = {1.0, 2.0};
  k.weights = {1.0, -1.0};
  CHECK_THAT(message(k), Contains("'weights[1]' = -1"));
  CHECK_THROWS_AS(UnitDesign(SamplingMethod::kMonteCarlo, 0, 1, 1), ConfigError);
  CHECK(message(Normal(1.0, 0.0)) == "no error");  // a point mass is allowed
  Distribution inf_bounds = Normal(0.0, 1.0);
  inf_bounds.lower_bound = -kInf;
  CHECK(message(inf_bounds) == "no error");
}

TEST_CASE("Moments of the truncated distributions against closed forms and against quadrature of the quantile",
          "[assessment][uncertainty]") {
  // Closed forms evaluated in double with erfc: a few ulps each.
  constexpr double kClosedForm = 1e-12;
  Distribution n;
  n.kind = DistributionKind::kNormal;
  n.mean = 3.0;
  n.sd = 0.5;
  auto m = railvib::assessment::Moments(n);
  CHECK(m.mean == Approx(3.0).epsilon(kClosedForm));
  CHECK(m.std_dev == Approx(0.5).epsilon(kClosedForm));
  // Symmetric truncation at +-1 sd: mean unchanged, var = sd² (1 - 2 φ(1) / (2 Φ(1) - 1)).
  n.lower_bound = 2.5;
  n.upper_bound = 3.5;
  m = railvib::assessment::Moments(n);
  const double phi1 = std::exp(-0.5) / std::sqrt(2.0 * M_PI), z = std::erf(1.0 / std::sqrt(2.0));
  CHECK(m.mean == Approx(3.0).epsilon(kClosedForm));
  CHECK(m.std_dev == Approx(0.5 * std::sqrt(1.0 - 2.0 * phi1 / z)).epsilon(kClosedForm));
  Distribution ln;
  ln.kind = DistributionKind::kLognormal;
  ln.mean = 2.0e6;
  ln.sd = 0.3e6;
  m = railvib::assessment::Moments(ln);  // the given mean and sd are the value's
  CHECK(m.mean == Approx(2.0e6).epsilon(kClosedForm));
  CHECK(m.std_dev == Approx(0.3e6).epsilon(kClosedForm));
  Distribution u;
  u.kind = DistributionKind::kUniform;
  u.low = 1.0;
  u.high = 5.0;
  u.upper_bound = 3.0;  // U[1, 3]
  m = railvib::assessment::Moments(u);
  CHECK(m.mean == Approx(2.0).epsilon(kClosedForm));
  CHECK(m.std_dev == Approx(2.0 / std::sqrt(12.0)).epsilon(kClosedForm));
  Distribution ui;
  ui.kind = DistributionKind::kUniformInteger;
  ui.low = 1;
  ui.high = 6;  // a die: mean 3.5, var 35/12
  m = railvib::assessment::Moments(ui);
  CHECK(m.mean == 3.5);
  CHECK(m.std_dev == Approx(std::sqrt(35.0 / 12.0)).epsilon(kClosedForm));
  Distribution d;
  d.kind = DistributionKind::kDiscrete;
  d.values = {1.0, 2.0, 10.0};
  d.weights = {1.0, 3.0, 1.0};
  d.upper_bound = 5.0;  // keeps 1 (w 1) and 2 (w 3): mean 1.75, var 3/16
  m = railvib::assessment::Moments(d);
  CHECK(m.mean == Approx(1.75).epsilon(kClosedForm));
  CHECK(m.std_dev == Approx(std::sqrt(3.0) / 4.0).epsilon(kClosedForm));
  // A truncated lognormal (no simple closed form to compare with): against the midpoint
  // rule on the quantile, E[x^k] = ∫_0^1 Q(u)^k du with M points. Q is smooth on the
  // bounded support, so the midpoint rule's error is ~ (1/M)² times Q'' (1e-8 relative
  // at M = 20000); kQuadrature allows 1e-7.
  ln.lower_bound = 1.7e6;
  ln.upper_bound = 2.9e6;
  constexpr int kM = 20000;
  constexpr double kQuadrature = 1e-7;
  double s1 = 0.0, s2 = 0.0;
  for (int i = 0; i < kM; ++i) {
    const double x = Quantile(ln, (i + 0.5) / kM);
    s1 += x / kM;
    s2 += x * x / kM;
  }
  m = railvib::assessment::Moments(ln);
  CHECK(m.mean == Approx(s1).epsilon(kQuadrature));
  // The sd from the quadrature is a difference of moments, sqrt(E[x²] - E[x]²), whose
  // relative error is kQuadrature times E[x²] / Var(x) ~ 1 / CoV² = 1e2 here.
  constexpr double kQuadratureSd = 1e2 * kQuadrature;
  CHECK(m.std_dev == Approx(std::sqrt(s2 - s1 * s1)).epsilon(kQuadratureSd));
  CHECK(m.mean > 1.7e6);
  CHECK(m.std_dev < 0.3e6);  // the truncation narrows it
}
