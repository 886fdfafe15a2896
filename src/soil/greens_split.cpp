// Closed-form part of the surface Green's function kernel; see greens_split.hpp.
#include "railvib/soil/greens_split.hpp"

#include <cmath>
#include <numbers>

#include "bessel.hpp"

namespace railvib::soil {
namespace {

constexpr double kPi = std::numbers::pi;

/// K0(x) for x > 0 by the scaled table (underflows to 0 beyond x ~ 700).
double FastK0(double x) {
  double ek0, xek1;
  internal::ScaledBesselK0K1(x, ek0, xek1);
  return ek0 * std::exp(-x);
}

}  // namespace

Complex GreensSplit::AtK(double k) const {
  const double q = k * k + a * a;
  const double inv_sqrt = 1.0 / std::sqrt(q);
  Complex s = c_inf * inv_sqrt * (1.0 + c2 / q);
  if (c_deep != 0.0)
    s += c_deep * (1.0 / std::sqrt(k * k + a_deep * a_deep) - 1.0 / std::sqrt(k * k + e_deep * e_deep));
  for (const GreensPole& p : poles) {
    const Complex kp2 = p.wavenumber * p.wavenumber;
    const Complex num = (kp2 + a * a) * (kp2 + a * a);
    s += 2.0 * p.wavenumber * p.residue * num / ((k * k - kp2) * q * q);
  }
  return s;
}

Complex GreensSplit::RealSpace(double r) const {
  const double ea = std::exp(-a * r);
  Complex t = c_inf * ea / r;
  if (c2 != 0.0) t += c_inf * c2 * ea / a;
  if (c_deep != 0.0) t += c_deep * (std::exp(-a_deep * r) - std::exp(-e_deep * r)) / r;
  if (!poles.empty()) {
    double k0, k1;
    internal::BesselK0K1(a * r, k0, k1);
    for (const GreensPole& p : poles) {
      const Complex h2 = internal::HankelH0Second(p.wavenumber * r);
      t += 2.0 * p.wavenumber * p.residue *
           (Complex(0.0, -0.5 * kPi) * h2 - k0 - (p.wavenumber * p.wavenumber + a * a) * r * k1 / (2.0 * a));
    }
  }
  return t / (2.0 * kPi);
}

Complex GreensSplit::Mixed(double kx, double y) const {
  const double b2 = kx * kx + a * a;
  const double b = std::sqrt(b2);
  double ek0, xek1;
  internal::ScaledBesselK0K1(b * y, ek0, xek1);
  const double eb = std::exp(-b * y);
  // (y/b) K1(b y) = (b y) e^{by} K1(b y) e^{-by} / b^2.
  Complex sum = c_inf * (ek0 * eb);
  if (c2 != 0.0) sum += c_inf * c2 * (xek1 * eb / b2);
  if (c_deep != 0.0)
    sum += c_deep * (FastK0(std::sqrt(kx * kx + a_deep * a_deep) * y) - FastK0(std::sqrt(kx * kx + e_deep * e_deep) * y));
  if (!poles.empty()) {
    const double p_b = 0.5 * kPi * eb / b;
    const double p3_b = 0.25 * kPi * (1.0 + b * y) * eb / (b2 * b);
    for (const GreensPole& p : poles) {
      const Complex kp2 = p.wavenumber * p.wavenumber;
      const Complex c = std::sqrt(Complex(kx * kx, 0.0) - kp2);  // principal: Re c >= 0
      // P(c) = (pi/2) e^{-c y} / c, written out (no library complex exp and division).
      const double mag = 0.5 * kPi * std::exp(-c.real() * y) / std::norm(c);
      const double ph = -c.imag() * y;
      const Complex p_c = mag * Complex(std::cos(ph), std::sin(ph)) * std::conj(c);
      sum += 2.0 * p.wavenumber * p.residue * (p_c - p_b - (kp2 + a * a) * p3_b);
    }
  }
  return sum / kPi;
}

}  // namespace railvib::soil
