// `railvib assess` as a user runs it (issue 19, uncertainty), on a one-bogie vehicle, one
// or two receivers and a coarse screening (40 Hz) so that each run takes seconds:
//  - bad uncertainty files and options exit 2 naming the file, input, field, value and range;
//  - with a seed-only input, v_w,95 over the samples is mean + 1.8 sd of the per-sample
//    v_w,max of samples.csv, computed here independently;
//  - fixed seeds reproduce samples.csv byte for byte, and a study run in two shards and
//    combined gives the same samples.csv, summary.csv, exceedance.csv, ranking.csv and
//    elasticities.csv as the unsharded run, byte for byte;
//  - the first-order columns (elasticities at the means, CoVs, shares) against closed
//    forms, and the soil-scale law e_E + e_rho = -1;
//  - the site and vehicle presets' [uncertainty] sections: the same study as a file, the
//    merge rule, screen ignoring them, preset check and dump, bad entries.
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
  // The first-order probes run in shard 0 only, and --combine takes its elasticities.csv.
  CHECK(fs::exists(s0 / "elasticities.csv"));
  CHECK(!fs::exists(s1 / "elasticities.csv"));
  for (const char* file : {"samples.csv", "summary.csv", "exceedance.csv", "ranking.csv", "elasticities.csv"}) {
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

TEST_CASE("assess: the first-order ranking's elasticities, CoVs and shares against closed forms", "[cli][assess]") {
  TempDir tmp;
  const fs::path f = tmp.path() / "fo.toml";
  WriteText(f, "kind = \"uncertainty\"\n" +
                   Input("key = \"vehicle:bogie_types[0].wheelset_mass_kg\"\ndistribution = \"normal\"\nmean = 2020\nsd = 60") +
                   Input("key = \"unevenness:level_factor\"\ndistribution = \"uniform\"\nlow = 0.8\nhigh = 1.2") +
                   Input("key = \"unevenness:seed\"\ndistribution = \"uniform_integer\"\nlow = 1\nhigh = 50"));
  const fs::path out = tmp.path() / "out";
  const Run r = tmp.RunCli("assess --uncertainty " + f.string() + " --samples 8 --distances 10" + kCoarse +
                           " --out " + out.string());
  INFO(r.output());
  REQUIRE(r.exit_code == 0);
  CHECK(Contains(r.out, "ranking by first-order share"));
  CHECK(Contains(r.out, "1st-ord sd"));
  // The inputs' CoVs: sd / mean of N(2020, 60) and of U[0.8, 1.2] (0.4 / sqrt(12) / 1).
  constexpr double kRoundOff = 1e-14;
  const std::map<std::string, double> cov{{"vehicle:bogie_types[0].wheelset_mass_kg", 60.0 / 2020.0},
                                          {"unevenness:level_factor", 0.4 / std::sqrt(12.0)}};
  std::map<std::string, std::map<std::string, double>> e;  // metric -> input -> elasticity
  for (const std::string metric : {"ppv", "ppv_per_axle_load"}) {
    double total = 0.0, share_sum = 0.0;
    std::vector<std::map<std::string, std::string>> rows;
    for (const auto& k : Rows(ReadFile(out / "ranking.csv")))
      if (k.at("metric") == metric) rows.push_back(k);
    REQUIRE(rows.size() == 2);  // the seed is not ranked
    for (const auto& k : rows) {
      const double c = std::stod(k.at("input_cov_sd_per_mean")), el = std::stod(k.at("elasticity_at_mean_dlny_dlnx"));
      CHECK(c == Approx(cov.at(k.at("input"))).epsilon(kRoundOff));
      e[metric][k.at("input")] = el;
      total += el * c * el * c;
      share_sum += std::stod(k.at("first_order_share_of_variance"));
    }
    CHECK(share_sum == Approx(1.0).epsilon(kRoundOff));
    for (const auto& k : rows) {
      const double c = cov.at(k.at("input")), el = e[metric][k.at("input")];
      CHECK(std::stod(k.at("first_order_share_of_variance")) == Approx(el * c * el * c / total).epsilon(1e-12));
    }
  }
  // PPV/N = PPV / N with N = g (m_c + m_b + 2 m_w) / 2 (DESIGN.md, the axle load): the
  // same probes give e(PPV/N) = e(PPV) - e(N), and e(N) for m_w is the central difference
  // of ln(m_c + m_b + 2 m_w) in ln m_w (h = 0.01, at the mean 2020; m_c = 20450, m_b =
  // 4200 in thalys_one_bogie.toml). The level factor does not change N. Round-off of the
  // logarithms' differences over 2h: ~1e-13.
  constexpr double kDifferenceRoundOff = 1e-10;
  const double h = 0.01, m_w = 2020.0, rest = 20450.0 + 4200.0;
  const double e_n = (std::log(rest + 2 * m_w * std::exp(h)) - std::log(rest + 2 * m_w * std::exp(-h))) / (2 * h);
  const std::string mw = "vehicle:bogie_types[0].wheelset_mass_kg", lf = "unevenness:level_factor";
  CHECK(e["ppv"][mw] - e["ppv_per_axle_load"][mw] == Approx(e_n).margin(kDifferenceRoundOff));
  CHECK(e["ppv"][lf] == Approx(e["ppv_per_axle_load"][lf]).margin(kDifferenceRoundOff));
  // elasticities.csv: every input, the seed without an elasticity and saying why.
  bool seed_row = false;
  for (const auto& k : Rows(ReadFile(out / "elasticities.csv")))
    if (k.at("input") == "unevenness:seed") {
      seed_row = true;
      CHECK(k.at("elasticity_at_mean_dlny_dlnx").empty());
      CHECK(Contains(k.at("note"), "a seed"));
    }
  CHECK(seed_row);
  // summary.csv: the first-order sd is the value at the means times sqrt(sum (e c)^2).
  for (const auto& s : Rows(ReadFile(out / "summary.csv")))
    if (s.at("metric") == "ppv") {
      double t = 0.0;
      for (const auto& [in, el] : e["ppv"]) t += el * cov.at(in) * el * cov.at(in);
      CHECK(std::stod(s.at("first_order_std_in_unit")) ==
            Approx(std::stod(s.at("at_input_means_in_unit")) * std::sqrt(t)).epsilon(1e-12));
    }
  // The JSON carries them too; --no-elasticities drops them (and the probe runs).
  const Run j = tmp.RunCli("assess --uncertainty " + f.string() + " --samples 8 --distances 10 --json" + kCoarse);
  REQUIRE(j.exit_code == 0);
  CHECK(Contains(j.out, "\"first_order_share\":"));
  CHECK(Contains(j.out, "\"first_order_std\":"));
  CHECK(!HasNonFinite(j.out));
  const Run n = tmp.RunCli("assess --uncertainty " + f.string() + " --samples 8 --distances 10 --no-elasticities" +
                           kCoarse + " --out " + (tmp.path() / "n").string());
  REQUIRE(n.exit_code == 0);
  CHECK(!fs::exists(tmp.path() / "n" / "elasticities.csv"));
  CHECK(!Contains(n.out, "ranking by first-order share"));
  // The sampled statistics do not depend on the probes.
  CHECK(ReadFile(tmp.path() / "n" / "samples.csv") == ReadFile(out / "samples.csv"));
}

namespace {

// mevergnies and thalys_one_bogie with [uncertainty] sections, and the same inputs as an
// uncertainty file (qualified keys, the same order: the site's, then the vehicle's).
const std::string kSiteSection =
    "\n[uncertainty]\ndescription = \"the site's own spreads\"\n"
    "[[uncertainty.input]]\nkey = \"unevenness:level_factor\"\ndistribution = \"lognormal\"\nmean = 1\nsd = 0.2\n"
    "[[uncertainty.input]]\nkey = \"soil.half_space.density_kg_per_m3\"   # relative to the site preset\n"
    "distribution = \"discrete\"\nvalues = [1600]\n";
const std::string kVehicleSection =
    "\n[uncertainty]\n"
    "[[uncertainty.input]]\nkey = \"bogie_types[0].wheelset_mass_kg\"\ndistribution = \"normal\"\nmean = 2020\nsd = 80\n"
    "[[uncertainty.input]]\nkey = \"vehicle:bogie_types[0].bogie_mass_kg\"\ndistribution = \"uniform\"\nlow = 4000\nhigh = 4400\n";
const std::string kSameAsFile =
    "kind = \"uncertainty\"\n" + Input("key = \"unevenness:level_factor\"\ndistribution = \"lognormal\"\nmean = 1\nsd = 0.2") +
    Input("key = \"site:soil.half_space.density_kg_per_m3\"\ndistribution = \"discrete\"\nvalues = [1600]") +
    Input("key = \"vehicle:bogie_types[0].wheelset_mass_kg\"\ndistribution = \"normal\"\nmean = 2020\nsd = 80") +
    Input("key = \"vehicle:bogie_types[0].bogie_mass_kg\"\ndistribution = \"uniform\"\nlow = 4000\nhigh = 4400");

}  // namespace

TEST_CASE("assess: [uncertainty] sections of the site and vehicle presets give the same study as a file",
          "[cli][assess]") {
  TempDir tmp;
  const std::string site_text = ReadFile(fs::path(RAILVIB_SOURCE_DIR) / "presets/sites/mevergnies.toml");
  const std::string vehicle_text = ReadFile(kOneBogie);
  const fs::path site = tmp.path() / "site.toml", vehicle = tmp.path() / "vehicle.toml", file = tmp.path() / "u.toml";
  WriteText(site, site_text + kSiteSection);
  WriteText(vehicle, vehicle_text + kVehicleSection);
  WriteText(file, kSameAsFile);
  const std::string coarse = " --set-screening max_freq_Hz=40 --set-screening sample_rate_Hz=128 --quiet";
  const std::string common = " --samples 6 --distances 10 --assess ns8176:C" + coarse;
  const fs::path a = tmp.path() / "a", b = tmp.path() / "b";
  const Run ra = tmp.RunCli("assess --site " + site.string() + " --vehicle " + vehicle.string() + common + " --out " +
                            a.string());
  INFO(ra.output());
  REQUIRE(ra.exit_code == 0);
  CHECK(Contains(ra.out, "site.toml [uncertainty] + "));
  const Run rb = tmp.RunCli("assess --uncertainty " + file.string() + " --vehicle " + kOneBogie + common + " --out " +
                            b.string());
  INFO(rb.output());
  REQUIRE(rb.exit_code == 0);
  for (const char* f : {"samples.csv", "summary.csv", "exceedance.csv", "ranking.csv", "elasticities.csv"}) {
    INFO(f);
    CHECK(ReadFile(a / f) == ReadFile(b / f));
  }
  // An --uncertainty file adds to the sections; a key in both is refused, naming both.
  const fs::path extra = tmp.path() / "extra.toml", dup = tmp.path() / "dup.toml";
  WriteText(extra, "kind = \"uncertainty\"\n" +
                       Input("key = \"vehicle:bogie_types[0].primary_stiffness_N_per_m\"\ndistribution = \"lognormal\"\nmean = 2.09e6\nsd = 0.2e6"));
  WriteText(dup, "kind = \"uncertainty\"\n" +
                     Input("key = \"vehicle:bogie_types[0].wheelset_mass_kg\"\ndistribution = \"normal\"\nmean = 2000\nsd = 10"));
  const std::string presets = " --site " + site.string() + " --vehicle " + vehicle.string();
  const Run rx = tmp.RunCli("assess" + presets + " --uncertainty " + extra.string() + common + " --no-elasticities");
  INFO(rx.output());
  REQUIRE(rx.exit_code == 0);
  CHECK(Contains(rx.out, "inputs: unevenness:level_factor site:soil.half_space.density_kg_per_m3 "
                         "vehicle:bogie_types[0].wheelset_mass_kg vehicle:bogie_types[0].bogie_mass_kg "
                         "vehicle:bogie_types[0].primary_stiffness_N_per_m"));
  CheckInputError(tmp.RunCli("assess" + presets + " --uncertainty " + dup.string() + common),
                  {"dup.toml: input[0] (vehicle:bogie_types[0].wheelset_mass_kg)", "also given by",
                   "vehicle.toml: [uncertainty] input[0]", "--no-preset-uncertainty"});
  // --no-preset-uncertainty: the file alone.
  const Run rn = tmp.RunCli("assess" + presets + " --uncertainty " + dup.string() + common +
                            " --no-preset-uncertainty --no-elasticities");
  INFO(rn.output());
  CHECK(rn.exit_code == 0);
  CHECK(Contains(rn.out, "inputs: vehicle:bogie_types[0].wheelset_mass_kg\n"));
  // Other commands ignore the section and say nothing of it.
  const Run screen = tmp.RunCli("screen" + presets +
                                " --speed 150 --distances 10 --set-screening max_freq_Hz=40 --set-screening sample_rate_Hz=128");
  INFO(screen.output());
  CHECK(screen.exit_code == 0);
  CHECK(!Contains(screen.output(), "uncertainty"));
  // preset check validates it; preset dump lists it after the keys, which are the plain preset's.
  const Run check = tmp.RunCli("preset check " + site.string());
  CHECK(check.exit_code == 0);
  CHECK(Contains(check.out, "[uncertainty]: 2 uncertain inputs"));
  const Run dump = tmp.RunCli("preset dump " + vehicle.string()), plain = tmp.RunCli("preset dump " + kOneBogie);
  REQUIRE(dump.exit_code == 0);
  CHECK(Contains(dump.out, "# [uncertainty]"));
  CHECK(Contains(dump.out, "vehicle:bogie_types[0].bogie_mass_kg  uniform  mean 4200"));
  const auto body = [](const std::string& s) {
    return s.substr(s.find('\n'), s.find("\n\n# [uncertainty]") + 1 - s.find('\n'));
  };
  CHECK(body(dump.out) == plain.out.substr(plain.out.find('\n')));
}

TEST_CASE("assess and preset check: a bad [uncertainty] entry names the file, the key, the value and the range",
          "[cli][assess]") {
  TempDir tmp;
  const std::string site_text = ReadFile(fs::path(RAILVIB_SOURCE_DIR) / "presets/sites/mevergnies.toml");
  auto site_with = [&](const std::string& name, const std::string& section) {
    const fs::path p = tmp.path() / (name + ".toml");
    WriteText(p, site_text + "\n[uncertainty]\n" + section);
    return p.string();
  };
  const std::string sd = site_with("sd", "[[uncertainty.input]]\nkey = \"soil.half_space.young_modulus_Pa\"\n"
                                         "distribution = \"normal\"\nmean = 129e6\nsd = -5\n");
  for (const std::string cmd : {"preset check " + sd, "assess --site " + sd + kCoarse + " --samples 2"})
    CheckInputError(tmp.RunCli(cmd), {"sd.toml: [uncertainty] input[0] (site:soil.half_space.young_modulus_Pa)",
                                      "'sd' = -5", "[0, inf)"});
  const std::string range = site_with("range", "[[uncertainty.input]]\nkey = \"soil.half_space.poisson_ratio\"\n"
                                               "distribution = \"uniform\"\nlow = 0.6\nhigh = 0.7\n");
  for (const std::string cmd : {"preset check " + range, "assess --site " + range + kCoarse + " --samples 2"})
    CheckInputError(tmp.RunCli(cmd), {"range.toml: [uncertainty] input[0] (site:soil.half_space.poisson_ratio)",
                                      "0.65", "allowed range"});
  const std::string other = site_with("other", "[[uncertainty.input]]\nkey = \"vehicle:bogie_types[0].wheelset_mass_kg\"\n"
                                               "distribution = \"normal\"\nmean = 2020\nsd = 10\n");
  CheckInputError(tmp.RunCli("preset check " + other),
                  {"other.toml: [uncertainty] input[0]", "vehicle:bogie_types[0].wheelset_mass_kg",
                   "a site preset varies that preset's keys"});
  const std::string field = site_with("field", "typo = 1\n[[uncertainty.input]]\nkey = \"unevenness:level_factor\"\n"
                                               "distribution = \"uniform\"\nlow = 0.5\nhigh = 1.5\n");
  CheckInputError(tmp.RunCli("preset check " + field), {"field.toml: [uncertainty]: unknown key 'typo'"});
  const std::string twice = site_with("twice", "[[uncertainty.input]]\nkey = \"unevenness:level_factor\"\n"
                                               "distribution = \"uniform\"\nlow = 0.5\nhigh = 1.5\n"
                                               "[[uncertainty.input]]\nkey = \"unevenness:level_factor\"\n"
                                               "distribution = \"uniform\"\nlow = 0.5\nhigh = 1.5\n");
  CheckInputError(tmp.RunCli("preset check " + twice), {"twice.toml: [uncertainty] input[1] (unevenness:level_factor)",
                                                         "given twice", "input[0]"});
}

TEST_CASE("assess: the elasticities of E and rho at the means sum to -1 for every metric (the soil-scale law)",
          "[cli][assess]") {
  // E and rho of the soil times s at fixed nu and damping keep every wave speed and divide
  // every Green's function, hence the receiver velocity, by s
  // (optimisation/uncertainty_evaluation.hpp): y(s E, s rho) = y(E, rho) / s for every
  // metric, which is homogeneous of degree 1 in the velocity (L_v: its rms velocity), so
  // e_E + e_rho = d ln y / d ln s = -1. The central differences obey it exactly: the
  // probe at rho e^h is the probe at E e^-h scaled by e^-h (the shortcut puts both on one
  // site), and likewise rho e^-h and E e^h; so the sum is -1 to round-off over 2h
  // (measured 2026-12-17: 1.3e-11).
  constexpr double kRoundOverStep = 1e-9;
  TempDir tmp;
  const fs::path f = tmp.path() / "soil.toml";
  WriteText(f, "kind = \"uncertainty\"\n" +
                   Input("key = \"site:soil.half_space.young_modulus_Pa\"\ndistribution = \"lognormal\"\nmean = 129e6\nsd = 13e6") +
                   Input("key = \"site:soil.half_space.density_kg_per_m3\"\ndistribution = \"normal\"\nmean = 1600\nsd = 50"));
  const fs::path out = tmp.path() / "out";
  const Run r = tmp.RunCli("assess --uncertainty " + f.string() + " --samples 2 --distances 10" + kCoarse + " --out " +
                           out.string());
  INFO(r.output());
  REQUIRE(r.exit_code == 0);
  std::map<std::string, double> sum;
  std::map<std::string, int> count;
  for (const auto& k : Rows(ReadFile(out / "elasticities.csv"))) {
    sum[k.at("metric")] += std::stod(k.at("elasticity_at_mean_dlny_dlnx"));
    ++count[k.at("metric")];
  }
  REQUIRE(sum.size() == 5);
  for (const auto& [metric, s] : sum) {
    INFO(metric);
    CHECK(count[metric] == 2);
    CHECK(s == Approx(-1.0).margin(kRoundOverStep));
  }
}
