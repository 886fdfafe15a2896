// Fail fast and loud (issue 15): every bad value and every failed run gets a clear
// error and a non-zero exit (cli_common.hpp ExitCode: 0 done, 1 run-time failure,
// 2 usage or input error), before any computation where the input alone shows it,
// and leaves no output directory behind. One test per item of the issue, each
// checking the exit code, the first line of the message and the files left.
//
// The binary runs through cli_runner.hpp: a private directory and Green's cache per
// test, so an empty cache after a run shows that nothing was computed.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "support/cli_runner.hpp"
#include "unit/cli/coarse_screening.hpp"

namespace fs = std::filesystem;
using namespace railvib::test;  // TempDir, Run, ReadFile, Contains, FirstLine, NumLines, StartsWith, NumEntries

namespace {

constexpr int kUsage = 2;       // a usage or input error
constexpr int kRunFailure = 1;  // a computation that failed

const std::string kOneBogie = std::string(RAILVIB_TEST_DATA_DIR) + "/thalys_one_bogie.toml";

// A one-bogie time-domain run on a short section: seconds, not minutes.
const std::string kShortVerify = "verify --vehicle '" + kOneBogie + "' --flexible-length 30 --speed 100 --quiet";

// Nothing computed: the private Green's cache is still empty.
bool NothingComputed(const TempDir& tmp) { return NumEntries(tmp.path() / "cache") == 0; }

// An input error: exit 2, the message on the first line of stderr, nothing computed,
// no `dir` created.
void CheckInputError(const TempDir& tmp, const Run& r, const std::string& first_line_start,
                     const fs::path& dir = {}) {
  INFO(r.err);
  CHECK(r.exit_code == kUsage);
  CHECK(StartsWith(FirstLine(r.err), first_line_start));
  CHECK(NothingComputed(tmp));
  if (!dir.empty()) CHECK_FALSE(fs::exists(dir));
}

std::string Distances(int n, double from, double to) {
  std::string s;
  for (int i = 0; i < n; ++i) s += (i ? "," : "") + std::to_string(from + (to - from) * i / (n - 1));
  return s;
}

}  // namespace

// ---- accepted silently before ----

TEST_CASE("verify --dt 0 and --elements-per-bay 0 are errors, not the defaults", "[cli][fail-fast]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "ver";
  CheckInputError(tmp, tmp.RunCli(kShortVerify + " --dt 0 --out '" + dir.string() + "'"),
                  "error: --dt 0 s is outside the allowed range (0, ", dir);
  CheckInputError(tmp, tmp.RunCli(kShortVerify + " --elements-per-bay 0 --out '" + dir.string() + "'"),
                  "error: --elements-per-bay 0 is outside the allowed range [1, 32]", dir);
  CheckInputError(tmp, tmp.RunCli("verify --vehicle '" + kOneBogie + "' --flexible-length 0"),
                  "error: --flexible-length 0 m is outside the allowed range (0, inf) m");
}

TEST_CASE("a negative or out-of-range seed is an error, not wrapped or clamped", "[cli][fail-fast]") {
  const TempDir tmp;
  CheckInputError(tmp, tmp.RunCli(kShortVerify + " --seed -1"),
                  "error: --seed '-1': expected a whole number in [0, 9223372036854775807]");
  CheckInputError(tmp, tmp.RunCli("screen --seed 99999999999999999999"),
                  "error: --seed 99999999999999999999 is outside the allowed range [0, 9223372036854775807]");
  CheckInputError(tmp, tmp.RunCli("screen --seed 9223372036854775808"),
                  "error: --seed 9223372036854775808 is outside the allowed range");
  CheckInputError(tmp, tmp.RunCli("screen --seed 1.5"), "error: --seed '1.5': expected a whole number");
}

TEST_CASE("screen --shard without --cases, and case options beside --cases, are errors", "[cli][fail-fast]") {
  const TempDir tmp;
  CheckInputError(tmp, tmp.RunCli("screen --shard 1/2"),
                  "error: --shard 1/2 selects cases of a case list: give --cases FILE.csv");
  const fs::path cases = tmp.path() / "cases.csv";
  std::ofstream(cases) << "vehicle,site,speed_m_per_s\nthalys,mevergnies,41.7\n";
  for (const std::string option : {"--vehicle ice", "--speed 100", "--site mevergnies",
                                   "--set-vehicle bogie_types[0].wheelset_mass_kg=2000"}) {
    INFO(option);
    CheckInputError(tmp, tmp.RunCli("screen --cases '" + cases.string() + "' " + option),
                    "error: " + option.substr(0, option.find(' ')) + " cannot be combined with --cases");
  }
}

TEST_CASE("screen --bands takes nominal band centres in order, as tune and sensitivity", "[cli][fail-fast]") {
  const TempDir tmp;
  CheckInputError(tmp, tmp.RunCli("screen --bands 7:80"),
                  "error: --bands '7:80': band range: lowest = 7 Hz is not a nominal one-third octave centre");
  CheckInputError(tmp, tmp.RunCli("screen --bands 80:8"),
                  "error: --bands '80:8': band range: lowest = 80 Hz is above highest = 8 Hz");
  // Beyond the screening's band limit, as tune refuses it: those bands would be empty.
  CheckInputError(tmp, tmp.RunCli("screen --bands 8:200"),
                  "error: --bands '8:200': band range: highest = 200 Hz is above the screening's highest frequency "
                  "100 Hz; lower --bands, or raise the screening's band limit with --set-screening max_freq_Hz=...");
}

TEST_CASE("a bad RAILVIB_CACHE_MAX_GB is an input error before the run", "[cli][fail-fast]") {
  const TempDir tmp;
  const Run r = tmp.RunCliWithEnv("RAILVIB_CACHE_MAX_GB='ten'", "screen --excitation axle-loads --distances 10");
  INFO(r.err);
  CHECK(r.exit_code == kUsage);
  CHECK(StartsWith(FirstLine(r.err), "error: environment variable RAILVIB_CACHE_MAX_GB = 'ten': expected the "
                                     "cache's size limit in GiB"));
  CHECK(r.out.empty());
}

// ---- failures that exited 0 ----

TEST_CASE("modes whose eigen-solution does not converge exits 1", "[cli][fail-fast]") {
  const TempDir tmp;
  // A primary stiffness of 1 mN/m leaves the car-body bounce of the coupled
  // bogie without a root the nonlinear eigen-iteration can reach (1 N/m now gives
  // a critically damped mode, which is a converged answer).
  const Run r = tmp.RunCli("modes --set-vehicle bogie_types[0].primary_stiffness_N_per_m=1e-3");
  INFO(r.err);
  CHECK(r.exit_code == kRunFailure);
  CHECK(StartsWith(FirstLine(r.err), "error: numerical failure: the coupled-bogie eigen-solution did not converge"));
  CHECK(Contains(r.err, "vehicle 'thalys'"));
  CHECK(r.out.empty());  // no table with a footnote
}

TEST_CASE("verify refuses a time step the method cannot support", "[cli][fail-fast]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "ver";
  // The Thalys wheel on its contact spring is at 192 Hz: at least ten steps per period.
  const Run r = tmp.RunCli(kShortVerify + " --dt 0.1 --out '" + dir.string() + "'");
  CheckInputError(tmp, r, "error: --dt 0.1 s is outside the allowed range (0, 0.000521332] s for thalys_one_bogie", dir);
  CHECK(Contains(r.err, "wheel-on-contact-spring frequency, 191.816 Hz"));
}

TEST_CASE("verify stops when the contact Newton runs near its maximum, and leaves no --out", "[cli][fail-fast]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "ver";
  // A converged step takes two iterations: a maximum of 2 puts the mean at the limit.
  const Run r = tmp.RunCli(kShortVerify + " --excitation smooth --no-compare --max-newton-iterations 2 --out '" +
                           dir.string() + "'");
  INFO(r.err);
  CHECK(r.exit_code == kRunFailure);
  CHECK(StartsWith(FirstLine(r.err), "error: numerical failure: contact Newton"));
  CHECK_FALSE(fs::exists(dir));
}

// ---- late errors ----

TEST_CASE("screen checks every preset before computing and leaves no --out behind", "[cli][fail-fast]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "late";
  CheckInputError(tmp, tmp.RunCli("screen --vehicle thalys,eurostar,ice,freight,tgv --speed 100,150 --out '" +
                                  dir.string() + "'"),
                  "error: unknown vehicle preset 'tgv'", dir);
  // A speed of the last case out of range, and a bad override of a case list row.
  CheckInputError(tmp, tmp.RunCli("screen --vehicle thalys,ice --speed 100,600 --out '" + dir.string() + "'"),
                  "error: speed 600 km/h is outside the allowed range [18, 540] km/h", dir);
  const fs::path cases = tmp.path() / "cases.csv";
  std::ofstream(cases) << "vehicle,site,speed_m_per_s,overrides\nthalys,mevergnies,41.7,\n"
                          "ice,mevergnies,41.7,vehicle:bogie_types[0].no_such_key=1\n";
  CheckInputError(tmp, tmp.RunCli("screen --cases '" + cases.string() + "' --out '" + dir.string() + "'"),
                  "error: " + cases.string() + ": data row 2: override 'vehicle:bogie_types[0].no_such_key=1'", dir);
  // Also in the shard that does not run that row: every task of a job array fails at once.
  CheckInputError(tmp, tmp.RunCli("screen --cases '" + cases.string() + "' --shard 0/2 --out '" + dir.string() + "'"),
                  "error: " + cases.string() + ": data row 2: override", dir);
}

TEST_CASE("a failed run removes the --out directory it created, a kept one stays", "[cli][fail-fast]") {
  const TempDir tmp;
  // A nested directory: the topmost one this run created goes too.
  const fs::path top = tmp.path() / "new", dir = top / "ver";
  const Run r = tmp.RunCli(kShortVerify + " --excitation smooth --no-compare --max-newton-iterations 2 --out '" +
                           dir.string() + "'");
  CHECK(r.exit_code == kRunFailure);
  CHECK_FALSE(fs::exists(top));
  // An existing empty directory is the user's: it stays.
  fs::create_directories(dir);
  const Run again = tmp.RunCli(kShortVerify + " --excitation smooth --no-compare --max-newton-iterations 2 --out '" +
                               dir.string() + "'");
  CHECK(again.exit_code == kRunFailure);
  CHECK(fs::is_directory(dir));
}

// ---- messages ----

TEST_CASE("a command-line parse error prints one line and a hint, not the help", "[cli][fail-fast]") {
  const TempDir tmp;
  struct Case {
    std::string args, first_line, command;
  };
  for (const Case& c : {Case{"screen --excitation rough", "error: --excitation: rough not in", "screen"},
                        // The library's ParseExcitation names the field (excitation), so
                        // every command checks the flag's value itself.
                        Case{"tune --excitation rough", "error: --excitation: rough not in", "tune"},
                        Case{"sensitivity --excitation rough", "error: --excitation: rough not in", "sensitivity"},
                        Case{"verify --speed 100,150", "error: Could not convert: --speed = 100,150", "verify"},
                        Case{"screen --sped 100", "error: The following arguments were not expected: 100 --sped", "screen"},
                        Case{"tune --speed", "error: --speed: 1 required", "tune"}}) {
    INFO(c.args);
    const Run r = tmp.RunCli(c.args);
    INFO(r.err);
    CHECK(r.exit_code == kUsage);
    CHECK(r.out.empty());
    CHECK(StartsWith(FirstLine(r.err), c.first_line));
    CHECK(NumLines(r.err) == 2);
    CHECK(Contains(r.err, "run 'railvib " + c.command + " --help' for the options"));
  }
}

TEST_CASE("override errors name --set-vehicle or --set-site and the preset", "[cli][fail-fast]") {
  const TempDir tmp;
  CheckInputError(tmp, tmp.RunCli("modes --set-vehicle bogie_types[3].wheelset_mass_kg=1"),
                  "error: --set-vehicle 'bogie_types[3].wheelset_mass_kg=1' (vehicle built-in preset 'thalys'");
  const Run range = tmp.RunCli("modes --vehicle ice --set-vehicle bogie_types[0].wheel_radius_m=2");
  CheckInputError(tmp, range, "error: --set-vehicle 'bogie_types[0].wheel_radius_m=2' (vehicle built-in preset 'ice'");
  CHECK(Contains(range.err, "[0.2, 0.7]"));
  const Run site = tmp.RunCli("modes --set-site soil.half_space.poisson_ratio=0.7");
  CheckInputError(tmp, site, "error: --set-site 'soil.half_space.poisson_ratio=0.7' (site built-in preset 'mevergnies'");
  CHECK(Contains(site.err, "[0, 0.5)"));
  CheckInputError(tmp, tmp.RunCli("modes --set-site track.no_such_key=1"),
                  "error: --set-site 'track.no_such_key=1' (site built-in preset 'mevergnies'");
  CheckInputError(tmp, tmp.RunCli("modes --set-vehicle 'bogie_types[x].wheelset_mass_kg=1'"),
                  "error: --set-vehicle 'bogie_types[x].wheelset_mass_kg=1'");
}

TEST_CASE("an output file option given a directory is an input error in every command", "[cli][fail-fast]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "somedir";
  fs::create_directories(dir);
  CheckInputError(tmp, tmp.RunCli("receptance --out '" + dir.string() + "'"),
                  "error: --out '" + dir.string() + "' is a directory; give a file name");
  CheckInputError(tmp, tmp.RunCli("greens --r 10 --f 1:2:1 --out '" + dir.string() + "'"),
                  "error: --out '" + dir.string() + "' is a directory");
  // A file in a directory still to be made is fine: writing it creates the directory.
  const fs::path nested = tmp.path() / "new" / "frf.csv";
  const Run ok = tmp.RunCli("receptance --f 1:5:1 --out '" + nested.string() + "'");
  INFO(ok.err);
  CHECK(ok.exit_code == 0);
  CHECK(fs::exists(nested));
  // And the converse mistake of screen, a file for --out DIR: the same exit code.
  const fs::path file = tmp.path() / "afile";
  std::ofstream(file) << "x\n";
  CheckInputError(tmp, tmp.RunCli("screen --out '" + file.string() + "'"),
                  "error: --out '" + file.string() + "' exists and is not a directory");
}

TEST_CASE("fit on identical distances prints its own one-line error, without Ceres' log", "[cli][fail-fast]") {
  const TempDir tmp;
  const fs::path csv = tmp.path() / "same.csv";
  std::ofstream(csv) << "distance_m,ppv_m_per_s\n10,1e-3\n10,2e-3\n10,1.5e-3\n";
  const Run r = tmp.RunCli("fit --in '" + csv.string() + "'");
  CheckInputError(tmp, r, "error: " + csv.string() + ": group 'all'");
  CHECK(Contains(r.err, "1 distinct distance among the 3 points"));
  CHECK(NumLines(r.err) == 1);
  // Nearly identical distances pass that check and reach Ceres' covariance: still one line.
  std::ofstream(csv) << "distance_m,ppv_m_per_s\n10,1e-3\n10.000000000001,2e-3\n10,1.5e-3\n";
  const Run near = tmp.RunCli("fit --in '" + csv.string() + "'");
  INFO(near.err);
  CHECK(near.exit_code == kUsage);
  CHECK(NumLines(near.err) == 1);
  CHECK_FALSE(Contains(near.err, "InitGoogleLogging"));
}

TEST_CASE("an internal error shows no path of the build machine", "[cli][fail-fast]") {
  const TempDir tmp;
  // A freight wagon with extreme dampers: the coupled-bogie eigen-analysis finds no
  // five modes (an internal invariant, issue 13). The message may name a file, not a path.
  const Run r = tmp.RunCli(
      "modes --vehicle freight --set-vehicle bogie_types[0].secondary_damping_N_s_per_m=1e7"
      " --set-vehicle bogie_types[0].primary_damping_N_s_per_m=1e6");
  INFO(r.err);
  CHECK_FALSE(Contains(r.output(), RAILVIB_SOURCE_DIR));
  CHECK_FALSE(Contains(r.output(), "/src/"));
  if (Contains(r.err, "internal error")) {  // until issue 13 makes these modes robust
    CHECK(r.exit_code == kRunFailure);
    CHECK(StartsWith(FirstLine(r.err), "error: internal error (please report): "));
    CHECK(Contains(r.err, " at coupled_bogie.cpp:"));
  }
}

TEST_CASE("option names are the same in every command, the old spellings still work", "[cli][fail-fast]") {
  const TempDir tmp;
  // --speed everywhere; tune's old --speeds is a hidden alias (tests/unit/cli/test_verify_cli.cpp runs it).
  const Run tune = tmp.RunCli("tune --help");
  CHECK(tune.exit_code == 0);
  CHECK(Contains(tune.out, "--speed TEXT"));
  CHECK_FALSE(Contains(tune.out, "--speeds"));
  // --plot is a flag: the figure goes next to --out FILE.
  const fs::path csv = tmp.path() / "frf.csv";
  const Run flag = tmp.RunCli("receptance --f 1:20:1 --out '" + csv.string() + "' --plot");
  INFO(flag.err);
  CHECK(flag.exit_code == 0);
  CHECK(fs::exists(csv));
  CHECK(fs::file_size(tmp.path() / "frf.png") > 0);
  // The old --plot FILE still works, with a note.
  const fs::path svg = tmp.path() / "old.svg";
  const Run old = tmp.RunCli("receptance --f 1:20:1 --plot '" + svg.string() + "'");
  INFO(old.err);
  CHECK(old.exit_code == 0);
  CHECK(fs::file_size(svg) > 0);
  CHECK(StartsWith(FirstLine(old.err), "note: --plot FILE is deprecated"));
  // --plot without --out FILE: nowhere to put the figure.
  CheckInputError(tmp, tmp.RunCli("receptance --plot"), "error: --plot writes its figure next to --out FILE");
  const fs::path fit_in = tmp.path() / "in.csv";
  std::ofstream(fit_in) << "distance_m,ppv_m_per_s\n5,2e-3\n10,1e-3\n20,0.5e-3\n40,0.26e-3\n";
  const Run fit = tmp.RunCli("fit --in '" + fit_in.string() + "' --out '" + (tmp.path() / "fit.csv").string() +
                             "' --plot");
  INFO(fit.err);
  CHECK(fit.exit_code == 0);
  CHECK(fs::file_size(tmp.path() / "fit.png") > 0);
}

TEST_CASE("--help states the allowed ranges", "[cli][fail-fast]") {
  const TempDir tmp;
  for (const std::string command : {"screen", "verify", "tune"}) {
    INFO(command);
    const Run r = tmp.RunCli(command + " --help");
    CHECK(r.exit_code == 0);
    CHECK(Contains(r.out, "[18, 540] km/h"));
    if (command != "tune") CHECK(Contains(r.out, "(1.72-120 m on standard gauge)"));
  }
  const Run verify = tmp.RunCli("verify --help");
  CHECK(Contains(verify.out, "--dt FLOAT"));
  CHECK(Contains(verify.out, "in (0, 1/(10 f)]"));
  CHECK(Contains(verify.out, "--record-rate"));
}

// ---- resource guards ----

TEST_CASE("screen refuses a run whose memory estimate exceeds --max-memory-gb", "[cli][fail-fast][resources]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "big";
  // 40 receivers to 120 m at 150 km/h: the record leads by 6 x 120 m, 4201 bins x 1024
  // lines of up to 8 B per receiver, 1.7 GB.
  const Run r = tmp.RunCli("screen --distances " + Distances(40, 2.0, 120.0) + " --max-memory-gb 0.5 --out '" +
                           dir.string() + "'");
  CheckInputError(tmp, r, "error: estimate: 1 case, 40 receivers, up to 4201 frequency bins x 1024 wavenumber lines",
                  dir);
  CHECK(Contains(r.err, "beyond the limit of 0.50 GB (--max-memory-gb)"));
  CheckInputError(tmp, tmp.RunCli("screen --max-memory-gb 0"), "error: --max-memory-gb 0 is outside the allowed range");
}

TEST_CASE("the screen memory estimate bounds the run's peak memory, usefully", "[cli][resources]") {
#if defined(__SANITIZE_ADDRESS__)
  // Under AddressSanitizer the peak RSS is mostly its shadow memory and quarantine (1.15 GB
  // against the run's 0.27 GB): the estimate bounds the tool's own use, so the check runs in
  // the normal build only.
  SUCCEED("skipped under AddressSanitizer");
  return;
#endif
  const TempDir tmp;
  const Run r = tmp.RunCliMeasured("screen --excitation axle-loads --json --distances " + Distances(20, 2.0, 120.0));
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  REQUIRE(r.peak_rss_kb > 0);
  const auto at = r.out.find("\"memory_bytes_upper_bound\": ");
  REQUIRE(at != std::string::npos);
  const double estimate = std::stod(r.out.substr(at + 28));
  const double peak = 1024.0 * static_cast<double>(r.peak_rss_kb);
  // An upper bound (the receivers' windows are truncated below the kernel tolerance,
  // measured 7.6 of the 13 MB per receiver), yet within a factor 2.5 of the use: a
  // looser bound would refuse runs that fit.
  constexpr double kUsefulBoundFactor = 2.5;
  CHECK(peak <= estimate);
  CHECK(estimate <= kUsefulBoundFactor * peak);
}

TEST_CASE("a Green's cache directory that cannot be written is warned about once", "[cli][resources]") {
  const TempDir tmp;
  const fs::path file = tmp.path() / "afile";
  std::ofstream(file) << "not a directory\n";
  const std::string cache = (file / "cache").string();
  const Run r = tmp.RunCliWithEnv("RAILVIB_CACHE_DIR='" + cache + "'",
                                  "screen --excitation axle-loads --speed 300 --distances 10");
  INFO(r.err);
  CHECK(r.exit_code == 0);  // a warning, not an error: the tables are rebuilt
  CHECK(StartsWith(FirstLine(r.err), "warning: the Green's function cache directory '" + cache +
                                         "' cannot be written"));
  CHECK(Contains(r.err, "RAILVIB_CACHE_DIR"));
  CHECK(r.err.find("cache directory") == r.err.rfind("cache directory"));  // once
}

// ---- honest reporting in verify ----

TEST_CASE("verify reports the flexible section apart from the transitions, the static state, and skips the "
          "screening with --no-compare",
          "[cli][fail-fast][verify]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "ver";
  const Run r = tmp.RunCli("verify --vehicle '" + kOneBogie +
                           "' --flexible-length 60 --speed 150 --excitation smooth --no-compare --record-rate 400"
                           " --distances 10 --quiet --json --out '" + dir.string() + "'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  auto number = [&](const std::string& key) {
    const auto at = r.out.find("\"" + key + "\": ");
    REQUIRE(at != std::string::npos);
    return std::stod(r.out.substr(at + key.size() + 4));
  };
  CHECK(Contains(r.out, "\"compared_with_screening\": false"));
  CHECK(number("screening_wall_time_s") == 0.0);
  // 400 Hz with the default step of 2.5e-4 s: a record every 10 steps.
  CHECK(number("record_dt_s") == Approx(2.5e-3).epsilon(1e-12));
  // Clearance max(10 m, 41.7 m/s x 0.1 s) = 10 m from both ends of the 60 m section.
  CHECK(number("statistics_half_length_m") == Approx(20.0).epsilon(1e-12));
  // The wheels ring in the transitions (the support stiffness changes 20-fold): a wider
  // force range there than on the flexible section, which stays near the static load.
  const double p = number("static_wheel_load_N");
  const double lo = number("min_contact_force_N"), hi = number("max_contact_force_N");
  const double tlo = number("transition_min_contact_force_N"), thi = number("transition_max_contact_force_N");
  CHECK(lo <= p);
  CHECK(hi >= p);
  CHECK(thi - tlo > hi - lo);
  // A smooth rail and a Thalys bogie: 1.5 % of the wheel load bounds the sleeper-passage
  // ripple on the flexible section (measured 69.9-70.8 kN of 70.3 kN).
  constexpr double kSmoothRailRipple = 0.015;
  CHECK(hi - lo < 2.0 * kSmoothRailRipple * p);
  CHECK(number("loss_of_contact_events") == 0.0);
  CHECK(number("transition_loss_of_contact_events") == 0.0);
  // Files: the static state of both wheels; nothing of the screening.
  const std::string statics = ReadFile(dir / "static_state.csv");
  CHECK(StartsWith(statics, "case_index,vehicle,site,overrides,excitation,seed,profile,speed_m_per_s,speed_kmh,"
                            "wheel,offset_behind_nose_m,position_x_m,static_wheel_load_N,contact_force_N,"
                            "rail_deflection_m,hertz_compression_m\n"));
  CHECK(Contains(statics, ",150,1,2.575,"));
  CHECK(NumLines(statics) == 3);
  for (const char* f : {"summary.csv", "bands.csv", "time_histories.csv", "ground_spectra.csv", "contact_forces.csv"})
    CHECK(fs::exists(dir / f));
  CHECK_FALSE(fs::exists(dir / "ballast_forces.csv"));  // only with --ballast-forces
  CHECK_FALSE(Contains(ReadFile(dir / "summary.csv"), "screening"));
  CHECK_FALSE(Contains(ReadFile(dir / "time_histories.csv"), "screening"));
  CHECK(NumLines(ReadFile(dir / "contact_forces.csv")) > 2);
}

TEST_CASE("verify counts contact losses on the flexible section and in the transitions apart", "[cli][verify]") {
  const TempDir tmp;
  // Unevenness x 20 in rms: several mm, the wheels jump.
  const Run r = tmp.RunCli("verify --vehicle '" + kOneBogie +
                           "' --flexible-length 30 --speed 288 --no-compare --distances 10 --quiet --json"
                           " --set-site unevenness.roughness_constant_m=2.12e-4 --seed 7");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  auto integer = [&](const std::string& key) {
    const auto at = r.out.find("\"" + key + "\": ");
    REQUIRE(at != std::string::npos);
    return std::stol(r.out.substr(at + key.size() + 4));
  };
  const long flexible = integer("loss_of_contact_events"), transitions = integer("transition_loss_of_contact_events");
  CHECK(flexible + transitions > 0);
  CHECK(flexible >= 0);
  CHECK(transitions >= 0);
}

TEST_CASE("screen on a layered site: the moving axle loads' PPV goes from the bottom material's to the top's with the layer's thickness",
          "[cli][soil][layered]") {
  // A soft layer (c_S = 100 m/s) over the Mevergnies half-space (176 m/s), receiver at
  // 10 m, 150 km/h: the axle loads' field is mostly quasi-static. Under a 3 m layer the
  // receiver (3.3 layer thicknesses away) sees the deep material's static field: the PPV
  // of the Mevergnies half-space, within a few per cent (measured -1 %). A 30 m layer holds
  // most of the field: the PPV rises towards that of a half-space of the top material,
  // and stays below it (measured 0.78 of it).
  const TempDir tmp;
  const std::string layered = "--site '" + std::string(RAILVIB_TEST_DATA_DIR) + "/soft_layer_site.toml'";
  auto ppv = [&](const std::string& site_args) {
    const Run r = tmp.RunCli("screen --excitation axle-loads --distances 10 --json " + site_args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const std::string key = "\"ppv_m_per_s\": ";
    const auto at = r.out.find(key);
    REQUIRE(at != std::string::npos);
    return std::stod(r.out.substr(at + key.size()));
  };
  const double p_bottom = ppv("--site mevergnies");
  const double p_thin = ppv(layered);
  const double p_thick = ppv(layered + " --set-site 'soil.layers[0].thickness_m=30'");
  const double p_top = ppv("--site mevergnies --set-site soil.half_space.young_modulus_Pa=41.6e6");
  INFO("PPV: bottom " << p_bottom << ", 3 m layer " << p_thin << ", 30 m layer " << p_thick << ", top " << p_top
                      << " m/s");
  constexpr double kThinTol = 0.05;  // [-] of the bottom material's PPV
  CHECK(std::isfinite(p_thin));
  CHECK(std::abs(p_thin - p_bottom) < kThinTol * p_bottom);
  CHECK(p_thin < p_thick);
  CHECK(p_thick < p_top);
  CHECK(p_thick - p_bottom > 0.5 * (p_top - p_bottom));
}

// The screening's numerical settings are data (issue 17): a preset of kind "screening",
// listed by `preset dump`, read by --screening and changed by --set-screening, with the
// same errors as the site's and the vehicle's keys.
TEST_CASE("screening settings: preset dump lists them, --set-screening and --screening set them, bad values are input errors",
          "[cli][fail-fast][settings]") {
  const TempDir tmp;
  const Run dump = tmp.RunCli("preset dump default");
  REQUIRE(dump.exit_code == 0);
  for (const char* key : {"screening.max_freq_Hz", "screening.record_lead_m", "screening.record_lead_per_distance",
                          "screening.kernel_tolerance", "screening.ground.remainder_reach_m"})
    CHECK(Contains(dump.out, key));
  CHECK(Contains(dump.out, "screening.record_lead_m                       m "));
  CHECK(tmp.RunCli("preset check default").exit_code == 0);

  const Run range = tmp.RunCli("screen --set-screening record_lead_per_distance=-1");
  CheckInputError(tmp, range, "error: --set-screening 'record_lead_per_distance=-1' (screening settings built-in preset 'default'");
  CHECK(Contains(range.err, "[0, inf)"));
  CheckInputError(tmp, tmp.RunCli("screen --set-screening no_such_key=1"),
                  "error: --set-screening 'no_such_key=1' (screening settings");
  const Run cross = tmp.RunCli("verify --set-screening max_freq_Hz=200");
  CheckInputError(tmp, cross, "error: ");
  CHECK(Contains(cross.err, "'screening.sample_rate_Hz' = 256"));
  CHECK(Contains(cross.err, "above 400 Hz"));

  // A lower band limit, from a flag and from a file (the default's text, `preset show`,
  // edited): the same run, and no band above it.
  const fs::path file = WriteCoarseScreening(tmp);
  const std::string run = "screen --excitation axle-loads --distances 10 --json";
  const Run flag = tmp.RunCli(run + kCoarseScreeningFlags);
  const Run from_file = tmp.RunCli(run + " --screening '" + file.string() + "'");
  REQUIRE(flag.exit_code == 0);
  REQUIRE(from_file.exit_code == 0);
  const auto bands_of = [](const std::string& json) { return json.substr(json.find("\"third_octave_bands\"")); };
  const auto nominal_max = [](const std::string& json) {
    double f_max = 0.0;
    for (std::size_t at = json.find("\"nominal_hz\": "); at != std::string::npos;
         at = json.find("\"nominal_hz\": ", at + 1))
      f_max = std::max(f_max, std::stod(json.substr(at + 14)));
    return f_max;
  };
  CHECK(bands_of(flag.out).substr(0, 4000) == bands_of(from_file.out).substr(0, 4000));
  CHECK(nominal_max(flag.out) <= 50.0);
  CHECK(nominal_max(tmp.RunCli(run).out) > 50.0);
  // --out writes the run's settings as a preset that --screening reads back: the same run.
  const fs::path out = tmp.path() / "coarse_out";
  REQUIRE(tmp.RunCli(run + kCoarseScreeningFlags + " --out '" + out.string() + "'").exit_code == 0);
  const fs::path written = out / "screening_settings.toml";
  REQUIRE(fs::exists(written));
  CHECK(tmp.RunCli("preset check '" + written.string() + "'").exit_code == 0);
  const Run read_back = tmp.RunCli(run + " --screening '" + written.string() + "'");
  REQUIRE(read_back.exit_code == 0);
  CHECK(bands_of(read_back.out).substr(0, 4000) == bands_of(flag.out).substr(0, 4000));
}

// The verification's time-domain settings are data too (issue 17): a preset of kind
// "verification", listed by `preset dump verification/default`, read by --verification
// and changed by --set-verification, which the numerical flags override.
TEST_CASE("verification settings: --set-verification, --verification FILE and the flag give the same run, and bad "
          "values are input errors",
          "[cli][fail-fast][settings]") {
  const TempDir tmp;
  const Run dump = tmp.RunCli("preset dump verification/default");
  REQUIRE(dump.exit_code == 0);
  for (const char* key : {"verification.flexible_length_m", "verification.dt_s", "verification.record_rate_Hz",
                          "verification.max_duration_s", "verification.ground.window_taper_m",
                          "verification.ground.ground.remainder_reach_m"})
    CHECK(Contains(dump.out, key));
  CHECK(tmp.RunCli("preset check verification/default").exit_code == 0);
  CHECK(Contains(tmp.RunCli("preset dump default").out, "screening.max_freq_Hz"));  // "default" stays the screening's
  CHECK(Contains(tmp.RunCli("preset list").out, "presets/verification/default.toml"));

  const Run range = tmp.RunCli("verify --set-verification max_mean_newton_fraction=2");
  CheckInputError(tmp, range,
                  "error: --set-verification 'max_mean_newton_fraction=2' (verification settings built-in preset 'default'");
  CHECK(Contains(range.err, "verification.max_mean_newton_fraction"));
  CHECK(Contains(range.err, "(0, 1]"));
  CheckInputError(tmp, tmp.RunCli("verify --set-verification no_such_key=1"),
                  "error: --set-verification 'no_such_key=1' (verification settings");
  // A key the screening sets, and a value the vehicle's time step limit refuses.
  const Run taken = tmp.RunCli("verify --set-verification max_freq_Hz=50");
  CheckInputError(tmp, taken, "error: --verification default --set-verification max_freq_Hz=50: ");
  CHECK(Contains(taken.err, "'verification.max_freq_Hz' = 50"));
  CHECK(Contains(taken.err, "screening.max_freq_Hz = 100"));
  const Run coarse_dt = tmp.RunCli("verify --set-verification dt_s=0.01");
  CheckInputError(tmp, coarse_dt, "error: --verification default --set-verification dt_s=0.01: ");
  CHECK(Contains(coarse_dt.err, "dt = 0.01 s is outside the allowed range (0, "));
  const fs::path wrong_kind = tmp.path() / "wrong_kind.toml";
  {
    std::ofstream f(wrong_kind);
    f << tmp.RunCli("preset show default").out;  // the screening's
  }
  CheckInputError(tmp, tmp.RunCli("verify --verification '" + wrong_kind.string() + "'"),
                  "error: " + wrong_kind.string() + ": key 'kind' = \"screening\"");

  // One short run (the time domain alone, 30 m of flexible track), its length given three
  // ways, and a flag that wins over the file: the same JSON but for the wall times.
  const auto without_wall_times = [](std::string json) {
    for (std::size_t at = json.find("wall_time_s\": "); at != std::string::npos; at = json.find("wall_time_s\": ", at)) {
      at += 14;
      json.erase(at, json.find_first_of(",}\n", at) - at);
    }
    return json;
  };
  const std::string run = "verify --vehicle '" + kOneBogie + "' --speed 100 --distances 10 --no-compare --quiet --json";
  const fs::path file = tmp.path() / "short_run.toml";
  const fs::path longer = tmp.path() / "longer_run.toml";
  {
    std::string text = tmp.RunCli("preset show verification/default").out;
    const std::string key = "flexible_length_m = 300.0";
    REQUIRE(text.find(key) != std::string::npos);
    std::ofstream(file) << std::string(text).replace(text.find(key), key.size(), "flexible_length_m = 30.0");
    std::ofstream(longer) << text.replace(text.find(key), key.size(), "flexible_length_m = 60.0");
  }
  const Run flag = tmp.RunCli(run + " --flexible-length 30");
  const Run set = tmp.RunCli(run + " --set-verification flexible_length_m=30");
  const Run from_file = tmp.RunCli(run + " --verification '" + file.string() + "'");
  const Run flag_wins = tmp.RunCli(run + " --verification '" + longer.string() + "' --flexible-length 30");
  REQUIRE(flag.exit_code == 0);
  REQUIRE(set.exit_code == 0);
  REQUIRE(from_file.exit_code == 0);
  REQUIRE(flag_wins.exit_code == 0);
  CHECK(Contains(flag.out, "\"flexible_length_m\": 30"));
  CHECK(without_wall_times(set.out) == without_wall_times(flag.out));
  CHECK(without_wall_times(from_file.out) == without_wall_times(flag.out));
  CHECK(without_wall_times(flag_wins.out) == without_wall_times(flag.out));
}
