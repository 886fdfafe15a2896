// Moving loads on the periodic track (Floquet bay) against closed forms.
#include <catch2/catch.hpp>

#include <cmath>

#include "oracles/moving_load_winkler.hpp"
#include "railvib/core/units.hpp"
#include "railvib/track/floquet_bay.hpp"

using namespace railvib;

namespace {
track::TrackParams PadOnlyTrack(double spacing) {
  // Rigid ballast and foundation: each sleeper is a railpad spring on the ground.
  track::TrackParams p;
  p.rail = {210e9, 3055e-8, 7850.0, 76.9e-4};
  p.support = {spacing, 120e6 * spacing / 0.6, 4e3 * spacing / 0.6, 150.0, 1e13, 0.0};
  p.foundation = {380.0, 1e13, 0.0, 0.0, 0.0};
  p.elements_per_bay = 2;
  return p;
}
}  // namespace

TEST_CASE("Moving constant and harmonic loads: dense supports tend to Fryba's Winkler beam",
          "[screening][track][analytic]") {
  // Supports every 0.1 m smeared into k = k_p/L, c = d_p/L. Above a support the
  // discrete model agrees to a few 1e-6 (measured); at midspan the rail sags
  // between supports by about (beta L)^4 / 384 relative plus the phase shift
  // e^{-i kappa L/2} of the moving field. Tolerances are dimensionless.
  constexpr double kAboveSupportTolerance = 1e-4;
  constexpr double kMidspanTolerance = 1e-3;
  const double spacing = 0.1, v = 40.0;
  const track::TrackParams p = PadOnlyTrack(spacing);
  const track::FloquetBay bay(p);
  const oracles::MovingLoadWinklerBeam beam(track::RailBendingStiffness(p.rail), p.support.railpad_stiffness / spacing,
                                            p.support.railpad_damping / spacing, track::RailMassPerLength(p.rail));
  for (double load_hz : {0.0, 30.0}) {
    for (double f : {0.5, 2.0, 8.0, 20.0, 35.0}) {
      const double omega = units::HzToRadPerS(f), load_omega = units::HzToRadPerS(load_hz);
      const double kappa = (omega - load_omega) / v;
      const auto r = bay.Solve(kappa, omega, v);
      const Complex expected = beam.Deflection(omega, load_omega, v);
      INFO("f = " << f << " Hz, load at " << load_hz << " Hz");
      CHECK(std::abs(r.rail_at_sleeper - expected) < kAboveSupportTolerance * std::abs(expected));
      const Complex expected_mid = expected * std::exp(Complex(0.0, -kappa * 0.5 * spacing));
      CHECK(std::abs(r.rail_at_midspan - expected_mid) < kMidspanTolerance * std::abs(expected));
    }
  }
}

TEST_CASE("Floquet bay: a uniform static load goes entirely through the ballast", "[screening][track][limit]") {
  // kappa = 0, omega = 0: the load (1/v) per unit length on every bay gives each
  // sleeper the force L / v (equilibrium), whatever the track.
  track::TrackParams p = PadOnlyTrack(0.6);
  p.support.ballast_stiffness = 47e6;
  p.foundation = {380.0, 72e6, 680e3, 160e6, -155e3};
  p.elements_per_bay = 4;
  const track::FloquetBay bay(p);
  const double v = 41.7;
  const auto r = bay.Solve(0.0, 0.0, v);
  CHECK_THAT(r.ballast_force.real(), Catch::Matchers::WithinRel(0.6 / v, 1e-12));
  CHECK(std::abs(r.ballast_force.imag()) < 1e-15);
  // The uniform deflection is the series stiffness per bay: pad, ballast, k_f (k_c inactive).
  const double k_series = 1.0 / (1.0 / p.support.railpad_stiffness + 1.0 / p.support.ballast_stiffness +
                                 1.0 / p.foundation.stiffness);
  CHECK_THAT(r.rail_at_sleeper.real(), Catch::Matchers::WithinRel(0.6 / v / k_series, 1e-9));
}

TEST_CASE("Aliased Floquet harmonics are negligible where the ground transfer matters",
          "[screening][track][approximation]") {
  // The screening keeps only |kappa| <= pi/L (moving_load_transfer.hpp). The
  // harmonics kappa +- 2 pi/L of the same load carry, at |kappa| <= 1 rad/m, at
  // most this fraction of the principal response (dimensionless).
  constexpr double kAliasBound = 1e-3;
  track::TrackParams p = PadOnlyTrack(0.6);
  p.support.ballast_stiffness = 47e6;
  p.support.ballast_damping = 72e3;
  p.foundation = {380.0, 72e6, 680e3, 160e6, -155e3};
  p.elements_per_bay = 4;
  const track::FloquetBay bay(p);
  const double v = 41.7, g = units::kTwoPi / 0.6;
  for (double f : {2.0, 20.0, 60.0, 100.0})
    for (double kappa : {0.0, 0.5, 1.0}) {
      const double omega = units::HzToRadPerS(f);
      const Complex a = bay.Solve(kappa, omega, v).ballast_force;
      INFO("f = " << f << " Hz, kappa = " << kappa);
      CHECK(std::abs(bay.Solve(kappa - g, omega, v).ballast_force) < kAliasBound * std::abs(a));
      CHECK(std::abs(bay.Solve(kappa + g, omega, v).ballast_force) < kAliasBound * std::abs(a));
    }
}
