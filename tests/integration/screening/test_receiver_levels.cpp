// Tests of screening/receiver_levels.hpp (issue 13): the band maximum as a pass-by
// band level that does not depend on the record length, the dynamic share against
// the axle-load response, the indicator amplitudes and report values, and the band
// range checks. One Thalys bogie (tests/data/thalys_one_bogie.toml) at 300 km/h.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "railvib/core/bands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/indicators.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/screening/receiver_levels.hpp"

namespace scr = railvib::screening;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;

namespace {

struct Fixture {
  railvib::vehicle::VehicleParams vehicle =
      railvib::io::LoadVehicle(std::string(RAILVIB_TEST_DATA_DIR) + "/thalys_one_bogie.toml");
  scr::Screening screen{railvib::io::LoadSite("mevergnies")};
  scr::ScreeningCase Case(scr::Excitation e) const {
    scr::ScreeningCase c;
    c.speed = railvib::units::KmhToMps(300.0);
    c.distances = {10.0, 20.0};
    c.excitation = e;
    c.track_spectra = false;
    return c;
  }
};

Fixture& Shared() {
  static Fixture f;
  return f;
}

}  // namespace

TEST_CASE("band max: the largest pass-by band level in the range", "[screening][levels]") {
  auto& f = Shared();
  const auto c = f.Case(scr::Excitation::kFull);
  const auto res = f.screen.Run(f.vehicle, c);
  const double tp = scr::PassageTime(f.vehicle, c.speed);
  // One bogie: the axles 3 m apart pass in 3 m / v.
  CHECK_THAT(tp, WithinRel(3.0 / c.speed, 1e-12));
  const auto lv = scr::ComputeReceiverLevels(res, nullptr, tp, {});
  REQUIRE(lv.size() == 2);
  for (std::size_t d = 0; d < 2; ++d) {
    // E_b = rms_b^2 T (core/bands.hpp), pass-by rms sqrt(E_b / T_p).
    const double record = static_cast<double>(res.receivers[d].velocity.size()) * res.dt;
    double largest = 0.0;
    for (std::size_t b = 0; b < res.bands.size(); ++b)
      if (res.bands[b].nominal >= 8.0 - 1e-9 && res.bands[b].nominal <= 80.0 + 1e-9)
        largest = std::max(largest, res.receivers[d].band_rms(static_cast<Eigen::Index>(b)) * std::sqrt(record / tp));
    CHECK_THAT(lv[d].band_max, WithinRel(largest, 1e-12));
    CHECK(lv[d].band_max_frequency >= 8.0);
    CHECK(lv[d].band_max_frequency <= 80.0);
    CHECK_THAT(lv[d].band_max_level, WithinRel(20.0 * std::log10(largest / 1e-9), 1e-12));
    // The smooth surrogate lies between the maximum and n^(1/12) times it (11 bands).
    CHECK(lv[d].band_smooth_max >= lv[d].band_max);
    CHECK(lv[d].band_smooth_max <= lv[d].band_max * std::pow(11.0, 1.0 / 12.0) * (1 + 1e-12));
    CHECK_FALSE(lv[d].has_dynamic_share);
  }
  SECTION("from the velocity history, and independent of the record length") {
    // The same level from the time history (FFT of the screening's own record), and
    // from that record padded with zeros to twice its length: the band energy of a
    // transient does not depend on the record once the record holds it. The padded
    // record's bins fall differently on the band edges (rectangular filters), so
    // it agrees to the energy of one bin at a band edge: 1 %.
    const auto& v = res.receivers[0].velocity;
    const auto same = scr::LevelsOfVelocity(v, res.dt, 10.0, tp, res.bands, {});
    // The record's own spectrum: the same to round-off, or, where the screening adds
    // the static field of the axle loads to the time history in closed form rather
    // than by its periodic sum, to that field's wrap-around in the 8-80 Hz bands
    // (3.5e-6 relative, measured).
    constexpr double kVelocityVsSpectrum = 1e-4;
    CHECK_THAT(same.band_max, WithinRel(lv[0].band_max, kVelocityVsSpectrum));
    railvib::Vec padded = railvib::Vec::Zero(2 * v.size());
    padded.head(v.size()) = v;
    const auto longer = scr::LevelsOfVelocity(padded, res.dt, 10.0, tp, res.bands, {});
    constexpr double kBandEdgeBin = 0.01;
    CHECK_THAT(longer.band_max, WithinRel(lv[0].band_max, kBandEdgeBin));
    CHECK(longer.band_max_frequency == lv[0].band_max_frequency);
    // The classic indicators of the time history are the screening's.
    CHECK_THAT(same.ppv, WithinRel(res.receivers[0].indicators.ppv, 1e-12));
    CHECK_THAT(same.kb_fmax, WithinRel(res.receivers[0].indicators.kb_fmax, 1e-12));
  }
}

TEST_CASE("dynamic share: the full response against the axle-load response", "[screening][levels]") {
  auto& f = Shared();
  const auto full = f.screen.Run(f.vehicle, f.Case(scr::Excitation::kFull));
  const auto qs = f.screen.Run(f.vehicle, f.Case(scr::Excitation::kAxleLoads));
  const double tp = scr::PassageTime(f.vehicle, full.speed);
  const auto lv = scr::ComputeReceiverLevels(full, &qs, tp, {});
  for (std::size_t d = 0; d < 2; ++d) {
    INFO("receiver " << d);
    REQUIRE(lv[d].has_dynamic_share);
    // E_qs is the axle-load run's own energy over every band: sum_b rms_b^2 T.
    const double record = static_cast<double>(qs.receivers[d].velocity.size()) * qs.dt;
    const double e_qs = qs.receivers[d].band_rms.squaredNorm() * record;
    constexpr double kSameBins = 1e-12;  // the same bins and weights: round-off
    CHECK_THAT(lv[d].quasi_static_energy, WithinRel(e_qs, kSameBins));
    CHECK(lv[d].dynamic_energy > 0.0);
    CHECK_THAT(lv[d].dynamic_fraction,
               WithinRel(lv[d].dynamic_energy / (lv[d].dynamic_energy + lv[d].quasi_static_energy), 1e-12));
    CHECK_THAT(lv[d].dynamic_rms_ratio, WithinRel(std::sqrt(lv[d].dynamic_energy / lv[d].quasi_static_energy), 1e-12));
    CHECK(lv[d].dynamic_fraction > 0.0);
    CHECK(lv[d].dynamic_fraction < 1.0);
  }
  // The axle-loads case against itself has no dynamic part: the overload that runs
  // the reference returns none for it.
  const auto self = scr::ComputeReceiverLevels(f.screen, f.vehicle, f.Case(scr::Excitation::kAxleLoads), qs, {});
  CHECK_FALSE(self[0].has_dynamic_share);
  CHECK(self[0].dynamic_energy == 0.0);
  // The overload that runs the reference itself gives the same numbers.
  const auto run = scr::ComputeReceiverLevels(f.screen, f.vehicle, f.Case(scr::Excitation::kFull), full, {});
  CHECK(run[1].dynamic_energy == lv[1].dynamic_energy);
}

TEST_CASE("indicator names, amplitudes and report values", "[screening][levels]") {
  for (auto i : scr::AllIndicators()) CHECK(scr::ParseIndicator(scr::IndicatorName(i)) == i);
  CHECK_THROWS_WITH(scr::ParseIndicator("loudness"), Contains("band-max") && Contains("dynamic-share"));
  scr::ReceiverLevels r;
  r.ppv = 1e-3;
  r.max_running_rms = 2e-4;
  r.band_max = 1e-6;
  r.dynamic_rms_ratio = 10.0;
  CHECK(scr::IndicatorAmplitude(r, scr::Indicator::kVdb) == scr::IndicatorAmplitude(r, scr::Indicator::kRunningRms));
  // 1 mm/s is 1 mm/s; 1e-6 m/s is 60 dB re 1e-9 m/s; an rms ratio of 10 is 20 dB
  // (10 log10 of the energy ratio 100); 2e-4 m/s is 20 log10(2e-4 / 2.54e-8) VdB.
  CHECK_THAT(scr::IndicatorReportValue(scr::Indicator::kPpv, r.ppv), WithinRel(1.0, 1e-12));
  CHECK_THAT(scr::IndicatorReportValue(scr::Indicator::kBandMax, r.band_max), WithinRel(60.0, 1e-12));
  CHECK_THAT(scr::IndicatorReportValue(scr::Indicator::kDynamicShare, r.dynamic_rms_ratio), WithinRel(20.0, 1e-12));
  CHECK_THAT(scr::IndicatorReportValue(scr::Indicator::kVdb, r.max_running_rms),
             WithinRel(20.0 * std::log10(2e-4 / 2.54e-8), 1e-12));
  CHECK(scr::IndicatorPerAxleLoad(scr::Indicator::kBandMax));
  CHECK_FALSE(scr::IndicatorPerAxleLoad(scr::Indicator::kDynamicShare));
}

TEST_CASE("band ranges are checked by name", "[screening][levels]") {
  CHECK_NOTHROW(scr::Validate(scr::BandRange{8.0, 80.0}, 100.0));
  CHECK_NOTHROW(scr::Validate(scr::BandRange{31.5, 31.5}, 100.0));
  CHECK_THROWS_WITH(scr::Validate(scr::BandRange{7.0, 80.0}, 100.0), Contains("lowest = 7"));
  CHECK_THROWS_WITH(scr::Validate(scr::BandRange{8.0, 90.0}, 100.0), Contains("highest = 90"));
  CHECK_THROWS_WITH(scr::Validate(scr::BandRange{80.0, 8.0}, 100.0), Contains("above highest"));
  CHECK_THROWS_WITH(scr::Validate(scr::BandRange{8.0, 125.0}, 100.0), Contains("screening's highest frequency"));
}

TEST_CASE("the p-norm's integer fast path agrees with std::pow", "[core][indicators]") {
  railvib::Vec v(5);
  v << 0.1, -0.7, 0.3, 1.2, -0.05;
  // p = 12 by binary powering, p = 12 + 1e-12 by std::pow: the same value to the
  // change of the exponent (relative 1e-12 x ln(max/min) ~ 1e-11) plus round-off.
  CHECK_THAT(railvib::indicators::PNorm(v, 12.0), WithinRel(railvib::indicators::PNorm(v, 12.0 + 1e-12), 1e-10));
  CHECK_THAT(railvib::indicators::PNorm(v, 1.0), WithinRel(v.cwiseAbs().mean(), 1e-14));
  CHECK(railvib::indicators::PNorm(v, 1e300) > 0.0);  // no integer cast of a huge p
}

TEST_CASE("band max below the screening's resolution reports no level", "[screening][levels]") {
  // A synthetic record: a 1 mm/s pulse whose band rms values are set by hand, once just
  // above and once just below kBandResolutionFraction x PPV (the ground transfer's
  // numerical floor, e.g. the evanescent axle-load field above 8 Hz at 300 m).
  constexpr double kPpv = 1e-3;               // [m/s]
  constexpr double kMargin = 2.0;             // factor either side of the floor [-]
  scr::ScreeningResult res;
  res.dt = 1.0 / 256.0;
  res.excitation = scr::Excitation::kAxleLoads;
  for (const auto& b : railvib::bands::ThirdOctaveBands(1.0, 100.0)) res.bands.push_back(b);
  scr::ReceiverResult rr;
  rr.distance = 300.0;
  rr.velocity = railvib::Vec::Zero(1024);
  rr.velocity(512) = kPpv;
  rr.indicators = railvib::indicators::ComputeVibrationIndicators(rr.velocity, res.dt);
  const double tp = 1.0;  // passage time [s]
  const double record = static_cast<double>(rr.velocity.size()) * res.dt;
  for (const double factor : {kMargin, 1.0 / kMargin}) {
    // Every band's pass-by rms at factor x the floor: band_rms = pass-by x sqrt(T_p / T).
    const double pass_by = factor * scr::kBandResolutionFraction * kPpv;
    rr.band_rms = railvib::Vec::Constant(static_cast<Eigen::Index>(res.bands.size()), pass_by * std::sqrt(tp / record));
    res.receivers = {rr};
    const auto lv = scr::ComputeReceiverLevels(res, nullptr, tp, {});
    REQUIRE(lv.size() == 1);
    CHECK_THAT(lv[0].band_max, WithinRel(pass_by, 1e-12));  // the amplitude itself is kept
    if (factor > 1.0) {
      CHECK(lv[0].band_max_resolved);
      CHECK_THAT(lv[0].band_max_level, WithinRel(20.0 * std::log10(pass_by / 1e-9), 1e-12));
    } else {
      CHECK_FALSE(lv[0].band_max_resolved);
      CHECK(std::isnan(lv[0].band_max_level));
    }
  }
}
