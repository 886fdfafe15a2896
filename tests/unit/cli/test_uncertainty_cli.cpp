// `railvib assess` as a user runs it (issue 19, uncertainty), on a one-bogie vehicle, one
// or two receivers and a coarse screening (40 Hz) so that each run takes seconds:
//  - bad uncertainty files and options exit 2 naming the file, input, field, value and range;
//  - with a seed-only input, v_w,95 over the samples is mean + 1.8 sd of the per-sample
//    v_w,max of samples.csv, computed here independently;
//  - fixed seeds reproduce samples.csv byte for byte, and a study run in two shards and
//    combined gives the same samples.csv, summary.csv, exceedance.csv and ranking.csv as
//    the unsharded run, byte for byte.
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
using namespace railvib::test;

namespace {

const std::string kOneBogie = std::string(RAILVIB_TEST_DATA_DIR) + "/thalys_one_bogie.toml";
// A coarse screening: 40 Hz, 128 Hz sampling (the metrics' weightings act below 80 Hz).
const std::string kCoarse =
    " --vehicle " + kOneBogie + " --set-screening max_freq_Hz=40 --set-screening sample_rate_Hz=128 --quiet";

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}


void CheckInputError(const Run& r, const std::vector<std::string>& parts) {
  INFO(r.output());
  CHECK(r.exit_code == 2);
  for (const auto& p : parts) CHECK(Contains(r.err, p));
}

std::string Input(const std::string& body) { return "[[input]]\n" + body + "\n"; }

}  // namespace

TEST_CASE("assess: bad uncertainty inputs exit 2 naming the file, input, field, value and range", "[cli][assess]") {
  TempDir tmp;
  const std::string head = "kind = \"uncertainty\"\nname = \"bad\"\n";
  auto run_with = [&](const std::string& name, const std::string& inputs, const std::string& extra = " --samples 4") {
    const fs::path f = tmp.path() / (name + ".toml");
    WriteText(f, head + inputs);
    return tmp.RunCli("assess --uncertainty " + f.string() + kCoarse + extra);
  };
  CheckInputError(run_with("unknown_key", Input("key = \"site:soil.half_space.stiffness_Pa\"\ndistribution = \"normal\"\nmean = 1\nsd = 0.1")),
                  {"unknown_key.toml: input[0] (site:soil.half_space.stiffness_Pa)", "stiffness_Pa", "does not exist"});
  CheckInputError(run_with("prefix", Input("key = \"soil.half_space.density_kg_per_m3\"\ndistribution = \"normal\"\nmean = 1\nsd = 0.1")),
                  {"input[0]", "site:<site preset key>"});
  CheckInputError(run_with("negative_sd", Input("key = \"vehicle:bogie_types[0].wheelset_mass_kg\"\ndistribution = \"normal\"\nmean = 2020\nsd = -5")),
                  {"negative_sd.toml: input[0] (vehicle:bogie_types[0].wheelset_mass_kg)", "'sd' = -5", "[0, inf)"});
  CheckInputError(run_with("support", Input("key = \"vehicle:bogie_types[0].wheelset_mass_kg\"\ndistribution = \"normal\"\nmean = 2020\nsd = 10\nbounds = [5000, 6000]")),
                  {"support.toml: input[0]", "bounds [5000, 6000]", "exclude its support"});
  CheckInputError(run_with("uniform_support", Input("key = \"vehicle:bogie_types[0].wheelset_mass_kg\"\ndistribution = \"uniform\"\nlow = 1900\nhigh = 2100\nbounds = [2200, 2300]")),
                  {"uniform_support.toml: input[0]", "exclude its support"});
  CheckInputError(run_with("lognormal", Input("key = \"site:soil.half_space.young_modulus_Pa\"\ndistribution = \"lognormal\"\nmean = -129e6\nsd = 10e6")),
                  {"lognormal.toml: input[0] (site:soil.half_space.young_modulus_Pa)", "'mean' = -129000000", "(0, inf)"});
  CheckInputError(run_with("range", Input("key = \"site:soil.half_space.poisson_ratio\"\ndistribution = \"uniform\"\nlow = 0.6\nhigh = 0.7")),
                  {"range.toml: input[0] (site:soil.half_space.poisson_ratio)", "poisson_ratio", "0.65", "allowed range"});
  CheckInputError(run_with("level", Input("key = \"unevenness:level_factor\"\ndistribution = \"normal\"\nmean = 1\nsd = 0.5")),
                  {"level.toml: input[0] (unevenness:level_factor)", "[0, inf)", "bounds = [0"});
  CheckInputError(run_with("seed", Input("key = \"unevenness:seed\"\ndistribution = \"normal\"\nmean = 5\nsd = 1")),
                  {"seed.toml: input[0] (unevenness:seed)", "uniform_integer"});
  CheckInputError(run_with("field", Input("key = \"unevenness:level_factor\"\ndistribution = \"uniform\"\nlow = 0.5\nhigh = 1\nsd = 3")),
                  {"field.toml: input[0]", "unknown field 'sd'"});
  const std::string good = Input("key = \"unevenness:level_factor\"\ndistribution = \"uniform\"\nlow = 0.5\nhigh = 1.5");
  CheckInputError(run_with("zero", good, " --samples 0"), {"--samples 0", "at least 1"});
  CheckInputError(run_with("method", good, " --samples 4 --method sobol"), {"--method"});
  const Run missing = tmp.RunCli("assess --uncertainty no_such_study" + kCoarse);
  CheckInputError(missing, {"unknown uncertainty preset 'no_such_study'", "soil_track_vehicle"});
  // The built-in examples are valid uncertainty files (preset check), a bad one is not.
  for (const char* name : {"soil_track_vehicle", "vehicle_unevenness"}) {
    const Run ok = tmp.RunCli(std::string("preset check ") + name);
    CHECK(ok.exit_code == 0);
    CHECK(Contains(ok.out, "valid uncertainty file"));
  }
  CHECK(tmp.RunCli("preset check " + (tmp.path() / "negative_sd.toml").string()).exit_code == 2);
  // Nothing was written by any of them.
  CHECK(!fs::exists(tmp.path() / "out"));
}

TEST_CASE("assess: with a seed-only input, v_w,95 is mean + 1.8 sd of the samples' v_w,max", "[cli][assess]") {
  TempDir tmp;
  const fs::path f = tmp.path() / "seeds.toml";
  WriteText(f, "kind = \"uncertainty\"\n" + Input("key = \"unevenness:seed\"\ndistribution = \"uniform_integer\"\nlow = 1\nhigh = 1000"));
  const fs::path out = tmp.path() / "out";
  const Run r = tmp.RunCli("assess --uncertainty " + f.string() + " --samples 6 --method mc --distances 10 --assess ns8176:C" +
                           kCoarse + " --out " + out.string());
  INFO(r.output());
  REQUIRE(r.exit_code == 0);
  const auto samples = Rows(ReadFile(out / "samples.csv"));
  REQUIRE(samples.size() == 6);
  std::vector<double> v_w;
  std::map<std::string, int> seeds;
  for (const auto& s : samples) {
    v_w.push_back(std::stod(s.at("v_w_max_m_per_s")));
    ++seeds[s.at("unevenness:seed")];
    // The NS 8176 per-sample value is that sample's v_w,max.
    CHECK(s.at("ns8176:C:value_m_per_s") == s.at("v_w_max_m_per_s"));
  }
  CHECK(seeds.size() >= 5);  // 6 draws of 1000 seeds: at most one repeat (fixed sample seed)
  double mean = 0.0;
  for (double x : v_w) mean += x;
  mean /= static_cast<double>(v_w.size());
  double var = 0.0;
  for (double x : v_w) var += (x - mean) * (x - mean);
  const double v_w95 = mean + 1.8 * std::sqrt(var / static_cast<double>(v_w.size() - 1));
  // The same sums in the same order, but written out and read back: round-off only.
  constexpr double kRoundOff = 1e-13;
  bool found = false;
  for (const auto& s : Rows(ReadFile(out / "summary.csv")))
    if (s.at("metric") == "v_w_max") {
      CHECK(std::stod(s.at("mean_plus_1_8_std_in_unit")) == Approx(v_w95).epsilon(kRoundOff));
      CHECK(std::stod(s.at("mean_in_unit")) == Approx(mean).epsilon(kRoundOff));
      found = true;
    }
  CHECK(found);
  const auto ex = Rows(ReadFile(out / "exceedance.csv"));
  REQUIRE(ex.size() == 1);
  CHECK(std::stod(ex[0].at("v_w95_over_samples_m_per_s")) == Approx(v_w95).epsilon(kRoundOff));
  // The samples differ (the seed moves v_w,max), so the spread is real.
  CHECK(var > 0.0);
}

TEST_CASE("assess: fixed seeds reproduce the samples bit for bit, and two shards combined equal the unsharded run",
          "[cli][assess]") {
  TempDir tmp;
  const fs::path f = tmp.path() / "study.toml";
  WriteText(f, "kind = \"uncertainty\"\n" +
                   Input("key = \"vehicle:bogie_types[0].wheelset_mass_kg\"\ndistribution = \"normal\"\nmean = 2020\nsd = 100\nbounds = [1800, 2240]") +
                   Input("key = \"unevenness:level_factor\"\ndistribution = \"lognormal\"\nmean = 1\nsd = 0.3") +
                   Input("key = \"unevenness:seed\"\ndistribution = \"discrete\"\nvalues = [1, 2, 3]\nweights = [1, 1, 2]"));
  const std::string common = "assess --uncertainty " + f.string() +
                             " --samples 7 --method lhs --sample-seed 11 --distances 8,16 --assess ns8176:C,"
                             "din4150-3:dwellings,fta:residential:frequent" + kCoarse;
  const fs::path a = tmp.path() / "a", a2 = tmp.path() / "a2", s0 = tmp.path() / "s0", s1 = tmp.path() / "s1",
                 c = tmp.path() / "c";
  const Run ra = tmp.RunCli(common + " --out " + a.string());
  INFO(ra.output());
  REQUIRE(ra.exit_code == 0);
  CHECK(Contains(ra.out, "P(exceed)"));
  CHECK(Contains(ra.out, "ranking of the inputs"));
  const Run ra2 = tmp.RunCli(common + " --threads 1 --out " + a2.string());
  REQUIRE(ra2.exit_code == 0);
  CHECK(ReadFile(a / "samples.csv") == ReadFile(a2 / "samples.csv"));  // another thread count too
  REQUIRE(tmp.RunCli(common + " --shard 0/2 --out " + s0.string()).exit_code == 0);
  REQUIRE(tmp.RunCli(common + " --shard 1/2 --out " + s1.string()).exit_code == 0);
  CHECK(Rows(ReadFile(s0 / "samples.csv")).size() == 4 * 2);  // samples 0, 2, 4, 6 at two distances
  const Run rc = tmp.RunCli("assess --combine " + s0.string() + "," + s1.string() + " --out " + c.string() + " --plot");
  INFO(rc.output());
  REQUIRE(rc.exit_code == 0);
  for (const char* file : {"samples.csv", "summary.csv", "exceedance.csv", "ranking.csv"}) {
    INFO(file);
    CHECK(ReadFile(a / file) == ReadFile(c / file));
  }
  CHECK(fs::file_size(c / "exceedance.png") > 0);
  CHECK(fs::file_size(c / "distribution.png") > 0);
  CHECK(fs::exists(c / "manifest.json"));
  // Units in the column names; every criterion at both distances.
  const auto ex = Rows(ReadFile(a / "exceedance.csv"));
  CHECK(ex.size() == 3 * 2);
  for (const auto& e : ex) {
    const double p = std::stod(e.at("probability")), se = std::stod(e.at("std_error")), n = 7.0;
    // LHS: binomial times sqrt(n/(n-1)), to the 17 digits written.
    CHECK(se == Approx(std::sqrt(p * (1 - p) / n * n / (n - 1))).margin(1e-15));
  }
  // A shard alone does not combine: sample 1 is missing.
  const Run half = tmp.RunCli("assess --combine " + s0.string() + " --out " + (tmp.path() / "half").string());
  CheckInputError(half, {"--combine", "in none of the shards"});
  // --json of the combined study.
  const Run j = tmp.RunCli("assess --combine " + s0.string() + "," + s1.string() + " --json");
  REQUIRE(j.exit_code == 0);
  CHECK(Contains(j.out, "\"exceedance\""));
  CHECK(Contains(j.out, "\"ranking\""));
  CHECK(!HasNonFinite(j.out));
}
