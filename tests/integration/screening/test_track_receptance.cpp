// Track receptance: reciprocity, passivity, static limit and truncation convergence.
#include <catch2/catch.hpp>

#include <cmath>

#include "railvib/core/units.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/screening/coupled_bogie.hpp"
#include "railvib/screening/receptance_curves.hpp"
#include "railvib/screening/track_characteristics.hpp"
#include "railvib/screening/track_receptance.hpp"

using namespace railvib;
using Catch::Matchers::WithinRel;

namespace {
const io::SiteParams& Site() {
  static const io::SiteParams s = io::LoadSite("mevergnies");
  return s;
}
Complex S(double f_hz) { return {0.0, units::HzToRadPerS(f_hz)}; }
}  // namespace

TEST_CASE("Track receptance is reciprocal (H_ij = H_ji)", "[screening][track][invariant]") {
  const screening::TrackReceptance t(Site().track);
  const double x0 = t.centre();
  for (double f : {0.0, 5.0, 40.0, 100.0}) {
    const CMat h = t.Evaluate(S(f), {x0 + 0.3, x0 + 3.3, x0 - 1.1});
    constexpr double kReciprocity = 1e-10;  // relative: LU round-off on a symmetric system
    CHECK(std::abs(h(0, 1) - h(1, 0)) < kReciprocity * std::abs(h(0, 0)));
    CHECK(std::abs(h(0, 2) - h(2, 0)) < kReciprocity * std::abs(h(0, 0)));
    CHECK(std::abs(h(1, 2) - h(2, 1)) < kReciprocity * std::abs(h(0, 0)));
  }
}

TEST_CASE("Track point receptance is passive: Im H < 0 for exp(+i omega t)", "[screening][track][invariant]") {
  const screening::TrackReceptance t(Site().track);
  for (double f = 1.0; f <= 200.0; f += 7.0) {
    const CMat h = t.Evaluate(S(f), {t.centre(), t.centre() + 0.3});
    CHECK(h(0, 0).imag() < 0.0);
    CHECK(h(1, 1).imag() < 0.0);
  }
}

TEST_CASE("Low-frequency receptance tends to the static compliance", "[screening][track][limit]") {
  const screening::TrackReceptance t(Site().track);
  const double x = t.centre() + 0.3;
  const Vec u = t.StaticResponse(x, 1.0);
  const track::RailPoint p = t.model().Locate(x);
  double w = 0.0;
  for (int k = 0; k < 4; ++k) w += p.weights[k] * u(p.dofs[k]);
  // At 0.01 Hz the inertia and damping terms are ~ (omega/omega_track)^1 ~ 1e-4 of K.
  constexpr double kQuasiStatic = 1e-3;
  CHECK_THAT(std::abs(t.Evaluate(S(0.01), {x})(0, 0)), WithinRel(w, kQuasiStatic));
  // Static deflection under a Thalys wheel (70 kN) is in DESIGN.md's 0.7-1.0 mm window.
  CHECK(w * 70e3 > 0.7e-3);
  CHECK(w * 70e3 < 1.0e-3);
}

TEST_CASE("Track receptance converges with the truncated length", "[screening][track][convergence]") {
  const screening::TrackReceptance t61(Site().track, 61), t121(Site().track, 121), t241(Site().track, 241);
  // Relative change from 121 to 241 sleepers at the centre, 1-100 Hz; the
  // absorbing end layers keep it small (see track_receptance.hpp).
  constexpr double kTruncationTolerance = 1e-3;
  for (double f : {0.5, 2.0, 10.0, 40.0, 70.0, 100.0}) {
    const Complex h121 = t121.Evaluate(S(f), {t121.centre() + 0.3})(0, 0);
    const Complex h241 = t241.Evaluate(S(f), {t241.centre() + 0.3})(0, 0);
    const Complex h61 = t61.Evaluate(S(f), {t61.centre() + 0.3})(0, 0);
    INFO("f = " << f << " Hz");
    CHECK(std::abs(h121 - h241) < kTruncationTolerance * std::abs(h241));
    // and the error shrinks with length
    CHECK(std::abs(h121 - h241) <= std::abs(h61 - h241) + 1e-18);
  }
}

TEST_CASE("Pinned-pinned resonance of the FE rail is near the Euler-Bernoulli formula", "[screening][track]") {
  const screening::TrackReceptance t(Site().track);
  std::vector<double> f;
  for (double x = 1200; x <= 1600; x += 1.0) f.push_back(x);
  const auto features = screening::FindReceptanceFeatures(t, f);
  const double f_pp = screening::PinnedPinnedFrequency(Site().track);
  double best = 1e9;
  for (const auto& ft : features)
    if (ft.where == "midspan" && ft.kind == "peak") best = std::min(best, std::abs(ft.freq - f_pp));
  // N_n = 4 elements per bay and the pads' support shift the peak by a few per cent.
  constexpr double kPinnedPinnedTolerance = 0.03;  // relative
  CHECK(best < kPinnedPinnedTolerance * f_pp);
}

TEST_CASE("Coupled wheel receptance: static limit is contact plus track compliance", "[screening][vehicle][limit]") {
  const auto v = io::LoadVehicle("thalys");
  const screening::TrackReceptance t(Site().track);
  const vehicle::BogieModel bogie(v.bogie_types.front(), 3.0);
  const screening::CoupledBogie c(bogie, vehicle::HertzCoefficient(v.contact, bogie.params()), &t,
                                  t.centre() + 0.3);
  const auto curves = screening::ComputeReceptanceCurves(c, t, t.centre(), {0.0, 1.0, 40.0});
  // At 0 Hz a force on wheel 1 compresses its contact spring and deflects the
  // track; the suspension transmits nothing at equilibrium except the small
  // redistribution through the rear wheel: z_w1 = 1/k_H + H_11 - H_12 * (F_2/F_1)
  // with F_2 = 0 because the vehicle's springs carry no net static force from F_1
  // only if the wheels were independent. Check the bound: 1/k_H + H11 >= z_w1 >= 1/k_H + H11 - |H12|.
  const CMat h = t.Evaluate(0.0, {t.centre() + 0.3, t.centre() + 3.3});
  const double upper = 1.0 / c.contact_stiffness() + h(0, 0).real();
  const double lower = upper - std::abs(h(0, 1));
  CHECK(curves.wheel(0).real() <= upper * (1 + 1e-12));
  CHECK(curves.wheel(0).real() >= lower);
  // Reciprocity within the vehicle: response of wheel 2 to a force on wheel 1
  // equals that of wheel 1 to a force on wheel 2.
  for (double f : {3.0, 40.0}) {
    const auto q1 = c.ResponseToWheelForce(S(f), 0);
    const auto q2 = c.ResponseToWheelForce(S(f), 1);
    CHECK(std::abs(q1(4) - q2(3)) < 1e-9 * std::abs(q1(3)));
  }
}
