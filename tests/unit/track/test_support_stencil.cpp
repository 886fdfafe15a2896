// The rail seat's support stencil (track/support_stencil.hpp) against matrices assembled
// by hand from [Kouroussis2015] Fig. 2, in the finite track model and in the Floquet bay.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>

#include "railvib/track/floquet_bay.hpp"
#include "railvib/track/rail_beam_element.hpp"
#include "railvib/track/support_stencil.hpp"
#include "railvib/track/track_model.hpp"
#include "track_test_util.hpp"

using namespace railvib;

namespace {
// The assembly adds the same few terms in both forms: only round-off may differ
// (relative to the largest entry, dimensionless).
constexpr double kAssemblyTolerance = 1e-14;

// One element per bay: the smallest mesh, small enough to assemble by hand.
track::TrackParams Track() { return track::test::MevergniesTrack(1); }

double RelativeDifference(const Mat& a, const Mat& b) { return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff(); }
}  // namespace

TEST_CASE("support stencil: the links, masses and scale of one rail seat", "[track][stencil]") {
  const track::TrackParams p = Track();
  const track::SupportStencil st = track::RailSeatSupport(p, 2.0);
  Eigen::Matrix3d k = Eigen::Matrix3d::Zero(), c = Eigen::Matrix3d::Zero();
  for (const auto& l : st.links) {
    track::StampLink([&](int i, int j, double v) { k(i, j) += v; }, l.a, l.b, l.stiffness);
    track::StampLink([&](int i, int j, double v) { c(i, j) += v; }, l.a, l.b, l.damping);
  }
  const double kp = 2.0 * 120e6, kb = 2.0 * 47e6, kf = 72e6;
  Eigen::Matrix3d k_hand;
  k_hand << kp, -kp, 0.0,  //
      -kp, kp + kb, -kb,   //
      0.0, -kb, kb + kf;
  const double dp = 2.0 * 4e3, db = 2.0 * 72e3, df = 680e3;
  Eigen::Matrix3d c_hand;
  c_hand << dp, -dp, 0.0,  //
      -dp, dp + db, -db,   //
      0.0, -db, db + df;
  CHECK(RelativeDifference(k, k_hand) <= kAssemblyTolerance);
  CHECK(RelativeDifference(c, c_hand) <= kAssemblyTolerance);
  CHECK(st.masses[0].dof == track::kSupportSleeper);
  CHECK(st.masses[0].mass == 150.0);
  CHECK(st.masses[1].dof == track::kSupportFoundation);
  CHECK(st.masses[1].mass == 380.0);
  CHECK(st.coupling.stiffness == 160e6);
  CHECK(st.coupling.damping == -155e3);
}

TEST_CASE("track model: two sleepers, one element, against the hand-assembled matrices", "[track][stencil]") {
  const track::TrackParams p = Track();
  const double s0 = 1.0, s1 = 0.5;  // support factors of the two sleepers
  const track::TrackModel m(p, 2, {s0, s1});
  REQUIRE(m.num_dofs() == 8);
  // DOFs node by node: w0 th0 zs0 zf0 | w1 th1 zs1 zf1.
  const int w[2] = {0, 4}, zs[2] = {2, 6}, zf[2] = {3, 7}, th[2] = {1, 5};
  const double l = p.support.sleeper_spacing;
  const track::Matrix4 ke = track::BeamElementStiffness(track::RailBendingStiffness(p.rail), l);
  const track::Matrix4 me = track::BeamElementMass(track::RailMassPerLength(p.rail), l);
  const int beam[4] = {w[0], th[0], w[1], th[1]};
  Mat k = Mat::Zero(8, 8), c = Mat::Zero(8, 8), mm = Mat::Zero(8, 8);
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) {
      k(beam[a], beam[b]) += ke(a, b);
      mm(beam[a], beam[b]) += me(a, b);
    }
  const auto& s = p.support;
  const auto& f = p.foundation;
  const double scale[2] = {s0, s1};
  for (int j = 0; j < 2; ++j) {
    const double kp = scale[j] * s.railpad_stiffness, kb = scale[j] * s.ballast_stiffness;
    const double dp = scale[j] * s.railpad_damping, db = scale[j] * s.ballast_damping;
    k(w[j], w[j]) += kp;
    k(w[j], zs[j]) -= kp;
    k(zs[j], w[j]) -= kp;
    k(zs[j], zs[j]) += kp + kb;
    k(zs[j], zf[j]) -= kb;
    k(zf[j], zs[j]) -= kb;
    k(zf[j], zf[j]) += kb + f.stiffness + f.coupling_stiffness;  // one neighbour each
    c(w[j], w[j]) += dp;
    c(w[j], zs[j]) -= dp;
    c(zs[j], w[j]) -= dp;
    c(zs[j], zs[j]) += dp + db;
    c(zs[j], zf[j]) -= db;
    c(zf[j], zs[j]) -= db;
    c(zf[j], zf[j]) += db + f.damping + f.coupling_damping;
    mm(zs[j], zs[j]) += s.sleeper_mass;
    mm(zf[j], zf[j]) += f.mass;
  }
  k(zf[0], zf[1]) -= f.coupling_stiffness;
  k(zf[1], zf[0]) -= f.coupling_stiffness;
  c(zf[0], zf[1]) -= f.coupling_damping;
  c(zf[1], zf[0]) -= f.coupling_damping;
  CHECK(RelativeDifference(Mat(m.stiffness_matrix()), k) <= kAssemblyTolerance);
  CHECK(RelativeDifference(Mat(m.damping_matrix()), c) <= kAssemblyTolerance);
  CHECK(RelativeDifference(Mat(m.mass_matrix()), mm) <= kAssemblyTolerance);
  CHECK(m.BallastStiffness(1) == s1 * s.ballast_stiffness);
  CHECK(m.BallastDamping(1) == s1 * s.ballast_damping);
}

TEST_CASE("Floquet bay: at kappa = 0 and omega = 0 the rail sits on the stencil's static springs", "[track][stencil]") {
  // kappa = 0: every bay moves alike, the foundation coupling does not act; omega = 0: a
  // static load of (1/v) per metre, i.e. L/v per bay, carried by railpad, ballast and
  // foundation in series: z_s - z_f = (L/v)/k_b, w_0 = (L/v)(1/k_p + 1/k_b + 1/k_f).
  const track::TrackParams p = Track();
  const double v = 50.0, L = p.support.sleeper_spacing;
  const track::FloquetResponse r = track::FloquetBay(p).Solve(0.0, 0.0, v);
  const double load = L / v;
  const double series = 1.0 / p.support.railpad_stiffness + 1.0 / p.support.ballast_stiffness + 1.0 / p.foundation.stiffness;
  // Each bay's load L/v goes through its railpad, ballast and foundation (the rail bends
  // between the sleepers, not at them): what remains is the solve's round-off.
  constexpr double kSolveTolerance = 1e-9;
  CHECK(std::abs(r.ballast_force - std::complex<double>(load, 0.0)) <= kSolveTolerance * load);
  CHECK(std::abs(r.rail_at_sleeper - std::complex<double>(load * series, 0.0)) <= kSolveTolerance * load * series);
}
