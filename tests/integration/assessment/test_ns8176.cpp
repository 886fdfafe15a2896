// NS 8176 statistical maximum and vibration class (assessment/ns8176.hpp).
#include <catch2/catch.hpp>

#include "railvib/assessment/ns8176.hpp"
#include "railvib/io/criteria_loader.hpp"

using namespace railvib;
using namespace railvib::assessment;
using Catch::Matchers::WithinRel;

namespace {
constexpr double kRoundOff = 1e-12;  // relative, a few operations in double
}

TEST_CASE("v_w,95 = mean + 1.8 sigma with the sample standard deviation", "[assessment][ns8176]") {
  // {1, 2, 3} x 0.1 mm/s: mean 0.2 mm/s, sigma (n - 1) = 0.1 mm/s, v_w95 = 0.38 mm/s.
  const auto s = StatisticalMaximumOf({0.1e-3, 0.2e-3, 0.3e-3});
  CHECK(s.num_passages == 3);
  CHECK_THAT(s.mean, WithinRel(0.2e-3, kRoundOff));
  CHECK_THAT(s.std_dev, WithinRel(0.1e-3, kRoundOff));
  CHECK_THAT(s.v_w95, WithinRel(0.38e-3, kRoundOff));
  // One passage: no spread, v_w95 is that passage's v_w.
  const auto one = StatisticalMaximumOf({0.25e-3});
  CHECK(one.std_dev == 0.0);
  CHECK(one.v_w95 == 0.25e-3);
  CHECK_THROWS_WITH(StatisticalMaximumOf({}), Catch::Contains("no passages"));
}

TEST_CASE("the vibration class is the first whose limit holds v_w,95", "[assessment][ns8176]") {
  const CriteriaSet set = io::LoadCriteria();
  const auto& c = set.ns8176;
  REQUIRE(c.classes.size() == 4);
  CHECK(VibrationClass(c, 0.05e-3) == "A");
  CHECK(VibrationClass(c, 0.10e-3) == "A");  // the limit itself is in the class
  CHECK(VibrationClass(c, 0.12e-3) == "B");
  CHECK(VibrationClass(c, 0.29e-3) == "C");
  CHECK(VibrationClass(c, 0.59e-3) == "D");
  CHECK(VibrationClass(c, 0.61e-3).empty());  // above D
  CHECK(ClassLimit(c, "C") == 0.30e-3);
  CHECK_THROWS_WITH(ClassLimit(c, "E"), Catch::Contains("A, B, C, D"));
}

TEST_CASE("a class table whose limits do not increase is refused, naming the key", "[assessment][ns8176]") {
  Ns8176Criteria c{"test", {{"A", 0.2e-3}, {"B", 0.1e-3}}};
  CHECK_THROWS_WITH(Validate(c, "t.toml"), Catch::Contains("t.toml: class[1].max_v_w95_m_per_s") &&
                                                Catch::Contains("previous class"));
  c.classes = {{"A", -1.0}};
  CHECK_THROWS_WITH(Validate(c, "t.toml"), Catch::Contains("(0, inf) m/s"));
}
