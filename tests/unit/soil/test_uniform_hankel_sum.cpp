// The Green's table's fast Hankel sums (src/soil/uniform_hankel_sum.hpp): the transform
// (Gaussian gridding of Hankel's expansion) against the direct sum, and a layered soil's
// uniform-grid Green's function against its pointwise evaluation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "railvib/soil/greens_function.hpp"
#include "soil/bessel.hpp"
#include "soil/uniform_hankel_sum.hpp"
#include "soil_test_util.hpp"

using namespace railvib;
using namespace railvib::soil;

namespace {

constexpr double kPi = std::numbers::pi;

/// sum_j |c_j| min(1, sqrt(2/(pi k_j r))): a bound of the summed terms' size at r.
double TermScale(const std::vector<double>& k, const std::vector<Complex>& c, double r) {
  double s = 0.0;
  for (std::size_t j = 0; j < k.size(); ++j) s += std::abs(c[j]) * std::min(1.0, std::sqrt(2.0 / (kPi * k[j] * r)));
  return s;
}

}  // namespace

TEST_CASE("Uniform Hankel sum: the transform equals the direct sum", "[soil][greens][hankel]") {
  // Nodes as a Green's table plan has them: Gauss panels (some in descending order, as a
  // panel mapped at its upper end), from near 0 to a cutoff, with random coefficients.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // The transform's error relative to the terms' scale: Greengard & Lee's estimate for
  // 8 grid points a side at oversampling 2 is about 5e-8; measured 1.6e-9 (these cases,
  // and a 100 Hz table row's nodes and spacing), so this bound holds the error 200 times
  // below the quadrature's tolerance 1e-6 [-].
  constexpr double kTol = 5e-9;
  struct Case {
    double k_max, r0, dr;
    std::size_t rows;
  };
  for (const Case& cs : {Case{20.0, 0.5, 0.04, 6000}, Case{3.0, 30.5, 0.3, 900}, Case{60.0, 0.5, 0.011, 2500},
                        Case{15.8, 0.5, 0.041, 6100}}) {
    std::vector<double> k;
    std::vector<Complex> c;
    const int panels = 300;
    for (int p = 0; p < panels; ++p) {
      const double a = cs.k_max * p / panels, b = cs.k_max * (p + 1) / panels;
      for (int i = 0; i < 12; ++i) {
        const double t = (i + 0.5) / 12.0;
        k.push_back(p % 5 == 3 ? b - (b - a) * t * t : a + (b - a) * t);
        c.emplace_back(u(rng), u(rng));
      }
    }
    std::vector<Complex> fast(cs.rows, Complex(0.0, 0.0)), direct(cs.rows, Complex(0.0, 0.0));
    // Rows from 0 and from an offset (a table's later block).
    for (std::size_t first : {std::size_t{0}, cs.rows / 3}) {
      const std::size_t n = cs.rows - first;
      std::fill(fast.begin(), fast.end(), Complex(1.0, -2.0));  // the sums are added
      std::fill(direct.begin(), direct.end(), Complex(1.0, -2.0));
      soil::internal::UniformHankelSum(k, c, cs.r0, cs.dr, first, std::span<Complex>(fast.data(), n), true);
      soil::internal::UniformHankelSum(k, c, cs.r0, cs.dr, first, std::span<Complex>(direct.data(), n), false);
      double worst = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double r = cs.r0 + static_cast<double>(first + i) * cs.dr;
        worst = std::max(worst, std::abs(fast[i] - direct[i]) / TermScale(k, c, r));
      }
      INFO("k_max " << cs.k_max << ", r0 " << cs.r0 << ", dr " << cs.dr << ", first row " << first
                    << ": largest error / term scale " << worst);
      CHECK(worst < kTol);
    }
  }
  // The direct sum itself against J0 node by node at a few rows (it is the reference).
  std::vector<double> k = {0.3, 2.0, 7.5, 11.9, 12.1, 40.0};
  std::vector<Complex> c = {{1.0, 0.5}, {-0.3, 2.0}, {0.7, -0.1}, {0.2, 0.2}, {-1.0, 0.4}, {0.5, 0.5}};
  std::vector<Complex> d(200, Complex(0.0, 0.0));
  soil::internal::UniformHankelSum(k, c, 0.5, 0.1, 0, d, false);
  // The J0 of bessel.hpp is accurate to 1e-9 absolute (its expansion at x = 12); the
  // recurred phasors add round-off only.
  constexpr double kJ0Tol = 2e-9;  // [-] relative to sum |c_j|
  double sum_c = 0.0;
  for (const Complex& x : c) sum_c += std::abs(x);
  for (std::size_t i : {0u, 37u, 150u, 199u}) {
    const double r = 0.5 + 0.1 * static_cast<double>(i);
    Complex ref = 0.0;
    for (std::size_t j = 0; j < k.size(); ++j) ref += c[j] * std::cyl_bessel_j(0.0, k[j] * r);
    CHECK(std::abs(d[i] - ref) < kJ0Tol * sum_c);
  }
}

TEST_CASE("Uniform-grid evaluation of a layered soil equals pointwise evaluation", "[soil][greens][layered]") {
  const SoilParams s = test::SoftOverStiff();  // the layered test site's soil
  const GreensFunction g(s);
  const double omega = 2.0 * kPi * 60.0;
  std::vector<Complex> uni(3000);
  const double r0 = 0.5, dr = 0.06;
  g.EvaluateUniform(omega, r0, dr, uni, GreensPart::kRemainder);
  // Different node sets (the uniform path's blocks, each with its own cutoff and panel
  // width) and J0 evaluations (the transform): agreement to the quadrature tolerance,
  // relative to |G_h| plus the static scale at r. Measured: 1.85e-5 at 24.5 m, the same to
  // 1e-10 with the direct sums (the blocks' plans set it, not the transform).
  constexpr double kTol = 4e-5;  // [-]
  const double c_static = (1.0 - s.half_space.poisson_ratio) / (2.0 * kPi * ShearModulus(s.half_space));
  for (std::size_t i : {0u, 5u, 400u, 1234u, 2999u}) {
    const double r = r0 + dr * static_cast<double>(i);
    Complex p;
    g.Evaluate(omega, std::span<const double>(&r, 1), std::span<Complex>(&p, 1), GreensPart::kRemainder);
    const double err = std::abs(uni[i] - p) / (std::abs(p) + c_static / r);
    INFO("r = " << r << " m: error " << err);
    CHECK(err < kTol);
  }
}
