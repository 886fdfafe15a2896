#include "railvib/timedomain/newmark.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/SparseLU>

#include "railvib/core/error.hpp"

namespace railvib::timedomain {

int HalfBandwidth(const SpMat& a) {
  int bw = 0;
  for (int c = 0; c < a.outerSize(); ++c)
    for (SpMat::InnerIterator it(a, c); it; ++it)
      if (it.value() != 0.0) bw = std::max(bw, static_cast<int>(std::abs(it.row() - it.col())));
  return bw;
}

NewmarkIntegrator::NewmarkIntegrator(SpMat mass, SpMat damping, SpMat stiffness, double dt, int num_threads)
    : m_(std::move(mass)), c_(std::move(damping)), k_(std::move(stiffness)), dt_(dt) {
  const auto n = m_.rows();
  if (n == 0 || m_.cols() != n || c_.rows() != n || c_.cols() != n || k_.rows() != n || k_.cols() != n)
    throw ConfigError("Newmark: M, C and K must be square and of the same size");
  if (!(dt > 0.0) || !std::isfinite(dt)) throw ConfigError("Newmark: time step must be > 0, got " + std::to_string(dt));
  const int bw = std::max({HalfBandwidth(m_), HalfBandwidth(c_), HalfBandwidth(k_)});
  lu_ = SplitBandedLU(static_cast<int>(n), bw, num_threads);
  const double a0 = 4.0 / (dt * dt), a1 = 2.0 / dt;
  auto add = [&](const SpMat& s, double f) {
    for (int col = 0; col < s.outerSize(); ++col)
      for (SpMat::InnerIterator it(s, col); it; ++it) lu_.Add(static_cast<int>(it.row()), static_cast<int>(it.col()), f * it.value());
  };
  add(k_, 1.0);
  add(c_, a1);
  add(m_, a0);
  lu_.Factorize();
  q_ = q_dot_ = q_ddot_ = force_ = history_ = scratch_ = v_avg_ = cv_ = Vec::Zero(n);
}

void NewmarkIntegrator::Initialize(double t, const Vec& q, const Vec& q_dot, const Vec& force) {
  RAILVIB_DEMAND(q.size() == size() && q_dot.size() == size() && force.size() == size(), "Newmark: state size");
  time_ = t;
  q_ = q;
  q_dot_ = q_dot;
  force_ = force;
  const Vec rhs = force - c_ * q_dot - k_ * q;
  Eigen::SparseLU<SpMat> lu;
  lu.compute(m_);
  if (lu.info() != Eigen::Success) throw NumericalError("Newmark: the mass matrix is singular");
  q_ddot_ = lu.solve(rhs);
  dissipated_ = 0.0;
  work_ = 0.0;
}

void NewmarkIntegrator::PrepareStep() {
  const double a0 = 4.0 / (dt_ * dt_), a1 = 2.0 / dt_, a2 = 4.0 / dt_;
  scratch_ = a0 * q_ + a2 * q_dot_ + q_ddot_;
  history_.noalias() = m_ * scratch_;
  scratch_ = a1 * q_ + q_dot_;
  history_.noalias() += c_ * scratch_;
}

double NewmarkIntegrator::Compliance(const Vec& b) const {
  Vec x = b;
  lu_.Solve(x);
  return b.dot(x);
}

Vec NewmarkIntegrator::InverseColumn(int j) const {
  Vec x = Vec::Zero(size());
  x(j) = 1.0;
  lu_.Solve(x);
  return x;
}

void NewmarkIntegrator::Advance(const Vec& q_next, const Vec& force_next) {
  const double a0 = 4.0 / (dt_ * dt_), a2 = 4.0 / dt_;
  // scratch_ = q'' at n+1; q_ddot_ keeps q''_n until the velocity update.
  scratch_ = a0 * (q_next - q_) - a2 * q_dot_ - q_ddot_;
  work_ += 0.5 * (q_next - q_).dot(force_ + force_next);
  v_avg_ = q_dot_ + 0.25 * dt_ * (q_ddot_ + scratch_);
  cv_.noalias() = c_ * v_avg_;
  dissipated_ += dt_ * v_avg_.dot(cv_);
  q_dot_ += 0.5 * dt_ * (q_ddot_ + scratch_);
  q_ddot_.swap(scratch_);
  q_ = q_next;
  force_ = force_next;
  time_ += dt_;
}

void NewmarkIntegrator::Step(const Vec& force_next) {
  PrepareStep();
  Vec q = force_next + history_;
  lu_.Solve(q);
  Advance(q, force_next);
}

int NewmarkIntegrator::StepNonlinear(const Vec& force_ext_next, const NonlinearForce& nonlinear,
                                     double tolerance, int max_iterations) {
  PrepareStep();
  const double a0 = 4.0 / (dt_ * dt_), a1 = 2.0 / dt_;
  const Mat a = Mat(k_) + a1 * Mat(c_) + a0 * Mat(m_);
  Vec q = q_ + dt_ * q_dot_ + 0.25 * dt_ * dt_ * q_ddot_ * 2.0;  // constant-acceleration predictor
  Vec f(size());
  Mat jac(size(), size());
  for (int it = 1; it <= max_iterations; ++it) {
    f.setZero();
    jac.setZero();
    nonlinear(q, f, jac);
    const Vec residual = force_ext_next + f + history_ - a * q;
    const Vec dq = (a - jac).partialPivLu().solve(residual);
    q += dq;
    if (!dq.allFinite()) throw NumericalError("Newmark Newton: non-finite update at t = " + std::to_string(time_ + dt_));
    if (dq.lpNorm<Eigen::Infinity>() <= tolerance) {
      f.setZero();
      jac.setZero();
      nonlinear(q, f, jac);
      Advance(q, force_ext_next + f);
      return it;
    }
  }
  throw NumericalError("Newmark Newton: no convergence in " + std::to_string(max_iterations) +
                       " iterations at t = " + std::to_string(time_ + dt_));
}

double NewmarkIntegrator::KineticEnergy() const { return 0.5 * q_dot_.dot(m_ * q_dot_); }
double NewmarkIntegrator::StrainEnergy() const { return 0.5 * q_.dot(k_ * q_); }

}  // namespace railvib::timedomain
