// Criteria specs, the FTA table, the evaluation of each standard on a receiver's
// metrics, and the criteria files (assessment/criterion.hpp, io/criteria_loader.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "railvib/assessment/criterion.hpp"
#include "railvib/io/criteria_loader.hpp"

using namespace railvib;
using namespace railvib::assessment;
using Catch::Matchers::WithinRel;

namespace {

constexpr double kRoundOff = 1e-12;

ReceiverMetrics Metrics() {
  ReceiverMetrics m;
  m.ppv = 6e-3;
  m.dominant_frequency = 30.0;
  m.kb_fmax = 0.15e-3;
  m.kb_cycle_maxima = {0.15e-3};
  m.weighted_velocity = StatisticalMaximumOf({0.2e-3});
  m.vdb = 73.0;
  return m;
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace

TEST_CASE("every built-in criteria file loads and cites its source", "[assessment][criteria]") {
  const CriteriaSet set = io::LoadCriteria();
  for (const auto* s : {&set.ns8176.source, &set.din4150_2.source, &set.din4150_3.source, &set.fta.source})
    CHECK(s->find("Table") != std::string::npos);
  CHECK(set.din4150_2.categories.size() == 5);
  CHECK(set.din4150_3.building_types.size() == 3);
  const auto& r = FindCategory(set.fta, "residential");
  CHECK(FtaLimit(r, EventFrequency::kFrequent) == 72.0);
  CHECK(FtaLimit(r, EventFrequency::kOccasional) == 75.0);
  CHECK(FtaLimit(r, EventFrequency::kInfrequent) == 80.0);
}

TEST_CASE("criteria specs are parsed against the tables, errors name the wrong part", "[assessment][criteria]") {
  const CriteriaSet set = io::LoadCriteria();
  const auto s = ParseCriterion("din4150-2:residential:night", set);
  CHECK(s.standard == Standard::kDin41502);
  CHECK(s.category == "residential");
  CHECK(s.period == DayPeriod::kNight);
  CHECK(ParseCriterion("fta:institutional:occasional", set).events == EventFrequency::kOccasional);
  CHECK_THROWS_WITH(ParseCriterion("din4150-2:residential", set),
                    Catch::Contains("criterion 'din4150-2:residential'") && Catch::Contains("CATEGORY:day|night"));
  CHECK_THROWS_WITH(ParseCriterion("iso2631:x", set), Catch::Contains("ns8176, din4150-2, din4150-3, fta"));
  CHECK_THROWS_WITH(ParseCriterion("ns8176:E", set), Catch::Contains("A, B, C, D"));
  CHECK_THROWS_WITH(ParseCriterion("fta:residential:often", set), Catch::Contains("frequent, occasional, infrequent"));
}

TEST_CASE("each standard's evaluation compares the metric its standard defines", "[assessment][criteria]") {
  const CriteriaSet set = io::LoadCriteria();
  const ReceiverMetrics m = Metrics();
  {
    const auto r = Evaluate(ParseCriterion("ns8176:C", set), set, m, 0.0);
    CHECK(r.metric == "v_w95");
    CHECK(r.value == 0.2e-3);
    CHECK(r.limit == 0.3e-3);
    CHECK(r.pass);
    CHECK(r.vibration_class == "C");
    CHECK_FALSE(Evaluate(ParseCriterion("ns8176:B", set), set, m, 0.0).pass);
  }
  {
    // Night, residential: A_u 0.1 < KB_Fmax 0.15 <= A_o 0.2 mm/s, so KB_FTr decides:
    // 40 passages: sqrt(40 * 30 / 28800) * 0.15 = 0.0306 mm/s <= A_r 0.05: met;
    // 200 passages: 0.0685 mm/s > 0.05: not met.
    const auto spec = ParseCriterion("din4150-2:residential:night", set);
    const auto a = Evaluate(spec, set, m, 40.0);
    CHECK(a.metric == "KB_FTr");
    CHECK_THAT(a.value, WithinRel(0.15e-3 * std::sqrt(1200.0 / 28800.0), kRoundOff));
    CHECK(a.limit == 0.05e-3);
    CHECK(a.pass);
    CHECK_FALSE(Evaluate(spec, set, m, 200.0).pass);
    // By day KB_Fmax 0.15 <= A_u 0.15: met on KB_Fmax alone.
    const auto d = Evaluate(ParseCriterion("din4150-2:residential:day", set), set, m, 200.0);
    CHECK(d.pass);
    CHECK(d.metric == "KB_Fmax");
    CHECK(d.reason == "KB_Fmax <= A_u");
  }
  {
    // PPV 6 mm/s at 30 Hz, dwellings: guideline 10 mm/s; sensitive: 3 + 0.5 * 5 = 5.5 mm/s.
    const auto d = Evaluate(ParseCriterion("din4150-3:dwellings", set), set, m, 0.0);
    CHECK(d.pass);
    CHECK_THAT(d.limit, WithinRel(10e-3, kRoundOff));
    const auto s = Evaluate(ParseCriterion("din4150-3:sensitive", set), set, m, 0.0);
    CHECK_FALSE(s.pass);
    CHECK_THAT(s.limit, WithinRel(5.5e-3, kRoundOff));
  }
  {
    // L_v 73 VdB, residential: frequent 72 fails, occasional 75 passes.
    const auto f = Evaluate(ParseCriterion("fta:residential:frequent", set), set, m, 0.0);
    CHECK(f.in_vdb);
    CHECK_FALSE(f.pass);
    CHECK(Evaluate(ParseCriterion("fta:residential:occasional", set), set, m, 0.0).pass);
  }
}

TEST_CASE("a user's criteria file replaces its standard's table, and bad files name file, key and range",
          "[assessment][criteria][io]") {
  const std::string good = WriteTemp("railvib_test_fta_criteria.toml",
                                     "kind = \"criteria\"\nstandard = \"fta\"\nsource = \"my office, Table 1\"\n"
                                     "[[category]]\nname = \"lab\"\nfrequent_vdb = 60\noccasional_vdb = 62\n"
                                     "infrequent_vdb = 64\n");
  const CriteriaSet set = io::LoadCriteria({good});
  CHECK(set.fta.source == "my office, Table 1");
  REQUIRE(set.fta.categories.size() == 1);
  CHECK(FtaLimit(set.fta.categories[0], EventFrequency::kInfrequent) == 64.0);
  CHECK(set.din4150_2.categories.size() == 5);  // the other tables stay built-in
  CHECK_THROWS_WITH(io::LoadCriteria({good, good}), Catch::Contains("a second file for standard fta"));

  const std::string bad_range = WriteTemp(
      "railvib_test_bad_range.toml",
      "kind = \"criteria\"\nstandard = \"ns8176\"\nsource = \"x, Table 1\"\n[[class]]\nname = \"A\"\n"
      "max_v_w95_m_per_s = -0.1\n");
  CHECK_THROWS_WITH(io::LoadCriteria({bad_range}), Catch::Contains(bad_range + ": class[0].max_v_w95_m_per_s = -0.1") &&
                                                       Catch::Contains("(0, inf) m/s"));
  const std::string unknown = WriteTemp(
      "railvib_test_unknown_key.toml",
      "kind = \"criteria\"\nstandard = \"ns8176\"\nsource = \"x, Table 1\"\n[[class]]\nname = \"A\"\n"
      "max_v_w95_mm_per_s = 0.1\n");
  CHECK_THROWS_WITH(io::LoadCriteria({unknown}), Catch::Contains("class[0].max_v_w95_mm_per_s: unknown key"));
  const std::string no_source =
      WriteTemp("railvib_test_no_source.toml", "kind = \"criteria\"\nstandard = \"fta\"\n[[category]]\nname = \"x\"\n");
  CHECK_THROWS_WITH(io::LoadCriteria({no_source}), Catch::Contains("source"));
  CHECK_THROWS_WITH(io::LoadCriteria({"/nonexistent/criteria.toml"}), Catch::Contains("does not exist"));
  for (const auto& f : {good, bad_range, unknown, no_source}) std::filesystem::remove(f);
}
