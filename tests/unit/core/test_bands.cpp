// Tests of core/bands.hpp: IEC 61260-1 base-10 band edges and labels, and band
// energies from a one-sided spectrum (ideal rectangular filters, Parseval).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "railvib/core/bands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/core/units.hpp"

using railvib::CVec;
using railvib::Vec;
using railvib::units::kPi;
namespace bands = railvib::bands;
namespace fft = railvib::fft;

TEST_CASE("band edges match the IEC 61260-1 examples of REFERENCE-DATA section 5", "[bands]") {
  // The reference values are printed to 4 (1 Hz, 8 Hz) or 3 (63 Hz) decimals.
  constexpr double kFourDecimals = 0.5e-4;  // [Hz], rounding of the printed values
  constexpr double kThreeDecimals = 0.5e-3;  // [Hz]
  const auto b1 = bands::ThirdOctaveBandOf(bands::ThirdOctaveIndexOfNominal(1.0));
  CHECK(b1.index == -30);
  CHECK(b1.center == Approx(1.0).epsilon(1e-14));
  CHECK(b1.lower == Approx(0.8913).epsilon(0).margin(kFourDecimals));
  CHECK(b1.upper == Approx(1.1220).epsilon(0).margin(kFourDecimals));
  const auto b8 = bands::ThirdOctaveBandOf(bands::ThirdOctaveIndexOfNominal(8.0));
  CHECK(b8.index == -21);
  CHECK(b8.center == Approx(7.9433).epsilon(0).margin(kFourDecimals));
  CHECK(b8.lower == Approx(7.0795).epsilon(0).margin(kFourDecimals));
  CHECK(b8.upper == Approx(8.9125).epsilon(0).margin(kFourDecimals));
  const auto b63 = bands::ThirdOctaveBandOf(bands::ThirdOctaveIndexOfNominal(63.0));
  CHECK(b63.index == -12);
  CHECK(b63.center == Approx(63.0957).epsilon(0).margin(kFourDecimals));
  CHECK(b63.lower == Approx(56.234).epsilon(0).margin(kThreeDecimals));
  CHECK(b63.upper == Approx(70.795).epsilon(0).margin(kThreeDecimals));
}

TEST_CASE("default bands: 25 nominal labels 1 .. 250 Hz, contiguous", "[bands]") {
  const std::vector<std::string> expected = {"1",  "1.25", "1.6", "2",   "2.5", "3.15", "4",
                                             "5",  "6.3",  "8",   "10",  "12.5", "16",  "20",
                                             "25", "31.5", "40",  "50",  "63",  "80",   "100",
                                             "125", "160", "200", "250"};
  const auto b = bands::ThirdOctaveBands();
  REQUIRE(b.size() == expected.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    CHECK(b[i].label == expected[i]);
    // Nominal and exact mid-band frequencies differ by < 3 % (IEC rounding of R10).
    CHECK(std::abs(b[i].nominal / b[i].center - 1.0) < 0.03);
    if (i + 1 < b.size()) CHECK(b[i].upper == Approx(b[i + 1].lower).epsilon(1e-13));
  }
  CHECK_THROWS_WITH(bands::ThirdOctaveIndexOfNominal(64.0),
                    Catch::Contains("not a nominal one-third-octave"));
  CHECK_THROWS_AS(bands::ThirdOctaveBands(250.0, 1.0), railvib::ConfigError);
}

TEST_CASE("a pure tone lands in its band with rms A/sqrt(2)", "[bands]") {
  // Integer number of cycles in the record: the tone is one bin, no leakage.
  constexpr double kToneTolerance = 1e-12;  // relative, round-off
  const double dt = 1e-3, amplitude = 2e-3;
  const std::size_t n = 20000;  // T = 20 s, df = 0.05 Hz
  for (double tone_hz : {1.05, 7.5, 10.0, 60.0}) {
    Vec x(n);
    for (std::size_t j = 0; j < n; ++j)
      x[static_cast<Eigen::Index>(j)] = amplitude * std::sin(2 * kPi * tone_hz * j * dt);
    const auto b = bands::ThirdOctaveBands();
    const Vec rms = bands::BandRms(fft::ForwardFft(x, dt), b);
    for (std::size_t i = 0; i < b.size(); ++i) {
      const bool inside = b[i].lower <= tone_hz && tone_hz < b[i].upper;
      if (inside)
        CHECK(rms[static_cast<Eigen::Index>(i)] ==
              Approx(amplitude / std::sqrt(2.0)).epsilon(kToneTolerance));
      else
        CHECK(rms[static_cast<Eigen::Index>(i)] <= 1e-12 * amplitude);
    }
  }
}

TEST_CASE("band energies sum to the signal energy when the bands cover the spectrum",
          "[bands]") {
  // Random spectrum on bins strictly inside [f_1(1 Hz), f_2(250 Hz)) = [0.891, 281.8) Hz,
  // inverted to a real series; Parseval makes Σ_b E_b = Σ_j x_j² dt to round-off.
  constexpr double kEnergyTolerance = 1e-11;  // relative
  const double dt = 1e-3;
  const std::size_t n = 16384;
  fft::OneSidedSpectrum s;
  s.num_samples = n;
  s.dt = dt;
  s.values = CVec::Zero(static_cast<Eigen::Index>(fft::NumOneSidedBins(n)));
  std::mt19937_64 rng(2015);
  for (Eigen::Index k = 0; k < s.values.size(); ++k) {
    const double f = s.frequency(static_cast<std::size_t>(k));
    if (f >= 0.9 && f < 281.0)
      s.values[k] = {static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5,
                     static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5};
  }
  const Vec x = fft::InverseFft(s);
  const double energy = x.squaredNorm() * dt;
  const Vec e = bands::BandEnergies(fft::ForwardFft(x, dt), bands::ThirdOctaveBands());
  CHECK(e.sum() == Approx(energy).epsilon(kEnergyTolerance));
  CHECK(e.minCoeff() > 0.0);  // every band got some of the random spectrum
  // Missing bands lose their share: dropping the 1 Hz band no longer sums up.
  const Vec e_part = bands::BandEnergies(fft::ForwardFft(x, dt), bands::ThirdOctaveBands(1.25, 250));
  CHECK(e_part.sum() < energy * (1.0 - 1e-6));
}
