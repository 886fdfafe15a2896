// Tests of optimisation/unevenness_fit.hpp: the PSD law fitted to Welch's estimate of
// a synthetic profile recovers the law that made it, within the estimate's statistical
// error (profile_psd.hpp error model), and the digamma functions it uses.
#include <catch2/catch.hpp>

#include <cmath>

#include "railvib/core/error.hpp"
#include "railvib/optimisation/unevenness_fit.hpp"
#include "railvib/unevenness/profile.hpp"
#include "railvib/unevenness/rail_psd.hpp"

using railvib::Vec;
namespace unev = railvib::unevenness;
namespace opt = railvib::optimisation;

namespace {
// Welch's estimate of a realisation of `p` made over a wider band, 0.05-20 m, than the
// fits' 0.1-10 m, as a measured record has content beyond the band: no band-edge
// deficit in the fitted bands.
unev::ProfilePsdEstimate Estimate(unev::UnevennessParams p, std::uint64_t seed) {
  p.min_wavelength = 0.05;
  p.max_wavelength = 20.0;
  const double dx = 0.00625;  // λ_min / 8
  const unev::RandomProfile prof(p, seed);
  const Vec h = prof.SamplePeriod(static_cast<std::size_t>(std::lround(p.profile_period / dx)));
  // Segments of 204.8 m, twenty times λ_max: the Hann main lobe (±2 bins, ±0.06 rad/m)
  // then keeps the steep (φ⁻⁴) content beyond 10 m out of the 10 m band.
  return unev::WelchPsd(h, dx, {32768, 0.5});
}
}  // namespace

TEST_CASE("digamma and trigamma", "[optimisation][unevenness-fit]") {
  constexpr double kEulerGamma = 0.57721566490153286;
  CHECK(opt::Digamma(1.0) == Approx(-kEulerGamma).epsilon(1e-12));
  CHECK(opt::Digamma(0.5) == Approx(-kEulerGamma - 2 * std::log(2.0)).epsilon(1e-12));
  CHECK(opt::Trigamma(1.0) == Approx(M_PI * M_PI / 6).epsilon(1e-12));
  CHECK(opt::Trigamma(0.5) == Approx(M_PI * M_PI / 2).epsilon(1e-12));
  CHECK(opt::Digamma(20.5) - opt::Digamma(19.5) == Approx(1.0 / 19.5).epsilon(1e-12));
}

TEST_CASE("fit: the paper's law is recovered from a synthetic profile", "[optimisation][unevenness-fit]") {
  // Data: the paper's class over 4 x 614.4 m. Start: A x 3, phi_2 x 2. In 0.63-63 rad/m the
  // law is A phi_2^2 / phi^4 to a few per cent (phi_1, phi_2 lie below the band), so the
  // data fix the level A phi_2^2 and hardly phi_1: the prior keeps phi_1 at the start's.
  unev::UnevennessParams truth;
  truth.profile_period = 2457.6;
  unev::UnevennessParams start = truth;
  start.roughness_constant *= 3.0;
  start.cutoff_2 *= 2.0;
  const auto fit = opt::FitUnevennessPsd(Estimate(truth, 5), start, 0.1, 10.0);
  REQUIRE(fit.params.psd_model == "garg_dukkipati");
  CHECK(fit.fitted_keys.size() == 3);
  CHECK(fit.bands.size() == 21);
  // The level: the rms over the band, which the whole band's data fix, within 3 % (its
  // estimate's standard error is about 1 %, mostly from the long-wavelength bands).
  constexpr double kRmsTolerance = 0.03;
  CHECK(unev::UnevennessRms(fit.params) == Approx(unev::UnevennessRms(truth)).epsilon(kRmsTolerance));
  // Every band's fitted mean within 4 of its own standard errors of the truth.
  for (const auto& b : fit.bands) {
    const double truth_mean = unev::UnevennessVariance(truth, b.band.min_wavenumber(), b.band.max_wavenumber()) /
                              (b.band.max_wavenumber() - b.band.min_wavenumber());
    INFO("band " << b.band.label << " m: measured " << b.measured_mean_psd / truth_mean << " fitted " << b.fitted_mean_psd / truth_mean << " start " << b.start_mean_psd / truth_mean << " nu " << b.degrees_of_freedom);
    CHECK(std::abs(std::log(b.fitted_mean_psd / truth_mean)) < 4.0 * std::sqrt(opt::Trigamma(b.degrees_of_freedom / 2)));
  }
  // The weighted residuals are those of a good fit: rms about 1.
  CHECK(fit.rms_weighted_residual < 2.0);
}

TEST_CASE("fit: the FRA law's roughness and cut-off are recovered", "[optimisation][unevenness-fit]") {
  // FRA class 4 (Omega_c = 0.82 rad/m, inside the band: identifiable); k held.
  unev::UnevennessParams truth;
  truth.psd_model = "fra";
  truth.profile_period = 2457.6;
  unev::UnevennessParams start = truth;
  start.fra_roughness *= 0.5;
  start.fra_cutoff *= 1.5;
  const auto fit = opt::FitUnevennessPsd(Estimate(truth, 9), start, 0.1, 10.0);
  CHECK(fit.fitted_keys.size() == 2);
  CHECK(fit.params.fra_scale == truth.fra_scale);
  // The statistical error of the two parameters from 21 bands: a few per cent.
  constexpr double kParameterTolerance = 0.1;  // relative
  CHECK(fit.params.fra_roughness == Approx(truth.fra_roughness).epsilon(kParameterTolerance));
  CHECK(fit.params.fra_cutoff == Approx(truth.fra_cutoff).epsilon(kParameterTolerance));
}

TEST_CASE("fit: too few bands with data is an input error", "[optimisation][unevenness-fit]") {
  unev::UnevennessParams truth;
  truth.profile_period = 614.4;
  CHECK_THROWS_WITH(opt::FitUnevennessPsd(Estimate(truth, 1), truth, 5.0, 8.0), Catch::Contains("need at least one more band"));
}
