// Homogeneous half-space Green's function: static limit (Boussinesq), Rayleigh speed
// from the phase, far-field decay, convergence in the numerical parameters, kernel
// asymptotics and input checks.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "oracles/boussinesq.hpp"
#include "railvib/core/error.hpp"
#include "railvib/soil/greens_function.hpp"
#include "soil_test_util.hpp"

using namespace railvib;
using namespace railvib::soil;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
double Omega(double f_hz) { return kTwoPi * f_hz; }
}  // namespace

TEST_CASE("Static limit is Boussinesq", "[soil][greens][analytic]") {
  const SoilParams s = test::Mevergnies();
  const GreensFunction g(s);
  const oracles::Boussinesq b(s.half_space.young_modulus, s.half_space.poisson_ratio);
  // omega = 0 returns the closed form itself: round-off only.
  constexpr double kRoundOff = 1e-13;  // [-]
  for (double r : {0.5, 3.0, 150.0}) {
    CHECK_THAT(g(r, 0.0).real(), WithinRel(b.SurfaceFlexibility(r), kRoundOff));
    CHECK(g(r, 0.0).imag() == 0.0);
  }
  // omega -> 0 through the wavenumber integral: at 0.01 Hz and r = 0.5 m,
  // k_S r = 1.8e-4; G - G_static = O(k_S r) (first dynamic term, radiation), so 1e-3
  // bounds it with margin and still pins the integral's static part.
  constexpr double kLowFreqTol = 1e-3;  // [-]
  for (double r : {0.5, 2.0}) {
    const Complex v = g(r, Omega(0.01));
    CHECK_THAT(v.real(), WithinRel(b.SurfaceFlexibility(r), kLowFreqTol));
    CHECK(std::abs(v.imag()) < kLowFreqTol * b.SurfaceFlexibility(r));
  }
}

TEST_CASE("Kernel: large-k expansion and Rayleigh pole", "[soil][greens][analytic]") {
  const SoilParams s = test::Mevergnies();
  const GreensFunction g(s);
  const double omega = Omega(20.0);
  const ComplexMaterial m = MakeComplexMaterial(s.half_space, "viscous", omega);
  const double nu = 0.3, g2 = (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu));
  // g = (1 - nu)/(mu* k) (1 + b/k^2 + O(k^-4)), b = k_S^2 [-g2/2 + (1 - g2)/4 + 1/(2(1 - g2))]:
  // at k = 1e3 |k_S| the O(k^-4) term is 1e-6 of b/k^2.
  const Complex b = m.ks * m.ks * (-0.5 * g2 + 0.25 * (1.0 - g2) + 0.5 / (1.0 - g2));
  const double k = 1e3 * std::abs(m.ks);
  const Complex b_num = (g.Kernel(k, omega) * m.mu * k / (1.0 - nu) - 1.0) * k * k;
  constexpr double kExpansionTol = 1e-5;  // [-] O(k^-2) relative remainder plus round-off
  CHECK_THAT(b_num.real(), WithinRel(b.real(), kExpansionTol));
  CHECK_THAT(b_num.imag(), WithinRel(b.imag(), kExpansionTol));
  // The Rayleigh ratio: nu = 1/4 gives c_R/c_S = sqrt(2 - 2/sqrt3) (classical closed form).
  constexpr double kRootTol = 1e-12;  // [-] bisection to 1e-16
  CHECK_THAT(1.0 / RayleighSlownessRatio(0.25), WithinRel(std::sqrt(2.0 - 2.0 / std::sqrt(3.0)), kRootTol));
  // The kernel blows up at the (undamped) Rayleigh wavenumber.
  SoilParams undamped = s;
  undamped.half_space.viscous_damping = 0.0;
  const GreensFunction gu(undamped);
  const double kr = gu.RayleighWavenumber(omega).real();
  CHECK(std::abs(gu.Kernel(kr * (1.0 + 1e-9), omega)) > 1e6 * std::abs(gu.Kernel(2.0 * kr, omega)));
}

TEST_CASE("Rayleigh wave speed from the phase of G at large distance", "[soil][greens]") {
  SoilParams s = test::Mevergnies();
  s.half_space.viscous_damping = 0.0;
  const GreensFunction g(s);
  const double f = 20.0, omega = Omega(f);
  // Unwrapped phase over r in [100, 140] m, least-squares slope.
  std::vector<double> r, phase;
  for (double x = 100.0; x <= 140.0; x += 0.5) r.push_back(x);
  std::vector<Complex> v(r.size());
  g.Evaluate(omega, r, v);
  double prev = std::arg(v[0]), offset = 0.0;
  for (const Complex& c : v) {
    double p = std::arg(c) + offset;
    while (p - prev > std::numbers::pi) { p -= kTwoPi; offset -= kTwoPi; }
    while (p - prev < -std::numbers::pi) { p += kTwoPi; offset += kTwoPi; }
    phase.push_back(p);
    prev = p;
  }
  double mr = 0, mp = 0;
  for (std::size_t i = 0; i < r.size(); ++i) { mr += r[i]; mp += phase[i]; }
  mr /= r.size(); mp /= r.size();
  double num = 0, den = 0;
  for (std::size_t i = 0; i < r.size(); ++i) { num += (r[i] - mr) * (phase[i] - mp); den += (r[i] - mr) * (r[i] - mr); }
  const double slope = num / den;  // d(phase)/dr = -k_R for e^{i(omega t - k r)}
  const double c_phase = -omega / slope;
  const double c_s = std::sqrt(ShearModulus(s.half_space) / s.half_space.density);
  // Reference: c_R/c_S = 0.92742 for nu = 0.3 (root of the Rayleigh equation), close to
  // Viktorov's (0.87 + 1.12 nu)/(1 + nu) = 0.92769.
  const double c_r = c_s / RayleighSlownessRatio(0.3);
  CHECK_THAT(c_r / c_s, WithinRel(0.92742, 1e-4));
  // The body waves (~ r^-2 at the surface) perturb the local phase by ~(k r)^-3/2 ~ 1e-3.
  constexpr double kSpeedTol = 2e-3;  // [-]
  CHECK_THAT(c_phase, WithinRel(c_r, kSpeedTol));
}

TEST_CASE("Far field decays as r^-1/2 times the material damping factor", "[soil][greens]") {
  // Hysteretic xi = 0.01 at 40 Hz: k_R r = 46 .. 230 over [30, 150] m, so the P and S
  // surface waves (relative amplitude ~ (k r)^-3/2) beat with the Rayleigh wave by ~1 %.
  // (With the viscous beta = 4e-4 at this frequency the P wave, attenuated half as fast
  // as the Rayleigh wave, takes over beyond ~100 m: a physical effect, not tested here.)
  SoilParams s = test::Mevergnies();
  s.damping_model = "hysteretic";
  s.half_space.viscous_damping = 0.0;
  s.half_space.hysteretic_damping_ratio = 0.01;
  const GreensFunction g(s);
  const double omega = Omega(40.0);
  const Complex kr = g.RayleighWavenumber(omega);  // Im k_R < 0: attenuation
  REQUIRE(kr.imag() < 0.0);
  // |G| sqrt(r) / exp(Im(k_R) r) is constant in the Rayleigh far field.
  auto normalised = [&](double r) { return std::abs(g(r, omega)) * std::sqrt(r) / std::exp(kr.imag() * r); };
  const double ref = normalised(30.0);
  constexpr double kDecayTol = 0.03;  // [-] body-wave beats and the (k r)^-1 Hankel term
  for (double r : {50.0, 75.0, 100.0, 125.0, 150.0}) CHECK_THAT(normalised(r), WithinRel(ref, kDecayTol));
  // The damping factor matters: without it the ratio would change by exp(|Im k_R| 120 m) = 6.
  CHECK(std::exp(-kr.imag() * 120.0) > 5.0);
}

TEST_CASE("Wavenumber integral converges in its numerical parameters", "[soil][greens][convergence]") {
  const SoilParams s = test::Mevergnies();
  const GreensFunction coarse(s);  // defaults
  GreensSettings fine_opt;
  fine_opt.rel_tol = 1e-10;
  fine_opt.gauss_points = 12;
  fine_opt.periods_per_panel = 0.5;
  const GreensFunction fine(s, fine_opt);
  GreensSettings loose_opt;
  loose_opt.rel_tol = 1e-3;
  const GreensFunction loose(s, loose_opt);
  const oracles::Boussinesq b(s.half_space.young_modulus, s.half_space.poisson_ratio);
  // Error measured against |G| + G_static(r): where damping makes G exponentially small
  // (e.g. 150 Hz at 150 m, |G| ~ 1e-70 G_static) the integral is accurate in absolute terms.
  constexpr double kDefaultTol = 1e-5;  // [-] defaults (rel_tol 1e-6) against the fine reference
  double worst_default = 0.0, worst_loose = 0.0;
  for (double f : {0.05, 5.0, 50.0, 150.0}) {
    for (double r : {0.5, 5.0, 50.0, 150.0}) {
      const Complex ref = fine(r, Omega(f));
      const double scale = std::abs(ref) + b.SurfaceFlexibility(r);
      const double e = std::abs(coarse(r, Omega(f)) - ref) / scale;
      const double el = std::abs(loose(r, Omega(f)) - ref) / scale;
      INFO("f = " << f << " Hz, r = " << r << " m: default error " << e << ", loose " << el);
      CHECK(e < kDefaultTol);
      worst_default = std::max(worst_default, e);
      worst_loose = std::max(worst_loose, el);
    }
  }
  // Tightening the tolerance reduces the error (the tolerance is what controls it).
  CHECK(worst_default < worst_loose);
}

TEST_CASE("Uniform-grid evaluation equals pointwise evaluation", "[soil][greens]") {
  const GreensFunction g(test::Mevergnies());
  const double omega = Omega(37.0);
  std::vector<Complex> uni(400);
  g.EvaluateUniform(omega, 0.5, 0.37, uni);
  // Different node sets (blocks) and J0 evaluation (recurred phasors): agreement to the
  // quadrature tolerance.
  constexpr double kTol = 1e-5;  // [-] relative to |G| + G_static(r)
  const SoilParams s = test::Mevergnies();
  const oracles::Boussinesq b(s.half_space.young_modulus, s.half_space.poisson_ratio);
  for (std::size_t i : {0u, 17u, 123u, 399u}) {
    const double r = 0.5 + 0.37 * static_cast<double>(i);
    const Complex p = g(r, omega);
    INFO("r = " << r << " m: " << std::abs(uni[i] - p) / (std::abs(p) + b.SurfaceFlexibility(r)));
    CHECK(std::abs(uni[i] - p) < kTol * (std::abs(p) + b.SurfaceFlexibility(r)));
  }
}

TEST_CASE("Bad inputs throw ConfigError naming the quantity", "[soil][greens]") {
  const GreensFunction g(test::Mevergnies());
  REQUIRE_THROWS_AS(g(0.0, 1.0), ConfigError);
  REQUIRE_THROWS_WITH(g(-1.0, 1.0), Catch::Matchers::Contains("distance r = -1"));
  REQUIRE_THROWS_WITH(g(1.0, -2.0), Catch::Matchers::Contains("omega = -2"));
  SoilParams undamped_layered = test::Mevergnies();
  undamped_layered.half_space.viscous_damping = 0.0;
  undamped_layered.layers.push_back(undamped_layered.half_space);
  undamped_layered.layers[0].thickness = 1.0;
  REQUIRE_THROWS_WITH(GreensFunction(undamped_layered), Catch::Matchers::Contains("viscous_damping_s"));
}
