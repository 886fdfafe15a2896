// Tests of unevenness/profile_psd.hpp: Welch's estimate of a synthetic profile recovers
// its PSD within its statistical error; the degrees of freedom of the error model; the
// wavelength bands.
//
// Error model (profile_psd.hpp): each band's estimate Ĥ_b satisfies ν_b Ĥ_b / H_b ~ χ²
// with ν_b degrees of freedom, so z_b = (ln(Ĥ_b / H_b) - β_b) / σ_b, with β_b =
// ψ(ν_b/2) - ln(ν_b/2) and σ_b² = ψ'(ν_b/2), is about standard normal. The synthetic
// profile is Eq. (4) with deterministic amplitudes and random phases, which is less
// variable than a Gaussian process (no amplitude scatter): the bounds are conservative.
#include <catch2/catch.hpp>

#include <cmath>

#include "railvib/core/units.hpp"
#include "railvib/optimisation/unevenness_fit.hpp"
#include "railvib/unevenness/profile.hpp"
#include "railvib/unevenness/profile_psd.hpp"
#include "railvib/unevenness/rail_psd.hpp"

using railvib::Vec;
using railvib::units::kTwoPi;
namespace unev = railvib::unevenness;
namespace opt = railvib::optimisation;

TEST_CASE("Welch: the degrees of freedom of Hann segments at 50 % overlap", "[unevenness][psd]") {
  // Percival & Walden (1993) eq. 292c: ν = 36 K² / (19 K - 1) for the Hann taper at 50 %
  // overlap (overlap correlation 1/6, Harris 1978 table 1).
  const Vec h = Vec::Random(64 * 33);  // K = 65 segments of 64
  const auto e = unev::WelchPsd(h, 0.01, {64, 0.5});
  REQUIRE(e.num_segments == 65);
  const double k = 65.0;
  CHECK(e.degrees_of_freedom == Approx(36 * k * k / (19 * k - 1)).epsilon(1e-12));
  // Bin correlations of the periodic Hann taper: 1, 4/9, 1/36, then 0.
  REQUIRE(e.bin_correlation.size() == 3);
  CHECK(e.bin_correlation[1] == Approx(4.0 / 9.0).epsilon(1e-12));
  CHECK(e.bin_correlation[2] == Approx(1.0 / 36.0).epsilon(1e-12));
}

TEST_CASE("Welch: white noise has the flat PSD of its variance", "[unevenness][psd]") {
  // Unit-variance uniform noise u ~ U(-√3, √3) at dx: one-sided H = 2 σ² dx / (2π) over
  // [0, π/dx]. Averaged over all bins (ν_total ≈ ν n/2 / (1 + 2 Σ r_d) large), within
  // 4 standard errors.
  std::srand(11);
  const double dx = 0.02;
  Vec h = Vec::Random(1 << 16) * std::sqrt(3.0);
  const auto e = unev::WelchPsd(h, dx, {256, 0.5});
  double mean = 0.0;
  for (std::size_t k = 0; k + 1 < e.psd.size(); ++k) mean += e.psd[k];
  mean /= static_cast<double>(e.psd.size() - 1);
  const double expected = 2.0 * 1.0 * dx / kTwoPi;
  const double nu_all = unev::BandDegreesOfFreedom(e, e.wavenumber.front(), e.wavenumber[e.psd.size() - 2]);
  CHECK(std::abs(mean / expected - 1.0) < 4.0 * std::sqrt(2.0 / nu_all));
}

TEST_CASE("Welch: a synthetic profile's PSD is recovered within its statistical error", "[unevenness][psd][statistical]") {
  // The paper's class on L_p = 2 x 614.4 m, 0.1-10 m, seed 2015, sampled at λ_min/8.
  // Segments of 4096 samples (51.2 m, five λ_max) at 50 % overlap.
  unev::UnevennessParams p;
  p.profile_period = 1228.8;
  const unev::RandomProfile prof(p, 2015);
  const double dx = 0.0125;
  const auto m = static_cast<std::size_t>(std::lround(p.profile_period / dx));
  const Vec h = prof.SamplePeriod(m);
  const auto e = unev::WelchPsd(h, dx, {4096, 0.5});
  CHECK(e.num_segments == 47);
  // Bands well inside the profile's band: their edges two Welch bins (the Hann main lobe)
  // from the band's ends, where the band-limited profile has no content beyond.
  constexpr double kZ = 4.0;  // standard normal bound per band (two-sided 6e-5)
  const double lo_edge = unev::MinWavenumber(p) + 2 * e.wavenumber_step;
  const double hi_edge = unev::MaxWavenumber(p) - 2 * e.wavenumber_step;
  int tested = 0;
  double sum_z = 0.0;
  for (const auto& b : unev::ThirdOctaveWavelengthBands(p.min_wavelength, p.max_wavelength)) {
    if (b.min_wavenumber() < lo_edge || b.max_wavenumber() > hi_edge) continue;
    const double est = unev::BandVariance(e, b.min_wavenumber(), b.max_wavenumber());
    // The expectation: the bins' cells, which the band counts, of the true PSD.
    const double step = e.wavenumber_step;
    double truth = 0.0;
    for (std::size_t k = 0; k < e.wavenumber.size(); ++k) {
      const double a = std::max(e.wavenumber[k] - step / 2, b.min_wavenumber());
      const double c = std::min(e.wavenumber[k] + step / 2, b.max_wavenumber());
      if (c > a) truth += unev::UnevennessVariance(p, a, c);
    }
    const double nu = unev::BandDegreesOfFreedom(e, b.min_wavenumber(), b.max_wavenumber());
    const double z = (std::log(est / truth) - (opt::Digamma(nu / 2) - std::log(nu / 2))) / std::sqrt(opt::Trigamma(nu / 2));
    INFO("band " << b.label << " m: estimate " << est << " m^2, PSD " << truth << " m^2, nu " << nu << ", z " << z);
    CHECK(std::abs(z) < kZ);
    sum_z += z;
    ++tested;
  }
  CHECK(tested >= 15);
  // No systematic bias: the mean of the z's within 4 standard errors of 0 (the bands'
  // estimates share no bin, so they are nearly independent).
  CHECK(std::abs(sum_z / tested) < kZ / std::sqrt(static_cast<double>(tested)));
}

TEST_CASE("wavelength bands: one-third octaves of 0.1-10 m, R10 labels", "[unevenness][psd]") {
  const auto b = unev::ThirdOctaveWavelengthBands(0.1, 10.0);
  REQUIRE(b.size() == 21);
  CHECK(b.front().label == "10");
  CHECK(b[1].label == "8");
  CHECK(b[2].label == "6.3");
  CHECK(b.back().label == "0.1");
  CHECK(b.front().longest == Approx(10.0 * std::pow(10.0, 0.05)).epsilon(1e-12));
  CHECK(b.front().min_wavenumber() == Approx(kTwoPi / (10.0 * std::pow(10.0, 0.05))).epsilon(1e-12));
  for (std::size_t i = 1; i < b.size(); ++i) CHECK(b[i].longest == Approx(b[i - 1].shortest).epsilon(1e-12));
}
