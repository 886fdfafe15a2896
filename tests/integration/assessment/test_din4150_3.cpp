// DIN 4150-3 guideline line and the dominant frequency (assessment/din4150_3.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "railvib/assessment/din4150_3.hpp"
#include "railvib/io/criteria_loader.hpp"

using namespace railvib;
using namespace railvib::assessment;
using Catch::Matchers::WithinRel;

namespace {
constexpr double kRoundOff = 1e-12;  // relative
}

TEST_CASE("the guideline line: constant to 10 Hz, interpolated to 50 and 100 Hz, constant above", "[assessment][din4150-3]") {
  const CriteriaSet set = io::LoadCriteria();
  REQUIRE(set.din4150_3.interpolation == GuidelineInterpolation::kLinear);
  const auto& d = FindBuildingType(set.din4150_3, "dwellings");
  const auto lin = GuidelineInterpolation::kLinear, log = GuidelineInterpolation::kLogFrequency;
  CHECK_THAT(GuidelineValue(d, lin, 0.5), WithinRel(5e-3, kRoundOff));
  CHECK_THAT(GuidelineValue(d, lin, 7.0), WithinRel(5e-3, kRoundOff));
  CHECK_THAT(GuidelineValue(d, lin, 10.0), WithinRel(5e-3, kRoundOff));
  // 30 Hz: halfway from 10 to 50 Hz: 5 + 0.5 (15 - 5) = 10 mm/s; in log f the fraction
  // is ln 3 / ln 5 = 0.6826: 11.83 mm/s.
  CHECK_THAT(GuidelineValue(d, lin, 30.0), WithinRel(10e-3, kRoundOff));
  CHECK_THAT(GuidelineValue(d, log, 30.0), WithinRel((5.0 + 10.0 * std::log(3.0) / std::log(5.0)) * 1e-3, kRoundOff));
  CHECK_THAT(GuidelineValue(d, lin, 75.0), WithinRel(17.5e-3, kRoundOff));
  CHECK_THAT(GuidelineValue(d, lin, 250.0), WithinRel(20e-3, kRoundOff));
  const auto& s = FindBuildingType(set.din4150_3, "sensitive");
  CHECK_THAT(GuidelineValue(s, lin, 50.0), WithinRel(8e-3, kRoundOff));
  const auto& c = FindBuildingType(set.din4150_3, "commercial");
  CHECK_THAT(GuidelineValue(c, lin, 100.0), WithinRel(50e-3, kRoundOff));
  CHECK_THROWS_WITH(FindBuildingType(set.din4150_3, "bridge"), Catch::Contains("commercial, dwellings, sensitive"));
}

TEST_CASE("the dominant frequency is the largest spectral line of the record", "[assessment][din4150-3]") {
  // 3 Hz at amplitude 1 and 17 Hz at amplitude 2 over 10 s: the peak is 17 Hz, to one
  // bin of the 0.1 Hz grid.
  constexpr double kDt = 1.0 / 1024.0;
  const auto n = static_cast<Eigen::Index>(10.0 / kDt);
  Vec v(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double t = static_cast<double>(j) * kDt;
    v[j] = 1e-3 * std::sin(2 * std::numbers::pi * 3.0 * t) + 2e-3 * std::sin(2 * std::numbers::pi * 17.0 * t);
  }
  constexpr double kOneBin = 0.1;  // [Hz]
  CHECK(std::abs(DominantFrequency(v, kDt) - 17.0) <= kOneBin);
  // A quasi-static bump (a half sine over the 10 s): its spectrum peaks at 0 and falls
  // as 1/f^2, so the search returns the lowest frequency, 1 Hz or just above it, where the
  // guideline is the 1-10 Hz value.
  for (Eigen::Index j = 0; j < n; ++j) v[j] = std::sin(std::numbers::pi * static_cast<double>(j) / static_cast<double>(n));
  CHECK(DominantFrequency(v, kDt) < 1.5);
  CHECK(DominantFrequency(v, kDt) >= 1.0);
}

TEST_CASE("a guideline line with decreasing frequencies is refused, naming the key", "[assessment][din4150-3]") {
  Din41503Criteria c;
  c.building_types = {{"x", "", {{10.0, 5e-3}, {5.0, 6e-3}}}};
  CHECK_THROWS_WITH(Validate(c, "b.toml"), Catch::Contains("b.toml: building[0].freq_hz[1]") &&
                                               Catch::Contains("increase"));
  c.building_types = {{"x", "", {{10.0, 5e-3}}}};
  CHECK_THROWS_WITH(Validate(c, "b.toml"), Catch::Contains("at least 2"));
}
