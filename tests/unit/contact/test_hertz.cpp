// Hertz contact law and its linearisation ([Kouroussis2015] Eq. (2)).
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>

#include <Eigen/Dense>

#include "railvib/contact/hertz.hpp"

using namespace railvib::contact;
using Catch::Matchers::WithinRel;

TEST_CASE("Linearised Hertz stiffness equals a central finite difference of the law", "[contact][fd]") {
  const double k_hz = 1.15e11, p = 70e3;
  const double delta0 = HertzStaticCompression(p, k_hz);
  CHECK_THAT(HertzForce(delta0, k_hz), WithinRel(p, 1e-12));
  const double h = 1e-4 * delta0;
  const double fd = (HertzForce(delta0 + h, k_hz) - HertzForce(delta0 - h, k_hz)) / (2 * h);
  // Central difference error ~ F''' h^2 / 6 relative to F' : (h/delta)^2 / 16 ~ 1e-9.
  constexpr double kFdTolerance = 1e-8;
  CHECK_THAT(LinearisedHertzStiffness(p, k_hz), WithinRel(fd, kFdTolerance));
  CHECK_THAT(HertzTangentStiffness(delta0, k_hz), WithinRel(fd, kFdTolerance));
}

TEST_CASE("Hertz law: no tension, loss of contact", "[contact]") {
  CHECK(HertzForce(-1e-5, 1e11) == 0.0);
  CHECK(HertzForce(0.0, 1e11) == 0.0);
  CHECK(HertzTangentStiffness(-1e-5, 1e11) == 0.0);
}

TEST_CASE("Jenkins K_Hz for a 0.46 m wheel", "[contact]") {
  // G = 3.86e-8 * 0.46^-0.115 = 4.2205e-8 m/N^(2/3); K = G^-1.5 = 1.1533e11 N/m^1.5.
  CHECK_THAT(JenkinsHertzCoefficient(0.46), WithinRel(1.1533e11, 1e-3));
  // Linearised stiffness at the Thalys wheel load is of order 1.5 GN/m.
  CHECK_THAT(LinearisedHertzStiffness(70.3e3, JenkinsHertzCoefficient(0.46)), WithinRel(1.467e9, 2e-3));
}

TEST_CASE("Linearised Hertz stiffness against the closed form 3/2 K_Hz^(2/3) P^(1/3)", "[contact]") {
  // pow and cbrt of the same numbers: only round-off between them (dimensionless).
  constexpr double kClosedFormTolerance = 1e-14;
  for (double p : {1e3, 52.5e3, 70.3e3, 1.2e5})
    for (double k_hz : {8e10, 1.1533e11, 1.4e11})
      CHECK_THAT(LinearisedHertzStiffness(p, k_hz),
                 WithinRel(1.5 * std::pow(k_hz, 2.0 / 3.0) * std::pow(p, 1.0 / 3.0), kClosedFormTolerance));
}

TEST_CASE("Contact compliance: I / k_H on the diagonal of the wheels' compliance, nothing off it", "[contact]") {
  using C = std::complex<double>;
  Eigen::Matrix2cd c;
  c << C(1e-9, -2e-10), C(3e-10, 1e-11),  //
      C(3e-10, 1e-11), C(8e-10, -4e-10);
  const double k_h = 1.467e9;
  const Eigen::Matrix2cd total = AddContactCompliance(c, k_h);
  // Two compliances in series add: (R + 1/k_H) at each wheel, the cross terms unchanged.
  constexpr double kSumTolerance = 1e-15;
  CHECK(std::abs(total(0, 0) - C(1e-9 + 1.0 / k_h, -2e-10)) <= kSumTolerance * std::abs(total(0, 0)));
  CHECK(std::abs(total(1, 1) - C(8e-10 + 1.0 / k_h, -4e-10)) <= kSumTolerance * std::abs(total(1, 1)));
  CHECK(total(0, 1) == c(0, 1));
  CHECK(total(1, 0) == c(1, 0));
  // On a rigid support (R = 0) the wheel sees the contact spring alone: K_w = k_H I.
  const Eigen::Matrix2cd kw = AddContactCompliance(Eigen::Matrix2cd::Zero().eval(), k_h).inverse();
  CHECK_THAT(kw(0, 0).real(), WithinRel(k_h, kSumTolerance));
  CHECK(std::abs(kw(0, 1)) == 0.0);
}
