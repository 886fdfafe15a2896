// `railvib verify` and `railvib tune --verify` as a user runs them (issues 5 and 6),
// on a one-bogie vehicle (tests/data/thalys_one_bogie.toml) so that a passage takes
// seconds:
//  - verify --out writes every output issue 5 names, with units in the column
//    names, the ballast force at every sleeper of the flexible section, and
//    records that agree with statics (the sleepers carry the axle load);
//  - `railvib fit` reads verify's summary.csv directly;
//  - tune --verify reports both paths' levels before and after, over the same seeds, with
//    the same paired interval, and a verdict.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"

namespace fs = std::filesystem;
using namespace railvib::test;  // TempDir, Run, ReadFile, Contains, HasNonFinite

namespace {

const std::string kOneBogie = std::string(RAILVIB_TEST_DATA_DIR) + "/thalys_one_bogie.toml";

std::vector<std::string> SplitLine(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line))
    if (!line.empty()) out.push_back(line);
  return out;
}

// The number after "key": in a JSON text (the first occurrence).
double JsonNumber(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  REQUIRE(at != std::string::npos);
  return std::stod(json.substr(at + key.size() + 3));
}

}  // namespace

TEST_CASE("verify --out writes every output of issue 5, and the sleepers carry the axle load", "[cli][verify]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "ver";
  // 30 m flexible section: 51 sleepers at 0.6 m, x = -15 .. 15 m.
  const Run r = tmp.RunCli("verify --vehicle '" + kOneBogie +
                           "' --speed 100 --flexible-length 30 --distances 10,20,40 --excitation axle-loads"
                           " --quiet --json --plot --ballast-forces --out '" + dir.string() + "'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_FALSE(HasNonFinite(r.out));
  CHECK(JsonNumber(r.out, "loss_of_contact_events") == 0.0);  // constant loads have no contact to lose
  // The tidy format (issue 14): the screening's records are rows of time_histories.csv
  // with path screening/screening_section; ballast forces only with --ballast-forces.
  for (const char* f : {"summary.csv", "bands.csv", "time_histories.csv", "ground_spectra.csv", "contact_forces.csv",
                        "ballast_forces.csv", "static_state.csv", "manifest.json", "time_histories.png",
                        "spectra.png", "screening_settings.toml", "verification_settings.toml"})
    CHECK(fs::exists(dir / f));
  // The run's settings as run, presets that read back (the flag's section length in them).
  CHECK(tmp.RunCli("preset check '" + (dir / "screening_settings.toml").string() + "'").exit_code == 0);
  CHECK(tmp.RunCli("preset check '" + (dir / "verification_settings.toml").string() + "'").exit_code == 0);
  CHECK(Contains(ReadFile(dir / "verification_settings.toml"), "flexible_length_m = 30"));

  const auto ballast = Lines(ReadFile(dir / "ballast_forces.csv"));
  const auto contact = Lines(ReadFile(dir / "contact_forces.csv"));
  REQUIRE(ballast.size() > 2);
  const auto header = SplitLine(ballast.front());
  constexpr std::size_t kFlexibleSleepers = 51;
  // The case key (9 columns) and path before time_s.
  constexpr std::size_t kTimeColumn = 10;
  REQUIRE(header.size() == kTimeColumn + 1 + kFlexibleSleepers);
  CHECK(header[kTimeColumn] == "time_s");
  CHECK(header[kTimeColumn + 1] == "ballast_force_x-15m_N");
  CHECK(header[kTimeColumn + 1 + kFlexibleSleepers / 2] == "ballast_force_x0m_N");
  CHECK(header.back() == "ballast_force_x15m_N");
  CHECK(ballast.size() == contact.size());  // one row per record in both

  // The bogie's centre is 4.075 m behind the nose, which passes x = 0 at t = 0: at
  // t = 4.075 m / v both wheels (+-1.5 m) and their deflection bowls (a few metres)
  // are well inside the section, so the one-rail ballast forces sum to the two
  // wheel loads, i.e. the axle load N = PPV / (PPV/N). What remains is the inertia
  // of the rail, sleepers and foundation masses under a load moving at 28 m/s,
  // about 1e-3 of N here: 1 % is a clear margin that still catches a missing
  // sleeper (each carries up to ~25 % of a wheel load) or a doubled rail.
  constexpr double kStaticSumTolerance = 0.01;
  const double axle_load = JsonNumber(r.out, "axle_load_N");
  const double t_centre = 4.075 / (100.0 / 3.6);
  double best_dt = 1e9, sum = 0.0;
  for (std::size_t i = 1; i < ballast.size(); ++i) {
    const auto row = SplitLine(ballast[i]);
    REQUIRE(row.size() == header.size());
    const double t = std::stod(row[kTimeColumn]);
    if (std::abs(t - t_centre) < best_dt) {
      best_dt = std::abs(t - t_centre);
      sum = 0.0;
      for (std::size_t j = kTimeColumn + 1; j < row.size(); ++j) sum += std::stod(row[j]);
    }
  }
  REQUIRE(best_dt < 0.01);
  CHECK(sum == Approx(axle_load).epsilon(kStaticSumTolerance));

  const auto summary = Lines(ReadFile(dir / "summary.csv"));
  // header + three receivers of each path: time_domain, screening, screening_section
  REQUIRE(summary.size() == 10);
  CHECK(Contains(summary.front(), "case_index,vehicle,site,overrides,excitation,seed,profile,speed_m_per_s,speed_kmh,"
                                  "path,distance_m,axle_load_N,ppv_m_per_s"));

  // railvib fit reads it as it is: one group (this vehicle at 100 km/h), three points.
  const Run fit = tmp.RunCli("fit --in '" + (dir / "summary.csv").string() + "'");
  INFO(fit.err);
  CHECK(fit.exit_code == 0);
  CHECK(Contains(fit.out, "thalys_one_bogie 100 km/h"));
}

TEST_CASE("tune --verify runs both vehicles in the time domain at every seed and reports the same interval",
          "[cli][verify][tune]") {
  const TempDir tmp;
  const Run r = tmp.RunCli("tune --vehicle '" + kOneBogie +
                           "' --params k1 --speeds 300 --distances 10,20 --seeds 1,2 --indicator ppv --verify"
                           " --quiet --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_FALSE(HasNonFinite(r.out));
  CHECK(Contains(r.out, "\"verification\""));
  CHECK(Contains(r.out, "\"confirmed\""));
  // The same paired interval over the same two seeds, for both paths of the runs.
  CHECK(Contains(r.out, "\"time_domain\": {\n"));
  CHECK(Contains(r.out, "\"screening_same_runs\": {\n"));
  CHECK(JsonNumber(r.out.substr(r.out.find("\"time_domain\"")), "num_seeds") == 2);
  CHECK(Contains(r.out, "ppv/N time domain at 300 km/h, 10 m"));
  // The time-domain PPV/N is a positive level of the same order as the screening's.
  const double td = JsonNumber(r.out.substr(r.out.find("ppv/N time domain at 300 km/h, 10 m")), "before");
  const double scr = JsonNumber(r.out.substr(r.out.find("\"quantity\": \"ppv/N at 300 km/h, 10 m\"")), "before");
  CHECK(td > 0.0);
  // Measured ratio 1.01 at 10 m and 20 m (issue 5's agreement); a factor 2 either way
  // would be a wiring fault (the wrong vehicle, receiver or normalisation).
  constexpr double kSameOrderFactor = 2.0;
  CHECK(td / scr < kSameOrderFactor);
  CHECK(scr / td < kSameOrderFactor);
  // The screening of the verification runs is the tuning's screening of the same
  // seeds and vehicles, possibly on a longer record (the verification's span): the
  // same change to a small fraction of a dB (0.007 dB measured with a longer record).
  const std::string sig = r.out.substr(r.out.find("\"significance\""));
  const std::string same = r.out.substr(r.out.find("\"screening_same_runs\""));
  constexpr double kSameScreening = 0.05;  // [dB]
  CHECK_THAT(JsonNumber(sig, "change_db"), Catch::Matchers::WithinAbs(JsonNumber(same, "change_db"), kSameScreening));
}
