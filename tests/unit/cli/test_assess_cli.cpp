// `railvib screen --assess` as a user runs it (issue 19, metrics), on a one-bogie vehicle
// so that a run takes about a second:
//  - the table, --json and assessment.csv carry every criterion at every receiver, with
//    units in the column names, the sources of the criteria, and values that agree with
//    the indicators of summary.csv and with their own definitions (v_w95 = mean + 1.8 sd,
//    the verdict = value <= limit);
//  - a user's criteria file replaces a built-in table;
//  - bad specs, files and option combinations exit 2 naming what is wrong.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/csv_rows.hpp"

namespace fs = std::filesystem;
using namespace railvib::test;  // TempDir, Run, ReadFile, Contains, HasNonFinite, Rows

namespace {

const std::string kOneBogie = std::string(RAILVIB_TEST_DATA_DIR) + "/thalys_one_bogie.toml";
const std::string kAllCriteria =
    "--assess ns8176:C,din4150-2:residential:night,din4150-3:dwellings,fta:residential:frequent --passages 40";


double Num(const std::map<std::string, std::string>& row, const std::string& column) {
  const auto it = row.find(column);
  REQUIRE(it != row.end());
  REQUIRE_FALSE(it->second.empty());
  return std::stod(it->second);
}

// CSV numbers are written round-trip exact; the JSON and CSV of one run hold the same doubles.
constexpr double kSameNumber = 1e-12;  // relative

}  // namespace

TEST_CASE("screen --assess reports every criterion in the table, JSON and assessment.csv", "[cli][assess]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "out";
  const std::string base = "screen --vehicle '" + kOneBogie + "' --speed 100 --distances 10,20 --realisations 3 " +
                           kAllCriteria;
  const Run r = tmp.RunCli(base + " --json --out '" + dir.string() + "'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  // Not HasNonFinite: "dominant" holds "nan"; a non-finite JSON number follows ": ".
  for (const char* bad : {": nan", ": -nan", ": inf", ": -inf", ": NaN"}) CHECK_FALSE(Contains(r.out, bad));
  CHECK(Contains(r.out, "\"assessment\": ["));
  CHECK(Contains(r.out, "\"criteria_sources\""));
  CHECK(Contains(r.out, "DIN 4150-2:1999-06, Table 1"));
  CHECK(Contains(r.out, "\"v_w95_m_per_s\""));

  REQUIRE(fs::exists(dir / "assessment.csv"));
  const auto rows = Rows(ReadFile(dir / "assessment.csv"));
  const auto summary = Rows(ReadFile(dir / "summary.csv"));
  REQUIRE(rows.size() == 2 * 4);  // 2 receivers x 4 criteria
  REQUIRE(summary.size() == 2);
  for (const auto& row : rows) {
    INFO(row.at("criterion") << " at " << row.at("distance_m") << " m");
    const auto& s = summary[row.at("distance_m") == summary[0].at("distance_m") ? 0 : 1];
    REQUIRE(row.at("distance_m") == s.at("distance_m"));
    // The metrics are the summary's indicators, not a second computation of them.
    CHECK_THAT(Num(row, "ppv_m_per_s"), Catch::Matchers::WithinRel(Num(s, "ppv_m_per_s"), kSameNumber));
    CHECK_THAT(Num(row, "kb_fmax_m_per_s"), Catch::Matchers::WithinRel(Num(s, "kb_fmax_m_per_s"), kSameNumber));
    CHECK_THAT(Num(row, "vdb"), Catch::Matchers::WithinRel(Num(s, "vdb"), kSameNumber));
    // NS 8176's statistical maximum over the 3 realisations.
    CHECK(Num(row, "realisations") == 3.0);
    CHECK_THAT(Num(row, "v_w95_m_per_s"),
               Catch::Matchers::WithinRel(Num(row, "v_w_mean_m_per_s") + 1.8 * Num(row, "v_w_std_m_per_s"), 1e-9));
    CHECK(Num(row, "v_w_std_m_per_s") > 0.0);  // the realisations differ
    CHECK(Num(row, "dominant_frequency_hz") >= 1.0);
    const bool vdb = row.at("standard") == "fta";
    const double value = Num(row, vdb ? "value_vdb" : "value_m_per_s");
    const double limit = Num(row, vdb ? "limit_vdb" : "limit_m_per_s");
    CHECK(row.at("pass") == (value <= limit ? "pass" : "fail"));
    CHECK_FALSE(row.at("criteria_source").empty());
    if (row.at("standard") == "din4150-2") {
      CHECK(Num(row, "a_u_m_per_s") == 0.1e-3);
      CHECK(Num(row, "passages") == 40.0);
      // One cycle per passage (a record of a few seconds): KB_FTr = KB_FTi sqrt(40 x 30 s / 8 h),
      // KB_FTi = KB_Fmax or 0 when at or below the 0.1 mm/s floor.
      const double kbf = Num(row, "kb_fmax_m_per_s");
      const double expected = kbf > 0.1e-3 ? kbf * std::sqrt(40.0 * 30.0 / 28800.0) : 0.0;
      CHECK_THAT(Num(row, "kb_ftr_m_per_s"), Catch::Matchers::WithinRel(expected, 1e-9));
    }
    if (row.at("standard") == "ns8176") {
      CHECK_THAT(value, Catch::Matchers::WithinRel(Num(row, "v_w95_m_per_s"), kSameNumber));
      CHECK(limit == 0.3e-3);
    }
    if (row.at("standard") == "din4150-3") CHECK_THAT(value, Catch::Matchers::WithinRel(Num(s, "ppv_m_per_s"), kSameNumber));
  }

  // The printed table has the section, with the verdicts and the sources.
  const Run t = tmp.RunCli(base);
  REQUIRE(t.exit_code == 0);
  CHECK(Contains(t.out, "assessment"));
  CHECK(Contains(t.out, "din4150-3:dwellings"));
  CHECK(Contains(t.out, "no building transfer"));
  CHECK(Contains(t.out, "NS 8176:2005, Table 1"));
}

TEST_CASE("screen --criteria FILE replaces the built-in table of its standard", "[cli][assess]") {
  const TempDir tmp;
  const fs::path strict = tmp.path() / "strict_fta.toml", lax = tmp.path() / "lax_fta.toml";
  auto write = [](const fs::path& p, double vdb) {
    std::ofstream(p) << "kind = \"criteria\"\nstandard = \"fta\"\nsource = \"test office, Table 9\"\n"
                     << "[[category]]\nname = \"lab\"\nfrequent_vdb = " << vdb << "\noccasional_vdb = " << vdb
                     << "\ninfrequent_vdb = " << vdb << "\n";
  };
  write(strict, 1.0);
  write(lax, 199.0);
  const std::string base = "screen --vehicle '" + kOneBogie + "' --speed 100 --distances 10 --json --assess fta:lab:frequent";
  const Run a = tmp.RunCli(base + " --criteria '" + strict.string() + "'");
  INFO(a.err);
  REQUIRE(a.exit_code == 0);
  CHECK(Contains(a.out, "\"pass\": false"));
  CHECK(Contains(a.out, "test office, Table 9"));
  const Run b = tmp.RunCli(base + " --criteria '" + lax.string() + "'");
  REQUIRE(b.exit_code == 0);
  CHECK(Contains(b.out, "\"pass\": true"));
  // Without the file the category "lab" does not exist in the built-in table.
  const Run c = tmp.RunCli(base);
  CHECK(c.exit_code == 2);
  CHECK(Contains(c.output(), "high-sensitivity, residential, institutional"));
}

TEST_CASE("bad --assess, --criteria and --passages exit 2 naming what is wrong", "[cli][assess]") {
  const TempDir tmp;
  const std::string base = "screen --vehicle '" + kOneBogie + "' --speed 100 --distances 10";
  struct Bad {
    std::string args, message;
  };
  const fs::path bad_file = tmp.path() / "bad.toml";
  std::ofstream(bad_file) << "kind = \"criteria\"\nstandard = \"din4150-3\"\nsource = \"x, Table 1\"\n"
                          << "interpolation = \"cubic\"\n";
  for (const Bad& b : std::vector<Bad>{
           {"--assess din4150-2:residential:night", "needs --passages"},
           {"--assess din4150-3:castle", "commercial, dwellings, sensitive"},
           {"--assess ns8176", "the form is ns8176:CLASS"},
           {"--assess fta:residential:often", "frequent, occasional, infrequent"},
           {"--passages 10", "give --assess"},
           {"--assess ns8176:C --passages 10", "din4150-2 criteria only"},
           {"--assess din4150-2:residential:night --passages 1000", "the allowed range is [0, 960]"},
           {"--criteria '" + bad_file.string() + "'", "without --assess"},
           {"--assess din4150-3:dwellings --criteria '" + bad_file.string() + "'", "interpolation"},
           {"--assess din4150-3:dwellings --criteria /nonexistent.toml", "does not exist"},
       }) {
    const Run r = tmp.RunCli(base + " " + b.args);
    INFO(b.args << "\n" << r.output());
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.output(), b.message));
  }
  const Run help = tmp.RunCli("screen --help");
  CHECK(help.exit_code == 0);
  CHECK(Contains(help.output(), "--assess"));
  CHECK(Contains(help.output(), "--criteria"));
  CHECK(Contains(help.output(), "--passages"));
}

TEST_CASE("preset check validates criteria files, built-in and a user's", "[cli][assess]") {
  const TempDir tmp;
  for (const char* standard : {"ns8176", "din4150-2", "din4150-3", "fta"}) {
    const Run r = tmp.RunCli(std::string("preset check '") + RAILVIB_SOURCE_DIR + "/presets/criteria/" + standard +
                             ".toml'");
    INFO(r.output());
    CHECK(r.exit_code == 0);
    CHECK(Contains(r.out, std::string("valid criteria file for standard ") + standard));
  }
  const fs::path bad = tmp.path() / "bad_din.toml";
  std::ofstream(bad) << "kind = \"criteria\"\nstandard = \"din4150-2\"\nsource = \"x, Table 1\"\ncycle_s = 0\n"
                     << "cycle_maximum_floor_m_per_s = 1e-4\nday_assessment_time_s = 57600\n"
                     << "night_assessment_time_s = 28800\n";
  const Run r = tmp.RunCli("preset check '" + bad.string() + "'");
  CHECK(r.exit_code == 2);
  CHECK(Contains(r.output(), bad.string() + ": cycle_s = 0"));
  CHECK(Contains(r.output(), "(0, inf) s"));
}

TEST_CASE("verify --assess assesses every path's receivers, and the paths' metrics agree", "[cli][assess][verify]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "ver";
  const Run r = tmp.RunCli("verify --vehicle '" + kOneBogie +
                           "' --speed 100 --flexible-length 30 --distances 10 --excitation axle-loads --quiet --json"
                           " --assess ns8176:C,din4150-3:dwellings,fta:residential:frequent --out '" + dir.string() + "'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(Contains(r.out, "\"criteria_sources\""));
  const auto rows = Rows(ReadFile(dir / "assessment.csv"));
  const auto summary = Rows(ReadFile(dir / "summary.csv"));
  REQUIRE(rows.size() == 3 * summary.size());  // 3 criteria per path and receiver
  std::map<std::string, double> v_w95;
  for (const auto& row : rows) {
    INFO(row.at("path") << " " << row.at("criterion"));
    CHECK(Num(row, "realisations") == 1.0);
    CHECK(Num(row, "v_w_std_m_per_s") == 0.0);  // one passage
    bool found = false;
    for (const auto& s : summary)
      if (s.at("path") == row.at("path")) {
        found = true;
        CHECK_THAT(Num(row, "ppv_m_per_s"), Catch::Matchers::WithinRel(Num(s, "ppv_m_per_s"), kSameNumber));
      }
    CHECK(found);
    v_w95[row.at("path")] = Num(row, "v_w95_m_per_s");
  }
  REQUIRE(v_w95.count("time_domain"));
  REQUIRE(v_w95.count("screening_section"));
  // The time domain and the screening of the same loads on the same section agree on v_w
  // as they agree on PPV (test_verify_cli: axle loads, within 5 %); v_w is a 1-s rms of
  // the weighted record, so it agrees at least as well.
  constexpr double kPathAgreement = 0.05;
  CHECK_THAT(v_w95["time_domain"], Catch::Matchers::WithinRel(v_w95["screening_section"], kPathAgreement));
}
