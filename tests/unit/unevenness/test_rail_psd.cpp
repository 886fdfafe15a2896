// Tests of unevenness/rail_psd.hpp and unevenness_params.hpp: the PSD laws, their
// band integrals against closed-form antiderivatives, the units decision (rms of
// the paper's medium class) and parameter validation.
#include <catch2/catch.hpp>

#include <ceres/jet.h>

#include <cmath>
#include <string>
#include <vector>

#include "railvib/core/archive.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "railvib/unevenness/rail_psd.hpp"
#include "railvib/unevenness/unevenness_params.hpp"

using railvib::units::kTwoPi;
namespace unev = railvib::unevenness;

namespace {

// Closed-form ∫ H dφ of Eq. (3). With u = φ²,
//   (u + φ1²) / (u² (u + φ2²)) = α/u² + β/u - β/(u + φ2²),
//   α = φ1²/φ2², β = (φ2² - φ1²)/φ2⁴   (match u⁰, u¹, u² after multiplying out),
// so ∫ H dφ = A φ2² [ -α/(3φ³) - β/φ - (β/φ2) atan(φ/φ2) ].
// Evaluated in long double: F(hi) - F(lo) cancels badly on narrow bands.
double GargIntegralExact(long double lo, long double hi, long double A, long double p1,
                         long double p2) {
  const long double alpha = p1 * p1 / (p2 * p2);
  const long double beta = (p2 * p2 - p1 * p1) / (p2 * p2 * p2 * p2);
  auto F = [&](long double phi) {
    return -alpha / (3 * phi * phi * phi) - beta / phi - beta / p2 * std::atan(phi / p2);
  };
  return static_cast<double>(A * p2 * p2 * (F(hi) - F(lo)));
}

// Closed-form ∫ S dΩ of the FRA form: k A_v Ωc²/(Ω²(Ω² + Ωc²)) = k A_v (1/Ω² - 1/(Ω² + Ωc²)),
// so ∫ = k A_v [ -1/Ω - atan(Ω/Ωc)/Ωc ].
double FraIntegralExact(long double lo, long double hi, long double Av, long double Wc,
                        long double k) {
  auto F = [&](long double W) { return -1.0L / W - std::atan(W / Wc) / Wc; };
  return static_cast<double>(k * Av * (F(hi) - F(lo)));
}

// Records the keys that Serialize declares.
struct KeyCollector {
  std::vector<std::string> keys;
  void Value(std::string_view k, double&, const railvib::Bound&, std::string_view) { keys.emplace_back(k); }
  void Choice(std::string_view k, std::string&, const std::vector<std::string>&, std::string_view) {
    keys.emplace_back(k);
  }
};

}  // namespace

TEST_CASE("units decision: paper medium class has rms 109 um over 0.1-10 m",
          "[unevenness][units]") {
  // Decision (unevenness_params.hpp): φ angular [rad/m], A = 0.53e-6 m, H in m²/(rad/m),
  // band 2π/10 .. 2π/0.1 rad/m. REFERENCE-DATA.md 3.3 reading I1: variance 1.19e-8 m²,
  // rms 109 µm (a Monte Carlo 2-km realisation gave 109.5 µm against sqrt(∫H) = 109.2 µm).
  const unev::UnevennessParams p;  // defaults = the paper's medium class
  REQUIRE(p.psd_model == "garg_dukkipati");
  REQUIRE(p.roughness_constant == 0.53e-6);
  REQUIRE(p.min_wavelength == 0.1);
  REQUIRE(p.max_wavelength == 10.0);
  const double variance = unev::UnevennessVariance(p);
  CHECK(variance == Approx(1.19e-8).epsilon(0).margin(0.005e-8));  // printed to 3 digits
  CHECK(railvib::units::MToUm(unev::UnevennessRms(p)) == Approx(109.2).epsilon(0).margin(0.05));
  // The other reading, φ in cycle/m (band 0.1 .. 10 cycle/m) with H in m²/(cycle/m),
  // would give 1.28 mm: the choice matters by a factor 12.
  CHECK(std::sqrt(unev::UnevennessVariance(p, 0.1, 10.0)) ==
        Approx(1.28e-3).epsilon(0).margin(0.005e-3));
}

TEST_CASE("band variance by quadrature equals the closed-form antiderivative",
          "[unevenness][analytic]") {
  // Quadrature converges to 1e-14 relative; the closed form is in long double.
  constexpr double kQuadratureTolerance = 1e-12;  // relative
  unev::UnevennessParams g;
  for (auto [lo, hi] : {std::pair{kTwoPi / 10, kTwoPi / 0.1}, std::pair{0.01, 0.2},
                        std::pair{kTwoPi / 25, kTwoPi / 1.0}, std::pair{3.0, 3.5}}) {
    CHECK(unev::UnevennessVariance(g, lo, hi) ==
          Approx(GargIntegralExact(lo, hi, g.roughness_constant, g.cutoff_1, g.cutoff_2))
              .epsilon(kQuadratureTolerance));
  }
  unev::UnevennessParams f;
  f.psd_model = "fra";
  for (auto [lo, hi] : {std::pair{kTwoPi / 10, kTwoPi / 0.1}, std::pair{kTwoPi / 25, kTwoPi / 1.0}})
    CHECK(unev::UnevennessVariance(f, lo, hi) ==
          Approx(FraIntegralExact(lo, hi, f.fra_roughness, f.fra_cutoff, f.fra_scale))
              .epsilon(kQuadratureTolerance));
  unev::UnevennessParams none;
  none.psd_model = "none";
  CHECK(unev::UnevennessVariance(none) == 0.0);
  CHECK_THROWS_AS(unev::UnevennessVariance(g, 0.0, 1.0), railvib::ConfigError);
}

TEST_CASE("FRA classes reproduce the rms table of REFERENCE-DATA 3.2", "[unevenness]") {
  // [C] values printed to 3 significant digits.
  unev::UnevennessParams f;
  f.psd_model = "fra";
  f.fra_roughness = 0.5376e-4;  // class 4
  CHECK(unev::UnevennessRms(f) == Approx(2.53e-3).epsilon(0).margin(0.005e-3));
  f.max_wavelength = 25.0;
  f.min_wavelength = 1.0;
  CHECK(unev::UnevennessRms(f) == Approx(5.72e-3).epsilon(0).margin(0.005e-3));
  f.fra_roughness = 0.0339e-4;  // class 6, 0.1-10 m
  f.max_wavelength = 10.0;
  f.min_wavelength = 0.1;
  CHECK(unev::UnevennessRms(f) == Approx(0.635e-3).epsilon(0).margin(0.0005e-3));
}

TEST_CASE("PSD laws: values, autodiff with ceres::Jet, temporal PSD", "[unevenness]") {
  const unev::UnevennessParams p;
  // At φ = φ2: H = A (φ2² + φ1²) / (2 φ2⁴).
  const double p1 = p.cutoff_1, p2 = p.cutoff_2;
  CHECK(unev::RailPsd(p, p2) ==
        Approx(p.roughness_constant * (p2 * p2 + p1 * p1) / (2 * p2 * p2 * p2 * p2)).epsilon(1e-14));
  // d/dφ by dual numbers against the analytic derivative of ln H:
  //   d ln H/dφ = 2φ/(φ² + φ1²) - 4/φ - 2φ/(φ² + φ2²).
  using Jet = ceres::Jet<double, 1>;
  for (double phi : {0.05, 0.7, 6.0}) {
    const Jet h = unev::GargDukkipatiPsd(Jet(phi, 0), Jet(p.roughness_constant), Jet(p1), Jet(p2));
    const double dlog = 2 * phi / (phi * phi + p1 * p1) - 4 / phi - 2 * phi / (phi * phi + p2 * p2);
    CHECK(h.a == Approx(unev::RailPsd(p, phi)).epsilon(1e-14));
    CHECK(h.v[0] == Approx(h.a * dlog).epsilon(1e-12));
  }
  // Temporal PSD at speed v: S(f) = (2π/v) H(2πf/v), zero outside the band; its
  // integral over f equals the band variance (change of variables φ = 2πf/v).
  const double v = 150.0 / 3.6;
  CHECK(unev::WheelUnevennessPsd(p, v, 100.0) ==
        Approx(kTwoPi / v * unev::RailPsd(p, kTwoPi * 100.0 / v)).epsilon(1e-14));
  CHECK(unev::WheelUnevennessPsd(p, v, 4.0) == 0.0);    // λ = 10.4 m > 10 m
  CHECK(unev::WheelUnevennessPsd(p, v, 420.0) == 0.0);  // λ = 0.099 m < 0.1 m
  CHECK(unev::WheelUnevennessPsd(p, v, 4.2) > 0.0);
}

TEST_CASE("unevenness params: keys carry units, validation names the key", "[unevenness][params]") {
  unev::UnevennessParams p;
  KeyCollector c;
  Serialize(c, p);
  CHECK(c.keys == std::vector<std::string>{"psd_model", "roughness_constant_m", "cutoff_1_rad_per_m",
                                           "cutoff_2_rad_per_m", "min_wavelength_m",
                                           "max_wavelength_m", "profile_period_m"});
  p.psd_model = "fra";
  KeyCollector cf;
  Serialize(cf, p);
  CHECK(cf.keys == std::vector<std::string>{"psd_model", "fra_roughness_m2_rad_per_m",
                                            "fra_cutoff_rad_per_m", "fra_scale", "min_wavelength_m",
                                            "max_wavelength_m", "profile_period_m"});
  p.psd_model = "none";
  KeyCollector cn;
  Serialize(cn, p);
  CHECK(cn.keys == std::vector<std::string>{"psd_model"});

  unev::UnevennessParams ok;
  CHECK_NOTHROW(unev::Validate(ok));
  unev::UnevennessParams bad = ok;
  bad.roughness_constant = -1e-6;
  CHECK_THROWS_WITH(unev::Validate(bad), Catch::Contains("unevenness.roughness_constant_m"));
  bad = ok;
  bad.min_wavelength = 20.0;
  CHECK_THROWS_WITH(unev::Validate(bad, "site.unevenness"),
                    Catch::Contains("site.unevenness.min_wavelength_m"));
  bad = ok;
  bad.profile_period = 5.0;
  CHECK_THROWS_WITH(unev::Validate(bad), Catch::Contains("unevenness.profile_period_m"));
  bad = ok;
  bad.psd_model = "gaussian";
  CHECK_THROWS_WITH(unev::Validate(bad), Catch::Contains("not one of the accepted values"));
  // "none" needs no band.
  unev::UnevennessParams none;
  none.psd_model = "none";
  none.min_wavelength = -1.0;
  CHECK_NOTHROW(unev::Validate(none));
}
