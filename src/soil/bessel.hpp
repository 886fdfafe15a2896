// Bessel functions needed by the soil Green's functions (internal header).
//
//  - BesselJ0(x), real x >= 0: power series for x < 12 (Abramowitz & Stegun 9.1.12,
//    absolute error < 1e-12 there), Hankel's asymptotic expansion for x >= 12
//    (A&S 9.2.5, 9.2.9, 9.2.10) truncated after the (8x)^-9 term: absolute error
//    < 1e-9. The P and Q factors are exposed so that the table build can reuse
//    recurred phasors e^{ix} instead of calling sin/cos per pair.
//  - HankelH0Second(z), complex z with -pi < arg z <= 0 (Im z <= 0): H0^(2)(z) =
//    J0(z) - i Y0(z), series (A&S 9.1.12, 9.1.13) for |z| <= 12, asymptotic (A&S
//    9.2.8) beyond. Relative error ~1e-11 for |arg z| < 0.5.
//  - BesselK0K1(x), real x > 0: K0 and K1 by the trapezoidal rule on
//    K_n(x) = ∫_0^∞ exp(-x cosh t) cosh(n t) dt (A&S 9.6.24), step 0.1: the rule
//    converges like exp(-pi^2 / step), so the error is below 1e-15 relative.
//  - ScaledBesselK0K1(x), real x > 0: e^x K0(x) and x e^x K1(x), the fast form for the
//    mixed-domain transfer (greens_split.cpp): both are smooth in t = ln x, so they are
//    tabulated once (by BesselK0K1) at kScaledKStep in t over [kScaledKMinX, kScaledKMaxX]
//    and read by 4-point Lagrange interpolation (error ~ step^4/24 * max|f''''| ~ 1e-10
//    relative, tested against std::cyl_bessel_k); below the table the leading series
//    (A&S 9.6.13), above it Hankel's expansion (A&S 9.7.2) to the x^-6 term.
#pragma once

#include <cmath>
#include <complex>
#include <numbers>

namespace railvib::soil::internal {

inline constexpr double kAsymptoticThreshold = 12.0;  ///< switch series -> asymptotic for J0 [-]

/// Coefficients a_n of Hankel's expansion, a_n = prod_{m=1..n} (2m-1)^2 / (n! 8^n).
inline constexpr double kHankelA[10] = {
    1.0,
    1.0 / 8.0,
    9.0 / 128.0,
    225.0 / 3072.0,
    11025.0 / 98304.0,
    893025.0 / 3932160.0,
    108056025.0 / 188743680.0,
    18261468225.0 / 10569646080.0,
    4108830350625.0 / 676457349120.0,
    1187451971330625.0 / 48704929136640.0,
};

/// P0(x), Q0(x) of J0(x) = sqrt(2/(pi x)) (P0 cos(x - pi/4) - Q0 sin(x - pi/4)).
inline void HankelPQ(double inv_x, double& p, double& q) {
  const double u = inv_x * inv_x;
  p = 1.0 + u * (-kHankelA[2] + u * (kHankelA[4] + u * (-kHankelA[6] + u * kHankelA[8])));
  q = inv_x * (-kHankelA[1] + u * (kHankelA[3] + u * (-kHankelA[5] + u * (kHankelA[7] - u * kHankelA[9]))));
}

/// Power-series coefficients of J0 in t = x^2: (-1)^m / (4^m (m!)^2), m = 0 .. kJ0SeriesTerms-1.
/// 34 terms reach 1e-17 at x = 12 (A&S 9.1.12).
inline constexpr int kJ0SeriesTerms = 34;
struct J0SeriesTable {
  double c[kJ0SeriesTerms];
  constexpr J0SeriesTable() : c() {
    double v = 1.0;
    for (int m = 0; m < kJ0SeriesTerms; ++m) {
      c[m] = v;
      v *= -0.25 / ((m + 1.0) * (m + 1.0));
    }
  }
};
inline constexpr J0SeriesTable kJ0Series{};

/// J0(x) for real x >= 0 (see file comment for accuracy).
inline double BesselJ0(double x) {
  x = std::abs(x);
  if (x < kAsymptoticThreshold) {
    const double t = x * x;
    double sum = kJ0Series.c[kJ0SeriesTerms - 1];
    for (int m = kJ0SeriesTerms - 2; m >= 0; --m) sum = sum * t + kJ0Series.c[m];
    return sum;
  }
  double p, q;
  HankelPQ(1.0 / x, p, q);
  const double phase = x - 0.25 * std::numbers::pi;
  return std::sqrt(2.0 / (std::numbers::pi * x)) * (p * std::cos(phase) - q * std::sin(phase));
}

/// J1(x) for real x >= 0: series (A&S 9.1.10) for x < 12, Hankel's expansion (A&S 9.2.5,
/// mu = 4) through the x^-5 term beyond (absolute error < 3e-7 at x = 12, falling as x^-6.5).
/// Used only for the tail correction of the wavenumber integral.
inline double BesselJ1(double x) {
  if (x < kAsymptoticThreshold) {
    const double t = -0.25 * x * x;
    double term = 0.5 * x, sum = term;
    for (int m = 1; m < 40; ++m) {
      term *= t / (static_cast<double>(m) * (m + 1));
      sum += term;
      if (std::abs(term) < 1e-17) break;
    }
    return sum;
  }
  const double ix = 1.0 / x, u = ix * ix;
  const double p = 1.0 + u * (15.0 / 128.0 - u * (14175.0 / 98304.0));
  const double q = ix * (3.0 / 8.0 + u * (-315.0 / 3072.0 + u * (1091475.0 / 3932160.0)));
  const double phase = x - 0.75 * std::numbers::pi;
  return std::sqrt(2.0 / (std::numbers::pi * x)) * (p * std::cos(phase) - q * std::sin(phase));
}

/// H0^(2)(z) = J0(z) - i Y0(z) for Im z <= 0, z != 0.
inline std::complex<double> HankelH0Second(std::complex<double> z) {
  using C = std::complex<double>;
  constexpr double kPi = std::numbers::pi;
  constexpr double kEulerGamma = 0.57721566490153286061;
  if (std::abs(z) <= kAsymptoticThreshold) {
    const C t = -0.25 * z * z;  // (-z^2/4)
    C term = 1.0, j0 = 1.0, ysum = 0.0;
    double harmonic = 0.0;
    for (int m = 1; m < 60; ++m) {
      term *= t / (static_cast<double>(m) * m);
      harmonic += 1.0 / m;
      j0 += term;
      ysum -= harmonic * term;  // A&S 9.1.13: sum (-1)^{m+1} H_m (z^2/4)^m/(m!)^2
      if (std::abs(term) * (1.0 + harmonic) < 1e-17 * std::abs(j0)) break;
    }
    const C y0 = (2.0 / kPi) * ((std::log(0.5 * z) + kEulerGamma) * j0 + ysum);
    return j0 - C(0.0, 1.0) * y0;
  }
  // A&S 9.2.8 with P, Q of A&S 9.2.9-9.2.10 (complex argument), optimally truncated.
  const C inv8z = 1.0 / (8.0 * z);
  C p = 1.0, q = 0.0, term = 1.0;
  double last = 1.0;
  for (int n = 1; n < 60; ++n) {
    term *= (2.0 * n - 1.0) * (2.0 * n - 1.0) / static_cast<double>(n) * inv8z;
    const double mag = std::abs(term);
    if (mag > last || mag < 1e-17) break;
    last = mag;
    // P = 1 - t_2 + t_4 - ..., Q = -t_1 + t_3 - t_5 + ... (t_n = a_n / z^n).
    const int m = n / 2;
    if (n % 2 == 0) p += (m % 2 == 0 ? 1.0 : -1.0) * term;
    else q += (m % 2 == 0 ? -1.0 : 1.0) * term;
  }
  const C chi = z - 0.25 * kPi;
  return std::sqrt(2.0 / (kPi * z)) * std::exp(C(0.0, -1.0) * chi) * (p - C(0.0, 1.0) * q);
}

/// K0(x), K1(x) for real x > 0.
inline void BesselK0K1(double x, double& k0, double& k1) {
  constexpr double kStep = 0.1;
  // Integrand exp(-x cosh t) < 1e-17 * exp(-x) once x (cosh t - 1) > 40.
  const double t_max = std::acosh(1.0 + 40.0 / x);
  const int n = static_cast<int>(std::ceil(t_max / kStep));
  double s0 = 0.5 * std::exp(-x), s1 = 0.5 * std::exp(-x);
  for (int i = 1; i <= n; ++i) {
    const double t = i * kStep;
    const double ch = std::cosh(t);
    const double e = std::exp(-x * ch);
    s0 += e;
    s1 += e * ch;
  }
  k0 = kStep * s0;
  k1 = kStep * s1;
}

inline constexpr double kScaledKMinX = 1e-6;   ///< [-]
inline constexpr double kScaledKMaxX = 60.0;   ///< [-]
inline constexpr double kScaledKStep = 0.005;  ///< table step in ln x [-]

/// e^x K0(x) and x e^x K1(x) for real x > 0 (see the file comment for the accuracy).
void ScaledBesselK0K1(double x, double& ek0, double& xek1);

}  // namespace railvib::soil::internal
