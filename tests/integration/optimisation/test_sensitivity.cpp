// Tests of optimisation/sensitivity.hpp (issue 13): elasticities against central
// finite differences of the screening done here independently, exact zeros for
// parameters that cannot enter, the closed-form elasticity of the axle load, the
// statistics over seeds, a track parameter, and the errors of bad setups. The
// vehicle is one Thalys bogie (tests/data/thalys_one_bogie.toml) at 300 km/h, so that
// a screening takes milliseconds.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/optimisation/sensitivity.hpp"
#include "railvib/screening/receiver_levels.hpp"

namespace opt = railvib::optimisation;
namespace scr = railvib::screening;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using SP = opt::SuspensionParameter;

namespace {

railvib::vehicle::VehicleParams OneBogie() {
  return railvib::io::LoadVehicle(std::string(RAILVIB_TEST_DATA_DIR) + "/thalys_one_bogie.toml");
}

const scr::Screening& SharedScreening() {
  static const scr::Screening screen(railvib::io::LoadSite("mevergnies"));
  return screen;
}

opt::SensitivitySetup Setup() {
  opt::SensitivitySetup s;
  s.speeds = {railvib::units::KmhToMps(300.0)};
  s.distances = {10.0, 20.0};
  s.seeds = {1, 2};
  s.all_vehicle_parameters = false;
  return s;
}

const opt::Elasticity& Find(const opt::SensitivityResult& r, const std::string& parameter, scr::Indicator i,
                            double distance) {
  for (const auto& e : r.entries)
    if (e.parameter == parameter && e.indicator == i && e.distance == distance) return e;
  FAIL("no entry for " << parameter);
  return r.entries.front();
}

// A / N of indicator i at the receiver `d` for vehicle v, seed, on the shared screening.
double Amplitude(const railvib::vehicle::VehicleParams& v, scr::Indicator i, std::uint64_t seed, std::size_t d,
                 scr::Excitation excitation = scr::Excitation::kFull) {
  scr::ScreeningCase c;
  c.speed = railvib::units::KmhToMps(300.0);
  c.distances = {10.0, 20.0};
  c.seed = seed;
  c.excitation = excitation;
  c.track_spectra = false;
  const auto res = SharedScreening().Run(v, c);
  const auto levels = scr::ComputeReceiverLevels(SharedScreening(), v, c, res, {});
  return scr::IndicatorAmplitude(levels[d], i) / (scr::IndicatorPerAxleLoad(i) ? res.axle_load : 1.0);
}

}  // namespace

TEST_CASE("elasticities agree with central finite differences of the screening", "[optimisation][sensitivity]") {
  const auto v = OneBogie();
  auto s = Setup();
  s.vehicle_parameters = {{0, SP::kPrimaryStiffness}, {0, SP::kWheelsetMass}};
  s.indicators = {scr::Indicator::kPNorm, scr::Indicator::kKbF, scr::Indicator::kBandMax,
                  scr::Indicator::kDynamicShare};
  const auto r = opt::ComputeSensitivities(SharedScreening(), v, s);
  REQUIRE(r.entries.size() == 2 * 4 * 2);
  // base + 2 parameters x 2 signs, x 2 seeds; axle-load references: the base loads
  // (shared by k1 +-) and m_w +- (new loads).
  CHECK(r.num_screening_runs == 5 * 2 + 3);

  // The same derivative by hand with a step relative in p (not in ln p) and half
  // the size: p (1 +- 0.005), e = (ln A+ - ln A-) / (ln(1.005) - ln(0.995)).
  // Both are central differences with truncation e''' h^2 / 6: with |e'''| of order
  // 1-10 for the smooth indicators (the elasticities change by O(1) over a factor e of
  // the parameter) and h = 0.01, 2e-5 to 2e-4 absolute (measured: up to 1.1e-4).
  // KB_Fmax and the band maximum are maxima over time samples or bands: where a
  // step of +-1 % moves the maximum to a neighbouring sample, the two steps' slopes
  // differ by the kink, measured up to 0.011 (0.8 %) for KB_F of m_w at 20 m.
  constexpr double kTruncation = 5e-4;  // absolute, elasticity [-]
  constexpr double kMaximumKink = 0.03;  // absolute, elasticity [-]
  constexpr double kRelStep = 0.005;
  for (const auto& [q, name] : {std::pair{SP::kPrimaryStiffness, "k1"}, std::pair{SP::kWheelsetMass, "m_w"}}) {
    auto plus = v, minus = v;
    opt::Field(plus.bogie_types[0], q) *= 1.0 + kRelStep;
    opt::Field(minus.bogie_types[0], q) *= 1.0 - kRelStep;
    for (auto ind : s.indicators)
      for (std::size_t d = 0; d < 2; ++d) {
        const auto& e = Find(r, name, ind, s.distances[d]);
        std::vector<double> by_hand;
        for (std::uint64_t seed : s.seeds)
          by_hand.push_back((std::log(Amplitude(plus, ind, seed, d)) - std::log(Amplitude(minus, ind, seed, d))) /
                            (std::log1p(kRelStep) - std::log1p(-kRelStep)));
        INFO(name << " " << scr::IndicatorName(ind) << " at " << s.distances[d] << " m");
        REQUIRE(e.per_seed.size() == 2);
        const bool maximum = ind == scr::Indicator::kKbF || ind == scr::Indicator::kBandMax;
        for (std::size_t k = 0; k < 2; ++k)
          CHECK_THAT(e.per_seed[k], WithinAbs(by_hand[k], maximum ? kMaximumKink : kTruncation));
        // The statistics over the seeds.
        CHECK_THAT(e.mean, WithinRel(0.5 * (e.per_seed[0] + e.per_seed[1]), 1e-12));
        CHECK_THAT(e.std_dev, WithinRel(std::abs(e.per_seed[0] - e.per_seed[1]) / std::sqrt(2.0), 1e-9));
        CHECK_THAT(e.std_error, WithinRel(e.std_dev / std::sqrt(2.0), 1e-12));
        CHECK_FALSE(e.no_effect);
      }
  }
  // The unsprung mass drives the band levels (the P2 resonance of the wheelset on the
  // track); the primary stiffness of this bogie barely does (0.04, measured).
  CHECK(Find(r, "m_w", scr::Indicator::kBandMax, 10.0).mean > 0.5);
  CHECK(std::abs(Find(r, "k1", scr::Indicator::kBandMax, 10.0).mean) < 0.2);
}

TEST_CASE("parameters that cannot enter have an elasticity of exactly 0", "[optimisation][sensitivity]") {
  const auto v = OneBogie();
  auto s = Setup();
  s.excitation = scr::Excitation::kAxleLoads;
  s.indicators = {scr::Indicator::kPpv, scr::Indicator::kBandMax, scr::Indicator::kKbF};
  for (auto q : opt::AllSuspensionParameters()) s.vehicle_parameters.push_back({0, q});

  SECTION("per axle load: moving constant loads scale with N, so nothing enters") {
    // Axle-loads excitation: the response is linear in the static loads and, for a
    // train of one bogie type, every load is the same N; the suspension, inertia and
    // wheel radius do not enter at all (bitwise-identical screenings), the masses
    // only through N, which L/N divides out (round-off, below kElasticityRoundOff).
    const auto r = opt::ComputeSensitivities(SharedScreening(), v, s);
    for (const auto& e : r.entries) {
      INFO(e.parameter << " " << scr::IndicatorName(e.indicator));
      CHECK(e.mean == 0.0);
      CHECK(e.std_dev == 0.0);
      CHECK(e.no_effect);
    }
  }
  SECTION("absolute levels: the car body mass enters through N alone") {
    // L = c N with N = g (m_c + m_b + 2 m_w) / 2, so d ln L / d ln m_c =
    // m_c / (m_c + m_b + 2 m_w) exactly; the central difference of ln(a + m e^x)
    // at h = 0.01 is exact to h^2 / 6 |d^3/dx^3| < 1e-5.
    s.per_axle_load = false;
    const auto r = opt::ComputeSensitivities(SharedScreening(), v, s);
    const auto& t = v.bogie_types[0];
    const double share = t.car_body_mass / (t.car_body_mass + t.bogie_mass + 2.0 * t.wheelset_mass);
    constexpr double kCentralDifference = 1e-5;  // absolute
    for (auto ind : s.indicators) {
      CHECK_THAT(Find(r, "m_c", ind, 10.0).mean, WithinAbs(share, kCentralDifference));
      CHECK(Find(r, "k1", ind, 10.0).mean == 0.0);
      CHECK(Find(r, "R_w", ind, 20.0).no_effect);
    }
  }
}

TEST_CASE("parameters are ranked by their largest effect", "[optimisation][sensitivity]") {
  const auto v = OneBogie();
  auto s = Setup();
  s.seeds = {1};
  s.indicators = {scr::Indicator::kBandMax};
  s.vehicle_parameters = {{0, SP::kSecondaryDamping}, {0, SP::kWheelsetMass}, {0, SP::kPrimaryStiffness}};
  const auto r = opt::ComputeSensitivities(SharedScreening(), v, s);
  const auto ranking = opt::RankParameters(r, scr::Indicator::kBandMax);
  REQUIRE(ranking.size() == 3);
  CHECK(ranking.front() == "m_w (standard)");
  CHECK(ranking.back() == "d2 (standard)");  // the car body on k2, d2 is at 1 Hz, far below 8 Hz
  // One seed: no spread.
  CHECK(Find(r, "m_w", scr::Indicator::kBandMax, 10.0).std_dev == 0.0);
}

TEST_CASE("a track parameter is differentiated on new site caches", "[optimisation][sensitivity]") {
  const auto v = OneBogie();
  auto s = Setup();
  s.seeds = {1};
  s.distances = {10.0};
  s.indicators = {scr::Indicator::kBandMax};
  s.track_parameters = {opt::TrackParameter::kRailpadStiffness};
  const auto r = opt::ComputeSensitivities(SharedScreening(), v, s);
  CHECK(r.num_site_rebuilds == 2);
  const auto& e = Find(r, "k_p", scr::Indicator::kBandMax, 10.0);
  CHECK(e.track);
  CHECK(e.value == SharedScreening().site().track.support.railpad_stiffness);
  // The railpad couples the wheel and rail to the sleeper around the P2 resonance:
  // a finite, non-negligible effect on the 8-80 Hz bands (0.3, measured).
  CHECK(std::isfinite(e.mean));
  CHECK(std::abs(e.mean) > 0.01);
}

TEST_CASE("bad sensitivity setups name the problem", "[optimisation][sensitivity]") {
  auto v = OneBogie();
  auto s = Setup();
  s.vehicle_parameters = {{0, SP::kPrimaryDamping}};
  SECTION("dynamic share needs dynamic loads") {
    s.excitation = scr::Excitation::kAxleLoads;
    s.indicators = {scr::Indicator::kDynamicShare};
    CHECK_THROWS_WITH(opt::ComputeSensitivities(SharedScreening(), v, s), Contains("dynamic-share"));
  }
  SECTION("a zero parameter cannot be varied in ln p") {
    v.bogie_types[0].primary_damping = 0.0;
    CHECK_THROWS_WITH(opt::ComputeSensitivities(SharedScreening(), v, s), Contains("d1") && Contains("positive"));
  }
  SECTION("an unknown bogie type") {
    s.vehicle_parameters = {{3, SP::kPrimaryDamping}};
    CHECK_THROWS_WITH(opt::ComputeSensitivities(SharedScreening(), v, s), Contains("bogie type index 3"));
  }
  SECTION("a band range that is not made of one-third octave centres") {
    s.band_range = {7.0, 80.0};
    CHECK_THROWS_WITH(opt::ComputeSensitivities(SharedScreening(), v, s), Contains("lowest = 7"));
  }
  SECTION("the step") {
    s.log_step = 0.0;
    CHECK_THROWS_AS(opt::ComputeSensitivities(SharedScreening(), v, s), railvib::ConfigError);
  }
}
