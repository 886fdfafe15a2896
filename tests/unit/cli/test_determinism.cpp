// The `railvib` binary as a user or a batch job runs it (issue 8):
//  - the same inputs and seed give byte-identical stdout, run after run (the
//    second screen run reads the Green's function cache the first one wrote, so
//    this also pins that a cached table reproduces the computed one exactly);
//  - --out refuses a non-empty directory without --force (exit 2, names it);
//  - bad input exits 2 with a message naming the option or key, the value and
//    the allowed range (STYLE.md section 8);
//  - a numerical failure at run time exits 1.
// The binary runs through cli_runner.hpp (a private directory and cache per test).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <utility>

#include "support/cli_runner.hpp"
#include "support/csv_rows.hpp"

namespace fs = std::filesystem;
using namespace railvib::test;  // TempDir, Run, ReadFile, Contains, HasNonFinite

TEST_CASE("screen --json is byte-identical for the same inputs and seed", "[cli][determinism]") {
  const TempDir tmp;
  const std::string args = "screen --json --distances 10,20 --seed 3";
  const Run first = tmp.RunCli(args);
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  REQUIRE(Contains(first.out, "\"seed\": 3"));
  CHECK_FALSE(HasNonFinite(first.out));
  const Run second = tmp.RunCli(args);  // reads the cache the first run wrote
  REQUIRE(second.exit_code == 0);
  CHECK(second.out == first.out);
}

TEST_CASE("modes --json is byte-identical run after run", "[cli][determinism]") {
  const TempDir tmp;
  const Run first = tmp.RunCli("modes --json");
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  REQUIRE(Contains(first.out, "car body bounce"));
  CHECK_FALSE(HasNonFinite(first.out));
  const Run second = tmp.RunCli("modes --json");
  REQUIRE(second.exit_code == 0);
  CHECK(second.out == first.out);
}

TEST_CASE("screen --out refuses a non-empty directory unless --force", "[cli]") {
  const TempDir tmp;
  const fs::path dir = tmp.path() / "study";
  fs::create_directories(dir);
  std::ofstream(dir / "keep.txt") << "earlier results\n";

  const Run refused = tmp.RunCli("screen --excitation axle-loads --distances 10 --out '" + dir.string() + "'");
  CHECK(refused.exit_code == 2);
  CHECK(Contains(refused.err, dir.string()));
  CHECK(Contains(refused.err, "--force"));
  CHECK(ReadFile(dir / "keep.txt") == "earlier results\n");  // untouched
  CHECK_FALSE(fs::exists(dir / "summary.csv"));

  // --force replaces only a directory railvib wrote (issue 14): foreign files stay.
  const Run foreign = tmp.RunCli("screen --excitation axle-loads --distances 10 --out '" + dir.string() + "' --force");
  CHECK(foreign.exit_code == 2);
  CHECK(Contains(foreign.err, "manifest.json"));
  CHECK(ReadFile(dir / "keep.txt") == "earlier results\n");

  const fs::path own = tmp.path() / "own";
  REQUIRE(tmp.RunCli("screen --excitation axle-loads --distances 10 --out '" + own.string() + "'").exit_code == 0);
  std::ofstream(own / "stale.csv") << "last run\n";
  CHECK(tmp.RunCli("screen --excitation axle-loads --distances 10 --out '" + own.string() + "'").exit_code == 2);
  const Run forced = tmp.RunCli("screen --excitation axle-loads --distances 10 --out '" + own.string() + "' --force");
  INFO(forced.err);
  CHECK(forced.exit_code == 0);
  CHECK(fs::exists(own / "summary.csv"));
  CHECK_FALSE(fs::exists(own / "stale.csv"));  // replaced, not left beside the new files
}

TEST_CASE("bad command-line values exit 2 naming the option, the value and the range", "[cli]") {
  const TempDir tmp;
  // Each of these fails before any computation, so the cases are cheap.
  SECTION("negative speed") {
    const Run r = tmp.RunCli("screen --speed -100");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.err, "--speed"));
    CHECK(Contains(r.err, "-100"));
    CHECK(Contains(r.err, "> 0"));
  }
  SECTION("speed outside the screening's range") {
    const Run r = tmp.RunCli("screen --speed 1e9 --distances 10");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.err, "speed"));
    CHECK(Contains(r.err, "1e+09"));
    CHECK(Contains(r.err, "[18, 540] km/h"));
  }
  SECTION("not a number in --speed") {
    const Run r = tmp.RunCli("screen --speed nan");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.err, "--speed 'nan'"));
  }
  SECTION("malformed --distances") {
    const Run r = tmp.RunCli("screen --distances 10,x5");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.err, "--distances '10,x5'"));
    CHECK(Contains(r.err, "'x5' is not a number"));
  }
  SECTION("empty item in --distances") {
    const Run r = tmp.RunCli("screen --distances 10,,20");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.err, "--distances '10,,20'"));
  }
  SECTION("--distances outside the allowed range") {
    const Run r = tmp.RunCli("screen --distances 1e9");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.err, "1e+09 m"));
    CHECK(Contains(r.err, "allowed range"));
  }
  SECTION("--realisations outside [1, 10000]") {
    const Run r = tmp.RunCli("screen --realisations 0");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.err, "--realisations 0"));
    CHECK(Contains(r.err, "[1, 10000]"));
  }
  SECTION("--realisations too large for an int") {
    const Run r = tmp.RunCli("screen --realisations 99999999999");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.err, "--realisations"));
  }
  SECTION("unknown preset name lists the built-in ones") {
    const Run r = tmp.RunCli("screen --vehicle tgv_nosuch");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.err, "'tgv_nosuch'"));
    CHECK(Contains(r.err, "thalys"));
    CHECK(Contains(r.err, "eurostar"));
  }
  SECTION("unknown --set key") {
    const Run r = tmp.RunCli("modes --set-vehicle bogie_types[0].no_such_key_kg=1");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.err, "bogie_types[0].no_such_key_kg"));
  }
  SECTION("--set value outside the key's range") {
    const Run r = tmp.RunCli("modes --set-site soil.half_space.poisson_ratio=0.7");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.err, "soil.half_space.poisson_ratio"));
    CHECK(Contains(r.err, "0.7"));
    CHECK(Contains(r.err, "[0, 0.5)"));
  }
  SECTION("frequency grid with max < min") {
    const Run r = tmp.RunCli("track --f 1:0:1");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.err, "--f '1:0:1'"));
    CHECK(Contains(r.err, "0 <= min < max"));
  }
  SECTION("unknown option") {
    const Run r = tmp.RunCli("screen --sped 100");
    CHECK(r.exit_code == 2);
    CHECK(Contains(r.out + r.err, "--sped"));
  }
}

TEST_CASE("a numerical failure at run time exits 1", "[cli]") {
  const TempDir tmp;
  // A secondary damping of 1e300 N s/m overflows the coupled bogie's state
  // matrix, so its eigen-analysis fails: a NumericalError, not a ConfigError
  // (the value is inside the key's declared range).
  const Run r = tmp.RunCli("modes --set-vehicle bogie_types[0].secondary_damping_N_s_per_m=1e300");
  CHECK(r.exit_code == 1);
  CHECK(Contains(r.err, "error: numerical failure"));
}

TEST_CASE("a warning that several cases share is printed once", "[cli]") {
  // Two trains at 300 km/h, above half the Mevergnies soil's Rayleigh speed: both cases
  // carry the same speed warning.
  const TempDir tmp;
  const Run r = tmp.RunCli("screen --vehicle thalys,ice --speed 300 --distances 10 --excitation axle-loads");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string warning = "warning: speed 300 km/h is";
  std::size_t count = 0;
  for (std::size_t at = r.err.find(warning); at != std::string::npos; at = r.err.find(warning, at + 1)) ++count;
  CHECK(count == 1);
}

namespace {
// bands.csv's rows at one distance: nominal centre -> (record level, pass-by level) [dB],
// NaN for an empty cell.
std::map<double, std::pair<double, double>> BandLevelsAt(const fs::path& file, double distance) {
  auto num = [](const std::string& s) { return s.empty() ? std::nan("") : std::stod(s); };
  std::map<double, std::pair<double, double>> out;
  for (const auto& row : Rows(ReadFile(file)))
    if (std::stod(row.at("distance_m")) == distance)
      out[std::stod(row.at("band_nominal_hz"))] = {num(row.at("level_db_re_1e-9_m_per_s")),
                                                   num(row.at("pass_by_level_db_re_1e-9_m_per_s"))};
  return out;
}
}  // namespace

TEST_CASE("bands.csv: a receiver's pass-by band levels do not depend on the other receivers", "[cli][determinism]") {
  // A farther receiver lengthens the record (its lead is 6 x the farthest distance), so
  // the record rms of a band at 10 m falls (4 dB at 40 Hz with a receiver at 100 m); the
  // pass-by rms sqrt(E_b / T_p) does not, in the bands whose energy comes from the
  // train's passage. Measured at 25-100 Hz: within 0.02 dB (the two frequency grids cut
  // the band edges differently). Below 25 Hz the longer record also holds more of the
  // approach and departure, which reach 10 m at these frequencies (up to 0.9 dB at
  // 10-20 Hz, 1.4 dB at 2.5 Hz, where a band holds few frequency bins): not compared.
  constexpr double kGridTolDb = 0.05;
  constexpr double kLowestComparedHz = 25.0;
  const TempDir tmp;
  for (const auto& [d, dir] : {std::pair{"10", "alone"}, std::pair{"10,100", "with_far"}}) {
    const Run r =
        tmp.RunCli(std::string("screen --distances ") + d + " --out '" + (tmp.path() / dir).string() + "'");
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
  }
  const auto alone = BandLevelsAt(tmp.path() / "alone" / "bands.csv", 10.0);
  const auto with_far = BandLevelsAt(tmp.path() / "with_far" / "bands.csv", 10.0);
  REQUIRE(alone.size() == with_far.size());
  int compared = 0;
  for (const auto& [f, levels] : alone) {
    const double a = levels.second, b = with_far.at(f).second;
    if (f < kLowestComparedHz || std::isnan(a) || std::isnan(b)) continue;
    INFO("band " << f << " Hz: " << a << " dB alone, " << b << " dB with a receiver at 100 m");
    CHECK(std::abs(a - b) <= kGridTolDb);
    ++compared;
  }
  CHECK(compared >= 6);
  // The record levels do differ: why the pass-by columns are there.
  CHECK(alone.at(40.0).first - with_far.at(40.0).first > 1.0);
}
