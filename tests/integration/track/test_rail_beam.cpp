// Rail beam elements and the assembled FE track against exact static solutions.
#include <catch2/catch.hpp>

#include <cmath>

#include "oracles/winkler_beam.hpp"
#include "railvib/screening/track_receptance.hpp"
#include "railvib/track/rail_beam_element.hpp"
#include "railvib/track/track_model.hpp"
#include "unit/track/track_test_util.hpp"

using namespace railvib;

namespace {
// Cubic Hermite elements are exact for a beam under nodal point loads (the exact
// deflection between loads is cubic), so only round-off remains (dimensionless).
constexpr double kExactTolerance = 1e-9;

using track::test::MevergniesTrack;
}  // namespace

TEST_CASE("Hermite beam: simply supported beam under a central load matches PL^3/(48EI)", "[track][analytic]") {
  // Assemble a free beam of n elements, pin both ends (w = 0), load the middle node.
  const double ei = 6.4e6, length = 6.0, load = 1e4;
  const int n = 8;
  const double l = length / n;
  const track::Matrix4 ke = track::BeamElementStiffness(ei, l);
  Mat k = Mat::Zero(2 * (n + 1), 2 * (n + 1));
  for (int e = 0; e < n; ++e) k.block<4, 4>(2 * e, 2 * e) += ke;
  Vec f = Vec::Zero(2 * (n + 1));
  f(2 * (n / 2)) = load;
  // Pin the ends: remove w_0 and w_n.
  std::vector<int> keep;
  for (int i = 0; i < 2 * (n + 1); ++i)
    if (i != 0 && i != 2 * n) keep.push_back(i);
  Mat kr(keep.size(), keep.size());
  Vec fr(keep.size());
  for (std::size_t a = 0; a < keep.size(); ++a) {
    fr(a) = f(keep[a]);
    for (std::size_t b = 0; b < keep.size(); ++b) kr(a, b) = k(keep[a], keep[b]);
  }
  const Vec u = kr.ldlt().solve(fr);
  const double w_mid = u(2 * (n / 2) - 1);  // w of the middle node (index shifted by 1)
  const double exact = load * std::pow(length, 3) / (48.0 * ei);
  CHECK_THAT(w_mid, Catch::Matchers::WithinRel(exact, kExactTolerance));
  // End slope: P L^2 / (16 EI) (clockwise at the left end, dw/dx > 0 for w downward).
  CHECK_THAT(u(0), Catch::Matchers::WithinRel(load * length * length / (16.0 * ei), kExactTolerance));
}

TEST_CASE("Hermite beam: mass matrix integrates the rigid-body motion exactly", "[track][analytic]") {
  // Translation (1, 0, 1, 0) must carry the element's total mass m l.
  const double m = 60.0, l = 0.15;
  const track::Matrix4 me = track::BeamElementMass(m, l);
  const track::Vector4 t(1, 0, 1, 0);
  CHECK_THAT(t.dot(me * t), Catch::Matchers::WithinRel(m * l, kExactTolerance));
  // Rigid rotation about the left node: w = x, theta = 1 carries no strain energy.
  const track::Vector4 r(0, 1, l, 1);
  const track::Matrix4 ke = track::BeamElementStiffness(6.4e6, l);
  CHECK(std::abs(r.dot(ke * r)) < 1e-6);
  // Shape functions interpolate the nodal values.
  CHECK_THAT(track::HermiteShape(0.0, l)(0), Catch::Matchers::WithinAbs(1.0, 1e-15));
  CHECK_THAT(track::HermiteShape(1.0, l)(2), Catch::Matchers::WithinAbs(1.0, 1e-15));
}

TEST_CASE("Discretely supported rail tends to the Winkler beam (Zimmermann) as supports get dense",
          "[track][analytic]") {
  // Make the ballast and foundation rigid (k_b, k_f >> k_p, k_c = 0) so each
  // sleeper is a spring k_p; the equivalent Winkler modulus is k = k_p / L.
  // The error of the discrete model is of order (beta L)^2 / 24 (a smeared-support
  // argument); with L = 0.15 m, beta L ~ 0.2 and the error is below 0.5 %.
  constexpr double kWinklerTolerance = 5e-3;  // relative, from (beta L)^2/24 ~ 2e-3 plus margin
  track::TrackParams p = MevergniesTrack();
  p.support.sleeper_spacing = 0.15;
  p.support.railpad_stiffness = 30e6;  // k = 2e8 N/m^2
  p.support.ballast_stiffness = 1e13;
  p.foundation.stiffness = 1e13;
  p.foundation.coupling_stiffness = 0.0;
  p.foundation.coupling_damping = 0.0;
  p.elements_per_bay = 2;
  const screening::TrackReceptance track(p, 401);
  const double load = 7e4;
  const double x0 = track.centre() + 0.5 * p.support.sleeper_spacing;
  const Vec u = track.StaticResponse(x0, load);
  const oracles::WinklerBeamStatic winkler(track::RailBendingStiffness(p.rail),
                                           p.support.railpad_stiffness / p.support.sleeper_spacing);
  for (double dx : {0.0, 0.6, 1.2, 2.4}) {
    const track::RailPoint pt = track.model().Locate(x0 + dx);
    double w = 0.0;
    for (int k = 0; k < 4; ++k) w += pt.weights[k] * u(pt.dofs[k]);
    INFO("distance from load " << dx << " m");
    CHECK_THAT(w, Catch::Matchers::WithinAbs(winkler.Deflection(dx, load),
                                             kWinklerTolerance * winkler.Deflection(0.0, load)));
  }
}

TEST_CASE("Assembled track matrices are symmetric and the mass is the physical mass", "[track][invariant]") {
  const track::TrackParams p = MevergniesTrack();
  const track::TrackModel m(p, 11);
  const SpMat kt = m.stiffness_matrix().transpose();
  CHECK((Mat(m.stiffness_matrix()) - Mat(kt)).norm() < 1e-9 * Mat(m.stiffness_matrix()).norm());
  CHECK((Mat(m.damping_matrix()) - Mat(SpMat(m.damping_matrix().transpose()))).norm() < 1e-9);
  // Rigid vertical translation of everything: total mass = rail + sleepers + foundation masses.
  Vec t = Vec::Zero(m.num_dofs());
  for (int n = 0; n < m.num_rail_nodes(); ++n) t(m.rail_w_dof(n)) = 1.0;
  for (int j = 0; j < m.num_sleepers(); ++j) t(m.sleeper_dof(j)) = t(m.foundation_dof(j)) = 1.0;
  const double total = t.dot(m.mass_matrix() * t);
  const double expected = track::RailMassPerLength(p.rail) * m.length() +
                          m.num_sleepers() * (p.support.sleeper_mass + p.foundation.mass);
  CHECK_THAT(total, Catch::Matchers::WithinRel(expected, 1e-12));
  // That translation stretches only the springs to the ground: t' K t = n k_f.
  CHECK_THAT(t.dot(m.stiffness_matrix() * t),
             Catch::Matchers::WithinRel(m.num_sleepers() * p.foundation.stiffness, 1e-9));
}

TEST_CASE("Track validation rejects a coupling damping that makes the foundation non-physical", "[track][input]") {
  track::TrackParams p = MevergniesTrack();
  REQUIRE_NOTHROW(track::Validate(p));  // the paper's d_f + 4 d_c = 60 kN s/m > 0
  p.foundation.coupling_damping = -200e3;  // d_f + 4 d_c = -120 kN s/m
  REQUIRE_THROWS_WITH(track::Validate(p), Catch::Contains("track.foundation.coupling_damping_N_s_per_m") &&
                                              Catch::Contains("d_f + 4 d_c"));
}
