// Tests of the closed-form soil oracles themselves (STYLE.md section 6: each oracle is tested).
#include <catch2/catch.hpp>

#include <cmath>

#include "oracles/boussinesq.hpp"
#include "oracles/lamb_pekeris.hpp"

using railvib::oracles::Boussinesq;
using railvib::oracles::LambPekeris;

namespace {
// Closed-form expressions evaluated in double precision: a few ulps of cancellation.
constexpr double kExactTol = 1e-12;  // [-]
}  // namespace

TEST_CASE("Boussinesq: w = (1 - nu)/(2 pi mu r)", "[soil][oracle][analytic]") {
  const Boussinesq b(129e6, 0.3);
  // mu = 129e6 / 2.6 = 49.615 MPa (REFERENCE-DATA.md section 0).
  CHECK_THAT(b.shear_modulus(), Catch::Matchers::WithinRel(49.615384615e6, 1e-10));
  const double w1 = b.SurfaceFlexibility(1.0);
  CHECK_THAT(w1, Catch::Matchers::WithinRel(0.7 / (2.0 * M_PI * 49.615384615384615e6), kExactTol));
  // 1/r decay.
  CHECK_THAT(b.SurfaceFlexibility(4.0), Catch::Matchers::WithinRel(w1 / 4.0, kExactTol));
}

TEST_CASE("Pekeris: arrivals, continuity and static limit", "[soil][oracle][analytic]") {
  // gamma^2 = (3 + sqrt3)/4 is a root of the Rayleigh cubic for nu = 1/4.
  CHECK_THAT(LambPekeris::TauR(), Catch::Matchers::WithinRel(1.0876638, 1e-7));
  // c_R / c_S = 1 / gamma = 0.919402 (classical value for nu = 1/4).
  CHECK_THAT(1.0 / LambPekeris::TauR(), Catch::Matchers::WithinRel(0.9194017, 1e-6));
  // Zero before and at the P arrival; continuous there (W -> 0 from above).
  CHECK(LambPekeris::W(0.5) == 0.0);
  CHECK_THAT(LambPekeris::W(LambPekeris::TauP() + 1e-9), Catch::Matchers::WithinAbs(0.0, 1e-3));
  // Continuous at the S arrival: both branches give -0.0915 at tau = 1.
  constexpr double kContinuityTol = 1e-6;  // [-] one-sided limits at tau = 1 +- 1e-9
  CHECK_THAT(LambPekeris::W(1.0 - 1e-9),
             Catch::Matchers::WithinAbs(LambPekeris::W(1.0 + 1e-9), kContinuityTol));
  CHECK_THAT(LambPekeris::W(1.0 + 1e-15), Catch::Matchers::WithinRel(
      (6.0 - std::sqrt((3.0 * std::sqrt(3.0) + 5.0) / (LambPekeris::TauR() * LambPekeris::TauR() - 1.0))) / 16.0,
      kExactTol));
  // Rayleigh singularity: large negative just before tau_R.
  CHECK(LambPekeris::W(LambPekeris::TauR() - 1e-6) < -10.0);
  // After the Rayleigh wave: the static value (1 - nu)/2 = 3/8, i.e. Boussinesq.
  const LambPekeris p(1e6, 100.0);
  const Boussinesq b(2.5e6, 0.25);  // E = 2 mu (1 + nu)
  CHECK_THAT(p.StepResponse(3.0, 1.0), Catch::Matchers::WithinRel(b.SurfaceFlexibility(3.0), kExactTol));
}
