// Layered soil (Kausel-Roësset stiffness matrices): identity with the homogeneous
// half-space, and the low/high-frequency limits of stiff-over-soft and soft-over-stiff.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "railvib/soil/greens_function.hpp"
#include "soil_test_util.hpp"

using namespace railvib;
using namespace railvib::soil;

namespace {
double Omega(double f_hz) { return 2.0 * std::numbers::pi * f_hz; }

SoilParams HalfSpace(const SoilLayerParams& m) {
  SoilParams s;
  s.damping_model = "hysteretic";
  s.half_space = m;
  s.half_space.thickness = 0.0;
  return s;
}
SoilParams TwoLayer(const SoilLayerParams& top, double h, const SoilLayerParams& bottom) {
  SoilParams s = HalfSpace(bottom);
  s.layers.push_back(top);
  s.layers[0].thickness = h;
  return s;
}
}  // namespace

TEST_CASE("Layers equal to the half-space reproduce the homogeneous G", "[soil][layered]") {
  const SoilParams hom = test::Mevergnies();
  SoilParams lay = hom;
  for (double h : {0.7, 2.0, 5.0}) {
    SoilLayerParams l = hom.half_space;
    l.thickness = h;
    lay.layers.push_back(l);
  }
  const GreensFunction gh(hom), gl(lay);
  REQUIRE(gl.layered());
  // Kernels: same wave field, different algebra (condensed 4x4 stiffness matrices).
  constexpr double kKernelTol = 1e-9;  // [-] round-off of the matrix algebra
  for (double k : {0.05, 0.6, 0.76, 2.0, 20.0})
    CHECK(std::abs(gl.Kernel(k, Omega(20.0)) - gh.Kernel(k, Omega(20.0))) <
          kKernelTol * std::abs(gh.Kernel(k, Omega(20.0))));
  // G: pole subtraction (homogeneous) against adaptive resolution of the pole (layered);
  // both at rel_tol = 1e-6 of the remainder scale.
  constexpr double kGreensTol = 1e-4;  // [-] relative to |G| + G_static(r)
  const double static_1m = gh(1.0, 0.0).real();
  for (double f : {1.0, 20.0, 80.0}) {
    for (double r : {1.0, 10.0, 50.0}) {
      const Complex a = gh(r, Omega(f)), b = gl(r, Omega(f));
      const double e = std::abs(a - b) / (std::abs(a) + static_1m / r);
      INFO("f = " << f << " Hz, r = " << r << " m: error " << e);
      CHECK(e < kGreensTol);
    }
  }
}

TEST_CASE("Layered limits: low frequency sees the deep material, high frequency the top",
          "[soil][layered]") {
  constexpr double kXi = 0.02;  // hysteretic damping ratio [-]
  const SoilLayerParams soft = test::Hysteretic(50e6, kXi), stiff = test::Hysteretic(400e6, kXi);
  const GreensFunction g_soft(HalfSpace(soft)), g_stiff(HalfSpace(stiff));
  // Low frequency, thin layer: f = 1 Hz, h = 1 m, lambda_S >= 176 m >> h; at r = 30 m the
  // displacement is that of the half-space below. High frequency, thick layer: f = 100 Hz,
  // h = 12 m, lambda_S(top) <= 5 m << h; at r = 3 m the waves never reach the interface
  // with appreciable amplitude (the reflection returns after 2h > 4 lambda).
  struct Case {
    const char* name;
    SoilLayerParams top, bottom;
  };
  for (const Case& c : {Case{"stiff over soft", stiff, soft}, Case{"soft over stiff", soft, stiff}}) {
    const bool stiff_top = c.top.young_modulus > c.bottom.young_modulus;
    const GreensFunction& g_top = stiff_top ? g_stiff : g_soft;
    const GreensFunction& g_bottom = stiff_top ? g_soft : g_stiff;
    INFO(c.name);
    {
      const GreensFunction g(TwoLayer(c.top, 1.0, c.bottom));
      const double w = Omega(1.0), r = 30.0;
      const Complex v = g(r, w), deep = g_bottom(r, w), top = g_top(r, w);
      // A 1 m layer changes the 30 m response by a few per cent at most.
      constexpr double kLowFreqTol = 0.1;  // [-]
      CHECK(std::abs(v - deep) < kLowFreqTol * std::abs(deep));
      CHECK(std::abs(v - deep) < std::abs(v - top));
    }
    {
      const GreensFunction g(TwoLayer(c.top, 12.0, c.bottom));
      const double w = Omega(100.0), r = 3.0;
      const Complex v = g(r, w), deep = g_bottom(r, w), top = g_top(r, w);
      constexpr double kHighFreqTol = 0.1;  // [-] residual reflections, damped by xi
      CHECK(std::abs(v - top) < kHighFreqTol * std::abs(top));
      CHECK(std::abs(v - top) < std::abs(v - deep));
    }
  }
}

