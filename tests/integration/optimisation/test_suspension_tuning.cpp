// Tests of optimisation/suspension_tuning.hpp and vehicle_tuning.hpp: the bounded
// log-parameter optimiser on problems with known optima (same code path as
// `railvib tune`), bounds and penalties, the smooth PPV surrogate, the ride
// constraints of a real bogie, and tuned presets that load and validate.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/optimisation/suspension_tuning.hpp"
#include "railvib/optimisation/vehicle_tuning.hpp"
#include "railvib/screening/track_receptance.hpp"

namespace opt = railvib::optimisation;
using Catch::Matchers::Contains;

namespace {
// r_j = c_j ln(p_j / p*_j): a quadratic in log-parameters with its minimum at p*.
opt::ResidualFunction LogQuadratic(std::vector<double> target, std::vector<double> scale) {
  return [target, scale](const std::vector<double>& p, std::vector<double>& r) {
    for (std::size_t j = 0; j < p.size(); ++j) r[j] = scale[j] * std::log(p[j] / target[j]);
    // A coupling term, so the problem is not separable: (ln p_0 - ln p_1 - c).
    r[p.size()] = std::log(p[0] / target[0]) - std::log(p[1] / target[1]);
    return true;
  };
}
// The defaults (function 1e-4, parameter 1e-3) suit the expensive, flat physical
// objective; these synthetic problems check the optimiser's answer tightly.
opt::LogLeastSquaresSettings Tight() {
  opt::LogLeastSquaresSettings o;
  o.function_tolerance = 1e-14;
  o.parameter_tolerance = 1e-12;
  o.gradient_tolerance = 1e-14;
  o.max_iterations = 100;
  return o;
}
}  // namespace

TEST_CASE("optimiser converges to the optimum of a log-quadratic", "[optimisation][tune]") {
  const std::vector<double> target{2.0e6, 7.5e3, 0.6e6, 4.0e4};  // k1, d1, k2, d2-like magnitudes
  const auto f = LogQuadratic(target, {1.0, 3.0, 0.5, 2.0});
  std::vector<opt::BoundedParameter> params{
      {"k1", 1.0e6, 0.25e6, 8e6}, {"d1", 2e4, 1e3, 1e5}, {"k2", 0.3e6, 0.1e6, 3e6}, {"d2", 1e4, 1e3, 1e5}};
  const auto res = opt::MinimiseLogLeastSquares(f, 5, params, Tight());
  // Residuals are linear in x = ln p, so the central difference is exact and LM
  // finds the minimum to round-off with tight tolerances.
  constexpr double kOptimiserTolerance = 1e-8;  // relative, in p
  for (std::size_t j = 0; j < target.size(); ++j) CHECK(res.optimum[j] == Approx(target[j]).epsilon(kOptimiserTolerance));
  CHECK(res.final_cost < 1e-8);
  CHECK(res.initial_cost > 1.0);
  CHECK(res.converged);
  CHECK(res.num_evaluations > 2 * 4);  // at least one central-difference Jacobian
  CHECK_THAT(res.brief_report, Contains("Ceres Solver Report"));

  SECTION("default tolerances stop within their parameter tolerance") {
    const auto loose = opt::MinimiseLogLeastSquares(f, 5, params);
    constexpr double kDefaultPrecision = 1e-2;  // parameter_tolerance 1e-3 in ln p, and a few steps
    for (std::size_t j = 0; j < target.size(); ++j)
      CHECK(loose.optimum[j] == Approx(target[j]).epsilon(kDefaultPrecision));
    CHECK(loose.num_evaluations <= res.num_evaluations);
  }
}

TEST_CASE("optimiser stops when cancel returns true", "[optimisation][tune]") {
  const auto f = LogQuadratic({2.0e6, 7.5e3}, {1.0, 1.0});
  std::vector<opt::BoundedParameter> params{{"k1", 1.0e6, 0.5e6, 8e6}, {"d1", 2e4, 1e3, 1e5}};
  opt::LogLeastSquaresSettings o = Tight();
  int polls = 0;
  o.cancel = [&polls] { return ++polls >= 2; };  // cancel at the second iteration
  CHECK_THROWS_AS(opt::MinimiseLogLeastSquares(f, 3, params, o), opt::Cancelled);
  CHECK(polls == 2);  // polled once per iteration, not again after it said stop
  o.cancel = [] { return false; };
  const auto res = opt::MinimiseLogLeastSquares(f, 3, params, o);
  CHECK(res.converged);
}

TEST_CASE("optimiser respects bounds", "[optimisation][tune]") {
  // Optimum of k1 at 2e6 but upper bound 1.5e6; d1 free inside.
  const auto f = LogQuadratic({2.0e6, 7.5e3}, {1.0, 1.0});
  std::vector<opt::BoundedParameter> params{{"k1", 1.0e6, 0.5e6, 1.5e6}, {"d1", 2e4, 1e3, 1e5}};
  const auto res = opt::MinimiseLogLeastSquares(f, 3, params, Tight());
  CHECK(res.optimum[0] <= 1.5e6 * (1 + 1e-12));
  CHECK(res.optimum[0] == Approx(1.5e6).epsilon(1e-6));
  CHECK(res.at_bound[0]);
  CHECK_FALSE(res.at_bound[1]);
  // With k1 pinned at its bound the coupling residual pulls d1 below its target:
  // minimise (ln d1/t1)^2 + (ln(1.5/2) - ln d1/t1)^2 -> ln(d1/t1) = ln(0.75)/2.
  CHECK(res.optimum[1] == Approx(7.5e3 * std::sqrt(0.75)).epsilon(1e-4));

  SECTION("a start outside the bounds is clamped into them") {
    params[0].initial = 9e6;
    const auto r2 = opt::MinimiseLogLeastSquares(f, 3, params, Tight());
    CHECK(r2.initial[0] == 1.5e6);
    CHECK(r2.optimum[0] <= 1.5e6 * (1 + 1e-12));
  }
  SECTION("invalid bounds are refused") {
    params[1].lower = 0.0;
    CHECK_THROWS_WITH(opt::MinimiseLogLeastSquares(f, 3, params, Tight()), Contains("d1") && Contains("0 < lower"));
  }
}

TEST_CASE("constraint penalties activate outside the window only", "[optimisation][tune]") {
  CHECK(opt::WindowViolation(1.2, 0.8, 1.6) == 0.0);
  CHECK(opt::WindowViolation(0.8, 0.8, 1.6) == 0.0);
  CHECK(opt::WindowViolation(2.0, 0.8, 1.6) == Approx(0.25));
  CHECK(opt::WindowViolation(0.4, 0.8, 1.6) == Approx(0.5));
  CHECK(opt::UpperLimitViolation(14.0, 15.0) == 0.0);
  CHECK(opt::UpperLimitViolation(18.0, 15.0) == Approx(0.2));
  CHECK(opt::LowerLimitViolation(3.0, 2.0) == 0.0);

  // Through the optimiser: minimise (ln p)^2 subject to p >= 2 as a penalty.
  constexpr double kWeight = 1e4;
  const opt::ResidualFunction f = [&](const std::vector<double>& p, std::vector<double>& r) {
    r[0] = std::log(p[0]);
    r[1] = std::sqrt(kWeight) * opt::LowerLimitViolation(p[0], 2.0);
    return true;
  };
  const auto res = opt::MinimiseLogLeastSquares(f, 2, {{"p", 4.0, 0.1, 10.0}}, Tight());
  // Quadratic penalty: the optimum violates by O(ln 2 / w) relative: p = 2 (1 - ~7e-5).
  CHECK(res.optimum[0] == Approx(2.0).epsilon(1e-3));
  CHECK(res.optimum[0] < 2.0);
  CHECK(res.final_residuals[1] > 0.0);  // active at the optimum
  // Unconstrained the optimum would be p = 1.
  const auto free = opt::MinimiseLogLeastSquares(
      [](const std::vector<double>& p, std::vector<double>& r) {
        r[0] = std::log(p[0]);
        return true;
      },
      1, {{"p", 4.0, 0.1, 10.0}}, Tight());
  CHECK(free.optimum[0] == Approx(1.0).epsilon(1e-4));
}

TEST_CASE("p-norm surrogate is smooth where PPV has a kink", "[optimisation][tune]") {
  // Two pulses of heights 1 and theta: PPV = max(1, theta) has slopes 0 and 1 on
  // either side of theta = 1; the p-norm's slope is continuous there.
  const int n = 2000;
  auto signal = [&](double theta) {
    railvib::Vec v(n);
    for (int j = 0; j < n; ++j) {
      const double t = j / static_cast<double>(n);
      v[j] = std::exp(-std::pow((t - 0.3) / 0.02, 2)) + theta * std::exp(-std::pow((t - 0.7) / 0.02, 2));
    }
    return v;
  };
  const double h = 1e-3;
  auto slope = [&](auto level, double theta) { return (level(signal(theta + h)) - level(signal(theta - h))) / (2 * h); };
  auto ppv = [](const railvib::Vec& v) { return v.cwiseAbs().maxCoeff(); };
  auto pnorm = [](const railvib::Vec& v) { return opt::PNorm(v, opt::kDefaultPNormExponent); };
  const double ppv_jump = slope(ppv, 1.0 + 10 * h) - slope(ppv, 1.0 - 10 * h);
  const double pnorm_jump = slope(pnorm, 1.0 + 10 * h) - slope(pnorm, 1.0 - 10 * h);
  CHECK(ppv_jump == Approx(1.0).epsilon(1e-9));
  // The p-norm's slope changes by (its curvature ~ 0.7 (p-1)/4) x 0.02 ~ 0.04 over the
  // same interval: far below the unit jump of max().
  constexpr double kSmoothSlopeJump = 0.1;
  CHECK(std::abs(pnorm_jump) < kSmoothSlopeJump);
  // And it tends to the peak as p grows.
  CHECK(opt::PNorm(signal(1.0), 200.0) == Approx(1.0).epsilon(0.05));
  CHECK_THROWS_AS(opt::PNorm(railvib::Vec(), 12.0), railvib::ConfigError);
}

namespace {
// Thalys with a second bogie type ("trailer", stiffer and heavier) on every other bogie.
railvib::vehicle::VehicleParams TwoTypeTrain() {
  auto v = railvib::io::LoadVehicle("thalys");
  auto trailer = v.bogie_types.front();
  trailer.name = "trailer";
  trailer.primary_stiffness *= 1.5;
  trailer.secondary_damping *= 0.8;
  trailer.car_body_mass *= 1.2;
  v.bogie_types.push_back(trailer);
  for (std::size_t b = 1; b < v.bogies.size(); b += 2) v.bogies[b].type = "trailer";
  railvib::vehicle::Validate(v);
  return v;
}
}  // namespace

TEST_CASE("tuned parameters make a preset that loads and validates", "[optimisation][tune]") {
  const auto base = TwoTypeTrain();
  using SP = opt::SuspensionParameter;
  const std::vector<SP> params{SP::kPrimaryStiffness, SP::kSecondaryDamping};
  const double k1 = base.bogie_types[0].primary_stiffness * 1.7, d2 = base.bogie_types[0].secondary_damping * 0.6;

  SECTION("all bogie types scaled together") {
    const auto v = opt::ApplySuspensionParameters(base, params, opt::BogieScope::kAll, {k1, d2});
    CHECK(v.bogie_types[0].primary_stiffness == k1);
    CHECK(v.bogie_types[1].primary_stiffness == Approx(base.bogie_types[1].primary_stiffness * 1.7).epsilon(1e-14));
    CHECK(v.bogie_types[1].secondary_damping == Approx(base.bogie_types[1].secondary_damping * 0.6).epsilon(1e-14));
    const auto text = railvib::io::ToToml(v, "tuned by a test");
    const auto back = railvib::io::ParseVehicle(text, "tuned.toml");
    CHECK(back.bogie_types[0].primary_stiffness == k1);  // shortest round-trip numbers
    CHECK(back.bogie_types[1].secondary_damping == v.bogie_types[1].secondary_damping);
  }
  SECTION("first bogie type only") {
    const auto v = opt::ApplySuspensionParameters(base, params, opt::BogieScope::kFirst, {k1, d2});
    CHECK(v.bogie_types[0].secondary_damping == d2);
    CHECK(v.bogie_types[1].primary_stiffness == base.bogie_types[1].primary_stiffness);
    CHECK_NOTHROW(railvib::io::ParseVehicle(railvib::io::ToToml(v), "tuned.toml"));
  }
}

TEST_CASE("ride constraints of a real bogie: car body window and secondary deflection", "[optimisation][tune]") {
  const auto vehicle = railvib::io::LoadVehicle("thalys");
  const auto site = railvib::io::LoadSite("mevergnies");
  const railvib::screening::TrackReceptance track(site.track);
  const double L = site.track.support.sleeper_spacing;
  const auto rc = opt::DefaultRideConstraints(opt::GuessVehicleClass(vehicle));
  CHECK(opt::GuessVehicleClass(vehicle) == opt::VehicleClass::kPassenger);
  CHECK(opt::GuessVehicleClass(railvib::io::LoadVehicle("freight")) == opt::VehicleClass::kFreight);

  const auto before = opt::RideOf(vehicle, track, L);
  REQUIRE(before.size() == vehicle.bogie_types.size());
  CHECK(opt::WindowViolation(before[0].car_body_freq, rc.car_body_min_freq, rc.car_body_max_freq) == 0.0);  // 1.36 Hz
  CHECK(opt::UpperLimitViolation(before[0].bogie_bounce_freq, rc.bogie_max_freq) == 0.0);

  // The car body rides on k2 in series with the two primary springs, 2 k1: its
  // frequency scales about as sqrt(k_series), k_series = (1/k2 + 1/(2 k1))^-1.
  const auto& t = vehicle.bogie_types[0];
  auto series_ratio = [&](double factor) {
    const double ks0 = 1.0 / (1.0 / t.secondary_stiffness + 0.5 / t.primary_stiffness);
    const double ks = 1.0 / (1.0 / (factor * t.secondary_stiffness) + 0.5 / t.primary_stiffness);
    return std::sqrt(ks / ks0);
  };
  // The bogie mass and the track shift it a little from the two-spring estimate.
  constexpr double kSeriesSpringEstimate = 0.05;  // relative
  const std::vector<opt::SuspensionParameter> k2{opt::SuspensionParameter::kSecondaryStiffness};
  // k2 x 4: car body ~1.8 Hz, above the 1.6 Hz window.
  const auto stiff = opt::ApplySuspensionParameters(vehicle, k2, opt::BogieScope::kAll, {4.0 * t.secondary_stiffness});
  const auto after = opt::RideOf(stiff, track, L);
  CHECK(after[0].car_body_freq == Approx(series_ratio(4.0) * before[0].car_body_freq).epsilon(kSeriesSpringEstimate));
  CHECK(opt::WindowViolation(after[0].car_body_freq, rc.car_body_min_freq, rc.car_body_max_freq) > 0.05);
  // k2 / 8: car body ~0.6 Hz, below the window, and m_c g / k2 x 8 (above 0.2 m).
  const auto soft = opt::ApplySuspensionParameters(vehicle, k2, opt::BogieScope::kAll, {t.secondary_stiffness / 8});
  const auto soft_ride = opt::RideOf(soft, track, L);
  CHECK(soft_ride[0].car_body_freq ==
        Approx(series_ratio(1.0 / 8) * before[0].car_body_freq).epsilon(kSeriesSpringEstimate));
  CHECK(soft_ride[0].secondary_deflection == Approx(8.0 * before[0].secondary_deflection).epsilon(1e-12));
  CHECK(opt::WindowViolation(soft_ride[0].car_body_freq, rc.car_body_min_freq, rc.car_body_max_freq) > 0.1);
  CHECK(opt::UpperLimitViolation(soft_ride[0].secondary_deflection, rc.max_secondary_deflection) > 0.0);
}

TEST_CASE("optimiser finds an interior optimum of a level-like objective with its default options",
          "[optimisation][tune]") {
  // Levels behave like powers of the parameters: L(p) = (p0/t0)^a + (t0/p0)^b has
  // its minimum at p0 = t0 (a = b), and ln p1 enters weakly through a second term.
  // Neither is linear in ln p, so Gauss-Newton alone overshoots; LM must get there.
  const double t0 = 3.0e6, t1 = 2.0e4;
  const opt::ResidualFunction f = [&](const std::vector<double>& p, std::vector<double>& r) {
    r[0] = std::pow(p[0] / t0, 0.8) + std::pow(t0 / p[0], 0.8);
    r[1] = 1.0 + 0.05 * std::pow(std::log(p[1] / t1), 2);
    return true;
  };
  const auto res = opt::MinimiseLogLeastSquares(f, 2, {{"k1", 1.0e6, 0.25e6, 4e6}, {"d1", 4e4, 1e4, 1.6e5}});
  // Default tolerances: parameter 1e-3, function 1e-3 relative. Near the minimum the
  // cost is flat to second order, so the steep parameter stops within about
  // sqrt(1e-3 x cost / curvature) ~ 3 % of its optimum, and the cost within the
  // function tolerance of the minimum 1/2 (2^2 + 1^2) = 2.5 (a few steps of 1e-3).
  constexpr double kDefaultOptimum = 0.05;  // relative, in p0
  CHECK_THAT(res.optimum[0], Catch::Matchers::WithinRel(t0, kDefaultOptimum));
  constexpr double kDefaultCost = 1e-2;  // relative: 0.04 dB, the weak d1 term left unfinished
  CHECK_THAT(res.final_cost, Catch::Matchers::WithinRel(2.5, kDefaultCost));
  CHECK(res.converged);
  CHECK_FALSE(res.at_bound[0]);
  CHECK(res.final_cost < res.initial_cost);
}

TEST_CASE("a parameter that barely matters does not freeze the others (issue 13, frozen run)",
          "[optimisation][tune]") {
  // r0 falls with x0 = ln p0 (elasticity 0.3, as the unsprung mass against a running
  // rms); p1 barely matters (elasticity 1e-4, as k2), and a penalty keeps p1 above
  // 0.8 of its start. With Ceres' default scaling the LM step in x1 is ~ 1/(1e-4)
  // long, lands on the penalty, and the run stopped after one iteration with every
  // parameter unchanged; in a ball of ln p the steep parameter goes to its bound.
  const opt::ResidualFunction f = [](const std::vector<double>& p, std::vector<double>& r) {
    r[0] = std::pow(p[0], 0.3) * std::pow(p[1], 1e-4);
    r[1] = std::sqrt(1e4) * opt::LowerLimitViolation(p[1], 0.8);
    return true;
  };
  const auto res = opt::MinimiseLogLeastSquares(f, 2, {{"m_w", 1.0, 0.25, 4.0}, {"k2", 1.0, 0.25, 4.0}});
  CHECK(res.num_iterations > 1);
  CHECK_THAT(res.optimum[0], Catch::Matchers::WithinRel(0.25, 1e-6));  // at its lower bound
  CHECK(res.at_bound[0]);
  CHECK(res.optimum[1] >= 0.8 * (1.0 - 1e-3));
  CHECK(res.converged);
}

TEST_CASE("the paired change over seeds and its interval", "[optimisation][tune][significance]") {
  // Deltas -1.0, -0.9, -0.8 dB: mean -0.9, sd 0.1, se 0.1/sqrt(3); t(0.975, 2) =
  // 4.3027 (tables), so the 95 % interval is -0.9 +- 0.2484 dB.
  const auto c = opt::ComparePairedLevels({0.0, 1.0, 2.0}, {-1.0, 0.1, 1.2});
  constexpr double kStudentT = 4.302652730;
  CHECK_THAT(c.mean, Catch::Matchers::WithinRel(-0.9, 1e-12));
  CHECK_THAT(c.std_error, Catch::Matchers::WithinRel(0.1 / std::sqrt(3.0), 1e-9));
  CHECK_THAT(c.ci_lower, Catch::Matchers::WithinRel(-0.9 - kStudentT * 0.1 / std::sqrt(3.0), 1e-6));
  CHECK_THAT(c.ci_upper, Catch::Matchers::WithinRel(-0.9 + kStudentT * 0.1 / std::sqrt(3.0), 1e-6));
  CHECK(c.significant);
  // The levels themselves differ by 1 dB between seeds: the change is smaller.
  CHECK_THAT(c.seed_spread, Catch::Matchers::WithinRel(1.0, 1e-12));
  CHECK_FALSE(c.exceeds_seed_spread);
  CHECK_THAT(c.verdict, Contains("WITHIN the seed-to-seed spread"));

  const auto noise = opt::ComparePairedLevels({0.0, 0.1, 0.2}, {-0.5, 0.4, 0.0});
  CHECK_FALSE(noise.significant);
  CHECK_THAT(noise.verdict, Contains("NOT significant"));

  const auto clear = opt::ComparePairedLevels({0.0, 0.2, 0.4}, {-3.0, -2.9, -2.5});
  CHECK(clear.significant);
  CHECK(clear.exceeds_seed_spread);

  const auto one = opt::ComparePairedLevels({1.0}, {0.0});
  CHECK_FALSE(one.has_interval);
  CHECK_THAT(one.verdict, Contains("one seed"));
  CHECK_THROWS_AS(opt::ComparePairedLevels({1.0, 2.0}, {0.0}), railvib::ConfigError);

  // G_k: 10 log10 of the weighted mean square relative to the reference.
  const auto g = opt::CombinedLevelsDb({{1.0, 1.0}, {2.0, 2.0}}, {1.0, 3.0}, {1.0, 1.0});
  CHECK_THAT(g[0], Catch::Matchers::WithinAbs(0.0, 1e-12));
  CHECK_THAT(g[1], Catch::Matchers::WithinRel(20.0 * std::log10(2.0), 1e-12));
}

namespace {
const railvib::screening::Screening& TuneScreening() {
  static const railvib::screening::Screening screen(railvib::io::LoadSite("mevergnies"));
  return screen;
}
const railvib::screening::TrackReceptance& TuneTrack() {
  static const railvib::screening::TrackReceptance track(railvib::io::LoadSite("mevergnies").track);
  return track;
}
}  // namespace

TEST_CASE("a ride constraint active at the optimum holds within its tolerance", "[optimisation][tune]") {
  // One freight bogie (the freight preset's first bogie) at 300 km/h, tuning k1
  // against the band maximum: a softer primary suspension lowers it (elasticity
  // +0.7, railvib sensitivity) and lowers the car body bounce (1.62 Hz at the start,
  // through k2 in series with 2 k1). With the window opening at 1.60 Hz the optimum
  // sits on that limit instead of k1's lower bound.
  auto vehicle = railvib::io::LoadVehicle("freight");
  vehicle.bogies.resize(1);
  railvib::vehicle::Validate(vehicle);
  opt::TuningSetup s;
  s.parameters = {opt::SuspensionParameter::kPrimaryStiffness};
  s.speeds = {railvib::units::KmhToMps(300.0)};
  s.distances = {10.0, 20.0};
  s.seeds = {1, 2};
  s.constraints = opt::DefaultRideConstraints(opt::VehicleClass::kFreight);
  constexpr double kCarBodyMin = 1.60;  // [Hz]
  s.constraints.car_body_min_freq = kCarBodyMin;
  const auto res = opt::TuneSuspension(TuneScreening(), TuneTrack(), vehicle, s);
  REQUIRE(res.converged);
  CHECK(res.constraints_met);
  const double f = res.after.ride.front().car_body_freq;
  CHECK(f >= kCarBodyMin * (1.0 - opt::kRideConstraintTolerance));
  // Active: within 0.5 % of the limit (the unconstrained optimum is far below it).
  CHECK(f <= kCarBodyMin * 1.005);
  CHECK(res.optimiser.optimum[0] < vehicle.bogie_types[0].primary_stiffness);
  CHECK_FALSE(res.optimiser.at_bound[0]);
  CHECK(res.after.max_constraint_violation() <= opt::kRideConstraintTolerance);
  CHECK(res.start_elasticities.size() == 1);
  CHECK(res.start_elasticities[0] > 0.0);  // softer is better
  CHECK(res.significance.num_seeds == 2);
  CHECK(res.significance.mean < 0.0);
}

TEST_CASE("every preset and every tunable parameter at both ends of its default bounds evaluates",
          "[optimisation][tune][robust]") {
  // Issue 13 item 5: any parameter within its box gives a screening and five
  // labelled modes per bogie type (no internal error), or a ConfigError naming it.
  using railvib::screening::ModeLabel;
  int evaluated = 0;
  for (const char* name : {"thalys", "eurostar", "ice", "freight"}) {
    const auto vehicle = railvib::io::LoadVehicle(name);
    for (auto q : opt::AllSuspensionParameters()) {
      opt::TuningSetup s;
      s.parameters = {q};
      s.speeds = {railvib::units::KmhToMps(150.0)};
      s.distances = {10.0};
      s.seeds = {1};
      s.constraints = opt::DefaultRideConstraints(opt::GuessVehicleClass(vehicle));
      INFO(name << " " << opt::SuspensionParameterName(q));
      try {
        const opt::SuspensionObjective objective(TuneScreening(), TuneTrack(), vehicle, s);
        const double p0 = objective.start().front();
        const auto [lo, hi] = opt::DefaultBounds(q, p0);
        for (double p : {lo, hi}) {
          const auto e = objective.Evaluate({p});
          ++evaluated;
          REQUIRE(e.ride.size() == vehicle.bogie_types.size());
          for (const auto& ride : e.ride) {
            REQUIRE(ride.modes.size() == 5);
            for (int l = 0; l < 5; ++l) CHECK(ride.modes[static_cast<std::size_t>(l)].label == static_cast<ModeLabel>(l));
            CHECK(std::isfinite(ride.car_body_freq));
            CHECK(ride.car_body_freq > 0.0);
          }
          CHECK(std::isfinite(e.level.front()));
          CHECK(e.level.front() > 0.0);
          // The tuned preset loads: R_w stays in the preset's range.
          CHECK_NOTHROW(railvib::vehicle::Validate(objective.Apply({p})));
        }
      } catch (const railvib::ConfigError& err) {
        // Allowed, if it names the parameter (e.g. a zero start value).
        CHECK_THAT(err.what(), Contains(opt::SuspensionParameterName(q)));
      }
    }
  }
  CHECK(evaluated == 4 * 9 * 2);  // the presets have positive values of every parameter
}

TEST_CASE("random parameter sets within the whole box evaluate for every preset", "[optimisation][tune][robust]") {
  std::mt19937 rng(13);  // fixed seed
  std::uniform_real_distribution<double> u(std::log(1.0 / opt::kDefaultBoundFactor), std::log(opt::kDefaultBoundFactor));
  for (const char* name : {"thalys", "eurostar", "ice", "freight"}) {
    const auto vehicle = railvib::io::LoadVehicle(name);
    opt::TuningSetup s;
    s.parameters = opt::AllSuspensionParameters();
    s.speeds = {railvib::units::KmhToMps(150.0)};
    s.distances = {10.0};
    s.seeds = {1};
    const opt::SuspensionObjective objective(TuneScreening(), TuneTrack(), vehicle, s);
    const auto p0 = objective.start();
    constexpr int kPointsPerPreset = 4;
    for (int trial = 0; trial < kPointsPerPreset; ++trial) {
      std::vector<double> p;
      for (std::size_t j = 0; j < p0.size(); ++j) {
        const auto [lo, hi] = opt::DefaultBounds(s.parameters[j], p0[j]);
        p.push_back(std::clamp(p0[j] * std::exp(u(rng)), lo, hi));
      }
      INFO(name << " trial " << trial);
      const auto e = objective.Evaluate(p);
      for (const auto& ride : e.ride) CHECK(ride.modes.size() == 5);
      CHECK(e.level.front() > 0.0);
    }
  }
}

TEST_CASE("a parameter that does not move the expensive rows costs only cheap evaluations", "[optimisation][tune]") {
  // r0 (expensive, a level) depends on p0 only; r1 (cheap, a penalty) on p1 only,
  // pulling it to 2. The column of p1 is frozen in r0 (elasticity 0 < 1e-3) and its
  // r1 entry is differenced by the cheap function alone; the optimum is unchanged.
  int expensive_calls = 0;
  const opt::ResidualFunction f = [&](const std::vector<double>& p, std::vector<double>& r) {
    ++expensive_calls;
    r[0] = std::pow(p[0], 0.5) + std::pow(p[0], -0.5);  // minimum 2 at p0 = 1
    r[1] = std::log(p[1] / 2.0);
    return true;
  };
  opt::CheapResiduals cheap;
  cheap.rows = {false, true};
  cheap.evaluate = [](const std::vector<double>& p, std::vector<double>& r) {
    r[1] = std::log(p[1] / 2.0);
    return true;
  };
  const std::vector<opt::BoundedParameter> params{{"a", 3.0, 0.25, 8.0}, {"b", 1.0, 0.25, 8.0}};
  // Central differences: a forward difference of the curved r0 would move the
  // stationary point by O(h) (0.4 % here), which is not what this test is about.
  auto options = Tight();
  options.central_differences = true;
  const auto with = opt::MinimiseLogLeastSquares(f, 2, params, options, &cheap);
  const int calls_with = expensive_calls;
  expensive_calls = 0;
  const auto without = opt::MinimiseLogLeastSquares(f, 2, params, options);
  REQUIRE(with.frozen_columns.size() == 2);
  CHECK_FALSE(with.frozen_columns[0]);
  CHECK(with.frozen_columns[1]);
  CHECK(with.num_cheap_evaluations > 0);
  CHECK(calls_with < expensive_calls);
  constexpr double kOptimum = 1e-6;  // relative: both residual sets are smooth and tightly solved
  CHECK_THAT(with.optimum[0], Catch::Matchers::WithinRel(1.0, kOptimum));
  CHECK_THAT(with.optimum[1], Catch::Matchers::WithinRel(2.0, kOptimum));
  CHECK_THAT(with.optimum[1], Catch::Matchers::WithinRel(without.optimum[1], kOptimum));
}

TEST_CASE("tune: an empty setup is refused naming the TuningSetup field, not a CLI flag", "[optimisation][tune][input]") {
  const auto vehicle = railvib::io::LoadVehicle("thalys");
  opt::TuningSetup s;
  s.parameters = {opt::AllSuspensionParameters().front()};
  s.speeds = {railvib::units::KmhToMps(150.0)};
  s.distances = {10.0};
  s.seeds = {1};
  auto refused = [&](opt::TuningSetup bad, const char* field) {
    INFO(field);
    CHECK_THROWS_WITH(opt::SuspensionObjective(TuneScreening(), TuneTrack(), vehicle, bad),
                      Catch::Contains(field) && !Catch::Contains("--"));
  };
  auto no_params = s;
  no_params.parameters.clear();
  refused(no_params, "TuningSetup::parameters");
  auto no_distances = s;
  no_distances.distances.clear();
  refused(no_distances, "TuningSetup::distances");
  auto dyn_axle = s;
  dyn_axle.indicator = opt::LevelIndicator::kDynamicShare;
  dyn_axle.excitation = railvib::site::Excitation::kAxleLoads;
  refused(dyn_axle, "TuningSetup::excitation");
}

TEST_CASE("a band max below the screening's resolution is refused at the start, naming where", "[optimisation][tune]") {
  // The moving axle loads alone at 10 m: their field at 20-40 Hz is e^{-omega d / v} <
  // e^{-30} of the static one, round-off below 1e-6 of the PPV (screening::BandResolved),
  // which no suspension can move. 50-80 Hz holds the sleepers' passage line: resolved.
  opt::TuningSetup s;
  s.parameters = {opt::SuspensionParameter::kPrimaryStiffness};
  s.speeds = {railvib::units::KmhToMps(150.0)};
  s.distances = {10.0};
  s.seeds = {1};
  s.excitation = railvib::screening::Excitation::kAxleLoads;
  s.indicator = opt::LevelIndicator::kBandMax;
  s.band_range = {20.0, 40.0};
  const auto vehicle = railvib::io::LoadVehicle("thalys");
  CHECK_THROWS_WITH(opt::SuspensionObjective(TuneScreening(), TuneTrack(), vehicle, s),
                    Contains("band max at speed 41.6667 m/s, distance 10 m is below the screening's resolution"));
  s.band_range = {50.0, 80.0};
  CHECK_NOTHROW(opt::SuspensionObjective(TuneScreening(), TuneTrack(), vehicle, s));
}
