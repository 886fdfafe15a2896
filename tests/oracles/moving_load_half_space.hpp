// Closed-form-based oracle: the steady surface response of a homogeneous viscoelastic
// half-space to a constant vertical point load moving along its surface, by direct
// wavenumber integration (written independently of src/soil: its own Lamb kernel, its own
// adaptive quadrature, std::cyl_bessel_k for the static transforms).
//
// Time convention e^{+i omega t}; displacement positive in the load direction (down).
// Material: mu* = mu (1 + i omega beta) (viscous, [Kouroussis2015] Table 4) or
// mu (1 + 2 i xi) (hysteretic); the same factor on lambda.
//
// Lamb's kernel (Lamb 1904; Kausel, Fundamental Solutions in Elastodynamics, 2006, ch. 10):
//   g(k, omega) = k_S^2 nu_P / (mu* D),  D = 4 k^2 nu_P nu_S - (2 k^2 - k_S^2)^2,
//   nu_c = sqrt(k^2 - k_c^2), Re nu_c >= 0, written as D = 4 k^2 (nu_P nu_S - k^2) +
//   k_S^2 (4 k^2 - k_S^2) with nu_P nu_S - k^2 = (k_P^2 k_S^2 - k^2 (k_P^2 + k_S^2)) /
//   (nu_P nu_S + k^2), free of the cancellation of the k^4 terms at large k.
// Mixed domain (a line load e^{-i k_x x} along x gives G~ e^{-i k_x x} at offset y):
//   G~(k_x, y, omega) = (1/pi) int_0^inf g(sqrt(k_x^2 + q^2), omega) cos(q y) dq,
// evaluated with the large-q terms C [ (q^2 + b^2)^{-1/2} + c2 (q^2 + b^2)^{-3/2} ]
// (b^2 = k_x^2 + a^2, C = (1 - nu)/mu*, a = Re k_S, c2 from g's 1/k^3 term) taken out and
// added back as (C/pi)[K0(b y) + c2 (y/b) K1(b y)]; the rest, O(q^-5), by adaptive
// 15-point Gauss-Kronrod with breakpoints at the branch points and the Rayleigh pole.
// Moving load. A unit load moving at v along y = 0, passing x = 0 at t = 0, gives at the
// receiver (0, y) the frequency-domain displacement U(omega) = (1/v) G~(omega/v, y, omega)
// (the load's spectrum is (1/v) e^{-i omega x/v}); the vertical velocity is
//   v_z(t) = (1/pi) Re int_0^inf i omega U(omega) e^{i omega t} d omega
//          = (v/pi) Re int_0^inf i k G~(k, y, k v) e^{i k v t} dk,
// integrated on graded then uniform Gauss-Legendre panels in k (resolving e^{ikvt} for
// |t| <= t_max) up to the evanescent decay of G~. Valid for v below the Rayleigh speed.
// Limits: v -> 0 gives Boussinesq's static field carried along, u(x, y) =
// (1 - nu) / (2 pi mu sqrt(x^2 + y^2)) (oracles/boussinesq.hpp); G~ inverted over k_x gives
// the point-load G(r, omega) of `railvib greens`. Both are tested (test_ground_transfer.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <vector>

#include "oracles/adaptive_quadrature.hpp"

namespace railvib::oracles {

struct HalfSpaceMaterial {
  double young_modulus = 0.0;    ///< E [Pa]
  double density = 0.0;          ///< rho [kg/m^3]
  double poisson_ratio = 0.0;    ///< nu [-]
  double viscous_damping = 0.0;  ///< beta [s]: E (1 + i omega beta)
  double hysteretic_damping_ratio = 0.0;  ///< xi [-]: E (1 + 2 i xi) (used if beta = 0)
};

class MovingLoadHalfSpace {
 public:
  using C = std::complex<double>;

  explicit MovingLoadHalfSpace(HalfSpaceMaterial m, double rel_tol = 1e-9) : m_(m), tol_(rel_tol) {}

  /// mu* [Pa] at omega.
  C ShearModulus(double omega) const {
    const double mu = m_.young_modulus / (2.0 * (1.0 + m_.poisson_ratio));
    const C f = m_.viscous_damping > 0.0 ? C(1.0, omega * m_.viscous_damping) : C(1.0, 2.0 * m_.hysteretic_damping_ratio);
    return mu * f;
  }
  /// Shear wave speed of the undamped material [m/s].
  double ShearSpeed() const { return std::sqrt(m_.young_modulus / (2.0 * (1.0 + m_.poisson_ratio)) / m_.density); }
  /// Rayleigh speed of the undamped material [m/s] (root of the Rayleigh equation by bisection).
  double RayleighSpeed() const {
    const double nu = m_.poisson_ratio, g2 = (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu));
    double lo = 0.5, hi = 1.0;
    for (int i = 0; i < 200; ++i) {
      const double x = 0.5 * (lo + hi), x2 = x * x;
      const double f = (2.0 - x2) * (2.0 - x2) - 4.0 * std::sqrt(1.0 - g2 * x2) * std::sqrt(1.0 - x2);
      (f < 0.0 ? lo : hi) = x;
    }
    return 0.5 * (lo + hi) * ShearSpeed();
  }

  /// Lamb's kernel g(k, omega) [m^3/N] at real k >= 0, omega > 0.
  C Kernel(double k, double omega) const {
    const Waves w = MakeWaves(omega);
    return KernelAt(k, w);
  }

  /// G~(k_x, y, omega) [m^2/N], y > 0, omega > 0, k_x real.
  C MixedGreens(double kx, double y, double omega) const {
    const Waves w = MakeWaves(omega);
    kx = std::abs(kx);
    const double a = w.ks.real();
    const double b = std::sqrt(kx * kx + a * a);
    const C closed = w.c_inf / std::numbers::pi *
                     (std::cyl_bessel_k(0.0, b * y) + w.c2 * (y / b) * std::cyl_bessel_k(1.0, b * y));
    auto f = [&](double q) {
      const double k = std::sqrt(kx * kx + q * q);
      const double s = q * q + b * b;
      const C rest = KernelAt(k, w) - w.c_inf / std::sqrt(s) * (1.0 + w.c2 / s);
      return rest * std::cos(q * y);
    };
    std::vector<double> breaks = {0.0};
    for (C kc : {w.kp, w.ks, w.kr})
      if (kc.real() > kx) breaks.push_back(std::sqrt(kc.real() * kc.real() - kx * kx));
    const double q_max = 30.0 * std::max(std::abs(w.ks), kx) + 30.0 / y;
    const int n_osc = static_cast<int>(std::ceil(q_max * y / std::numbers::pi));
    for (int i = 1; i <= n_osc; ++i) breaks.push_back(q_max * i / n_osc);
    std::sort(breaks.begin(), breaks.end());
    const double scale = std::abs(w.c_inf) * std::max(1.0, std::abs(closed) / std::abs(w.c_inf));
    C sum = 0.0;
    for (std::size_t i = 0; i + 1 < breaks.size(); ++i)
      if (breaks[i + 1] > breaks[i]) sum += IntegrateAdaptive(f, breaks[i], breaks[i + 1], tol_ * scale / breaks.size());
    return closed + sum / std::numbers::pi;
  }

  /// Vertical surface velocity v_z(t_i) [m/s per N] at (0, y) under a unit load moving at
  /// `speed` [m/s] along y = 0 and passing x = 0 at t = 0. @pre speed below the Rayleigh speed.
  std::vector<double> Velocity(double speed, double y, const std::vector<double>& t) const {
    double t_max = 0.0;
    for (double ti : t) t_max = std::max(t_max, std::abs(ti));
    const double cr = RayleighSpeed();
    const double k_max = 40.0 / (y * std::sqrt(std::max(1e-4, 1.0 - (speed / cr) * (speed / cr))));
    const double dk = std::min(std::numbers::pi / (4.0 * speed * std::max(t_max, y / speed)), k_max / 64.0);
    // Panels: geometric grading towards k = 0 (log singularity of G~ there), then uniform.
    std::vector<double> edges = {0.0};
    for (int i = 40; i >= 1; --i) edges.push_back(dk * std::pow(0.5, i));
    for (double e = dk; e < k_max + 0.5 * dk; e += dk) edges.push_back(e);
    static constexpr double kGx[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                      -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                      0.7966664774136267,  0.9602898564975363};
    static constexpr double kGw[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                      0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                      0.2223810344533745, 0.1012285362903763};
    std::vector<double> nodes, weights;
    std::vector<C> values;
    for (std::size_t p = 0; p + 1 < edges.size(); ++p) {
      const double a = edges[p], b = edges[p + 1], h = 0.5 * (b - a), c = 0.5 * (a + b);
      for (int i = 0; i < 8; ++i) {
        const double k = c + h * kGx[i];
        nodes.push_back(k);
        weights.push_back(h * kGw[i]);
        values.push_back(C(0.0, k) * MixedGreens(k, y, k * speed));
      }
    }
    std::vector<double> out(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) {
      C s = 0.0;
      for (std::size_t j = 0; j < nodes.size(); ++j) s += weights[j] * values[j] * std::polar(1.0, nodes[j] * speed * t[i]);
      out[i] = speed / std::numbers::pi * s.real();
    }
    return out;
  }

 private:
  struct Waves {
    C mu, kp, ks, kr, c_inf, c2;
  };
  Waves MakeWaves(double omega) const {
    Waves w;
    const double nu = m_.poisson_ratio;
    w.mu = ShearModulus(omega);
    const C lambda = w.mu * (2.0 * nu / (1.0 - 2.0 * nu));
    w.ks = std::sqrt(m_.density * omega * omega / w.mu);
    w.kp = std::sqrt(m_.density * omega * omega / (lambda + 2.0 * w.mu));
    w.kr = w.ks * (ShearSpeed() / RayleighSpeed());
    w.c_inf = (1.0 - nu) / w.mu;
    // g = (C/k)(1 + beta/k^2 + ...): beta = k_S^2 [-g2/2 + (1 - g2)/4 + 1/(2 (1 - g2))],
    // g2 = (k_P/k_S)^2; the subtraction C (q^2+b^2)^{-1/2}(1 + c2/(q^2+b^2)) matches it
    // to O(k^-5) with c2 = beta + a^2/2. (Any c2 is exact: it only speeds convergence.)
    const double g2 = (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu));
    const C beta = w.ks * w.ks * (-0.5 * g2 + 0.25 * (1.0 - g2) + 0.5 / (1.0 - g2));
    w.c2 = beta + 0.5 * w.ks.real() * w.ks.real();
    return w;
  }
  static C Nu(double k, C kc) {
    C n = std::sqrt(C(k * k, 0.0) - kc * kc);
    if (n.real() < 0.0) n = -n;
    return n;
  }
  C KernelAt(double k, const Waves& w) const {
    const C nup = Nu(k, w.kp), nus = Nu(k, w.ks);
    const C kp2 = w.kp * w.kp, ks2 = w.ks * w.ks;
    const double k2 = k * k;
    const C d = 4.0 * k2 * (kp2 * ks2 - k2 * (kp2 + ks2)) / (nup * nus + k2) + ks2 * (4.0 * k2 - ks2);
    return ks2 * nup / (w.mu * d);
  }

  HalfSpaceMaterial m_;
  double tol_;
};

}  // namespace railvib::oracles
