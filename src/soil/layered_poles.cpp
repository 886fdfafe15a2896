// Trapped surface-wave poles of the layered kernel; see layered_poles.hpp.
#include "layered_poles.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace railvib::soil::internal {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kStepPerWidth = 1.0 / 3; ///< grid step in peak widths [-]
constexpr int kMaxGridPoints = 4000;      ///< grid size cap (very light damping) [-]
constexpr int kMaxNewton = 40;            ///< Newton iterations per pole [-]
/// |dk| / |k| at convergence [-]. Near a pole f = 1/g carries the kernel's round-off
/// (about 1e-12 |g|, layered_kernel.hpp), so Newton's last steps jitter at about 1e-12 |k|:
/// a test at that level (it was 1e-13) passes or fails by chance, and one frequency
/// evaluated twice, one ulp apart (the Green's table's split and the ground transfer's),
/// kept a pole in one split and lost it in the other. The split is exact for any k_p, so
/// 1e-10 (the pole then within about 1e-12 |k|: Newton's rate with the central
/// difference is about 1e-6 a step) costs nothing in accuracy.
constexpr double kNewtonTol = 1e-10;
constexpr double kMaxWander = 8.0;        ///< |k_p - start| in start widths [-]
constexpr int kCirclePoints = 32;         ///< trapezoidal nodes of the residue integral [-]
constexpr double kBranchClearance = 0.5;  ///< circle radius / distance to k_S,hs, at most [-]

}  // namespace

std::vector<GreensPole> FindTrappedPoles(const std::vector<LayerMaterial>& layers,
                                         const ComplexMaterial& half_space,
                                         const std::vector<double>& rayleigh_ratios) {
  std::vector<GreensPole> poles;
  const double k_lo = half_space.ks.real();
  if (!(k_lo > 0.0)) return poles;
  double k_hi = 0.0, rel_width = 1.0;
  for (std::size_t m = 0; m <= layers.size(); ++m) {
    const ComplexMaterial& mat = m < layers.size() ? layers[m].m : half_space;
    const double ratio = m < rayleigh_ratios.size() ? rayleigh_ratios[m] : 1.0;
    k_hi = std::max(k_hi, ratio * mat.ks.real());
    rel_width = std::min(rel_width, std::abs(mat.ks.imag()) / mat.ks.real());
  }
  k_hi *= kPoleSearchMargin;
  if (!(k_hi > k_lo) || !(rel_width > 0.0)) return poles;
  const double span = std::log(k_hi / k_lo);
  const int n = std::clamp(static_cast<int>(std::ceil(span / (kStepPerWidth * rel_width))), 8, kMaxGridPoints);
  const double ratio = std::exp(span / n);

  auto g_real = [&](double k) { return LayeredSurfaceFlexibility(k, layers, half_space); };
  auto f = [&](Complex k) { return 1.0 / LayeredSurfaceFlexibility(k, layers, half_space); };

  std::vector<double> k(n + 1), a(n + 1);
  for (int i = 0; i <= n; ++i) {
    k[i] = k_lo * std::pow(ratio, i);
    a[i] = std::norm(g_real(k[i]));
  }
  for (int i = 1; i < n; ++i) {
    if (!(a[i] > a[i - 1] && a[i] >= a[i + 1])) continue;
    // 1/|g|^2 through the three points: c (k - x)^2 + m, with Im k_p^2 = m / c.
    const double x0 = k[i - 1], x1 = k[i], x2 = k[i + 1];
    const double y0 = 1.0 / a[i - 1], y1 = 1.0 / a[i], y2 = 1.0 / a[i + 1];
    const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1);
    const double c = (d12 - d01) / (x2 - x0);
    const double step = x2 - x0;
    double x = x1, b = step;
    if (c > 0.0) {
      x = 0.5 * (x0 + x1) - d01 / (2.0 * c);
      x = std::clamp(x, x0, x2);
      const double m = y1 - c * (x1 - x) * (x1 - x);
      if (m > 0.0) b = std::clamp(std::sqrt(m / c), 0.05 * step, 20.0 * step);
    }
    const Complex start(x, -b);
    Complex kp = start;
    bool converged = false;
    for (int it = 0; it < kMaxNewton; ++it) {
      const double h = 1e-3 * std::max(std::abs(kp.imag()), 1e-6 * std::abs(kp));
      const Complex fp = (f(kp + h) - f(kp - h)) / (2.0 * h);
      const Complex dk = f(kp) / fp;
      if (!std::isfinite(dk.real()) || !std::isfinite(dk.imag())) break;
      kp -= dk;
      if (std::abs(dk) <= kNewtonTol * std::abs(kp)) {
        converged = true;
        break;
      }
    }
    // Newton's f = 1/g is nearly linear over many peak widths, so it converges from the
    // grid's maximum even when the grid is coarser than the peak (very light damping).
    if (!converged || !(kp.imag() < 0.0) || std::abs(kp - start) > std::max(kMaxWander * b, 2.0 * step)) continue;
    // The half-space's branch cuts run left of Re k_S,hs: a pole right of it is on the
    // proper sheet, and the circle stays clear of the cut.
    if (!(kp.real() > half_space.ks.real())) continue;
    const double radius = std::min(0.5 * std::abs(kp.imag()), kBranchClearance * std::abs(kp - half_space.ks));
    bool duplicate = false;
    for (const GreensPole& p : poles) duplicate = duplicate || std::abs(p.wavenumber - kp) < 1e-8 * std::abs(kp);
    if (duplicate) continue;
    // rho = (1/2 pi i) \oint g dk = mean over the circle of g(k) (k - k_p).
    Complex rho = 0.0;
    for (int j = 0; j < kCirclePoints; ++j) {
      const Complex z = std::polar(radius, 2.0 * kPi * j / kCirclePoints);
      rho += LayeredSurfaceFlexibility(kp + z, layers, half_space) * z;
    }
    rho /= static_cast<double>(kCirclePoints);
    if (!std::isfinite(rho.real()) || !std::isfinite(rho.imag())) continue;
    poles.push_back({kp, rho});
  }
  std::sort(poles.begin(), poles.end(),
            [](const GreensPole& p, const GreensPole& q) { return p.wavenumber.real() < q.wavenumber.real(); });
  return poles;
}

}  // namespace railvib::soil::internal
