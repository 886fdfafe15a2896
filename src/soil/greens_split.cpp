// Closed-form part of the surface Green's function kernel; see greens_split.hpp.
#include "railvib/soil/greens_split.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "bessel.hpp"
#include "principal_sqrt.hpp"

namespace railvib::soil {
namespace {

constexpr double kPi = std::numbers::pi;

/// K0(x) for x > 0 by the scaled table (underflows to 0 beyond x ~ 700).
double FastK0(double x) {
  double ek0, xek1;
  internal::ScaledBesselK0K1(x, ek0, xek1);
  return ek0 * std::exp(-x);
}

/// The principal sqrt(x + i y) for y >= 0 (Re >= 0, Im >= 0), written out: std::sqrt's
/// scaled hypot and branch handling cost as much as the rest of a pole's term. Other y:
/// std::sqrt.
Complex PrincipalSqrt(Complex z) {
  if (!(z.imag() >= 0.0)) return std::sqrt(z);
  return internal::PrincipalSqrtUpper(z.real(), z.imag());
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
  Complex out;
  MixedAt(kx, std::span<const double>(&y, 1), std::span<Complex>(&out, 1));
  return out;
}

Complex GreensSplit::MixedSum(double kx, double y1, double y2) const {
  const double y[2] = {y1, y2};
  Complex out[2];
  MixedAt(kx, y, out);
  return out[0] + out[1];
}

void GreensSplit::MixedAt(double kx, std::span<const double> ys, std::span<Complex> out) const {
  // What does not depend on y (b, and each pole's c_p and coefficient) once for all ys.
  const double b2 = kx * kx + a * a;
  const double b = std::sqrt(b2);
  const double b_d = c_deep != 0.0 ? std::sqrt(kx * kx + a_deep * a_deep) : 0.0;
  const double b_e = c_deep != 0.0 ? std::sqrt(kx * kx + e_deep * e_deep) : 0.0;
  constexpr std::size_t kMaxPoles = 16;
  std::array<Complex, kMaxPoles> pole_c, pole_kp2, pole_w;
  std::array<double, kMaxPoles> pole_norm;
  const std::size_t np = std::min(poles.size(), kMaxPoles);
  for (std::size_t i = 0; i < np; ++i) {
    const GreensPole& p = poles[i];
    pole_kp2[i] = p.wavenumber * p.wavenumber;
    pole_c[i] = PrincipalSqrt(Complex(kx * kx, 0.0) - pole_kp2[i]);  // Re c >= 0
    pole_norm[i] = std::norm(pole_c[i]);
    pole_w[i] = 2.0 * p.wavenumber * p.residue;
  }
  for (std::size_t n = 0; n < ys.size(); ++n) {
    const double y = ys[n];
    double ek0, xek1;
    internal::ScaledBesselK0K1(b * y, ek0, xek1);
    const double eb = std::exp(-b * y);
    // (y/b) K1(b y) = (b y) e^{by} K1(b y) e^{-by} / b^2.
    Complex sum = c_inf * (ek0 * eb);
    if (c2 != 0.0) sum += c_inf * c2 * (xek1 * eb / b2);
    if (c_deep != 0.0) sum += c_deep * (FastK0(b_d * y) - FastK0(b_e * y));
    if (!poles.empty()) {
      const double p_b = 0.5 * kPi * eb / b;
      const double p3_b = 0.25 * kPi * (1.0 + b * y) * eb / (b2 * b);
      for (std::size_t i = 0; i < poles.size(); ++i) {
        Complex c, kp2, w;
        double norm;
        if (i < np) {
          c = pole_c[i], kp2 = pole_kp2[i], w = pole_w[i], norm = pole_norm[i];
        } else {
          const GreensPole& p = poles[i];
          kp2 = p.wavenumber * p.wavenumber;
          c = PrincipalSqrt(Complex(kx * kx, 0.0) - kp2);
          norm = std::norm(c);
          w = 2.0 * p.wavenumber * p.residue;
        }
        // P(c) = (pi/2) e^{-c y} / c, written out (no library complex exp and division).
        const double mag = 0.5 * kPi * std::exp(-c.real() * y) / norm;
        const double ph = -c.imag() * y;
        const Complex p_c = mag * Complex(std::cos(ph), std::sin(ph)) * std::conj(c);
        sum += w * (p_c - p_b - (kp2 + a * a) * p3_b);
      }
    }
    out[n] = sum / kPi;
  }
}

}  // namespace railvib::soil
