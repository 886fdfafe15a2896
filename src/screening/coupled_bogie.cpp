#include "railvib/screening/coupled_bogie.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "railvib/contact/hertz.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"

namespace railvib::screening {
namespace {

using vehicle::BogieDof;
using vehicle::Index;
constexpr int kN = vehicle::kNumBogieDofs;
// Relative change of a root between secant steps that ends the iteration
// (dimensionless): far below the 3 significant digits reported.
constexpr double kModeTolerance = 1e-10;
constexpr int kMaxModeIterations = 60;
// Largest secant step relative to |s| (dimensionless).
constexpr double kMaxRelativeStep = 0.25;
// Imaginary part, relative to |lambda|, of the second start of a stalled real root.
constexpr double kOffAxisStart = 0.05;
// Real-axis search for a stalled overdamped pair: scan points, bisection steps
// (2^-60 of a scan interval: round-off), and the largest fixed-point residual
// |lambda_frozen(s) - s| / |s| that makes a sign change of det D(s) a root
// (dimensionless; poles of K_w(s) give residuals of order 1).
constexpr int kRealScanPoints = 48;
constexpr int kBisections = 60;
constexpr double kRealRootResidual = 1e-6;
// An eigenvalue whose imaginary part is below this fraction of its modulus is
// a real (overdamped) root (dimensionless).
constexpr double kRealRootTolerance = 1e-7;
// Two roots closer than this (relative to their modulus) are the same root
// (dimensionless): 1e3 x the iteration's tolerance, far below any physical
// splitting of two modes that the report could show (3 digits).
constexpr double kSameRootTolerance = 1e-7;
// ... and shapes whose modal assurance criterion exceeds this are the same shape.
constexpr double kSameShapeMac = 0.5;

}  // namespace

const char* ModeLabelName(ModeLabel l) {
  switch (l) {
    case ModeLabel::kCarBodyBounce: return "car body bounce";
    case ModeLabel::kBogieBounce: return "bogie bounce";
    case ModeLabel::kBogiePitch: return "bogie pitch";
    case ModeLabel::kAxleHopInPhase: return "axle hop in phase";
    case ModeLabel::kAxleHopAntiPhase: return "axle hop in anti-phase";
    default: return "?";
  }
}

const char* ModeKindName(ModeKind k) {
  switch (k) {
    case ModeKind::kOscillatory: return "oscillatory";
    case ModeKind::kOverdamped: return "overdamped";
    case ModeKind::kCriticallyDamped: return "critically damped";
  }
  return "?";
}

CoupledBogie::CoupledBogie(const vehicle::BogieModel& bogie, double hertz_coefficient,
                           const TrackReceptance* track, double front_wheel_x)
    : bogie_(bogie),
      k_h_(vehicle::ContactStiffness(bogie, hertz_coefficient)),
      track_(track),
      x_{front_wheel_x, front_wheel_x + bogie.axle_spacing()} {}

Eigen::Matrix2cd CoupledBogie::TrackAtWheels(Complex s) const {
  if (!track_) return Eigen::Matrix2cd::Zero();
  const CMat h = track_->Evaluate(s, {x_[0], x_[1]});
  return h.topLeftCorner<2, 2>();
}

Eigen::Matrix2cd CoupledBogie::WheelSupportStiffness(Complex s) const {
  return WheelSupportStiffness(TrackAtWheels(s));
}

Eigen::Matrix2cd CoupledBogie::WheelSupportStiffness(const Eigen::Matrix2cd& track_at_wheels) const {
  return contact::AddContactCompliance(track_at_wheels, k_h_).inverse();
}

BogieCMatrix CoupledBogie::DynamicStiffnessWith(Complex s, const Eigen::Matrix2cd& kw) const {
  BogieCMatrix d = bogie_.mass_matrix().cast<Complex>() * (s * s) +
                   bogie_.damping_matrix().cast<Complex>() * s +
                   bogie_.stiffness_matrix().cast<Complex>();
  const int w[2] = {Index(BogieDof::kWheel1), Index(BogieDof::kWheel2)};
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) d(w[a], w[b]) += kw(a, b);
  return d;
}

BogieCMatrix CoupledBogie::DynamicStiffness(Complex s) const {
  return DynamicStiffnessWith(s, WheelSupportStiffness(s));
}

BogieCVector CoupledBogie::ResponseToWheelForce(Complex s, int wheel) const {
  return ResponseToWheelForce(s, wheel, TrackAtWheels(s));
}

BogieCVector CoupledBogie::ResponseToWheelForce(Complex s, int wheel,
                                                const Eigen::Matrix2cd& track_at_wheels) const {
  BogieCVector f = BogieCVector::Zero();
  f(wheel == 0 ? Index(BogieDof::kWheel1) : Index(BogieDof::kWheel2)) = 1.0;
  return DynamicStiffnessWith(s, WheelSupportStiffness(track_at_wheels)).partialPivLu().solve(f);
}

namespace {

struct Root {
  Complex lambda;
  BogieCVector shape;
  bool converged = false;
};

// Eigenpairs of M s^2 + C s + K_eff = 0 (K_eff complex) via the companion form.
void FrozenEigen(const vehicle::BogieModel& b, const BogieCMatrix& k_eff, CVec& values, CMat& vectors) {
  const Mat minv = b.mass_matrix().inverse();
  CMat a = CMat::Zero(2 * kN, 2 * kN);
  a.topRightCorner(kN, kN).setIdentity();
  a.bottomLeftCorner(kN, kN) = -(minv.cast<Complex>() * k_eff);
  a.bottomRightCorner(kN, kN) = -(minv * b.damping_matrix()).cast<Complex>();
  Eigen::ComplexEigenSolver<CMat> es(a);
  if (es.info() != Eigen::Success) throw NumericalError("eigen-analysis of the coupled bogie failed");
  values = es.eigenvalues();
  vectors = es.eigenvectors().topRows(kN);
}

std::array<double, 5> EnergyShares(const vehicle::BogieModel& b, const BogieCVector& q) {
  const auto& m = b.mass_matrix();
  const int c = Index(BogieDof::kCarBody), bb = Index(BogieDof::kBogie),
            th = Index(BogieDof::kBogiePitch), w1 = Index(BogieDof::kWheel1),
            w2 = Index(BogieDof::kWheel2);
  std::array<double, 5> e = {m(c, c) * std::norm(q(c)), m(bb, bb) * std::norm(q(bb)),
                             m(th, th) * std::norm(q(th)),
                             m(w1, w1) * std::norm(q(w1) + q(w2)) / 2.0,
                             m(w1, w1) * std::norm(q(w1) - q(w2)) / 2.0};
  const double total = std::accumulate(e.begin(), e.end(), 0.0);
  if (!(total > 0.0)) return {0.2, 0.2, 0.2, 0.2, 0.2};  // a null shape carries no label preference
  for (double& x : e) x /= total;
  return e;
}

bool IsReal(Complex l) { return std::abs(l.imag()) <= kRealRootTolerance * std::abs(l); }

// The root in the upper half-plane: the problem is real (K_w(conj s) = conj K_w(s)),
// so conj(lambda) with the conjugate shape is a root whenever lambda is.
Root Canonical(Root r) {
  if (r.lambda.imag() < 0.0) {
    r.lambda = std::conj(r.lambda);
    r.shape = r.shape.conjugate();
  }
  if (IsReal(r.lambda)) r.lambda.imag(0.0);
  return r;
}

bool SameRoot(Complex a, Complex b) { return std::abs(a - b) <= kSameRootTolerance * std::max(std::abs(a), std::abs(b)); }

// One mode slot: an oscillatory pair (one root with Im > 0 stands for it) or two
// real roots (an overdamped mode). Every slot gives exactly one mode.
struct Slot {
  Root a, b;          // b is used when `real_pair`
  bool real_pair = false;
  Root start_a, start_b;  // the frozen estimates, kept for the fall-back
};

}  // namespace

namespace {

// The modal assurance criterion of two shapes, |a^H b|^2 / (|a|^2 |b|^2) [-].
double Mac(const BogieCVector& a, const BogieCVector& b) {
  const double den = a.squaredNorm() * b.squaredNorm();
  return den > 0.0 ? std::norm(a.dot(b)) / den : 0.0;
}

// Step 1's real roots paired into slots by the similarity of their energy shares (greedy).
void PairRealRoots(const vehicle::BogieModel& bogie, const std::vector<Root>& reals, std::vector<Slot>& slots) {
  std::vector<bool> used(reals.size(), false);
  for (std::size_t i = 0; i < reals.size(); ++i) {
    if (used[i]) continue;
    used[i] = true;
    const auto ei = EnergyShares(bogie, reals[i].shape);
    std::size_t best = i;
    double best_d = 1e300;
    for (std::size_t j = i + 1; j < reals.size(); ++j) {
      if (used[j]) continue;
      const auto ej = EnergyShares(bogie, reals[j].shape);
      double d = 0.0;
      for (int k = 0; k < 5; ++k) d += std::abs(ei[k] - ej[k]);
      if (d < best_d) {
        best_d = d;
        best = j;
      }
    }
    Slot s;
    s.a = s.start_a = reals[i];
    s.real_pair = true;
    if (best != i) {
      used[best] = true;
      s.b = s.start_b = reals[best];
    } else {
      s.b = s.start_b = reals[i];  // cannot happen for a real 10x10 problem (reals come in even numbers)
    }
    slots.push_back(s);
  }
}

// 1. Start from the roots with the track frozen at its static stiffness, k_static = K +
//    P^T K_w(0) P (a real problem: conjugate pairs and real roots, up to round-off in
//    the imaginary parts, within kRealRootTolerance), and make five slots: one per
//    conjugate pair, and the real roots paired by the similarity of their energy
//    shares (greedy), so that coalescing and overdamped modes keep a slot.
std::vector<Slot> StartSlots(const vehicle::BogieModel& bogie, const BogieCMatrix& k_static) {
  CVec values;
  CMat vectors;
  // (The same complex solver as the refinement's, so that the shapes of nearly
  // repeated roots, e.g. the two axle hops on stiff contact springs, come in the
  // same basis as the refinement's and the MAC keeps them apart.)
  FrozenEigen(bogie, k_static, values, vectors);
  // Roots in the upper half-plane stand for their conjugate pair; so that pairs
  // and reals add up to ten, as many roots count as complex above the axis as below
  // (those with the smallest relative imaginary part count as real first).
  std::vector<Eigen::Index> upper, lower;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (IsReal(values(i))) continue;
    (values(i).imag() > 0.0 ? upper : lower).push_back(i);
  }
  auto by_relative_imag = [&](Eigen::Index a, Eigen::Index b) {
    return std::abs(values(a).imag()) / std::abs(values(a)) > std::abs(values(b).imag()) / std::abs(values(b));
  };
  std::sort(upper.begin(), upper.end(), by_relative_imag);
  std::sort(lower.begin(), lower.end(), by_relative_imag);
  const std::size_t num_pairs = std::min(upper.size(), lower.size());
  std::vector<Slot> slots;
  std::vector<Root> reals;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    Complex l = values(i);
    const bool pair_upper = std::find(upper.begin(), upper.begin() + num_pairs, i) != upper.begin() + num_pairs;
    const bool pair_lower = std::find(lower.begin(), lower.begin() + num_pairs, i) != lower.begin() + num_pairs;
    if (pair_lower) continue;  // the conjugate of a kept root
    if (!pair_upper) l.imag(0.0);
    const Root r{l, vectors.col(i), false};
    if (pair_upper) {
      Slot s;
      s.a = s.start_a = r;
      slots.push_back(s);
    } else {
      reals.push_back(r);
    }
  }
  PairRealRoots(bogie, reals, slots);
  RAILVIB_DEMAND(slots.size() == 5, "the frozen bogie problem must give five mode slots");
  return slots;
}

// The frozen problem's eigenvalue (with its shape) that continues a root near s.
using NearestRoot = std::function<Complex(Complex s, const BogieCVector& reference, BogieCVector* shape)>;

// The eigenvalue of the problem frozen at s (k_eff = K + P^T K_w(s) P) that continues a
// root: close to s and with the same shape (MAC), so that close modes (the two axle
// hops) keep their identity.
Complex NearestFrozenRoot(const vehicle::BogieModel& bogie, const BogieCMatrix& k_eff, Complex s,
                          const BogieCVector& reference, BogieCVector* shape) {
  CVec v;
  CMat vec;
  FrozenEigen(bogie, k_eff, v, vec);
  Eigen::Index best = 0;
  double best_score = 1e300;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const BogieCVector q = vec.col(i);
    const double score = std::abs(v(i) - s) / std::abs(s) + 2.0 * (1.0 - Mac(q, reference));
    if (score < best_score) {
      best_score = score;
      best = i;
    }
  }
  if (shape) *shape = vec.col(best);
  return v(best);
}

// One root of the nonlinear problem refined from its start: a secant iteration on
// s = lambda_frozen(s).
Root Refine(const NearestRoot& nearest, const Root& start) {
  Root r = start;
  const BogieCVector reference = start.shape;
  Complex s0 = start.lambda;
  Complex g0 = nearest(s0, reference, nullptr) - s0;
  Complex s1 = s0 + g0;
  for (int it = 0; it < kMaxModeIterations && std::isfinite(std::abs(s1)) && std::abs(s1) > 0.0; ++it) {
    const Complex g1 = nearest(s1, reference, nullptr) - s1;
    if (std::abs(g1) <= kModeTolerance * std::abs(s1)) {
      r.converged = true;
      break;
    }
    const Complex denom = g1 - g0;
    Complex s2 = std::abs(denom) > 0.0 ? s1 - g1 * (s1 - s0) / denom : s1 + g1;
    // A secant step longer than the fixed-point step or a fraction of |s| is
    // cut back: a long step can land in another mode's basin (an axle hop at
    // 85 Hz on the static track reaching a bogie mode at 7 Hz).
    const double max_step = std::min(kMaxRelativeStep * std::abs(s1), std::max(std::abs(g1), 1e-300) * 4.0);
    if (std::abs(s2 - s1) > max_step) s2 = s1 + (s2 - s1) * (max_step / std::abs(s2 - s1));
    s0 = s1;
    g0 = g1;
    s1 = s2;
  }
  if (!std::isfinite(std::abs(s1)) || !(std::abs(s1) > 0.0)) return start;  // diverged: keep the estimate
  r.lambda = nearest(s1, reference, &r.shape);
  return Canonical(r);
}

// A real start whose iteration stalls: near a coalescence the two real roots may
// have become a complex pair with a small imaginary part, which an iteration on
// the real axis cannot reach (the frozen problem is real there); a second try
// starts off the axis (kOffAxisStart) and is kept if it converges.
Root RefineRobust(const NearestRoot& nearest, const Root& start) {
  Root r = Refine(nearest, start);
  if (r.converged || start.lambda.imag() != 0.0) return r;
  Root kicked = start;
  kicked.lambda += Complex(0.0, kOffAxisStart * std::abs(start.lambda));
  const Root r2 = Refine(nearest, kicked);
  return r2.converged ? r2 : r;
}

// 2. Refine each slot's roots of the nonlinear problem, and let a slot change between
//    an oscillatory and an overdamped mode where its roots cross the real axis.
void RefineSlots(const NearestRoot& nearest, std::vector<Slot>& slots) {
  for (Slot& s : slots) {
    s.a = RefineRobust(nearest, s.start_a);
    if (s.real_pair) {
      s.b = RefineRobust(nearest, s.start_b);
      // Both roots of an overdamped pair left the real axis: it is an oscillatory
      // mode now (the two starts reach lambda and its conjugate).
      if (!IsReal(s.a.lambda) || !IsReal(s.b.lambda)) {
        if (IsReal(s.a.lambda)) s.a = s.b;
        s.real_pair = false;
      }
    } else if (IsReal(s.a.lambda)) {
      // An oscillatory start reached the real axis: the mode is overdamped; its
      // second real root continues from the conjugate start.
      Root conj_start = s.start_a;
      conj_start.lambda = std::conj(conj_start.lambda);
      conj_start.shape = conj_start.shape.conjugate();
      s.b = Refine(nearest, conj_start);
      if (!IsReal(s.b.lambda)) s.b = s.a;
      s.real_pair = true;
    }
  }
}

// The sign changes of det D(x) on a log-spaced scan of [lo, hi] (lo < hi < 0),
// bisected, that are roots: their fixed-point residual is small (a pole of K_w(s)
// also changes the sign).
std::vector<double> RealRootsBetween(const CoupledBogie& coupled, const NearestRoot& nearest, double lo, double hi,
                                     const BogieCVector& reference) {
  auto det_real = [&](double x) { return coupled.DynamicStiffness(Complex(x, 0.0)).partialPivLu().determinant().real(); };
  auto residual = [&](Complex x) { return std::abs(nearest(x, reference, nullptr) - x) / std::abs(x); };
  std::vector<double> found;
  double x0 = lo, f0 = det_real(x0);
  for (int i = 1; i <= kRealScanPoints; ++i) {
    const double x1 = lo * std::pow(hi / lo, static_cast<double>(i) / kRealScanPoints), f1 = det_real(x1);
    if (std::isfinite(f0) && std::isfinite(f1) && (f0 < 0.0) != (f1 < 0.0)) {
      double a = x0, b = x1, fa = f0;
      for (int k = 0; k < kBisections; ++k) {
        const double m = 0.5 * (a + b), fm = det_real(m);
        if ((fm < 0.0) == (fa < 0.0)) {
          a = m;
          fa = fm;
        } else {
          b = m;
        }
      }
      const double root = 0.5 * (a + b);
      if (residual(root) <= kRealRootResidual) found.push_back(root);
    }
    x0 = x1;
    f0 = f1;
  }
  return found;
}

// The root of `found` (not empty) closest to `target`, other than `exclude`.
double ClosestRoot(const std::vector<double>& found, double target, double exclude) {
  double best = found.front(), d = 1e300;
  for (double r : found)
    if (r != exclude && std::abs(r - target) < d) {
      d = std::abs(r - target);
      best = r;
    }
  return best;
}

// A real pair whose iterations stalled: near a coalescence the frozen problem has
// two close real eigenvalues and `nearest` may alternate between them. On the
// real axis D(s) is real, so the pair's roots are sign changes of det D(s) near
// the estimates: a scan (kRealScanPoints, log-spaced over [2 a, a / 2] around the
// estimates a) and bisection find them; a sign change is kept only if the
// fixed-point residual there is small (a pole of K_w(s) also changes the sign).
void ResolveStalledRealPairs(const CoupledBogie& coupled, const NearestRoot& nearest, std::vector<Slot>& slots) {
  for (Slot& sl : slots) {
    if (!IsReal(sl.start_a.lambda) || (sl.a.converged && (!sl.real_pair || sl.b.converged))) continue;
    const double ea = std::min(sl.a.lambda.real(), sl.b.lambda.real());
    const double eb = std::max(sl.a.lambda.real(), sl.b.lambda.real());
    if (!(eb < 0.0)) continue;
    const double lo = 2.0 * ea, hi = 0.5 * eb;  // lo < hi < 0
    const std::vector<double> found = RealRootsBetween(coupled, nearest, lo, hi, sl.start_a.shape);
    if (found.empty()) continue;
    const double ra = ClosestRoot(found, ea, std::nan("")), rb = found.size() > 1 ? ClosestRoot(found, eb, ra) : ra;
    sl.a.lambda = ra;
    sl.b.lambda = rb;
    nearest(ra, sl.start_a.shape, &sl.a.shape);
    nearest(rb, sl.start_a.shape, &sl.b.shape);
    sl.a.converged = sl.b.converged = true;
    sl.real_pair = true;
  }
}

// Whether two slots hold the same root with the same shape.
bool ShareARoot(const Slot& x, const Slot& y) {
  for (const Root* rx : {&x.a, &x.b}) {
    if (rx == &x.b && !x.real_pair) continue;
    for (const Root* ry : {&y.a, &y.b}) {
      if (ry == &y.b && !y.real_pair) continue;
      if (SameRoot(rx->lambda, ry->lambda) && Mac(rx->shape, ry->shape) > kSameShapeMac) return true;
    }
  }
  return false;
}

// Two slots that reached the same root lost track of one mode: the slot whose
// shape moved further from its start falls back to its frozen estimate, flagged
// as not converged.
// (A repeated eigenvalue with distinct shapes, such as the two axle hops on
// very stiff contact springs, is two modes: the shapes must agree too.)
void SeparateSharedRoots(std::vector<Slot>& slots) {
  for (std::size_t i = 0; i < slots.size(); ++i)
    for (std::size_t j = i + 1; j < slots.size(); ++j) {
      if (!ShareARoot(slots[i], slots[j])) continue;
      Slot& worse = Mac(slots[i].a.shape, slots[i].start_a.shape) < Mac(slots[j].a.shape, slots[j].start_a.shape)
                        ? slots[i]
                        : slots[j];
      worse.a = worse.start_a;
      worse.b = worse.start_b;
      worse.real_pair = IsReal(worse.start_a.lambda);
      worse.a.converged = worse.b.converged = false;
    }
}

// 3. The mode of one slot (its label comes later).
CoupledMode ModeOfSlot(const vehicle::BogieModel& bogie, const Slot& s) {
  CoupledMode m;
  if (!s.real_pair) {
    m.kind = ModeKind::kOscillatory;
    m.eigenvalue = s.a.lambda;
    m.f0 = std::abs(s.a.lambda) / units::kTwoPi;
    m.damping_ratio = -s.a.lambda.real() / std::abs(s.a.lambda);
    m.energy_share = EnergyShares(bogie, s.a.shape);
    m.converged = s.a.converged;
  } else {
    const double la = s.a.lambda.real(), lb = s.b.lambda.real();
    const bool coalesced = SameRoot(s.a.lambda, s.b.lambda);
    m.kind = coalesced ? ModeKind::kCriticallyDamped : ModeKind::kOverdamped;
    const double w0 = la * lb > 0.0 ? std::sqrt(la * lb) : std::max(std::abs(la), std::abs(lb));
    m.f0 = w0 / units::kTwoPi;
    m.damping_ratio = coalesced || !(la * lb > 0.0) ? 1.0 : -(la + lb) / (2.0 * w0);
    m.eigenvalue = std::abs(la) < std::abs(lb) ? la : lb;
    m.converged = s.a.converged && s.b.converged;
    const auto ea = EnergyShares(bogie, s.a.shape), eb = EnergyShares(bogie, s.b.shape);
    for (int k = 0; k < 5; ++k) m.energy_share[k] = coalesced ? ea[k] : 0.5 * (ea[k] + eb[k]);
  }
  m.overdamped = m.kind != ModeKind::kOscillatory;
  return m;
}

// 4. One label per mode, maximising the total energy share (5! permutations):
//    labels follow the shapes, not the frequency order, so modes that swap
//    order as parameters change keep their labels. Sorts the modes by label.
void AssignLabels(std::vector<CoupledMode>& modes) {
  std::array<int, 5> perm = {0, 1, 2, 3, 4}, best_perm = perm;
  double best_score = -1.0;
  do {
    double score = 0.0;
    for (int i = 0; i < 5; ++i) score += modes[i].energy_share[perm[i]];
    if (score > best_score) {
      best_score = score;
      best_perm = perm;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  for (int i = 0; i < 5; ++i) {
    modes[i].label = static_cast<ModeLabel>(best_perm[i]);
    modes[i].label_share = modes[i].energy_share[best_perm[i]];
  }
  std::sort(modes.begin(), modes.end(),
            [](const CoupledMode& a, const CoupledMode& b) { return a.label < b.label; });
}

}  // namespace

std::vector<CoupledMode> CoupledBogie::Modes() const {
  // DynamicStiffnessWith(0, K_w) is K + P^T K_w P.
  std::vector<Slot> slots = StartSlots(bogie_, DynamicStiffnessWith(0.0, WheelSupportStiffness(0.0)));
  const NearestRoot nearest = [this](Complex s, const BogieCVector& reference, BogieCVector* shape) {
    return NearestFrozenRoot(bogie_, DynamicStiffnessWith(0.0, WheelSupportStiffness(s)), s, reference, shape);
  };
  RefineSlots(nearest, slots);
  ResolveStalledRealPairs(*this, nearest, slots);
  SeparateSharedRoots(slots);
  std::vector<CoupledMode> modes;
  for (const Slot& s : slots) modes.push_back(ModeOfSlot(bogie_, s));
  AssignLabels(modes);
  return modes;
}

}  // namespace railvib::screening
