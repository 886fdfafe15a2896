// Measured rail profiles through the CLI (issue 14):
//  - screen --profile of a sinusoid puts the line f = v / lambda into the contact force
//    and, Doppler-spread around it, into the ground spectrum;
//  - screen --profile-out -> screen --profile reproduces the seeded run;
//  - railvib profile: the Welch PSD of a seeded profile against the site's law within
//    its statistical error, the files and their unit-named columns, the fitted site
//    preset usable as --site, and errors that name the file, row and value;
//  - a bad case row is reported with the file name, row and column before any run.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"

namespace fs = std::filesystem;
using namespace railvib::test;  // TempDir, Run, ReadFile, Contains, HasNonFinite

namespace {

const std::string kOneBogie = std::string(RAILVIB_TEST_DATA_DIR) + "/thalys_one_bogie.toml";
constexpr double kPi = 3.14159265358979323846;

std::vector<std::string> SplitLine(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// A CSV file as rows of named cells.
std::vector<std::map<std::string, std::string>> ReadCsv(const fs::path& p) {
  std::stringstream ss(ReadFile(p));
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(ss, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) {
      header = SplitLine(line);
      continue;
    }
    const auto cells = SplitLine(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

double Num(const std::map<std::string, std::string>& row, const std::string& key) {
  const auto it = row.find(key);
  REQUIRE(it != row.end());
  return std::stod(it->second);
}

double JsonNumber(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  REQUIRE(at != std::string::npos);
  return std::stod(json.substr(at + key.size() + 4));
}

std::vector<double> JsonNumbers(const std::string& json, const std::string& key) {
  std::vector<double> out;
  const std::string k = "\"" + key + "\": ";
  for (auto at = json.find(k); at != std::string::npos; at = json.find(k, at + 1))
    out.push_back(std::stod(json.substr(at + k.size())));
  return out;
}

}  // namespace

TEST_CASE("screen --profile of a sinusoid gives the line f = v / lambda in the contact force and the ground spectrum",
          "[cli][profile]") {
  const TempDir tmp;
  // lambda = 1.5 m: the bogie's wheelbase (3 m) is two wavelengths, so the two wheels'
  // dynamic loads add in phase at the receiver (at lambda = 2 m they cancel at f0).
  constexpr double kWavelength = 1.5;    // [m]
  constexpr double kAmplitude = 1e-5;    // [m], a sine well inside the linear range
  constexpr double kSpeedKmh = 144.0;    // 40 m/s
  const double v = kSpeedKmh / 3.6, f0 = v / kWavelength;  // 26.67 Hz
  const fs::path prof = tmp.path() / "sine.csv";
  {
    std::ofstream out(prof);
    out << "x_m,z_m\n";
    char buf[64];
    for (int i = 0; i <= 80000; ++i) {  // -400 .. 400 m every 1 cm
      const double x = -400.0 + 0.01 * i;
      std::snprintf(buf, sizeof buf, "%.4f,%.9e\n", x, kAmplitude * std::sin(2.0 * kPi * x / kWavelength));
      out << buf;
    }
  }
  const fs::path dir = tmp.path() / "out";
  const Run r = tmp.RunCli("screen --vehicle '" + kOneBogie + "' --distances 10 --speed 144 --profile '" +
                           prof.string() + "' --json --out '" + dir.string() + "'");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_FALSE(HasNonFinite(r.out));

  // Contact force: the largest line between 5 Hz and below the sleeper passing (v / 0.6 m
  // = 66.7 Hz, which the smooth rail gives too) lies within one line spacing v / L_p of f0.
  constexpr double kLowHz = 5.0, kHighHz = 50.0;
  const auto contact = ReadCsv(dir / "contact_forces.csv");
  REQUIRE(contact.size() > 10);
  double best_f = 0.0, best_a = 0.0, spacing = 1e9, prev = -1.0;
  for (const auto& row : contact) {
    const double f = Num(row, "freq_hz"), a = Num(row, "front_wheel_force_amplitude_N");
    if (prev >= 0.0 && f > prev) spacing = std::min(spacing, f - prev);
    prev = f;
    if (f > kLowHz && f < kHighHz && a > best_a) best_a = a, best_f = f;
  }
  CHECK(std::abs(best_f - f0) <= spacing);
  for (const auto& row : contact) {  // every row carries the profile as its key
    CHECK(row.at("profile") == prof.string());
    CHECK(row.at("seed").empty());
  }

  // Ground spectrum at 10 m: a source moving at v past the receiver is heard Doppler
  // shifted, f0 / (1 -+ v/c cos theta); for surface waves of c >= 120 m/s (the site's
  // Rayleigh speed is about 150 m/s) that spreads the line over 0.75 .. 1.5 f0 at 40 m/s.
  // The spectrum at f0 (closest approach) lies on that plateau, and the plateau holds
  // almost all of the 5-50 Hz energy (the rest: the quasi-static field's tail and the
  // sleeper passing's lower Doppler edge).
  constexpr double kDopplerLow = 0.75, kDopplerHigh = 1.5;
  constexpr double kOnPlateau = 0.5;       // |V(f0)| against the 5-50 Hz maximum (measured 0.96)
  constexpr double kPlateauShare = 0.9;    // energy share of the Doppler band (measured > 0.99)
  const auto ground = ReadCsv(dir / "ground_spectra.csv");
  double vmax = 0.0, v_at_f0 = 0.0, df_best = 1e9, e_all = 0.0, e_band = 0.0;
  for (const auto& row : ground) {
    if (row.at("path") != "screening" || Num(row, "distance_m") != 10.0) continue;
    const double f = Num(row, "freq_hz"), a = Num(row, "velocity_spectrum_abs_m_per_s_per_hz");
    if (f < kLowHz || f > kHighHz) continue;
    vmax = std::max(vmax, a);
    e_all += a * a;
    if (f > kDopplerLow * f0 && f < kDopplerHigh * f0) e_band += a * a;
    if (std::abs(f - f0) < df_best) df_best = std::abs(f - f0), v_at_f0 = a;
  }
  REQUIRE(vmax > 0.0);
  CHECK(v_at_f0 > kOnPlateau * vmax);
  CHECK(e_band > kPlateauShare * e_all);
  // The one-third octave band holding f0 (25 Hz: 22.4-28.2 Hz) is the band max of 8-80 Hz.
  CHECK(JsonNumber(r.out, "band_max_centre_hz") == 25.0);
}

TEST_CASE("screen --profile-out, then screen --profile of that file, reproduces the seeded run", "[cli][profile]") {
  const TempDir tmp;
  const fs::path prof = tmp.path() / "seed3.csv";
  const std::string common = "screen --vehicle '" + kOneBogie + "' --distances 10,20 --speed 200 --json";
  const Run seeded = tmp.RunCli(common + " --seed 3 --profile-out '" + prof.string() + "'");
  INFO(seeded.err);
  REQUIRE(seeded.exit_code == 0);
  REQUIRE(fs::exists(prof));
  const Run replay = tmp.RunCli(common + " --profile '" + prof.string() + "'");
  INFO(replay.err);
  REQUIRE(replay.exit_code == 0);
  // The file holds one period of the seed's profile, Fourier-interpolated to 98304
  // samples and written to 17 digits; read back and conditioned on the same grid it is
  // the seed's lines to round-off (measured 1e-14 relative in PPV).
  constexpr double kRoundTrip = 1e-9;
  for (const char* key : {"ppv_m_per_s", "rms_m_per_s", "band_max_pass_by_rms_m_per_s", "kb_fmax_m_per_s"}) {
    const auto a = JsonNumbers(seeded.out, key), b = JsonNumbers(replay.out, key);
    INFO(key);
    REQUIRE(a.size() >= 2);  // per receiver (rms_m_per_s also per band)
    REQUIRE(b.size() == a.size());
    for (std::size_t i = 0; i < a.size(); ++i) CHECK(b[i] == Approx(a[i]).epsilon(kRoundTrip).margin(1e-20));
  }
  // The replay names its profile, the seeded run its seed.
  CHECK(Contains(replay.out, "\"profile\": \"" + prof.string() + "\""));
  CHECK(Contains(seeded.out, "\"seed\": 3"));
  // With a profile the screening is deterministic: --realisations is refused.
  const Run refused = tmp.RunCli(common + " --profile '" + prof.string() + "' --realisations 4");
  CHECK(refused.exit_code == 2);
  CHECK(Contains(refused.err, "--realisations"));
}

TEST_CASE("railvib profile: the PSD of a seeded profile against the site's law, bands, files and a fitted site",
          "[cli][profile]") {
  const TempDir tmp;
  const fs::path prof = tmp.path() / "seed1.csv";
  REQUIRE(tmp.RunCli("screen --vehicle '" + kOneBogie + "' --distances 10 --speed 200 --seed 1 --excitation full"
                     " --profile-out '" + prof.string() + "' --json").exit_code == 0);
  const fs::path dir = tmp.path() / "prof";
  const Run r = tmp.RunCli("profile '" + prof.string() + "' --out '" + dir.string() + "' --plot --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_FALSE(HasNonFinite(r.out));
  CHECK(JsonNumber(r.out, "schema_version") == 1.0);
  for (const char* f : {"psd.csv", "bands.csv", "unevenness_fit.toml", "site_fitted.toml", "profile_psd.png",
                        "manifest.json"})
    CHECK(fs::exists(dir / f));
  CHECK(StartsWith(ReadFile(dir / "psd.csv"), "wavenumber_rad_per_m,wavelength_m,psd_m2_per_rad_per_m,"
                                              "preset_psd_m2_per_rad_per_m,fitted_psd_m2_per_rad_per_m\n"));
  CHECK(StartsWith(ReadFile(dir / "bands.csv"),
                   "band_nominal_wavelength_m,band_shortest_wavelength_m,band_longest_wavelength_m,rms_m,"
                   "level_db_re_1e-6_m,preset_rms_m,fitted_rms_m,degrees_of_freedom\n"));

  // The seed's profile holds the site's lines over 0.1-10 m: in every band inside that
  // range the Welch variance is the law's within its chi^2 error. The variance ratio of a
  // band with nu degrees of freedom has a standard deviation sqrt(2/nu); 4 of them over
  // about 19 bands leave a false alarm far below 1e-3 (the bands at the ends reach past
  // the generated range and are left out).
  constexpr double kSigmas = 4.0;
  const auto bands = ReadCsv(dir / "bands.csv");
  int inside = 0;
  for (const auto& b : bands) {
    if (Num(b, "band_shortest_wavelength_m") < 0.1 || Num(b, "band_longest_wavelength_m") > 10.0) continue;
    ++inside;
    const double ratio = std::pow(Num(b, "rms_m") / Num(b, "preset_rms_m"), 2);
    INFO("band " << b.at("band_nominal_wavelength_m") << " m, ratio " << ratio);
    CHECK(std::abs(ratio - 1.0) < kSigmas * std::sqrt(2.0 / Num(b, "degrees_of_freedom")));
  }
  CHECK(inside >= 15);

  // The fitted site is a preset: screen runs with it.
  const Run as_site = tmp.RunCli("screen --vehicle '" + kOneBogie + "' --site '" + (dir / "site_fitted.toml").string() +
                                 "' --distances 10 --speed 200 --json");
  INFO(as_site.err);
  CHECK(as_site.exit_code == 0);
  CHECK(Contains(as_site.out, "(fitted)"));
  CHECK(Contains(ReadFile(dir / "unevenness_fit.toml"), "[unevenness]"));

  // The table: bands in um, the fitted law as an [unevenness] table.
  const Run table = tmp.RunCli("profile '" + prof.string() + "'");
  REQUIRE(table.exit_code == 0);
  CHECK(Contains(table.out, "rms [um]"));
  CHECK(Contains(table.out, "[unevenness]"));
  // --out refuses to overwrite without --force, and replaces with it.
  CHECK(tmp.RunCli("profile '" + prof.string() + "' --out '" + dir.string() + "'").exit_code == 2);
  CHECK(tmp.RunCli("profile '" + prof.string() + "' --out '" + dir.string() + "' --force").exit_code == 0);
  CHECK_FALSE(fs::exists(dir / "profile_psd.png"));  // replaced: no --plot this time
}

TEST_CASE("railvib profile: errors name the file, the row and the value, and exit 2", "[cli][profile][fail-fast]") {
  const TempDir tmp;
  const fs::path bad = tmp.path() / "bad.csv";
  std::ofstream(bad) << "x_m,z_m\n0,0\n0.1,abc\n";
  Run r = tmp.RunCli("profile '" + bad.string() + "'");
  CHECK(r.exit_code == 2);
  CHECK(Contains(r.err, bad.string() + ": data row 2, column 'z_m': 'abc' is not a finite number"));

  const fs::path shortp = tmp.path() / "short.csv";
  std::ofstream(shortp) << "x_m,z_m\n0,0\n0.1,0\n0.2,1e-6\n";
  r = tmp.RunCli("profile '" + shortp.string() + "'");
  CHECK(r.exit_code == 2);
  CHECK(Contains(r.err, shortp.string() + ": the record holds 3 samples"));

  r = tmp.RunCli("profile '" + (tmp.path() / "missing.csv").string() + "'");
  CHECK(r.exit_code == 2);
  CHECK(Contains(r.err, "missing.csv"));

  r = tmp.RunCli("profile '" + bad.string() + "' --band 3:1");
  CHECK(r.exit_code == 2);
  CHECK(Contains(r.err, "--band '3:1'"));

  r = tmp.RunCli("profile '" + bad.string() + "' --plot");
  CHECK(r.exit_code == 2);
  CHECK(Contains(r.err, "--out"));

  r = tmp.RunCli("profile --help");
  CHECK(r.exit_code == 0);
  CHECK(Contains(r.out, "x_m,z_m or x_m,z_left_m,z_right_m"));
}

TEST_CASE("screen --cases: a bad row is reported with the file name, row and column before any run",
          "[cli][cases][fail-fast]") {
  const TempDir tmp;
  const fs::path cases = tmp.path() / "cases.csv";
  std::ofstream(cases) << "vehicle,site,speed_kmh\n" << kOneBogie << ",mevergnies,200\n"
                       << kOneBogie << ",mevergnies,fast\n";
  const fs::path dir = tmp.path() / "out";
  const Run r = tmp.RunCli("screen --cases '" + cases.string() + "' --distances 10 --out '" + dir.string() + "'");
  CHECK(r.exit_code == 2);
  CHECK(Contains(r.err, cases.string() + ": data row 2, column 'speed_kmh': 'fast' is not a finite number"));
  CHECK_FALSE(fs::exists(dir));  // nothing computed, nothing written
}

TEST_CASE("verify --profile-out, then verify --profile of that file, reproduces the seeded time-domain run",
          "[cli][profile][verify]") {
  const TempDir tmp;
  const fs::path prof = tmp.path() / "seed2.csv";
  const std::string common = "verify --vehicle '" + kOneBogie +
                             "' --speed 100 --flexible-length 30 --distances 10 --no-compare --quiet --json";
  const Run seeded = tmp.RunCli(common + " --seed 2 --profile-out '" + prof.string() + "'");
  INFO(seeded.err);
  REQUIRE(seeded.exit_code == 0);
  REQUIRE(fs::exists(prof));
  const Run replay = tmp.RunCli(common + " --profile '" + prof.string() + "'");
  INFO(replay.err);
  REQUIRE(replay.exit_code == 0);
  // The same lines drive the wheels (to round-off); the Newmark/Newton run is
  // deterministic, so the contact forces and the ground response agree far below any
  // physical tolerance (1e-6 relative leaves room for the Newton stopping test).
  constexpr double kRoundTrip = 1e-6;
  for (const char* key : {"ppv_m_per_s", "min_contact_force_N", "max_contact_force_N", "kb_fmax_m_per_s"}) {
    INFO(key);
    CHECK(JsonNumber(replay.out, key) == Approx(JsonNumber(seeded.out, key)).epsilon(kRoundTrip));
  }
  CHECK(Contains(replay.out, "\"profile\": \"" + prof.string() + "\""));
}

TEST_CASE("railvib profile: a two-rail record is the mean of its rails", "[cli][profile]") {
  const TempDir tmp;
  const fs::path one = tmp.path() / "one.csv", two = tmp.path() / "two.csv";
  {
    std::ofstream a(one), b(two);
    a << "x_m,z_m\n";
    b << "x_m,z_left_m,z_right_m\n";
    char buf[128];
    for (int i = 0; i < 8192; ++i) {  // 82 m every 1 cm
      const double x = 0.01 * i;
      const double mean = 2e-5 * std::sin(2.0 * kPi * x / 3.1) + 5e-6 * std::sin(2.0 * kPi * x / 0.7);
      const double half_difference = 1e-5 * std::cos(2.0 * kPi * x / 1.3);  // cancels in the mean
      std::snprintf(buf, sizeof buf, "%.4f,%.17g\n", x, mean);
      a << buf;
      std::snprintf(buf, sizeof buf, "%.4f,%.17g,%.17g\n", x, mean + half_difference, mean - half_difference);
      b << buf;
    }
  }
  const Run r1 = tmp.RunCli("profile '" + one.string() + "' --json");
  const Run r2 = tmp.RunCli("profile '" + two.string() + "' --json");
  INFO(r1.err << r2.err);
  REQUIRE(r1.exit_code == 0);
  REQUIRE(r2.exit_code == 0);
  CHECK(Contains(r2.out, "\"two_rails_averaged\": true"));
  CHECK(Contains(r1.out, "\"two_rails_averaged\": false"));
  // The same samples up to the round-off of (m + d) + (m - d) over 2.
  constexpr double kMeanOfRails = 1e-9;
  CHECK(JsonNumber(r2.out, "rms_m") == Approx(JsonNumber(r1.out, "rms_m")).epsilon(kMeanOfRails));
}
