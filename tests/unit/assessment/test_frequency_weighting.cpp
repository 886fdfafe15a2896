// ISO 2631-2 W_m weighting and the NS 8176 weighted velocity against their definitions
// (assessment/frequency_weighting.hpp, assessment/ns8176.hpp): the check values of
// REFERENCE-DATA.md section 5, and a sinusoid of known amplitude and frequency through
// the weighting and the slow time weighting.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "railvib/assessment/frequency_weighting.hpp"
#include "railvib/assessment/ns8176.hpp"

using namespace railvib;
using namespace railvib::assessment;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// The check values are given to 4 decimals: half a unit of the last digit [-].
constexpr double kCheckValueTolerance = 0.5e-4;
// The frequency-domain filter is the analogue one exactly at the FFT bins; what is left
// is the sampling of the result (none) and the first-order-hold discretisation of the
// exponential average, O((2 omega dt)^2 / 12) ~ 1e-4 at 10 Hz and dt = 1/2048 s.
// 2e-3 relative (0.02 dB) is far inside ISO 8041's tolerances for a weighting and
// time weighting (tenths of a dB to 1 dB in the pass band) [M].
constexpr double kSignalTolerance = 2e-3;
constexpr double kDt = 1.0 / 2048.0;  // [s]

Vec Sine(double amplitude, double freq_hz, double duration_s) {
  const auto n = static_cast<Eigen::Index>(std::llround(duration_s / kDt));
  Vec v(n);
  for (Eigen::Index j = 0; j < n; ++j)
    v[j] = amplitude * std::sin(2.0 * std::numbers::pi * freq_hz * static_cast<double>(j) * kDt);
  return v;
}

}  // namespace

TEST_CASE("W_m has the check values of ISO 2631-2 (REFERENCE-DATA section 5)", "[assessment][weighting]") {
  const WeightingParams wm = WmWeighting();
  CHECK_THAT(WeightingMagnitude(wm, 1.0), WithinAbs(0.8330, kCheckValueTolerance));
  CHECK_THAT(WeightingMagnitude(wm, 10.0), WithinAbs(0.4941, kCheckValueTolerance));
  CHECK(WeightingMagnitude(wm, 0.0) == 0.0);
  // Between 2.5 and 40 Hz W_m on acceleration is, within 2 %, a first-order high-pass
  // on velocity with corner 5.684 Hz: |W_m(f)| 2 pi f ~ 2 pi f / sqrt(1 + (f / 5.684)^2)
  // (REFERENCE-DATA section 5), i.e. W_m ~ 1 / sqrt(1 + (f/5.684)^2).
  constexpr double kVelocityHighPassAgreement = 0.02;  // the reference's "within 2 %"
  for (double f : {2.5, 5.0, 10.0, 20.0, 40.0}) {
    INFO("f = " << f << " Hz");
    CHECK_THAT(WeightingMagnitude(wm, f), WithinRel(1.0 / std::sqrt(1.0 + std::pow(f / 5.684, 2)),
                                                    kVelocityHighPassAgreement));
  }
}

TEST_CASE("a weighted sinusoid has amplitude A |W(f)| and phase arg W(f)", "[assessment][weighting]") {
  const WeightingParams wm = WmWeighting();
  for (double f : {1.0, 4.0, 10.0, 31.5}) {
    INFO("f = " << f << " Hz");
    constexpr double kAmplitude = 1e-3;  // [m/s]
    const Vec v = Sine(kAmplitude, f, 12.0);
    const Vec w = WeightVelocity(v, kDt, wm);
    REQUIRE(w.size() >= v.size());
    const auto h = WeightingResponse(wm, f);
    // Steady state from t = 6 s (the band-limit transient has decayed as e^{-6/0.28}).
    double worst = 0.0;
    for (Eigen::Index j = static_cast<Eigen::Index>(6.0 / kDt); j < v.size(); ++j) {
      const double t = static_cast<double>(j) * kDt;
      const double expected = kAmplitude * std::abs(h) * std::sin(2.0 * std::numbers::pi * f * t + std::arg(h));
      worst = std::max(worst, std::abs(w[j] - expected));
    }
    CHECK(worst < kSignalTolerance * kAmplitude * std::abs(h));
  }
}

TEST_CASE("v_w of a sinusoid: W_m and the slow (1 s) exponential rms, ripple included", "[assessment][ns8176]") {
  // Steady state of y' = (u - y)/tau with u = (A W)^2 sin^2(wt) = (A W)^2/2 (1 - cos 2wt):
  //   y = (A W)^2/2 (1 - cos(2wt - phi) / sqrt(1 + (2 w tau)^2)),
  // so max_t v_w = (A W / sqrt 2) sqrt(1 + 1 / sqrt(1 + (2 w tau)^2)).
  const WeightingParams wm = WmWeighting();
  for (double f : {1.0, 10.0, 40.0}) {
    INFO("f = " << f << " Hz");
    constexpr double kAmplitude = 2e-4;  // [m/s]
    const Vec v = Sine(kAmplitude, f, 20.0);
    const double omega = 2.0 * std::numbers::pi * f;
    const double ripple = 1.0 / std::sqrt(1.0 + std::pow(2.0 * omega * kSlowTimeConstant, 2));
    const double expected = kAmplitude * WeightingMagnitude(wm, f) / std::sqrt(2.0) * std::sqrt(1.0 + ripple);
    CHECK_THAT(MaxWeightedVelocity(v, kDt), WithinRel(expected, kSignalTolerance));
  }
}

TEST_CASE("v_w of a short burst: the slow time constant lowers it below the steady value", "[assessment][ns8176]") {
  // A 0.5-s burst at 10 Hz: the mean square rises as (A W)^2/2 (1 - e^{-t/tau}), so v_w,max
  // is about A W / sqrt 2 sqrt(1 - e^{-0.5}) = 0.63 of the steady value.
  // Within 3 %: the ripple (0.8 % of the mean square at 10 Hz) and the weighting's
  // start and stop transients (the burst starts and ends abruptly) move it.
  constexpr double kBurstTolerance = 0.03;
  constexpr double kAmplitude = 1e-3;
  const Vec v = Sine(kAmplitude, 10.0, 0.5);
  const double steady = kAmplitude * WeightingMagnitude(WmWeighting(), 10.0) / std::sqrt(2.0);
  CHECK_THAT(MaxWeightedVelocity(v, kDt), WithinRel(steady * std::sqrt(1.0 - std::exp(-0.5)), kBurstTolerance));
}

TEST_CASE("WeightVelocity refuses an empty record and a bad dt", "[assessment][weighting]") {
  CHECK_THROWS_WITH(WeightVelocity(Vec(), kDt, WmWeighting()), Catch::Contains("empty"));
  CHECK_THROWS_WITH(WeightVelocity(Vec::Ones(4), 0.0, WmWeighting()), Catch::Contains("dt"));
}
