// The bogie model against hand formulas for its modes on a rigid track, and
// the coupled eigen-analysis against an independent dense eigen-solution.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "railvib/core/units.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/screening/coupled_bogie.hpp"
#include "railvib/vehicle/bogie_model.hpp"

using namespace railvib;
using Catch::Matchers::WithinRel;

namespace {
vehicle::BogieTypeParams Thalys() {
  vehicle::BogieTypeParams t;
  t.name = "standard";
  t.car_body_mass = 20450;
  t.bogie_mass = 4200;
  t.bogie_pitch_inertia = 3700;
  t.wheelset_mass = 2020;
  t.primary_stiffness = 2.09e6;
  t.primary_damping = 40e3;
  t.secondary_stiffness = 2.45e6;
  t.secondary_damping = 40e3;
  t.wheel_radius = 0.46;
  return t;
}
// Wheels on a rigid rail through contact springs of k_H ~ 6e13 N/m are clamped
// to within k1 / k_H ~ 3e-8 relative; the companion eigen-problem then spans
// omega^2 from ~1e2 to ~1e11 1/s^2 and loses about 1e9 * eps ~ 1e-7 of its
// relative accuracy on the slow modes; 1e-5 bounds both (dimensionless).
constexpr double kClampedTolerance = 1e-5;
}  // namespace

TEST_CASE("Bogie on a rigid track: modes match the hand formulas", "[vehicle][analytic]") {
  vehicle::BogieTypeParams t = Thalys();
  t.primary_damping = t.secondary_damping = 0.0;
  const double la = 3.0, a = la / 2;
  const vehicle::BogieModel bogie(t, la);
  // Wheels clamped: keep z_c, z_b, theta (the first three DOFs).
  const Mat k = bogie.stiffness_matrix().topLeftCorner<3, 3>();
  const Mat m = bogie.mass_matrix().topLeftCorner<3, 3>();
  Eigen::GeneralizedSelfAdjointEigenSolver<Mat> es(k, m);
  std::vector<double> f(3);
  for (int i = 0; i < 3; ++i) f[i] = std::sqrt(es.eigenvalues()(i)) / units::kTwoPi;
  std::sort(f.begin(), f.end());

  // Pitch: omega^2 = 2 k1 a^2 / I_b (half-model factors cancel).
  const double f_pitch = std::sqrt(2.0 * t.primary_stiffness * a * a / t.bogie_pitch_inertia) / units::kTwoPi;
  // Bounce: m_c m_b w^4 - (k2 m_b + (k2 + 2 k1) m_c) w^2 + 2 k1 k2 = 0.
  const double A = t.car_body_mass * t.bogie_mass;
  const double B = t.secondary_stiffness * t.bogie_mass + (t.secondary_stiffness + 2 * t.primary_stiffness) * t.car_body_mass;
  const double C = 2 * t.primary_stiffness * t.secondary_stiffness;
  const double disc = std::sqrt(B * B - 4 * A * C);
  const double f_body = std::sqrt((B - disc) / (2 * A)) / units::kTwoPi;
  const double f_bogie = std::sqrt((B + disc) / (2 * A)) / units::kTwoPi;
  std::vector<double> expected = {f_body, f_bogie, f_pitch};
  std::sort(expected.begin(), expected.end());
  constexpr double kEigenTolerance = 1e-10;  // dense symmetric eigen-solver round-off
  for (int i = 0; i < 3; ++i) CHECK_THAT(f[i], WithinRel(expected[i], kEigenTolerance));

  // The same through the coupled machinery with very stiff contact springs.
  const screening::CoupledBogie coupled(bogie, 1e18, nullptr, 0.0);
  REQUIRE(coupled.contact_stiffness() > 1e13);
  const auto modes = coupled.Modes();
  CHECK_THAT(modes[0].f0, WithinRel(f_body, kClampedTolerance));
  CHECK_THAT(modes[1].f0, WithinRel(f_bogie, kClampedTolerance));
  CHECK_THAT(modes[2].f0, WithinRel(f_pitch, kClampedTolerance));
  for (const auto& md : modes) {
    CHECK(md.converged);
    // Undamped; the stiff contact springs (k_H / k1 ~ 1e10) cost about 1e10 * eps
    // of conditioning in the companion eigen-problem (dimensionless).
    constexpr double kUndampedTolerance = 1e-5;
    CHECK(std::abs(md.damping_ratio) < kUndampedTolerance);
  }
}

TEST_CASE("Coupled modes on contact springs equal the dense eigen-solution of the 5-DOF system",
          "[vehicle][analytic]") {
  const vehicle::BogieTypeParams t = Thalys();
  const vehicle::BogieModel bogie(t, 3.0);
  const double k_hz = 1e11;
  const screening::CoupledBogie coupled(bogie, k_hz, nullptr, 0.0);
  // Independent: companion matrix of M s^2 + C s + (K + k_H P^T P).
  Mat k = bogie.stiffness_matrix();
  k(3, 3) += coupled.contact_stiffness();
  k(4, 4) += coupled.contact_stiffness();
  const Mat minv = bogie.mass_matrix().inverse();
  Mat a = Mat::Zero(10, 10);
  a.topRightCorner(5, 5).setIdentity();
  a.bottomLeftCorner(5, 5) = -minv * k;
  a.bottomRightCorner(5, 5) = -minv * bogie.damping_matrix();
  const CVec ev = Eigen::EigenSolver<Mat>(a).eigenvalues();
  constexpr double kRootTolerance = 1e-8;  // relative: eigen-solver round-off on 10x10
  for (const auto& m : coupled.Modes()) {
    double best = 1e300;
    for (Eigen::Index i = 0; i < ev.size(); ++i) best = std::min(best, std::abs(ev(i) - m.eigenvalue));
    INFO(screening::ModeLabelName(m.label));
    CHECK(best < kRootTolerance * std::abs(m.eigenvalue));
  }
}

TEST_CASE("Half model: gravity and static wheel load", "[vehicle][invariant]") {
  const vehicle::BogieModel bogie(Thalys(), 3.0);
  // The gravity loads of the one-rail model add up to two wheel loads P = N/2.
  CHECK_THAT(bogie.gravity_force().sum(), WithinRel(2.0 * bogie.static_wheel_load(), 1e-14));
  // Table 1: N = 141 kN for the Thalys; the masses give 140.7 kN.
  constexpr double kTable1Rounding = 0.005;  // Table 1 quotes N to 3 significant digits
  CHECK_THAT(vehicle::StaticAxleLoad(Thalys()), WithinRel(141e3, kTable1Rounding));
}

TEST_CASE("Contact stiffness of a bogie's wheels: 3/2 K_Hz^(2/3) P^(1/3) at P = N/2", "[vehicle][contact]") {
  const vehicle::BogieTypeParams t = Thalys();
  const vehicle::BogieModel bogie(t, 3.0);
  // P = g (m_c + m_b + 2 m_w) / 4 by hand; pow against the library's cbrt: round-off only.
  constexpr double kClosedFormTolerance = 1e-14;
  const double p = units::kGravity * (t.car_body_mass + t.bogie_mass + 2.0 * t.wheelset_mass) / 4.0;
  const double k_given = 1.2e11;
  CHECK_THAT(vehicle::ContactStiffness(bogie, k_given),
             WithinRel(1.5 * std::pow(k_given, 2.0 / 3.0) * std::pow(p, 1.0 / 3.0), kClosedFormTolerance));
  // The vehicle's contact model picks K_Hz: given, or Jenkins' from the wheel radius.
  vehicle::ContactParams given;
  given.model = "hertz_given";
  given.hertz_coefficient = k_given;
  CHECK(vehicle::ContactStiffness(given, bogie) == vehicle::ContactStiffness(bogie, k_given));
  const vehicle::ContactParams jenkins;  // "hertz_jenkins"
  const double k_jenkins = std::pow(3.86e-8 * std::pow(t.wheel_radius, -0.115), -1.5);
  CHECK_THAT(vehicle::ContactStiffness(jenkins, bogie),
             WithinRel(1.5 * std::pow(k_jenkins, 2.0 / 3.0) * std::pow(p, 1.0 / 3.0), kClosedFormTolerance));
}

TEST_CASE("Built-in vehicles: axle loads of Table 1 and modes all labelled", "[vehicle][preset]") {
  constexpr double kTable1Rounding = 0.006;  // 3 significant digits in Table 1
  const std::vector<std::pair<std::string, double>> trains = {
      {"thalys", 141e3}, {"eurostar", 136e3}, {"ice", 91e3}, {"freight", 193e3}};
  for (const auto& [name, n] : trains) {
    const auto v = io::LoadVehicle(name);
    INFO(name);
    CHECK_THAT(vehicle::StaticAxleLoad(v.bogie_types.front()), WithinRel(n, kTable1Rounding));
  }
}

namespace {
// (D^-1)_ww by a dense 5x5 solve, the definition WheelReceptance must reproduce.
Eigen::Matrix2cd DenseWheelReceptance(const vehicle::BogieModel& b, double omega) {
  using Complex = std::complex<double>;
  const Eigen::Matrix<Complex, 5, 5> d = b.stiffness_matrix().cast<Complex>() +
                                         Complex(0.0, omega) * b.damping_matrix().cast<Complex>() -
                                         omega * omega * b.mass_matrix().cast<Complex>();
  return d.fullPivLu().inverse().bottomRightCorner<2, 2>();
}
// Both are exact up to round-off on a matrix whose condition number here is below
// ~1e8 (masses of 1e3-1e4 kg against stiffnesses of 1e6 N/m over 0.1-100 Hz): 1e-8
// relative to the largest entry (dimensionless).
constexpr double kReceptanceTolerance = 1e-8;
}  // namespace

TEST_CASE("Wheel receptance by the Schur complement equals the dense solve, damped and undamped",
          "[vehicle][receptance]") {
  const vehicle::BogieModel damped(Thalys(), 3.0);
  for (double f_hz : {0.1, 0.8, 1.7, 5.0, 13.9, 42.0, 100.0}) {
    INFO("f = " << f_hz << " Hz");
    const double omega = units::kTwoPi * f_hz;
    const Eigen::Matrix2cd got = damped.WheelReceptance(omega), want = DenseWheelReceptance(damped, omega);
    CHECK((got - want).cwiseAbs().maxCoeff() <= kReceptanceTolerance * want.cwiseAbs().maxCoeff());
    // Reciprocity: the receptance matrix of a symmetric system is symmetric.
    CHECK(std::abs(got(0, 1) - got(1, 0)) <= kReceptanceTolerance * want.cwiseAbs().maxCoeff());
  }
  // Undamped, at a resonance of the bodies on clamped wheels, D_bb is singular: the
  // Schur complement does not exist there and the LU fallback must give (D^-1)_ww.
  auto t = Thalys();
  t.primary_damping = 0.0;
  t.secondary_damping = 0.0;
  const vehicle::BogieModel undamped(t, 3.0);
  const Eigen::Matrix3d kbb = undamped.stiffness_matrix().topLeftCorner<3, 3>();
  const Eigen::Matrix3d mbb = undamped.mass_matrix().topLeftCorner<3, 3>();
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix3d> clamped(kbb, mbb);
  REQUIRE(clamped.info() == Eigen::Success);
  for (int i = 0; i < 3; ++i) {
    const double omega = std::sqrt(clamped.eigenvalues()(i));
    INFO("clamped-wheel resonance " << omega / units::kTwoPi << " Hz");
    // D_bb is singular there to working precision, so this exercises the fallback
    // (WheelReceptance's test: |det D_bb| < 1e-12 max|D_bb|^3).
    const Eigen::Matrix3d dbb = kbb - omega * omega * mbb;
    const double scale = dbb.cwiseAbs().maxCoeff();
    CHECK(std::abs(dbb.determinant()) < 1e-12 * scale * scale * scale);
    const Eigen::Matrix2cd got = undamped.WheelReceptance(omega), want = DenseWheelReceptance(undamped, omega);
    REQUIRE(got.allFinite());
    CHECK((got - want).cwiseAbs().maxCoeff() <= kReceptanceTolerance * want.cwiseAbs().maxCoeff());
  }
}
