// Tests of core/fft.hpp: scaling convention (≈ continuous Fourier transform),
// exact inverse, Parseval, the frequency grid and concurrent use.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <random>
#include <thread>
#include <vector>

#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/core/units.hpp"

using railvib::Complex;
using railvib::Vec;
using railvib::units::kPi;
namespace fft = railvib::fft;

namespace {

Vec RandomSeries(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Vec x(static_cast<Eigen::Index>(n));
  // Raw 64-bit output to [-1, 1): platform-independent.
  for (auto& v : x) v = static_cast<double>(rng() >> 11) * 0x1.0p-52 - 1.0;
  return x;
}

}  // namespace

TEST_CASE("frequency grid f_k = k / (n dt), n/2 + 1 bins", "[fft]") {
  const double dt = 0.002;
  for (std::size_t n : {7u, 8u}) {
    const Vec f = fft::OneSidedFrequencies(n, dt);
    REQUIRE(static_cast<std::size_t>(f.size()) == n / 2 + 1);
    const double df = 1.0 / (static_cast<double>(n) * dt);
    CHECK(fft::FrequencyStep(n, dt) == Approx(df).epsilon(1e-15));
    for (Eigen::Index k = 0; k < f.size(); ++k) CHECK(f[k] == Approx(k * df).epsilon(1e-15));
  }
  CHECK(fft::OneSidedWeight(0, 8) == 1.0);
  CHECK(fft::OneSidedWeight(4, 8) == 1.0);  // Nyquist bin of an even length
  CHECK(fft::OneSidedWeight(3, 7) == 2.0);  // no Nyquist bin for odd n
  CHECK(fft::GoodFftSize(1000) == 1000);
  CHECK(fft::GoodFftSize(1021) == 1024);  // 1021 prime; 1022 = 2·7·73, 1023 = 3·11·31
  CHECK(fft::GoodFftSize(11) == 12);
}

TEST_CASE("InverseFft(ForwardFft(x)) == x for even and odd lengths", "[fft]") {
  // Round-off of a length-n FFT pair is O(eps log n); 1e-13 relative to max|x| = 1.
  constexpr double kRoundTripTolerance = 1e-13;  // [-]
  for (std::size_t n : {1u, 2u, 15u, 16u, 1000u, 1021u}) {
    const Vec x = RandomSeries(n, 42 + n);
    const Vec y = fft::InverseFft(fft::ForwardFft(x, 0.01));
    REQUIRE(y.size() == x.size());
    CHECK((y - x).cwiseAbs().maxCoeff() <= kRoundTripTolerance);
  }
}

TEST_CASE("Gaussian pulse: X_k equals the continuous transform", "[fft][analytic]") {
  // x(t) = exp(-(t - t_c)² / (2 s²))  =>  X(f) = s sqrt(2π) exp(-2π² s² f²) e^{-i 2π f t_c}.
  // The pulse is e^{-200} at the record ends and its transform e^{-1200} at Nyquist,
  // so the rectangle rule is spectrally accurate: only round-off remains.
  constexpr double kSpectralTolerance = 1e-13;  // [s], absolute, vs X(0) = 0.125 s
  const double s = 0.05, t_c = 1.0, dt = 1e-3;
  const std::size_t n = 2000;
  Vec x(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double t = static_cast<double>(j) * dt - t_c;
    x[static_cast<Eigen::Index>(j)] = std::exp(-t * t / (2 * s * s));
  }
  const fft::OneSidedSpectrum X = fft::ForwardFft(x, dt);
  REQUIRE(X.values.size() == 1001);
  double max_err = 0.0;
  for (Eigen::Index k = 0; k < X.values.size(); ++k) {
    const double f = X.frequency(static_cast<std::size_t>(k));
    const Complex exact = s * std::sqrt(2 * kPi) * std::exp(-2 * kPi * kPi * s * s * f * f) *
                          std::exp(Complex(0.0, -2 * kPi * f * t_c));
    max_err = std::max(max_err, std::abs(X.values[k] - exact));
  }
  CHECK(max_err <= kSpectralTolerance);
  CHECK(std::abs(X.values[0]) == Approx(s * std::sqrt(2 * kPi)).epsilon(1e-12));
}

TEST_CASE("one-sided exponential: exact DFT sum and continuous limit", "[fft][analytic]") {
  // x(t) = e^{-a t}, t >= 0. On f_k = k/T the scaled DFT is a geometric series:
  //   X_k = dt Σ_{j<n} e^{-(a + iω_k) j dt} = dt (1 - e^{-aT}) / (1 - e^{-(a + iω_k) dt}),
  // using e^{-iω_k T} = 1. Its continuous limit is 1/(a + iω); the rectangle rule at
  // the jump x(0) = 1 is off by dt/2 (Euler-Maclaurin) plus O(dt² ω), and the record
  // truncation by e^{-aT}.
  constexpr double kExactSumTolerance = 1e-12;  // [s], round-off of the FFT
  const double a = 20.0, dt = 1e-4;
  const std::size_t n = 20000;  // T = 2 s, e^{-aT} = 4e-18
  Vec x(n);
  for (std::size_t j = 0; j < n; ++j) x[static_cast<Eigen::Index>(j)] = std::exp(-a * j * dt);
  const fft::OneSidedSpectrum X = fft::ForwardFft(x, dt);
  const double T = n * dt;
  for (std::size_t k : {0u, 1u, 7u, 100u, 1000u}) {
    const double omega = 2 * kPi * X.frequency(k);
    const Complex exact_sum =
        dt * (1.0 - std::exp(-a * T)) / (1.0 - std::exp(-Complex(a, omega) * dt));
    CHECK(std::abs(X.values[static_cast<Eigen::Index>(k)] - exact_sum) <= kExactSumTolerance);
    const Complex continuous = 1.0 / Complex(a, omega);
    // Error bound dt/2 + ω dt² (derivation above): the scaling is that of X(f).
    CHECK(std::abs(X.values[static_cast<Eigen::Index>(k)] - continuous) <=
          0.5 * dt * 1.01 + omega * dt * dt);
  }
}

TEST_CASE("Parseval: Σ x² dt = df Σ w_k |X_k|²", "[fft]") {
  constexpr double kParsevalTolerance = 1e-12;  // relative round-off
  for (std::size_t n : {9u, 10u, 4096u}) {
    const double dt = 0.003;
    const Vec x = RandomSeries(n, 7 * n);
    const double time_energy = x.squaredNorm() * dt;
    CHECK(fft::SpectrumEnergy(fft::ForwardFft(x, dt)) ==
          Approx(time_energy).epsilon(kParsevalTolerance));
  }
}

TEST_CASE("concurrent transforms of many sizes agree with serial ones", "[fft][threads]") {
  // Plan creation is guarded by a mutex; execution is reentrant.
  const std::vector<std::size_t> sizes = {64, 100, 128, 243, 500, 777, 1024, 2048};
  std::vector<Vec> inputs, serial;
  for (std::size_t n : sizes) inputs.push_back(RandomSeries(n, n));
  std::vector<Vec> parallel(sizes.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < sizes.size(); ++i)
    threads.emplace_back([&, i] {
      for (int rep = 0; rep < 20; ++rep) parallel[i] = fft::InverseFft(fft::ForwardFft(inputs[i], 1.0));
    });
  for (auto& t : threads) t.join();
  for (std::size_t i = 0; i < sizes.size(); ++i)
    CHECK((parallel[i] - inputs[i]).cwiseAbs().maxCoeff() <= 1e-13);
}

TEST_CASE("bad input is rejected with a message", "[fft]") {
  CHECK_THROWS_AS(fft::ForwardFft(Vec(), 0.01), railvib::ConfigError);
  CHECK_THROWS_WITH(fft::ForwardFft(Vec::Ones(4), 0.0), Catch::Contains("dt"));
  fft::OneSidedSpectrum bad;
  bad.num_samples = 8;
  bad.dt = 0.1;
  bad.values = railvib::CVec::Zero(4);  // needs 5
  CHECK_THROWS_WITH(fft::InverseFft(bad), Catch::Contains("expected n/2 + 1 = 5"));
}

// WindowTransform: a Gaussian pulse x(t) = exp(-(t - tc)^2 / (2 s^2)) has the transform
// X(f) = s sqrt(2 pi) exp(-2 pi^2 f^2 s^2) e^{-i 2 pi f tc}. Sampled at two intervals
// that share no grid, and transformed onto one f grid over a window that holds the pulse,
// both give X(f) to the sampling's accuracy; a window that cuts the pulse at its centre
// gives half of the pulse's transform at f = 0.
TEST_CASE("WindowTransform of a sampled Gaussian pulse is its continuous transform on any grid", "[fft]") {
  constexpr double kSigma = 0.05, kCentre = 1.3;  // [s]
  constexpr double kDf = 0.0637;                  // [Hz], a step that neither record's length gives
  constexpr std::size_t kBins = 400;              // up to 25 Hz, where |X| ~ 1e-5 of X(0)
  // A band-limited pulse sampled well above its bandwidth: the rectangle rule is exact to
  // round-off (the trapezoid rule on a rapidly decaying smooth integrand); measured
  // 1.1e-13 of X(0) (an independent NumPy sum of the same cells).
  constexpr double kTolerance = 1e-12;
  const auto exact = [](double f) {
    return kSigma * std::sqrt(2.0 * kPi) * std::exp(-2.0 * kPi * kPi * f * f * kSigma * kSigma) *
           std::polar(1.0, -2.0 * kPi * f * kCentre);
  };
  for (const double dt : {0.0012, 0.00390625}) {
    INFO("dt = " << dt << " s");
    const double t0 = -0.7;
    const auto n = static_cast<Eigen::Index>(std::ceil(4.0 / dt));
    Vec x(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      const double t = t0 + static_cast<double>(j) * dt;
      x[j] = std::exp(-(t - kCentre) * (t - kCentre) / (2.0 * kSigma * kSigma));
    }
    const railvib::CVec X = fft::WindowTransform(x, t0, dt, 0.0, 2.5, kDf, kBins);
    REQUIRE(X.size() == static_cast<Eigen::Index>(kBins));
    const double scale = std::abs(exact(0.0));
    for (std::size_t k = 0; k < kBins; ++k)
      CHECK(std::abs(X[static_cast<Eigen::Index>(k)] - exact(static_cast<double>(k) * kDf)) < kTolerance * scale);
    // Cut at the pulse's centre (a sample there for neither dt): half the area, to the
    // edge cell's share (one sample of height 1 over dt).
    const railvib::CVec half = fft::WindowTransform(x, t0, dt, 0.0, kCentre, kDf, 1);
    CHECK(std::abs(half[0].real() - 0.5 * scale) < dt);
  }
  CHECK_THROWS_AS(fft::WindowTransform(Vec::Ones(4), 0.0, 0.0, 0.0, 1.0, kDf, 4), railvib::ConfigError);
  CHECK_THROWS_AS(fft::WindowTransform(Vec::Ones(4), 0.0, 0.1, 0.0, 1.0, -1.0, 4), railvib::ConfigError);
}
