// The verification path against the screening (the frequency-domain linear
// model): the moving constant loads, and the response to a small unevenness,
// where the nonlinear time-domain model must reduce to the linear one.
// A one-bogie train and an 84 m flexible section keep the runs short; both paths use
// the same ground transfer over the infinite track (the time domain continues its
// section by the steady quasi-static loads, timedomain/ground_response.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "railvib/core/bands.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/comparison/verification.hpp"

using namespace railvib;
using Catch::Matchers::WithinAbs;

namespace {
constexpr double kFlexibleLength = 84.0;  // [m]
constexpr double kSpeed = 41.67;  // 150 km/h
const std::vector<double> kDistances{10.0, 20.0};

vehicle::VehicleParams OneBogie() {
  auto v = io::LoadVehicle("thalys");
  v.bogies.resize(1);
  return v;
}

screening::ScreeningSettings ScreenSettings() { return {}; }

// Both paths through comparison::RunVerification, the comparison `railvib verify` runs.
comparison::VerificationResult RunBoth(const site::SiteParams& site, screening::Excitation e,
                                       double speed = kSpeed) {
  const screening::Screening screen(site, ScreenSettings());
  comparison::VerificationCase c;
  c.speed = speed;
  c.distances = kDistances;
  c.excitation = e;
  c.seed = 3;
  c.train_track.flexible_length = kFlexibleLength;
  c.train_track.transition_length = 9.0;
  return comparison::RunVerification(screen, OneBogie(), c);
}

// Band energies of a spectrum V(f_k) on f_k = k df: the comparison's own measure.
using comparison::BandEnergiesOf;
double Db(double a, double b) { return 10.0 * std::log10(a / b); }

// Moving constant axle loads: both paths solve the same linear problem (the screening
// exactly by Floquet, the time domain on a finite FE section with Newmark).
void CheckAxleLoadsAgree(const site::SiteParams& site, double speed) {
  const auto p = RunBoth(site, screening::Excitation::kAxleLoads, speed);
  const auto b = bands::ThirdOctaveBands(2.0, 80.0);
  for (std::size_t r = 0; r < kDistances.size(); ++r) {
    INFO("d = " << kDistances[r] << " m");
    // Newmark at 2.5e-4 s: period error (omega dt)^2/12 < 1e-3 at 80 Hz. Measured: up to
    // 1.6e-3 (half-space, 150 km/h) and 1.2e-3 (layered, 100 km/h); PPV within 0.5 % (dimensionless).
    constexpr double kPpvTolerance = 0.005;
    const double ratio = p.ground.receivers[r].indicators.ppv / p.screening_section.receivers[r].indicators.ppv;
    CHECK_THAT(ratio, WithinAbs(1.0, kPpvTolerance));
    const Vec et = BandEnergiesOf(p.ground.receivers[r].spectrum, p.ground.df, b);
    const Vec es = BandEnergiesOf(p.screening_section.receivers[r].spectrum, p.screening_section.df, b);
    // Band levels within 0.1 dB (measured: < 0.013 dB) where the band holds at least
    // 1e-4 of the largest band energy (weaker bands are dominated by the two paths'
    // different record edges) [dB].
    constexpr double kBandToleranceDb = 0.1;
    for (std::size_t k = 0; k < b.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      if (es(i) < 1e-4 * es.maxCoeff()) continue;
      INFO("band " << b[k].label << " Hz");
      CHECK_THAT(Db(et(i), es(i)), WithinAbs(0.0, kBandToleranceDb));
    }
  }
}
}  // namespace

TEST_CASE("Verify vs screening: moving constant axle loads agree in PPV and band levels",
          "[timedomain][screening][moving]") {
  CheckAxleLoadsAgree(io::LoadSite("mevergnies"), kSpeed);
}

// On a layered site (a 3 m soft layer over the Mevergnies half-space) the two paths share
// the layered ground transfer, with its trapped surface waves, and must agree as well.
// At 100 km/h, 0.3 times the top layer's Rayleigh speed (93 m/s). At 150 km/h (0.45 c_R,
// near the screening's 0.5 c_R warning) the PPV ratio at 10 m was measured at 1.0048:
// the two paths part there, which is not understood yet (issue 12), so that speed is not
// asserted here.
TEST_CASE("Verify vs screening on a layered site: moving constant axle loads agree in PPV and band levels",
          "[timedomain][screening][moving][layered]") {
  constexpr double kLayeredSpeed = 27.78;  // 100 km/h [m/s]
  CheckAxleLoadsAgree(io::LoadSite(std::string(RAILVIB_TEST_DATA_DIR) + "/soft_layer_site.toml"), kLayeredSpeed);
}

TEST_CASE("Verify vs screening: with a small unevenness the nonlinear run reduces to the linear model",
          "[timedomain][screening][linear]") {
  // The response to the unevenness alone is the difference of the full and the smooth
  // runs, in either path. With the unevenness amplitude scaled by 0.1 (roughness
  // constant x 0.01) the dynamic contact forces are ~1 % of P, so the Hertz law is
  // linear to ~1 % and the two paths must agree on that difference.
  auto site = io::LoadSite("mevergnies");
  site.unevenness.roughness_constant *= 0.01;
  const auto full = RunBoth(site, screening::Excitation::kFull);
  const auto smooth = RunBoth(site, screening::Excitation::kSmooth);
  CHECK(full.run.total_loss_of_contact_events == 0);
  const auto b = bands::ThirdOctaveBands(10.0, 80.0);
  for (std::size_t r = 0; r < kDistances.size(); ++r) {
    INFO("d = " << kDistances[r] << " m");
    const CVec dt_td = full.ground.receivers[r].spectrum - smooth.ground.receivers[r].spectrum;
    const CVec dt_scr = full.screening_section.receivers[r].spectrum - smooth.screening_section.receivers[r].spectrum;
    const Vec et = BandEnergiesOf(dt_td, full.ground.df, b);
    const Vec es = BandEnergiesOf(dt_scr, full.screening_section.df, b);
    // The screening's moving dynamic load is the fixed-point receptance at midspan
    // (its documented approximation), the time domain's the exact moving contact, and
    // the Hertz law is linear only to ~1 %: band levels of the unevenness response
    // within 0.5 dB (measured: < 0.2 dB) in 10-80 Hz, where the unevenness dominates [dB].
    constexpr double kLinearBandToleranceDb = 0.5;
    for (std::size_t k = 0; k < b.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      if (es(i) < 1e-3 * es.maxCoeff()) continue;
      INFO("band " << b[k].label << " Hz");
      CHECK_THAT(Db(et(i), es(i)), WithinAbs(0.0, kLinearBandToleranceDb));
    }
  }
}

TEST_CASE("RunVerification: PPV ratios and band level differences are those of its two paths",
          "[timedomain][screening][verification]") {
  const auto site = io::LoadSite("mevergnies");
  const auto v = RunBoth(site, screening::Excitation::kAxleLoads);
  REQUIRE(v.receivers.size() == kDistances.size());
  REQUIRE(v.comparison_bands.size() == 17);  // 2, 2.5, ..., 80 Hz
  CHECK(v.comparison_bands.front().nominal == 2.0);
  CHECK(v.comparison_bands.back().nominal == 80.0);
  const double floor_fraction = comparison::kComparisonFloor;
  for (std::size_t r = 0; r < kDistances.size(); ++r) {
    INFO("d = " << kDistances[r] << " m");
    const auto& rc = v.receivers[r];
    CHECK(rc.distance == kDistances[r]);
    CHECK(rc.ppv_ratio == v.ground.receivers[r].indicators.ppv / v.screening_section.receivers[r].indicators.ppv);
    // The time domain's comparison spectrum is on the screening's grid; here the run's
    // record interval fits it, so the time domain's own spectrum is on the same grid and
    // must give the same scored band energies: the records' difference carries what the
    // time domain adds to the shared quasi-static field. They differ by what the two
    // records' ends hold (the periodic records' wrap and edge cells), which shows only
    // in weak bands. Measured: < 0.006 dB within 30 dB of the largest band, 0.11 dB at
    // -38 dB [dB].
    REQUIRE(std::abs(v.ground.df - v.screening_section.df) < 1e-9 * v.screening_section.df);
    REQUIRE(rc.spectrum.size() == v.screening_section.receivers[r].spectrum.size());
    const Vec et = BandEnergiesOf(rc.spectrum, v.screening_section.df, v.comparison_bands);
    const Vec es = BandEnergiesOf(v.screening_section.receivers[r].spectrum, v.screening_section.df, v.comparison_bands);
    const Vec e_own = BandEnergiesOf(v.ground.receivers[r].spectrum.head(
                                   std::min(rc.spectrum.size(), v.ground.receivers[r].spectrum.size())), v.ground.df,
                               v.comparison_bands);
    constexpr double kOwnSpectrumToleranceDb = 0.05;      // bands within kStrongBandDb of the largest
    constexpr double kWeakOwnSpectrumToleranceDb = 0.25;  // the other scored bands
    constexpr double kStrongBandDb = 30.0;
    const double floor = floor_fraction * std::max(et.maxCoeff(), es.maxCoeff());
    double worst = 0.0;
    int at_floor = 0;
    for (Eigen::Index b = 0; b < et.size(); ++b) {
      INFO("band " << v.comparison_bands[static_cast<std::size_t>(b)].label << " Hz");
      CHECK(rc.band_energy(b) == et(b));
      CHECK(rc.screening_band_energy(b) == es(b));
      if (et(b) > floor && es(b) > floor) {
        CHECK(rc.level_difference(b) == Db(et(b), es(b)));
        const bool strong = Db(et(b), et.maxCoeff()) > -kStrongBandDb;
        CHECK_THAT(Db(et(b), e_own(b)),
                   WithinAbs(0.0, strong ? kOwnSpectrumToleranceDb : kWeakOwnSpectrumToleranceDb));
        worst = std::max(worst, std::abs(rc.level_difference(b)));
      } else {
        CHECK(std::isnan(rc.level_difference(b)));
        ++at_floor;
      }
    }
    CHECK(rc.max_abs_level_difference == worst);
    // Moving constant loads put little above ~10 Hz at these distances, but the
    // constant-load line is resolved at every bin (with the sleepers' alias at f_s):
    // every band the comparison scores stays within a few dB, none is at hundreds
    // (measured: at most 0.1 dB at 10 m and 20 m) [dB].
    constexpr double kMaxScoredDifferenceDb = 3.0;
    CHECK(rc.max_abs_level_difference < kMaxScoredDifferenceDb);
    CHECK(at_floor < static_cast<int>(et.size()));
    CHECK(std::isfinite(rc.level_difference(0)));
  }
}

TEST_CASE("RunVerification checks the ground response's settings before the time-domain run",
          "[timedomain][verification][settings]") {
  // A struct set in code (e.g. from Python) has not been through the preset's bounds:
  // refused at once, naming the key, not after the run's seconds.
  const auto site = io::LoadSite("mevergnies");
  const screening::Screening screen(site, ScreenSettings());
  comparison::VerificationCase c;
  c.speed = 40.0;
  c.distances = {10.0};
  c.excitation = screening::Excitation::kAxleLoads;
  c.ground.window_taper = 0.0;
  bool run_started = false;
  c.train_track.progress = [&](double) { run_started = true; };
  CHECK_THROWS_WITH(comparison::RunVerification(screen, OneBogie(), c),
                    Catch::Contains("key 'ground.window_taper_m' = 0 is outside the allowed range (0, inf)"));
  CHECK_FALSE(run_started);
}
