// Adaptive Gauss-Kronrod quadrature (7/15 points) of a complex function on [a, b], for
// the oracles and the tests that check closed forms by direct integration. Nodes and
// weights of the Kronrod extension of the 7-point Gauss rule (Kronrod 1965; the values
// as tabulated in Piessens et al., QUADPACK, 1983). The interval with the largest
// |K15 - G7| is bisected until the summed estimate is below `tol` (absolute) or
// `max_intervals` intervals are in use.
#pragma once

#include <cmath>
#include <complex>
#include <functional>
#include <queue>

namespace railvib::oracles {

inline std::complex<double> IntegrateAdaptive(const std::function<std::complex<double>(double)>& f, double a,
                                              double b, double tol, int max_intervals = 2000) {
  using C = std::complex<double>;
  static constexpr double xk[8] = {0.991455371120812639, 0.949107912342758525, 0.864864423359769073,
                                   0.741531185599394440, 0.586087235467691130, 0.405845151377397167,
                                   0.207784955007898468, 0.0};
  static constexpr double wk[8] = {0.022935322010529225, 0.063092092629978553, 0.104790010322250184,
                                   0.140653259715525919, 0.169004726639267903, 0.190350578064785410,
                                   0.204432940075298892, 0.209482141084727828};
  static constexpr double wg[4] = {0.129484966168869693, 0.279705391489276668, 0.381830050505118945,
                                   0.417959183673469388};
  struct Piece {
    double a, b;
    C value;
    double error;
    bool operator<(const Piece& o) const { return error < o.error; }
  };
  auto rule = [&](double lo, double hi) {
    const double c = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
    const C fc = f(c);
    C k = wk[7] * fc, g = wg[3] * fc;
    for (int i = 0; i < 7; ++i) {
      const C s = f(c - h * xk[i]) + f(c + h * xk[i]);
      k += wk[i] * s;
      if (i % 2 == 1) g += wg[i / 2] * s;
    }
    return Piece{lo, hi, k * h, std::abs((k - g) * h)};
  };
  std::priority_queue<Piece> heap;
  const Piece first = rule(a, b);
  C total = first.value;
  double error = first.error;
  heap.push(first);
  for (int n = 1; error > tol && n < max_intervals; ++n) {
    const Piece worst = heap.top();
    heap.pop();
    const double m = 0.5 * (worst.a + worst.b);
    const Piece l = rule(worst.a, m), r = rule(m, worst.b);
    total += l.value + r.value - worst.value;
    error += l.error + r.error - worst.error;
    heap.push(l);
    heap.push(r);
  }
  return total;
}

}  // namespace railvib::oracles
