// Lamb's problem: the inverse FFT of G for an undamped half-space (nu = 1/4) against
// Pekeris' (1955) closed form for a suddenly applied point load.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "oracles/lamb_pekeris.hpp"
#include "railvib/core/error.hpp"
#include "railvib/soil/greens_function.hpp"
#include "railvib/soil/time_response.hpp"

using namespace railvib;
using namespace railvib::soil;

TEST_CASE("Step response matches Pekeris (1955): arrivals and amplitude", "[soil][time][lamb]") {
  // mu = 1e7 Pa, rho = 1000 kg/m^3 -> c_S = 100 m/s; nu = 1/4; no damping (hysteretic xi = 0).
  SoilParams s;
  s.damping_model = "hysteretic";
  s.half_space.poisson_ratio = oracles::LambPekeris::kPoissonRatio;
  s.half_space.density = 1000.0;
  s.half_space.young_modulus = 2.0 * 1e7 * 1.25;
  const double mu = 1e7, c_s = 100.0, r = 10.0;
  const oracles::LambPekeris pekeris(mu, c_s);
  // f_max = 1000 Hz -> dt = 0.5 ms, d tau = c_S dt / r = 0.005; df = 2 Hz -> period 0.5 s,
  // 4.6 times the Rayleigh arrival t_R = 0.109 s (the response is static after t_R).
  constexpr double kDf = 2.0;           // [Hz]
  constexpr std::size_t kNumFreqs = 501;
  const GreensFunction g(s);
  const double dist[] = {r};
  const SurfaceTimeResponse resp = SurfaceTimeResponses(g, dist, kDf, kNumFreqs);
  const double dt = resp.time[1] - resp.time[0];
  const double dtau = c_s * dt / r;
  const double u_static = pekeris.StepResponse(r, 1.0);
  auto tau_of = [&](Eigen::Index i) { return c_s * resp.time[i] / r; };
  const Eigen::Index n = resp.time.size();

  // P arrival: first sample above 2 % of the static value. The 20 % taper smooths the
  // onset over ~1/(0.8 f_max) = 1.25 ms, i.e. 2.5 d tau.
  constexpr double kOnsetFraction = 0.02;  // [-]
  Eigen::Index i_p = 0;
  while (i_p < n && std::abs(resp.step(i_p, 0)) < kOnsetFraction * u_static) ++i_p;
  constexpr double kArrivalTolTau = 0.02;  // [-] 4 samples
  CHECK(std::abs(tau_of(i_p) - oracles::LambPekeris::TauP()) < kArrivalTolTau);

  // Rayleigh arrival: the most negative displacement (W -> -inf at tau_R).
  Eigen::Index i_r = 0;
  for (Eigen::Index i = 0; i < n / 2; ++i)
    if (resp.step(i, 0) < resp.step(i_r, 0)) i_r = i;
  CHECK(std::abs(tau_of(i_r) - oracles::LambPekeris::TauR()) < 2.0 * dtau);

  // Displacement between the arrivals and after them (away from the singularity and the
  // kinks, where the band limit smooths Pekeris' curve by ~d tau): 3 % of the static value.
  constexpr double kAmplitudeTol = 0.03;  // [-] of u_static
  double worst = 0.0;
  for (Eigen::Index i = 0; i < n / 2; ++i) {
    const double tau = tau_of(i);
    const bool between_p_s = tau > 0.62 && tau < 0.95;
    const bool after_r = tau > 1.2 && tau < 4.0;
    const bool before_p = tau < 0.5;
    if (!(between_p_s || after_r || before_p)) continue;
    const double e = std::abs(resp.step(i, 0) - pekeris.StepResponse(r, resp.time[i])) / u_static;
    worst = std::max(worst, e);
  }
  INFO("worst step-response error / u_static = " << worst);
  CHECK(worst < kAmplitudeTol);

  // S arrival: the kink at tau = 1, W(1) = -0.0915 (the sign change of the slope of the
  // Rayleigh ramp begins there); compare around it with the same tolerance.
  for (double tau : {0.97, 1.0, 1.03}) {
    const auto i = static_cast<Eigen::Index>(std::lround(tau / dtau));
    CHECK(std::abs(resp.step(i, 0) - pekeris.StepResponse(r, resp.time[i])) <
          2.0 * kAmplitudeTol * u_static);
  }
  // Long-time limit: Boussinesq.
  CHECK_THAT(resp.step(n / 2, 0), Catch::Matchers::WithinRel(u_static, kAmplitudeTol));
}

TEST_CASE("Time response input checks", "[soil][time]") {
  CMat spectra = CMat::Zero(3, 1);
  const double r[] = {1.0};
  TimeResponseSettings o;
  o.taper_fraction = 1.5;
  REQUIRE_THROWS_WITH(TimeResponseFromSpectra(r, spectra, 1.0, o), Catch::Matchers::Contains("taper_fraction = 1.5"));
  REQUIRE_THROWS_AS(TimeResponseFromSpectra(r, spectra, 0.0), ConfigError);
}
