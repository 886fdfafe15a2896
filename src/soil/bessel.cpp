// Tabulated scaled modified Bessel functions; see bessel.hpp.
#include "bessel.hpp"

#include <cmath>
#include <vector>

namespace railvib::soil::internal {
namespace {

struct ScaledKTable {
  double t0 = 0.0, inv_step = 0.0;
  int n = 0;
  std::vector<double> ek0, xek1;  // at t_i = t0 + i step
  ScaledKTable() {
    t0 = std::log(kScaledKMinX);
    const double t1 = std::log(kScaledKMaxX);
    // Two nodes beyond each end keep the 4-point stencil inside the table.
    n = static_cast<int>(std::ceil((t1 - t0) / kScaledKStep)) + 4;
    t0 -= 2.0 * kScaledKStep;
    inv_step = 1.0 / kScaledKStep;
    ek0.resize(n);
    xek1.resize(n);
    for (int i = 0; i < n; ++i) {
      const double x = std::exp(t0 + i * kScaledKStep);
      double k0, k1;
      BesselK0K1(x, k0, k1);
      const double ex = std::exp(x);
      ek0[i] = ex * k0;
      xek1[i] = x * ex * k1;
    }
  }
};

const ScaledKTable& Table() {
  static const ScaledKTable t;
  return t;
}

}  // namespace

void ScaledBesselK0K1(double x, double& ek0, double& xek1) {
  constexpr double kEulerGamma = 0.57721566490153286061;
  if (x < kScaledKMinX) {  // A&S 9.6.13: K0 ~ -ln(x/2) - gamma, x K1 ~ 1, times e^x ~ 1 + x
    ek0 = (1.0 + x) * (-std::log(0.5 * x) - kEulerGamma);
    xek1 = 1.0 + x;
    return;
  }
  if (x > kScaledKMaxX) {  // A&S 9.7.2: e^x K_nu(x) ~ sqrt(pi/(2x)) sum_k a_k(nu) x^-k
    const double s = std::sqrt(0.5 * std::numbers::pi / x);
    double t0 = 1.0, t1 = 1.0, p0 = 1.0, p1 = 1.0;
    for (int k = 1; k <= 6; ++k) {
      const double odd = (2.0 * k - 1.0) * (2.0 * k - 1.0);
      t0 *= (0.0 - odd) / (k * 8.0 * x);
      t1 *= (4.0 - odd) / (k * 8.0 * x);
      p0 += t0;
      p1 += t1;
    }
    ek0 = s * p0;
    xek1 = x * s * p1;
    return;
  }
  const ScaledKTable& tab = Table();
  const double u = (std::log(x) - tab.t0) * tab.inv_step;
  const int i = static_cast<int>(u);  // in [2, n - 3] for x inside the table range
  const double t = u - i;
  const double w0 = -t * (t - 1.0) * (t - 2.0) / 6.0, w1 = (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0;
  const double w2 = -(t + 1.0) * t * (t - 2.0) / 2.0, w3 = (t + 1.0) * t * (t - 1.0) / 6.0;
  ek0 = w0 * tab.ek0[i - 1] + w1 * tab.ek0[i] + w2 * tab.ek0[i + 1] + w3 * tab.ek0[i + 2];
  xek1 = w0 * tab.xek1[i - 1] + w1 * tab.xek1[i] + w2 * tab.xek1[i + 1] + w3 * tab.xek1[i + 2];
}

}  // namespace railvib::soil::internal
