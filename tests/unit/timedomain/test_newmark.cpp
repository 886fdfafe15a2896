// Newmark average acceleration against the exact single-DOF oscillator
// (tests/oracles/sdof_oscillator.hpp): accuracy, second-order convergence, the
// discrete energy balance, the banded LU and the generic Newton step.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "oracles/sdof_oscillator.hpp"
#include "railvib/contact/hertz.hpp"
#include "railvib/timedomain/newmark.hpp"

using namespace railvib;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {
SpMat Scalar(double v) {
  SpMat m(1, 1);
  m.insert(0, 0) = v;
  return m;
}

// Integrates the oracle's case to t_end with n steps; returns max_i |x_num - x_exact|
// over the steps (the sup norm: a point error can sit on a zero of the error curve).
double SdofError(const oracles::SdofOscillator& o, double m, double c, double k, double t_end, int n) {
  const double dt = t_end / n;
  timedomain::NewmarkIntegrator nm(Scalar(m), Scalar(c), Scalar(k), dt);
  Vec f(1);
  f(0) = o.Force(0.0);
  nm.Initialize(0.0, Vec::Constant(1, o.Displacement(0.0)), Vec::Constant(1, o.Velocity(0.0)), f);
  double err = 0.0;
  for (int i = 1; i <= n; ++i) {
    f(0) = o.Force(i * dt);
    nm.Step(f);
    err = std::max(err, std::abs(nm.q()(0) - o.Displacement(i * dt)));
  }
  return err;
}

// Trapezoidal rule: global error C (omega dt)^2 with C independent of dt, so an
// error ratio of 4 per halving; at omega dt ~ 0.1-0.4 the next term, O((omega dt)^4),
// moves the ratio by a few per cent (dimensionless).
constexpr double kSecondOrderRatio = 4.0;
constexpr double kRatioTolerance = 0.15;
}  // namespace

TEST_CASE("SDOF oracle satisfies its ODE and initial conditions", "[timedomain][oracle]") {
  const double m = 2.0, c = 3.0, k = 800.0;
  oracles::SdofOscillator o(m, c, k);
  o.SetCase(50.0, 13.0, 0.01, -0.2);
  // Initial conditions: exact by construction up to round-off (m, m/s).
  constexpr double kRoundOff = 1e-14;
  CHECK_THAT(o.Displacement(0.0), WithinAbs(0.01, kRoundOff));
  CHECK_THAT(o.Velocity(0.0), WithinAbs(-0.2, kRoundOff));
  // ODE residual by central differences, h = 1e-4 s: truncation O(h^2 x'''') ~ 1e-6 of m x''.
  const double h = 1e-4;
  constexpr double kFdTolerance = 1e-5;  // relative to the force amplitude scale
  for (double t : {0.05, 0.3, 1.1}) {
    const double x = o.Displacement(t);
    const double xdd = (o.Displacement(t + h) - 2 * x + o.Displacement(t - h)) / (h * h);
    const double xd = (o.Displacement(t + h) - o.Displacement(t - h)) / (2 * h);
    CHECK_THAT(m * xdd + c * xd + k * x - o.Force(t), WithinAbs(0.0, kFdTolerance * 50.0));
    CHECK_THAT(o.Velocity(t), WithinAbs(xd, 1e-6));
  }
}

TEST_CASE("Newmark: free undamped SDOF matches the exact solution, 2nd order in dt", "[timedomain][newmark]") {
  const double m = 1.5, k = 1500.0;
  oracles::SdofOscillator o(m, 0.0, k);
  o.SetCase(0.0, 0.0, 0.002, 0.05);
  const double period = 2 * std::numbers::pi / o.natural_frequency();
  const double t_end = 3.0 * period;
  const double e1 = SdofError(o, m, 0.0, k, t_end, 120);
  const double e2 = SdofError(o, m, 0.0, k, t_end, 240);
  const double e3 = SdofError(o, m, 0.0, k, t_end, 480);
  CHECK_THAT(e1 / e2, WithinAbs(kSecondOrderRatio, kSecondOrderRatio * kRatioTolerance));
  CHECK_THAT(e2 / e3, WithinAbs(kSecondOrderRatio, kSecondOrderRatio * kRatioTolerance));
  // 160 steps per period: phase error (omega dt)^2/12 per radian, 3 periods ->
  // about 3 * 2 pi * (2 pi/160)^2 / 12 = 2.4e-3 of the amplitude (~2.2e-3 m) (m).
  const double amplitude = std::hypot(0.002, 0.05 / o.natural_frequency());
  CHECK(e3 < 5e-3 * amplitude);
}

TEST_CASE("Newmark: forced damped SDOF matches the exact solution, 2nd order in dt", "[timedomain][newmark]") {
  const double m = 1.0, c = 4.0, k = 2500.0;  // zeta = 0.04, f_n = 7.96 Hz
  oracles::SdofOscillator o(m, c, k);
  o.SetCase(100.0, 31.0, 0.0, 0.0);
  const double t_end = 1.7;
  const double e1 = SdofError(o, m, c, k, t_end, 400);
  const double e2 = SdofError(o, m, c, k, t_end, 800);
  const double e3 = SdofError(o, m, c, k, t_end, 1600);
  CHECK_THAT(e1 / e2, WithinAbs(kSecondOrderRatio, kSecondOrderRatio * kRatioTolerance));
  CHECK_THAT(e2 / e3, WithinAbs(kSecondOrderRatio, kSecondOrderRatio * kRatioTolerance));
}

TEST_CASE("Newmark: constant load (step) converges to the static deflection F/k", "[timedomain][newmark]") {
  const double m = 1.0, c = 20.0, k = 1e4, f0 = 10.0;  // zeta = 0.1
  oracles::SdofOscillator o(m, c, k);
  o.SetCase(f0, 0.0, 0.0, 0.0);
  const double dt = 1e-3;
  timedomain::NewmarkIntegrator nm(Scalar(m), Scalar(c), Scalar(k), dt);
  nm.Initialize(0.0, Vec::Zero(1), Vec::Zero(1), Vec::Constant(1, f0));
  for (int i = 0; i < 5000; ++i) nm.Step(Vec::Constant(1, f0));
  // After 5 s (decay e^{-zeta omega_n t} = e^{-50}) only the static part remains (m).
  constexpr double kStaticTolerance = 1e-12;
  CHECK_THAT(nm.q()(0), WithinRel(f0 / k, kStaticTolerance));
  CHECK_THAT(nm.q()(0), WithinAbs(o.Displacement(5.0), 1e-10));
}

TEST_CASE("Newmark: discrete energy balance dT + dU + D = W holds to round-off", "[timedomain][newmark][energy]") {
  // A 3-DOF chain with damping, under a sinusoidal force on the last mass.
  const int n = 3;
  std::vector<Triplet> mt, ct, kt;
  for (int i = 0; i < n; ++i) {
    mt.emplace_back(i, i, 1.0 + i);
    kt.emplace_back(i, i, 2e3);
    ct.emplace_back(i, i, 3.0);
    if (i + 1 < n) {
      kt.emplace_back(i, i + 1, -1e3);
      kt.emplace_back(i + 1, i, -1e3);
      ct.emplace_back(i, i + 1, -1.0);
      ct.emplace_back(i + 1, i, -1.0);
    }
  }
  SpMat mm(n, n), cc(n, n), kk(n, n);
  mm.setFromTriplets(mt.begin(), mt.end());
  cc.setFromTriplets(ct.begin(), ct.end());
  kk.setFromTriplets(kt.begin(), kt.end());
  timedomain::NewmarkIntegrator nm(mm, cc, kk, 2e-3);
  nm.Initialize(0.0, Vec::Zero(n), Vec::Zero(n), Vec::Zero(n));
  for (int s = 1; s <= 3000; ++s) {
    Vec f = Vec::Zero(n);
    f(n - 1) = 50.0 * std::sin(17.0 * s * 2e-3);
    nm.Step(f);
  }
  const double lhs = nm.KineticEnergy() + nm.StrainEnergy() + nm.dissipated_energy();
  // The identity is exact; only round-off over 3000 steps remains (dimensionless).
  constexpr double kEnergyIdentityTolerance = 1e-10;
  CHECK_THAT(lhs, WithinRel(nm.external_work(), kEnergyIdentityTolerance));
  CHECK(nm.dissipated_energy() > 0.0);
}

TEST_CASE("RealBandedLU solves a banded system like a dense LU", "[timedomain][newmark]") {
  const int n = 40, bw = 3;
  timedomain::RealBandedLU lu(n, bw);
  Mat dense = Mat::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - bw); j <= std::min(n - 1, i + bw); ++j) {
      const double v = (i == j) ? 10.0 + i : 1.0 / (1.0 + std::abs(i - j) + 0.1 * i);
      lu.Add(i, j, v);
      dense(i, j) = v;
    }
  Vec b = Vec::LinSpaced(n, -1.0, 2.0);
  const Vec x_ref = dense.partialPivLu().solve(b);
  lu.Factorize();
  lu.Solve(b);
  // Diagonally dominant: no pivoting needed, round-off only (dimensionless).
  constexpr double kLuTolerance = 1e-12;
  CHECK((b - x_ref).lpNorm<Eigen::Infinity>() < kLuTolerance * x_ref.lpNorm<Eigen::Infinity>());
}

TEST_CASE("Newmark Newton: a mass resting on a Hertz spring stays at rest, dropped, it converges at 2nd order",
          "[timedomain][newmark][hertz]") {
  const double m = 1000.0, hertz = 1e11, g = 9.81;
  const double weight = m * g;
  const double delta_static = contact::HertzStaticCompression(weight, hertz);
  auto law = [&](const Vec& q, Vec& f, Mat& j) {
    f(0) = -contact::HertzForce(q(0), hertz);
    j(0, 0) = -contact::HertzTangentStiffness(q(0), hertz);
  };
  auto run = [&](double x0, double dt, double t_end) {
    timedomain::NewmarkIntegrator nm(Scalar(m), Scalar(0.0), Scalar(0.0), dt);
    nm.Initialize(0.0, Vec::Constant(1, x0), Vec::Zero(1),
                  Vec::Constant(1, weight - contact::HertzForce(x0, hertz)));
    const int steps = static_cast<int>(std::lround(t_end / dt));
    for (int i = 0; i < steps; ++i) nm.StepNonlinear(Vec::Constant(1, weight), law, 1e-15);
    return nm.q()(0);
  };
  // At rest at the static compression: no drift beyond the Newton tolerance (m).
  constexpr double kDriftTolerance = 1e-14;
  CHECK_THAT(run(delta_static, 1e-4, 0.5), WithinAbs(delta_static, kDriftTolerance));
  // Released from 2x the static compression: self-convergence ratio ~4 per halving.
  const double t_end = 0.013;
  const double x1 = run(2 * delta_static, 2e-5, t_end);
  const double x2 = run(2 * delta_static, 1e-5, t_end);
  const double x3 = run(2 * delta_static, 5e-6, t_end);
  const double x4 = run(2 * delta_static, 2.5e-6, t_end);
  CHECK_THAT((x1 - x2) / (x2 - x3), WithinAbs(kSecondOrderRatio, kSecondOrderRatio * kRatioTolerance));
  CHECK_THAT((x2 - x3) / (x3 - x4), WithinAbs(kSecondOrderRatio, kSecondOrderRatio * kRatioTolerance));
}
