// `railvib tune`, `railvib sensitivity` and the new `railvib screen` columns as a
// user runs them (issue 13), on one Thalys bogie (tests/data/thalys_one_bogie.toml)
// at 300 km/h so that a run takes seconds:
//  - exit status 0 for a converged tune whose constraints hold, 1 when it does not
//    converge or a constraint is violated (with the report of what it reached), 2
//    for usage errors;
//  - the report carries the start elasticities and the paired interval over seeds;
//  - a running-rms tune of k1,d1,k2,d2,m_w moves (issue 13's "frozen run");
//  - sensitivity writes a ranked table, JSON, elasticities.csv with units and
//    tornado plots; screen's summary.csv has the band-max and dynamic-share columns.
#include <catch2/catch.hpp>

#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/csv_rows.hpp"
#include "unit/cli/coarse_screening.hpp"

namespace fs = std::filesystem;
using namespace railvib::test;  // TempDir, Run, ReadFile, Contains, HasNonFinite

namespace {

const std::string kOneBogie = std::string(RAILVIB_TEST_DATA_DIR) + "/thalys_one_bogie.toml";
const std::string kFast = " --vehicle '" + kOneBogie + "' --speeds 300 --distances 10,20 ";

// The number after "key": in a JSON text (the first occurrence).
double JsonNumber(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  REQUIRE(at != std::string::npos);
  return std::stod(json.substr(at + key.size() + 3));
}


// The JSON text without the whitespace between tokens (strings kept as they are),
// so that a test can look for "\"key\":value" whatever the pretty-printing.
std::string Compact(const std::string& json) {
  std::string out;
  bool in_string = false;
  for (std::size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (c == '"' && (i == 0 || json[i - 1] != '\\')) in_string = !in_string;
    if (!in_string && (c == ' ' || c == '\n' || c == '\t' || c == '\r')) continue;
    out += c;
  }
  return out;
}

}  // namespace

TEST_CASE("tune: a converged run with its constraints met exits 0 and reports the interval", "[cli][tune]") {
  const TempDir tmp;
  const Run r = tmp.RunCli("tune" + kFast + "--params k1,d1 --seeds 1,2 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_FALSE(HasNonFinite(r.out));
  const std::string j = Compact(r.out);
  CHECK(Contains(j, "\"converged\":true"));
  CHECK(Contains(j, "\"constraints_met\":true"));
  CHECK(Contains(j, "\"indicator\":\"band-max\""));
  CHECK(Contains(j, "\"start_elasticities\":{\"k1\":"));
  CHECK(Contains(j, "\"significance\":{\"num_seeds\":2"));
  const double lo = JsonNumber(j, "ci_lower_db"), hi = JsonNumber(j, "ci_upper_db");
  const double mean = JsonNumber(j, "change_db");
  CHECK(lo <= mean);
  CHECK(mean <= hi);
  CHECK(Contains(j, "band-max at 300 km/h, 10 m"));
  CHECK(Contains(j, "\"failures\":[]"));
}

TEST_CASE("tune: the table says how the change compares with the seed-to-seed spread", "[cli][tune]") {
  const TempDir tmp;
  const Run r = tmp.RunCli("tune" + kFast + "--params k1,d1 --seeds 1,2");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(Contains(r.out, "elasticities of the objective at the start"));
  CHECK(Contains(r.out, "95% interval"));
  CHECK((Contains(r.out, "NOT significant") || Contains(r.out, "significant")));
  CHECK(Contains(r.out, "ride constraints: met within 0.1%"));
}

TEST_CASE("tune: a run that does not converge exits 1 and shows what it reached", "[cli][tune]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "tuned";
  const Run r = tmp.RunCli("tune" + kFast + "--params k1,d1,m_w --seeds 1 --max-iterations 1 --out '" +
                           dir.string() + "'");
  CHECK(r.exit_code == 1);
  CHECK(Contains(r.err, "did not converge"));
  CHECK(Contains(r.err, "--max-iterations"));
  CHECK(Contains(r.out, "quantity"));  // the before/after table of what it reached
  CHECK(fs::exists(dir / "before_after.csv"));
  CHECK(fs::exists(dir / "tuned_thalys_one_bogie.toml"));
}

TEST_CASE("tune: a ride constraint that cannot be met exits 1 and names it", "[cli][tune]") {
  const TempDir tmp;
  // k1 within x [1/4, 4] cannot lift the car body bounce (1.36 Hz, set by k2) to 3 Hz.
  const Run r = tmp.RunCli("tune" + kFast + "--params k1 --seeds 1 --car-body-hz 3:4");
  CHECK(r.exit_code == 1);
  CHECK(Contains(r.err, "ride constraints not met"));
  CHECK(Contains(r.err, "car body bounce window"));
  CHECK(Contains(r.out, "NOT met"));
}

TEST_CASE("tune: usage errors exit 2", "[cli][tune]") {
  const TempDir tmp;
  const Run bad_indicator = tmp.RunCli("tune" + kFast + "--indicator loudness");
  CHECK(bad_indicator.exit_code == 2);
  CHECK(Contains(bad_indicator.err, "accepted values are ppv, pnorm, running-rms, vdb, kbf, band-max"));
  const Run bad_bands = tmp.RunCli("tune" + kFast + "--bands 7:80");
  CHECK(bad_bands.exit_code == 2);
  CHECK(Contains(bad_bands.err, "lowest = 7"));
  const Run bad_param = tmp.RunCli("tune" + kFast + "--params k1,z9");
  CHECK(bad_param.exit_code == 2);
  CHECK(Contains(bad_param.err, "R_w"));
  const Run dyn_verify = tmp.RunCli("tune" + kFast + "--indicator dynamic-share --verify");
  CHECK(dyn_verify.exit_code == 2);
  CHECK(Contains(dyn_verify.err, "no time-domain counterpart"));
  // What the library refuses by its field name (TuningSetup::...), the CLI names by its flag.
  const Run no_params = tmp.RunCli("tune" + kFast + "--params ,");
  CHECK(no_params.exit_code == 2);
  CHECK(Contains(no_params.err, "error: --params ',': give at least one parameter"));
  CHECK_FALSE(Contains(no_params.err, "TuningSetup"));
  const Run dyn_axle = tmp.RunCli("tune" + kFast + "--indicator dynamic-share --excitation axle-loads");
  CHECK(dyn_axle.exit_code == 2);
  CHECK(Contains(dyn_axle.err, "error: --indicator dynamic-share needs dynamic loads: --excitation full or smooth"));
  CHECK_FALSE(Contains(dyn_axle.err, "TuningSetup"));
  // --verification and --set-verification set --verify's time-domain runs: refused without
  // it, and checked before the tuning starts (a time step above the runs' bound).
  const Run no_verify = tmp.RunCli("tune" + kFast + "--set-verification dt_s=1e-5");
  CHECK(no_verify.exit_code == 2);
  CHECK(Contains(no_verify.err, "add --verify"));
  const Run coarse_dt = tmp.RunCli("tune" + kFast + "--verify --set-verification dt_s=0.01");
  CHECK(coarse_dt.exit_code == 2);
  CHECK(Contains(coarse_dt.err, "--set-verification dt_s=0.01"));
  CHECK(Contains(coarse_dt.err, "outside the allowed range"));
}

TEST_CASE("tune: a running-rms tune of k1,d1,k2,d2,m_w does not freeze", "[cli][tune]") {
  // Issue 13: it stopped after one iteration with every parameter unchanged. The
  // running rms responds to m_w (elasticity about +0.3 at 300 km/h, sensitivity).
  const TempDir tmp;
  const Run r = tmp.RunCli("tune" + kFast + "--params k1,d1,k2,d2,m_w --indicator running-rms --seeds 1,2 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string j = Compact(r.out);
  CHECK(JsonNumber(j, "iterations") > 1);
  const auto at = j.find("\"quantity\":\"m_w (standard)\"");
  REQUIRE(at != std::string::npos);
  const std::string row = j.substr(at);
  const double before = JsonNumber(row, "before"), after = JsonNumber(row, "after");
  CHECK(after < 0.9 * before);  // a lighter wheelset
}

TEST_CASE("sensitivity: ranked table, JSON, CSV with units and tornado plots", "[cli][sensitivity]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "sens";
  const Run r = tmp.RunCli("sensitivity" + kFast + "--seeds 1,2 --indicators band-max,kbf,dynamic-share --out '" +
                           dir.string() + "'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  // The ranking: the unsprung mass first for the band maximum of one Thalys bogie.
  const std::string table = r.out.substr(r.out.find("band-max/N"));
  const std::string first = table.substr(table.find("   1  "), 40);
  CHECK(Contains(first, "m_w (standard)"));
  CHECK(Contains(r.out, "dB per doubling"));
  const std::string csv = ReadFile(dir / "elasticities.csv");
  const std::string header = FirstLine(csv);
  for (const char* col : {"speed_m_per_s", "distance_m", "elasticity_mean", "elasticity_std",
                          "level_change_per_doubling_db", "parameter_si_unit", "elasticity_seed_1",
                          "elasticity_seed_2"})
    CHECK(Contains(header, col));
  // 9 parameters x 3 indicators x 2 distances, plus the header.
  std::stringstream ss(csv);
  std::string line;
  int rows = 0;
  while (std::getline(ss, line))
    if (!line.empty()) ++rows;
  CHECK(rows == 1 + 9 * 3 * 2);
  for (const char* png : {"tornado_band-max.png", "tornado_kbf.png", "tornado_dynamic-share.png"}) {
    INFO(png);
    CHECK(fs::exists(dir / png));
    CHECK(fs::file_size(dir / png) > 1000);
  }

  const Run j = tmp.RunCli("sensitivity" + kFast + "--seeds 1 --params k1,m_w --indicators band-max --json");
  INFO(j.err);
  REQUIRE(j.exit_code == 0);
  CHECK_FALSE(HasNonFinite(j.out));
  CHECK(Contains(Compact(j.out), "\"ranking\":[\"m_w (standard)\",\"k1 (standard)\"]"));
  CHECK(Contains(Compact(j.out), "\"elasticity_per_seed\":["));
}

TEST_CASE("sensitivity: usage errors exit 2", "[cli][sensitivity]") {
  const TempDir tmp;
  const Run r = tmp.RunCli("sensitivity" + kFast + "--types trailer");
  CHECK(r.exit_code == 2);
  CHECK(Contains(r.err, "no bogie type 'trailer'"));
  const Run t = tmp.RunCli("sensitivity" + kFast + "--track-params k_z");
  CHECK(t.exit_code == 2);
  CHECK(Contains(t.err, "k_p, d_p, m_s, k_b, d_b"));
}

TEST_CASE("screen: band-max and the dynamic share in the table, summary.csv and JSON", "[cli][screen]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "scr";
  const Run r = tmp.RunCli("screen --vehicle '" + kOneBogie + "' --speed 300 --distances 10,20 --out '" +
                           dir.string() + "'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(Contains(r.out, "band max [dB] @Hz"));
  CHECK(Contains(r.out, "dyn. share"));
  const std::string header = FirstLine(ReadFile(dir / "summary.csv"));
  for (const char* col : {"band_max_level_db_re_1e-9_m_per_s", "band_max_centre_hz", "band_range_lowest_hz",
                          "dynamic_share_fraction", "kb_fmax_m_per_s", "vdb"})
    CHECK(Contains(header, col));
  const Run j = tmp.RunCli("screen --vehicle '" + kOneBogie + "' --speed 300 --distances 10 --bands 16:63 --json");
  REQUIRE(j.exit_code == 0);
  CHECK(Contains(Compact(j.out), "\"band_range_lowest_hz\":16"));
  const double share = JsonNumber(j.out, "dynamic_share_fraction");
  CHECK(share > 0.0);
  CHECK(share < 1.0);
  const double hz = JsonNumber(j.out, "band_max_centre_hz");
  CHECK(hz >= 16.0);
  CHECK(hz <= 63.0);
}

// A band the screening cannot resolve (below 1e-6 of the receiver's PPV) has no level in
// bands.csv (an empty cell) or the JSON (null); the others have one. The moving axle loads
// alone at 150 km/h, 10 m: their quasi-static field falls like e^{-omega d / v}, about
// e^{-7.5} = 5e-4 at 5 Hz (resolved) and e^{-30} at 20 Hz (round-off); the sleepers'
// passage at v / L = 69 Hz lifts the 63 Hz band again.
TEST_CASE("screen: bands below the screening's resolution have no level in bands.csv and the JSON", "[cli][screen]") {
  constexpr double kResolution = 1e-6;  // screening::kBandResolutionFraction [-]
  const TempDir tmp;
  const fs::path dir = tmp.path() / "scr";
  const std::string run = "screen --vehicle '" + kOneBogie + "' --excitation axle-loads --distances 10";
  const Run r = tmp.RunCli(run + " --out '" + dir.string() + "'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto summary = Rows(ReadFile(dir / "summary.csv"));
  REQUIRE(summary.size() == 1);
  const double ppv = std::stod(summary[0].at("ppv_m_per_s"));
  std::map<std::string, std::string> level_at;
  for (const auto& row : Rows(ReadFile(dir / "bands.csv"))) {
    const double rms = std::stod(row.at("rms_m_per_s"));
    const bool resolved = rms > 0.0 && rms >= kResolution * ppv;
    const std::string& level = row.at("level_db_re_1e-9_m_per_s");
    INFO(row.at("band_nominal_hz") << " Hz: rms " << rms << ", level '" << level << "'");
    CHECK(level.empty() == !resolved);
    level_at[row.at("band_nominal_hz")] = level;
  }
  CHECK_FALSE(level_at.at("5").empty());
  CHECK(level_at.at("20").empty());
  CHECK_FALSE(level_at.at("63").empty());
  const Run j = tmp.RunCli(run + " --json");
  REQUIRE(j.exit_code == 0);
  CHECK(Contains(Compact(j.out), "\"level_db_re_1e-9_m_per_s\":null"));
  CHECK_FALSE(HasNonFinite(j.out));
}

// The screening's numerical settings are data in tune and sensitivity too (issue 17): the
// settings preset (--screening) and its overrides (--set-screening), as in screen and
// verify. The same settings from a file and from flags give the same run, which differs
// from the default settings' run; a bad override fails before any computation.
TEST_CASE("tune and sensitivity: --screening and --set-screening set the screening's settings",
          "[cli][tune][settings]") {
  const TempDir tmp;
  // The JSON without its wall time ("seconds": ...), the one field that differs between runs.
  const auto without_seconds = [](const std::string& json) {
    return std::regex_replace(json, std::regex("\"seconds\": *[-+0-9.eE]+"), "\"seconds\": X");
  };
  // A coarser band limit (50 Hz at 128 Hz sampling), a setting every result feels (the
  // band-max range, checked against it, then 8-40 Hz).
  const std::string flags = kCoarseScreeningFlags;
  const std::string from_file = " --screening '" + WriteCoarseScreening(tmp).string() + "'";

  const std::string sens = "sensitivity --vehicle '" + kOneBogie +
                           "' --speeds 300 --distances 10 --seeds 1 --params k1 --indicators ppv --bands 8:40 --json";
  const std::string tune =
      "tune" + kFast + "--params k1 --seeds 1 --max-iterations 1 --indicator ppv --bands 8:40 --json";
  for (const std::string& run : {sens, tune}) {
    INFO(run);
    const Run by_flags = tmp.RunCli(run + flags), by_file = tmp.RunCli(run + from_file), plain = tmp.RunCli(run);
    // tune: one iteration may end unconverged (exit 1) with its report printed all the same.
    for (const Run* r : {&by_flags, &by_file, &plain}) REQUIRE((r->exit_code == 0 || r->exit_code == 1));
    CHECK_FALSE(HasNonFinite(by_flags.out));
    CHECK(without_seconds(by_flags.out) == without_seconds(by_file.out));
    CHECK(without_seconds(by_flags.out) != without_seconds(plain.out));
  }
  for (const std::string command : {"tune", "sensitivity"}) {
    const Run bad = tmp.RunCli(command + " --set-screening record_lead_per_distance=-1");
    CHECK(bad.exit_code == 2);
    CHECK(Contains(bad.err, "error: --set-screening 'record_lead_per_distance=-1' (screening settings built-in "
                            "preset 'default'"));
    CHECK(Contains(bad.err, "[0, inf)"));
    const Run unknown = tmp.RunCli(command + " --screening coarse");
    CHECK(unknown.exit_code == 2);
    CHECK(Contains(unknown.err, "unknown screening preset 'coarse'"));
  }
}
