// Tests of screening/passage_spectrum.hpp: the axle comb of a regular train against
// its factorised closed form, passage-frequency peaks and wheelbase zeros, and the
// ICE 3 numbers of REFERENCE-DATA.md section 1.3.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "railvib/screening/passage_spectrum.hpp"

using railvib::Complex;
using railvib::CVec;
using railvib::Vec;
using railvib::units::kTwoPi;
namespace scr = railvib::screening;

namespace {

// n_cars identical cars of length L_c; bogie centres at x0 + c L_c and + L_b; axles ± L_a/2.
std::vector<double> RegularTrain(int n_cars, double L_c, double L_b, double L_a, double x0) {
  std::vector<double> x;
  for (int c = 0; c < n_cars; ++c)
    for (double bogie : {0.0, L_b})
      for (double axle : {-L_a / 2, L_a / 2}) x.push_back(x0 + c * L_c + bogie + axle);
  return x;
}

// ICE 3 (8 cars, REFERENCE-DATA.md 1.3 [I]): end cars 25.835 m, intermediate 24.775 m,
// pivots 17.375 m apart, wheelbase 2.5 m; per intermediate car axles at +3.70 ± 1.25 and
// +21.075 ± 1.25 from its front; the lead car's first pivot 4.76 m behind the nose.
std::vector<double> Ice3Axles() {
  std::vector<double> pivots = {4.76, 4.76 + 17.375};
  double front = 25.835;
  for (int c = 0; c < 6; ++c, front += 24.775) {
    pivots.push_back(front + 3.70);
    pivots.push_back(front + 21.075);
  }
  pivots.push_back(front + 3.70);  // rear end car, mirrored lead car
  pivots.push_back(front + 3.70 + 17.375);
  std::vector<double> x;
  for (double p : pivots) {
    x.push_back(p - 1.25);
    x.push_back(p + 1.25);
  }
  return x;
}

double Abs(const CVec& s, Eigen::Index i) { return std::abs(s[i]); }

}  // namespace

TEST_CASE("passage frequencies of Eqs. (6)-(9)", "[screening][passage]") {
  const double v = 150.0 / 3.6;
  const auto f = scr::ComputePassageFrequencies(v, 2.5, 17.375, 24.775, 0.6);
  // REFERENCE-DATA.md 1.5, printed to 2-3 decimals.
  CHECK(f.axle == Approx(16.67).epsilon(0).margin(0.005));
  CHECK(f.bogie == Approx(2.398).epsilon(0).margin(0.0005));
  CHECK(f.carriage == Approx(1.682).epsilon(0).margin(0.0005));
  CHECK(f.sleeper == Approx(69.44).epsilon(0).margin(0.005));
  CHECK(scr::WheelbaseZeroHz(v, 2.5) == Approx(8.33).epsilon(0).margin(0.005));
  CHECK(scr::WheelbaseZeroHz(v, 3.0) == Approx(6.94).epsilon(0).margin(0.005));
  CHECK(scr::WheelbaseZeroHz(v, 3.0, 1) == Approx(3 * 6.944).epsilon(1e-3));
  CHECK_THROWS_AS(scr::PassageFrequencyHz(0.0, 1.0), railvib::ConfigError);
}

TEST_CASE("regular train: comb equals its factorised form, peaks at m f_c, zeros of the wheelbase",
          "[screening][passage][analytic]") {
  constexpr double kRoundOff = 1e-12;  // relative to the total load, sums of 40 unit phasors
  const double v = 40.0, L_c = 20.0, L_b = 14.0, L_a = 2.5, x0 = 3.0, N = 1.5e5;
  const int n_cars = 10;
  const auto x = RegularTrain(n_cars, L_c, L_b, L_a, x0 + L_a / 2);
  const std::vector<double> loads(x.size(), N);
  Vec f = Vec::LinSpaced(4001, 0.0, 40.0);
  const CVec s = scr::AxleCombSpectrum(x, loads, v, f);
  for (Eigen::Index j = 0; j < f.size(); j += 37) {
    const double w = kTwoPi * f[j];
    Complex cars = 0.0;
    for (int c = 0; c < n_cars; ++c) cars += std::exp(Complex(0, -w * c * L_c / v));
    const Complex exact = N * std::exp(Complex(0, -w * x0 / v)) * cars *
                          (1.0 + std::exp(Complex(0, -w * L_b / v))) *
                          (1.0 + std::exp(Complex(0, -w * L_a / v)));
    CHECK(std::abs(s[j] - exact) <= kRoundOff * N * x.size());
  }
  // f = 0: the total load.
  CHECK(s[0].real() == Approx(N * x.size()).epsilon(1e-15));
  // The car factor |Σ_c e^{-iωcL_c/v}| <= n_cars, with equality at m f_c, f_c = v/L_c:
  // dividing |S| by the bogie and wheelbase envelopes isolates it.
  const double f_c = v / L_c;  // 2 Hz; grid step 0.01 Hz puts m f_c on the grid
  for (Eigen::Index j = 1; j < f.size(); ++j) {
    const double w = kTwoPi * f[j];
    const double envelope = N * std::abs(1.0 + std::exp(Complex(0, -w * L_b / v))) *
                            std::abs(1.0 + std::exp(Complex(0, -w * L_a / v)));
    if (envelope < 1e-3 * N) continue;  // near a zero of the envelope
    const double car_factor = Abs(s, j) / envelope;
    CHECK(car_factor <= n_cars * (1.0 + 1e-12));
    const double m = f[j] / f_c;
    if (std::abs(m - std::round(m)) < 1e-9) CHECK(car_factor == Approx(n_cars).epsilon(1e-12));
  }
  // With one axle per car the comb alone remains: |S| = n N at m f_c, local maxima there.
  std::vector<double> single;
  for (int c = 0; c < n_cars; ++c) single.push_back(x0 + c * L_c);
  const CVec comb = scr::AxleSequenceSpectrum(single, v, f);
  for (int m = 1; m <= 19; ++m) {
    const auto j = static_cast<Eigen::Index>(std::lround(m * f_c / 0.01));
    REQUIRE(f[j] == Approx(m * f_c).epsilon(1e-12));
    CHECK(Abs(comb, j) == Approx(n_cars).epsilon(1e-12));
    CHECK(Abs(comb, j) > Abs(comb, j - 1));
    CHECK(Abs(comb, j) > Abs(comb, j + 1));
  }
  // Zeros at odd multiples of v/(2 L_a) = 8 Hz: 8, 24, 40 Hz.
  for (int m = 0; m < 3; ++m) {
    const double fz = scr::WheelbaseZeroHz(v, L_a, m);
    const CVec z = scr::AxleCombSpectrum(x, loads, v, Vec::Constant(1, fz));
    CHECK(std::abs(z[0]) <= kRoundOff * N * x.size());
  }
}

TEST_CASE("ICE 3 at 150 km/h: 5th carriage harmonic (8.41 Hz) suppressed", "[screening][passage]") {
  // REFERENCE-DATA.md 1.3 [C]: |Σ exp(-iωx_k/v)| is 0.01 at 5 f_c = 8.41 Hz, next to the
  // wheelbase zero v/(2 L_a) = 8.33 Hz, against about 18 at 1.68, 5.05 and 11.77 Hz.
  const auto x = Ice3Axles();
  REQUIRE(x.size() == 32);
  CHECK(x[0] == Approx(3.51).epsilon(1e-12));
  CHECK(x[2] == Approx(20.885).epsilon(1e-12));
  CHECK(x[4] == Approx(28.285).epsilon(1e-12));
  CHECK(x[30] == Approx(194.31).epsilon(1e-12));
  CHECK(x[31] == Approx(196.81).epsilon(1e-12));
  const double v = 150.0 / 3.6;
  const double f_c = scr::PassageFrequencyHz(v, 24.775);
  Vec f(4);
  f << f_c, 3 * f_c, 5 * f_c, 7 * f_c;
  const CVec s = scr::AxleSequenceSpectrum(x, v, f);
  CHECK(5 * f_c == Approx(8.41).epsilon(0).margin(0.005));
  CHECK(Abs(s, 2) < 0.05);                    // suppressed (reference: 0.01)
  CHECK(Abs(s, 0) == Approx(18).margin(1.5));  // "about 18"
  CHECK(Abs(s, 1) == Approx(18).margin(1.5));
  CHECK(Abs(s, 3) == Approx(18).margin(1.5));
  // The five largest local maxima below 18 Hz: 1.70, 5.04, 11.78, 15.11, 16.82 Hz.
  const Vec grid = Vec::LinSpaced(18001, 0.5, 18.5);  // 1 mHz
  const CVec g = scr::AxleSequenceSpectrum(x, v, grid);
  std::vector<std::pair<double, double>> peaks;  // (|S|, f)
  for (Eigen::Index j = 1; j + 1 < grid.size(); ++j)
    if (Abs(g, j) > Abs(g, j - 1) && Abs(g, j) >= Abs(g, j + 1)) peaks.emplace_back(Abs(g, j), grid[j]);
  std::sort(peaks.rbegin(), peaks.rend());
  REQUIRE(peaks.size() >= 5);
  std::vector<double> top;
  for (int i = 0; i < 5; ++i) top.push_back(peaks[static_cast<std::size_t>(i)].second);
  std::sort(top.begin(), top.end());
  const std::vector<double> expected = {1.70, 5.04, 11.78, 15.11, 16.82};
  for (std::size_t i = 0; i < 5; ++i) CHECK(top[i] == Approx(expected[i]).epsilon(0).margin(0.01));
}

TEST_CASE("passage spectrum input checks", "[screening][passage]") {
  const Vec f = Vec::Ones(2);
  CHECK_THROWS_WITH(scr::AxleCombSpectrum({1.0, 2.0}, {1.0}, 10.0, f),
                    Catch::Contains("2 axle positions but 1 loads"));
  CHECK_THROWS_AS(scr::AxleCombSpectrum({}, {}, 10.0, f), railvib::ConfigError);
  CHECK_THROWS_AS(scr::AxleSequenceSpectrum({1.0}, -1.0, f), railvib::ConfigError);
}
