#include "railvib/track/floquet_bay.hpp"

#include <cmath>
#include <span>
#include <utility>

#include "railvib/core/error.hpp"
#include "railvib/track/rail_beam_element.hpp"
#include "railvib/track/support_stencil.hpp"

namespace railvib::track {
namespace {

// Solves d q = f (d n x n, n = 2 N_n + 2; d and f are overwritten) by Gaussian elimination with partial pivoting,
// the pivots chosen by |.|^2 and divided by as conj(p) / |p|^2. Eigen's PartialPivLU spent
// most of a bay's solve in hypot (its pivot scores, and the 1-norm it keeps for rcond) and
// in the library's complex division; rows whose multiplier is 0 (most of them: the bay's
// matrix is banded but for the Floquet corner terms) are skipped. A zero pivot gives a
// non-finite q, which Solve reports.
void SolveBay(CMat& d, CVec& f, CVec& q) {
  const Eigen::Index n = d.rows();
  for (Eigen::Index c = 0; c < n; ++c) {
    Eigen::Index p = c;
    double best = std::norm(d(c, c));
    for (Eigen::Index r = c + 1; r < n; ++r)
      if (const double v = std::norm(d(r, c)); v > best) {
        best = v;
        p = r;
      }
    if (p != c) {
      d.row(p).swap(d.row(c));
      std::swap(f(p), f(c));
    }
    const Complex inv = std::conj(d(c, c)) / best;
    for (Eigen::Index r = c + 1; r < n; ++r) {
      if (d(r, c) == Complex(0.0, 0.0)) continue;
      const Complex m = d(r, c) * inv;
      for (Eigen::Index j = c + 1; j < n; ++j) d(r, j) -= m * d(c, j);
      f(r) -= m * f(c);
    }
  }
  for (Eigen::Index c = n - 1; c >= 0; --c) {
    Complex v = f(c);
    for (Eigen::Index j = c + 1; j < n; ++j) v -= d(c, j) * q(j);
    q(c) = v * std::conj(d(c, c)) / std::norm(d(c, c));
  }
}

}  // namespace

FloquetBay::FloquetBay(const TrackParams& params) : params_(params) {
  const int nn = params.elements_per_bay;
  const double l = params.support.sleeper_spacing / nn;
  ke_ = BeamElementStiffness(RailBendingStiffness(params.rail), l);
  me_ = BeamElementMass(RailMassPerLength(params.rail), l);
  // 4-point Gauss-Legendre on [0, 1].
  const double a = std::sqrt(3.0 / 7.0 - 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
  const double b = std::sqrt(3.0 / 7.0 + 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
  const double wa = (18.0 + std::sqrt(30.0)) / 36.0, wb = (18.0 - std::sqrt(30.0)) / 36.0;
  for (auto [x, w] : {std::pair{-b, wb}, {-a, wa}, {a, wa}, {b, wb}}) {
    gauss_x_.push_back(0.5 * (x + 1.0));
    gauss_w_.push_back(0.5 * w);
    gauss_n_.push_back(HermiteShape(0.5 * (x + 1.0), l));
  }
}

FloquetResponse FloquetBay::Solve(double kappa, double omega, double speed) const {
  FloquetResponse r;
  SolveMany(omega, speed, std::span<const double>(&kappa, 1), std::span<FloquetResponse>(&r, 1));
  return r;
}

void FloquetBay::SolveMany(double omega, double speed, std::span<const double> kappas,
                           std::span<FloquetResponse> out) const {
  RAILVIB_DEMAND(out.size() == kappas.size(), "FloquetBay::SolveMany: out.size() != kappas.size()");
  const int nn = params_.elements_per_bay;
  const double bay = params_.support.sleeper_spacing;
  const double l = bay / nn;
  const int n = 2 * nn + 2;   // rail nodes 0..nn-1 (w, theta), then z_s, z_f
  const int zs = 2 * nn, zf = 2 * nn + 1;
  const Complex iw(0.0, omega);
  // Local DOF a of element e -> reduced DOF (node nn is node 0 times mu).
  auto dof_of = [nn](int e, int a) { return 2 * ((e + a / 2) % nn) + a % 2; };
  auto element = [&](int a, int b) { return ke_(a, b) - omega * omega * me_(a, b); };
  // What does not depend on kappa, once: the elements before the bay's last, whose
  // Bloch factors are 1 (their terms conj(1) x 1 are x exactly), and the support stencil.
  CMat d0 = CMat::Zero(n, n);
  for (int e = 0; e + 1 < nn; ++e)
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) d0(dof_of(e, a), dof_of(e, b)) += Complex(element(a, b), 0.0);
  // The support stencil (support_stencil.hpp) at the sleeper, DOFs (w_0, z_s, z_f), as
  // impedances k + i omega d; the masses as -omega^2 m.
  const SupportStencil st = RailSeatSupport(params_);
  const int sdof[kNumSupportDofs] = {0, zs, zf};
  auto global = [&sdof](int local) { return local == kSupportGround ? -1 : sdof[local]; };
  auto impedance = [&iw](const SupportLink& k) -> Complex { return k.stiffness + iw * k.damping; };
  CMat d(n, n);
  CVec f(n), q(n);
  auto add = [&d](int i, int j, const Complex& v) { d(i, j) += v; };
  for (std::size_t m = 0; m < kappas.size(); ++m) {
    const double kappa = kappas[m];
    const Complex mu = std::exp(Complex(0.0, -kappa * bay));  // propagation constant
    d = d0;
    f.setZero();
    for (int e = 0; e < nn; ++e) {
      int dof[4];
      Complex t[4];
      for (int a = 0; a < 4; ++a) {
        dof[a] = dof_of(e, a);
        t[a] = e + a / 2 == nn ? mu : Complex(1.0, 0.0);
      }
      if (e + 1 == nn)
        for (int a = 0; a < 4; ++a)
          for (int b = 0; b < 4; ++b) d(dof[a], dof[b]) += std::conj(t[a]) * element(a, b) * t[b];
      // Consistent load of (1/v) e^{-i kappa x} over the element.
      for (std::size_t g = 0; g < gauss_x_.size(); ++g) {
        const double x = (e + gauss_x_[g]) * l;
        const Complex p = std::exp(Complex(0.0, -kappa * x)) * (gauss_w_[g] * l / speed);
        for (int a = 0; a < 4; ++a) f(dof[a]) += std::conj(t[a]) * gauss_n_[g](a) * p;
      }
    }
    for (const SupportLink& k : st.links) StampLink(add, global(k.a), global(k.b), impedance(k));
    for (const SupportMass& k : st.masses) d(sdof[k.dof], sdof[k.dof]) -= omega * omega * k.mass;
    // The foundation coupling with both neighbours, whose z_f are mu^{-1} z_f and mu z_f:
    // (k_c + i w d_c)(2 - mu - 1/mu).
    d(zf, zf) += impedance(st.coupling) * (2.0 - mu - 1.0 / mu);

    SolveBay(d, f, q);
    if (!q.allFinite()) throw NumericalError("Floquet bay solve produced a non-finite response");
    FloquetResponse& r = out[m];
    r.ballast_force = impedance(st.ballast()) * (q(zs) - q(zf));
    r.rail_at_sleeper = q(0);
    if (nn % 2 == 0) {
      r.rail_at_midspan = q(2 * (nn / 2));
    } else {  // Hermite interpolation inside the middle element
      const int e = nn / 2;
      const Eigen::Vector4d w = HermiteShape((0.5 * bay - e * l) / l, l);
      const Complex w2 = (e + 1 == nn) ? mu * q(0) : q(2 * (e + 1));
      const Complex t2 = (e + 1 == nn) ? mu * q(1) : q(2 * (e + 1) + 1);
      r.rail_at_midspan = w(0) * q(2 * e) + w(1) * q(2 * e + 1) + w(2) * w2 + w(3) * t2;
    }
  }
}

}  // namespace railvib::track
