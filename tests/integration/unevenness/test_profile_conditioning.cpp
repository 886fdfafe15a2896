// Tests of unevenness/measured_profile.hpp ConditionProfile and periodic_profile.hpp:
// a measured record made one period of a run (resampled, mean and trend removed,
// band-limited), the round trip through a written profile file, and the length checks.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/profile_csv.hpp"
#include "railvib/unevenness/measured_profile.hpp"
#include "railvib/unevenness/profile.hpp"

using railvib::Vec;
using railvib::units::kTwoPi;
namespace unev = railvib::unevenness;
namespace fs = std::filesystem;

namespace {

// The paper's site: L_p = 1024 bays of 0.6 m, band 0.1-10 m.
constexpr double kPeriod = 614.4;  // [m]

unev::ProfileConditioning Conditioning(double begin, double end) {
  unev::ProfileConditioning c;
  c.period = kPeriod;
  c.min_wavelength = 0.1;
  c.max_wavelength = 10.0;
  c.needed_begin = begin;
  c.needed_end = end;
  return c;
}

// A record x_0 + j dx, j = 0 .. n-1, of h(x).
template <class F>
unev::MeasuredProfile Record(double x0, double dx, int n, F h) {
  std::vector<double> x(n), z(n);
  for (int j = 0; j < n; ++j) {
    x[j] = x0 + j * dx;
    z[j] = h(x[j]);
  }
  return unev::MeasuredProfile(x, z);
}

}  // namespace

TEST_CASE("a written profile file read back gives the seed's lines to round-off", "[unevenness][measured][roundtrip]") {
  // --profile-out then --profile: the realisation of a seed over one period, written on
  // the tool's grid (16 samples per 0.1 m, shortest round-trip decimals), read and
  // conditioned. The file covers the whole window and is periodic, so end matching and
  // the mean change only k = 0, and the FFT of the period gives the lines back.
  unev::UnevennessParams p;
  p.profile_period = kPeriod;
  const unev::RandomProfile seeded(p, 7);
  const std::size_t m = unev::ProfileGridSize(kPeriod, p.min_wavelength);
  CHECK(m == 98304);  // 16 x 614.4 / 0.1 = 98304 = 3 x 2^15, a fast size already
  const fs::path file = fs::temp_directory_path() / ("railvib_profile_roundtrip_" + std::to_string(::getpid()) + ".csv");
  { std::ofstream(file) << railvib::io::ProfileCsvText(seeded, m, {"test"}); }
  const railvib::io::ProfileFile f = railvib::io::ReadProfileCsv(file);
  fs::remove(file);
  CHECK_FALSE(f.two_rails);
  CHECK(f.profile.x_min() == -0.5 * kPeriod);
  CHECK(f.profile.x_max() == Approx(0.5 * kPeriod).epsilon(1e-15));

  auto c = Conditioning(-185.0, 165.0);
  c.origin = 0.5 * (f.profile.x_min() + f.profile.x_max());
  const unev::ConditionedProfile out = unev::ConditionProfile(f.profile, c);
  CHECK_FALSE(out.tapered);
  CHECK(out.notes.empty());
  REQUIRE(out.profile.first_index() == seeded.first_index());
  REQUIRE(out.profile.lines().size() == seeded.lines().size());
  // Round-off: the decimals of x and z are exact round trips; what is left is the FFT's
  // and the interpolation weights' last bits, relative to the largest line.
  constexpr double kRoundOff = 1e-10;  // relative to the largest amplitude
  double a_max = 0.0;
  for (const auto& l : seeded.lines()) a_max = std::max(a_max, l.amplitude);
  double worst = 0.0;
  for (std::size_t i = 0; i < seeded.lines().size(); ++i) {
    const auto z0 = unev::LineComplexAmplitude(seeded.lines()[i], 0.0);
    const auto z1 = unev::LineComplexAmplitude(out.profile.lines()[i], 0.0);
    worst = std::max(worst, std::abs(z1 - z0) / a_max);
  }
  CHECK(worst < kRoundOff);
  CHECK(std::abs(out.trend_slope) < 1e-15);
}

TEST_CASE("conditioning: a sine over the window gives one line, mean and trend go", "[unevenness][measured]") {
  // h = 1 mm cos(2π x/λ + 0.4) + 5 mm + 2e-4 x, λ = L_p/256 = 2.4 m, sampled every
  // 0.05 m over more than the window. The window's end values differ by the trend only
  // (the sine has whole periods in L_p), so end matching removes the line exactly.
  const double lambda = kPeriod / 256.0;
  const auto rec = Record(-320.0, 0.05, 12801, [&](double x) {
    return 1e-3 * std::cos(kTwoPi * x / lambda + 0.4) + 5e-3 + 2e-4 * x;
  });
  auto c = Conditioning(-240.0, 240.0);
  const auto out = unev::ConditionProfile(rec, c);
  CHECK_FALSE(out.tapered);
  CHECK(out.trend_slope == Approx(2e-4).epsilon(1e-9));
  REQUIRE(out.notes.size() == 1);  // the record is longer than one period
  CHECK_THAT(out.notes[0], Catch::Contains("only that period"));
  // Linear interpolation of samples dx = 0.05 m apart acts as the filter sinc²(dx/λ) on
  // average over the resampling points: the sine's amplitude drops by (π dx/λ)²/3 =
  // 1.4e-3 for λ = 2.4 m; the other lines hold the interpolation's residue at the
  // harmonics of the sample spacing, out of the band. Bound: twice that.
  const double kInterpolation = 2.0 * std::pow(railvib::units::kPi * 0.05 / lambda, 2) / 3.0;  // relative
  for (const auto& l : out.profile.lines()) {
    const auto k = std::lround(l.wavenumber * kPeriod / kTwoPi);
    if (k == 256) {
      CHECK(l.amplitude == Approx(1e-3).epsilon(kInterpolation));
      CHECK(std::remainder(l.phase - 0.4, kTwoPi) == Approx(0.0).margin(1e-9));
    } else {
      CHECK(l.amplitude < 1e-12);
    }
  }
}

TEST_CASE("conditioning: a record shorter than the period is tapered, and must cover the span",
          "[unevenness][measured]") {
  const double lambda = kPeriod / 300.0;
  auto h = [&](double x) { return 1e-3 * std::sin(kTwoPi * x / lambda); };
  const auto rec = Record(1000.0, 0.02, 30001, h);  // 600 m of chainage, centred on x_m = 1300
  auto c = Conditioning(-240.0, 240.0);
  c.origin = 1300.0;
  const auto out = unev::ConditionProfile(rec, c);
  CHECK(out.tapered);
  CHECK(out.used_begin == Approx(-300.0));
  CHECK(out.used_end == Approx(300.0));
  // Inside the span the profile is the record (band-limited), to the interpolation and
  // the taper's leakage through the sharp band limit.
  constexpr double kInsideSpan = 2e-2;  // relative to the amplitude
  for (double x : {-230.0, -100.0, 0.0, 57.3, 230.0})
    CHECK(out.profile.Evaluate(x) == Approx(h(x + 1300.0)).margin(kInsideSpan * 1e-3));
  // Outside the record the profile is zero (up to the band limit's leakage).
  CHECK(std::abs(out.profile.Evaluate(305.0)) < kInsideSpan * 1e-3);

  // The span must be at least λ_max inside the record's ends: 295 m is not.
  c.needed_end = 295.0;
  CHECK_THROWS_WITH(unev::ConditionProfile(rec, c), Catch::Contains("the passage needs x = -240 m .. 295 m") &&
                                                        Catch::Contains("covers track x = -300 m .. 300 m"));
  // Repeated, it covers the whole period.
  c.repeat = true;
  const auto rep = unev::ConditionProfile(rec, c);
  CHECK_FALSE(rep.tapered);
  CHECK(rep.repeats == Approx(kPeriod / 600.0));
  // A span beyond one period is refused whatever the record.
  c.needed_begin = -400.0;
  CHECK_THROWS_WITH(unev::ConditionProfile(rec, c), Catch::Contains("beyond one profile period"));
}

TEST_CASE("conditioning: a coarse record keeps only the wavelengths it resolves", "[unevenness][measured]") {
  // Samples every 0.25 m resolve λ >= 0.5 m: the band 0.1-0.5 m is left empty, with a note.
  const auto rec = Record(-310.0, 0.25, 2481, [](double x) { return 1e-4 * std::cos(kTwoPi * x / 1.2); });
  const auto out = unev::ConditionProfile(rec, Conditioning(-200.0, 200.0));
  CHECK(out.min_wavelength == Approx(0.5));
  CHECK(out.profile.lines().back().wavenumber <= kTwoPi / 0.5 * (1 + 1e-12));
  REQUIRE_FALSE(out.notes.empty());
  CHECK_THAT(out.notes.back(), Catch::Contains("resolves wavelengths down to 0.5 m"));
}

TEST_CASE("periodic profile: lines from one period's samples, and checks", "[unevenness][profile]") {
  // Three cosines on a 10 m period sampled at 64 points from x0 = -5: exact.
  const double lp = 10.0, x0 = -5.0;
  Vec s(64);
  for (int j = 0; j < 64; ++j) {
    const double x = x0 + j * lp / 64;
    s[j] = 2.0 * std::cos(kTwoPi * 3 * x / lp + 1.0) + 0.5 * std::cos(kTwoPi * 7 * x / lp - 2.0);
  }
  const auto p = unev::PeriodicProfile::FromPeriodSamples(lp, x0, s, 2, 10);
  REQUIRE(p.lines().size() == 9);
  CHECK(p.lines()[1].amplitude == Approx(2.0).epsilon(1e-13));
  CHECK(p.lines()[1].phase == Approx(1.0).epsilon(1e-12));
  CHECK(p.lines()[5].amplitude == Approx(0.5).epsilon(1e-13));
  CHECK(p.lines()[5].phase == Approx(-2.0).epsilon(1e-12));
  CHECK(p.Evaluate(1.234) == Approx(2.0 * std::cos(kTwoPi * 3 * 1.234 / lp + 1.0) +
                                    0.5 * std::cos(kTwoPi * 7 * 1.234 / lp - 2.0)).epsilon(1e-12));
  CHECK_THROWS_AS(unev::PeriodicProfile::FromPeriodSamples(lp, x0, s, 2, 32), railvib::ConfigError);  // k_max >= M/2
  CHECK_THROWS_WITH(unev::PeriodicProfile(lp, 1, {1.0, -1.0}, {0.0, 0.0}), Catch::Contains("line 2"));
  // RunProfile: the given profile, else the seed's realisation.
  unev::UnevennessParams up;
  CHECK(unev::RunProfile(up, 3, p).lines().size() == 9);
  CHECK(unev::RunProfile(up, 3, std::nullopt).lines().size() == unev::RandomProfile(up, 3).lines().size());
}
