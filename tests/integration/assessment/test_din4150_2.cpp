// DIN 4150-2 KB_FTr and the assessment against A_u, A_o, A_r (assessment/din4150_2.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "railvib/assessment/din4150_2.hpp"
#include "railvib/core/indicators.hpp"
#include "railvib/io/criteria_loader.hpp"

using namespace railvib;
using namespace railvib::assessment;
using Catch::Matchers::WithinRel;

namespace {
constexpr double kRoundOff = 1e-12;  // relative
}

TEST_CASE("cycle maxima: the maximum per 30-s cycle, those at or below the floor set to 0", "[assessment][din4150-2]") {
  // 70 s at dt = 1 s: cycles [0, 30), [30, 60), [60, 70).
  Vec kbf = Vec::Constant(70, 0.05e-3);
  kbf[12] = 0.4e-3;   // cycle 0
  kbf[30] = 0.1e-3;   // cycle 1: exactly the floor -> 0
  kbf[65] = 0.3e-3;   // cycle 2
  const auto m = CycleMaxima(kbf, 1.0, 30.0, 0.1e-3);
  REQUIRE(m.size() == 3);
  CHECK(m[0] == 0.4e-3);
  CHECK(m[1] == 0.0);
  CHECK(m[2] == 0.3e-3);
}

TEST_CASE("KB_FTr is the energy mean of the cycle maxima over the assessment time", "[assessment][din4150-2]") {
  // One passage, one cycle of 0.5 mm/s; 10 passages by day (T_r = 16 h):
  //   KB_FTr = sqrt(10 * 30 s / 57600 s * (0.5 mm/s)^2) = 0.5 mm/s * sqrt(300 / 57600).
  CHECK_THAT(KbFTr({0.5e-3}, 10.0, 30.0, 57600.0), WithinRel(0.5e-3 * std::sqrt(300.0 / 57600.0), kRoundOff));
  // Passages that fill the whole assessment time: KB_FTr = KB_FTm, the energy mean
  // sqrt((0.3^2 + 0.4^2) / 2) mm/s of the cycle maxima.
  CHECK_THAT(KbFTr({0.3e-3, 0.4e-3}, 480.0, 30.0, 28800.0), WithinRel(std::sqrt(0.125) * 1e-3, kRoundOff));
  CHECK(KbFTr({0.3e-3}, 0.0, 30.0, 28800.0) == 0.0);
  CHECK_THROWS_WITH(KbFTr({0.3e-3}, 961.0, 30.0, 28800.0), Catch::Contains("do not fit"));
  CHECK_THROWS_WITH(KbFTr({0.3e-3}, -1.0, 30.0, 28800.0), Catch::Contains(">= 0"));
}

TEST_CASE("KB_FTr of a sinusoidal passage from KB_F", "[assessment][din4150-2]") {
  // A 10-s, 20 Hz passage of amplitude A: KB_F reaches (A |H_KB| / sqrt 2) (1 + ripple)^(1/2)
  // (the Fast average's ripple bound, as ns8176's test derives) in one cycle; the KB_FTr of
  // n passages in T_r is that maximum times sqrt(n T_c / T_r).
  constexpr double kDt = 1.0 / 2048.0, kAmplitude = 1e-3, kF = 20.0;
  const auto n = static_cast<Eigen::Index>(10.0 / kDt);
  Vec v(n);
  for (Eigen::Index j = 0; j < n; ++j) v[j] = kAmplitude * std::sin(2.0 * std::numbers::pi * kF * j * kDt);
  const auto maxima = CycleMaxima(indicators::KbF(v, kDt), kDt, 30.0, 0.1e-3);
  REQUIRE(maxima.size() == 1);
  const double omega = 2.0 * std::numbers::pi * kF;
  const double ripple = 1.0 / std::sqrt(1.0 + std::pow(2.0 * omega * indicators::kKbFastTimeConstant, 2));
  const double kbfmax = kAmplitude * indicators::KbWeightingMagnitude(kF) / std::sqrt(2.0) * std::sqrt(1.0 + ripple);
  constexpr double kFirstOrderHold = 2e-3;  // O((2 omega dt)^2) of the discretisation, relative
  CHECK_THAT(maxima[0], WithinRel(kbfmax, kFirstOrderHold));
  CHECK_THAT(KbFTr(maxima, 100.0, 30.0, 57600.0), WithinRel(kbfmax * std::sqrt(3000.0 / 57600.0), kFirstOrderHold));
}

TEST_CASE("the DIN 4150-2 decision: A_u, then A_o, then KB_FTr against A_r", "[assessment][din4150-2]") {
  const CriteriaSet set = io::LoadCriteria();
  const auto& night = LimitsOf(FindCategory(set.din4150_2, "residential"), DayPeriod::kNight);
  CHECK(night.lower == 0.1e-3);
  CHECK(night.upper == 0.2e-3);
  CHECK(night.mean == 0.05e-3);
  CHECK(AssessDin41502(0.09e-3, 1.0, night).met);                       // below A_u: KB_FTr not looked at
  CHECK(AssessDin41502(0.09e-3, 1.0, night).reason == "KB_Fmax <= A_u");
  CHECK_FALSE(AssessDin41502(0.25e-3, 0.0, night).met);                 // above A_o
  CHECK(AssessDin41502(0.25e-3, 0.0, night).reason == "KB_Fmax > A_o");
  CHECK(AssessDin41502(0.15e-3, 0.04e-3, night).met);
  CHECK_FALSE(AssessDin41502(0.15e-3, 0.06e-3, night).met);
  CHECK(AssessDin41502(0.15e-3, 0.06e-3, night).reason == "KB_FTr > A_r");
  CHECK_THROWS_WITH(FindCategory(set.din4150_2, "rural"), Catch::Contains("industrial, commercial, mixed"));
  CHECK(AssessmentTime(set.din4150_2, DayPeriod::kDay) == 57600.0);
  CHECK_THROWS_WITH(ParseDayPeriod("evening"), Catch::Contains("day, night"));
}

TEST_CASE("a DIN 4150-2 table with A_u above A_o is refused, naming the key", "[assessment][din4150-2]") {
  Din41502Criteria c;
  c.categories = {{"x", "", {0.5e-3, 0.4e-3, 0.1e-3}, {0.1e-3, 0.2e-3, 0.05e-3}}};
  CHECK_THROWS_WITH(Validate(c, "my.toml"), Catch::Contains("my.toml: category[0].day_lower_m_per_s") &&
                                                Catch::Contains("A_u <= A_o"));
}
