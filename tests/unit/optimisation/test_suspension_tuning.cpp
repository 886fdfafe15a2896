// Tests of optimisation/suspension_tuning.hpp and vehicle_tuning.hpp: the bounded
// log-parameter optimiser on problems with known optima (same code path as
// `railvib tune`), bounds and penalties, the smooth PPV surrogate, the ride
// constraints of a real bogie, and tuned presets that load and validate.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "railvib/core/error.hpp"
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
opt::LogLeastSquaresOptions Tight() {
  opt::LogLeastSquaresOptions o;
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
  opt::LogLeastSquaresOptions o = Tight();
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
  CHECK(opt::WindowViolation(before[0].car_body_hz, rc.car_body_min_hz, rc.car_body_max_hz) == 0.0);  // 1.36 Hz
  CHECK(opt::UpperLimitViolation(before[0].bogie_bounce_hz, rc.bogie_max_hz) == 0.0);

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
  CHECK(after[0].car_body_hz == Approx(series_ratio(4.0) * before[0].car_body_hz).epsilon(kSeriesSpringEstimate));
  CHECK(opt::WindowViolation(after[0].car_body_hz, rc.car_body_min_hz, rc.car_body_max_hz) > 0.05);
  // k2 / 8: car body ~0.6 Hz, below the window, and m_c g / k2 x 8 (above 0.2 m).
  const auto soft = opt::ApplySuspensionParameters(vehicle, k2, opt::BogieScope::kAll, {t.secondary_stiffness / 8});
  const auto soft_ride = opt::RideOf(soft, track, L);
  CHECK(soft_ride[0].car_body_hz ==
        Approx(series_ratio(1.0 / 8) * before[0].car_body_hz).epsilon(kSeriesSpringEstimate));
  CHECK(soft_ride[0].secondary_deflection == Approx(8.0 * before[0].secondary_deflection).epsilon(1e-12));
  CHECK(opt::WindowViolation(soft_ride[0].car_body_hz, rc.car_body_min_hz, rc.car_body_max_hz) > 0.1);
  CHECK(opt::UpperLimitViolation(soft_ride[0].secondary_deflection, rc.max_secondary_deflection) > 0.0);
}
