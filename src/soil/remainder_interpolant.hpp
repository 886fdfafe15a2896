// A piecewise Chebyshev interpolant of a layered soil's kernel remainder h(k) = g(k) - s(k)
// on the real wavenumber axis at one frequency (internal header; docs/ground-transfer.md,
// "Layered soils", Speed).
//
// Once the trapped poles are in the split s, h is smooth on the real axis but for the
// half-space's square-root branch points at Re k_P and Re k_S (complex by material
// damping, so only nearly singular) and whatever narrow features the pole search left in
// it. Every q-integral of the moving-load transfer, every alias, seat and receiver at one
// frequency, and the Hankel plan of the remainder table evaluate the same h(k), which costs
// about 20 times the half-space's closed form per call (layered_kernel.hpp). This
// interpolant is built once per frequency from one adaptive scan and evaluated instead.
//
// Construction on [0, k_top]:
//   - breakpoints at 0, the half-space's Re k_P and Re k_S (square-root maps k = a + (b-a)u^2
//     or k = b - (b-a)u^2 cluster the panel's nodes there, so h is smooth in u), every
//     layer's Re k_P and Re k_S and the poles' Re k_p; panels no wider than `max_width`
//     up to twice the last breakpoint, then geometric panels (ratio kGeometricRatio);
//   - on each panel, kNodes values at the Chebyshev points of the first kind (in u for a
//     mapped panel), their Chebyshev coefficients, and two checks: the last two
//     coefficients and the error at the panel's centre (not a node) against the direct h
//     must be <= tol = max(kRelTol, kRoundOff (1 + (k/k_ref)^2)) max |g| over the panel's
//     nodes, the second term the layered kernel's own round-off (P/SV basis,
//     layered_kernel.hpp); otherwise the panel is bisected (a mapped panel keeps its
//     mapped quarter), to a depth of kMaxDepth;
//   - more than kMaxPanels panels: the build gives up (ok() false) and callers evaluate h
//     directly.
// Beyond k_top callers evaluate h directly.
#pragma once

#include <array>
#include <functional>
#include <vector>

#include "railvib/core/types.hpp"

namespace railvib::soil::internal {

class RemainderInterpolant {
 public:
  static constexpr int kNodes = 16;              ///< Chebyshev nodes per panel [-]
  static constexpr double kRelTol = 1e-10;       ///< error relative to max |g| on a panel [-]
  static constexpr double kRoundOff = 1e-12;     ///< the layered kernel's relative round-off [-]
  static constexpr double kGeometricRatio = 1.5; ///< panel b / a beyond the breakpoints [-]
  static constexpr int kMaxDepth = 30;           ///< bisections per initial panel [-]
  static constexpr int kMaxPanels = 2000;        ///< beyond: no interpolant (typical: 40-90) [-]

  /// A breakpoint of h; `singular` = a square-root branch point (mapped panels on each side).
  struct Breakpoint {
    double k;
    bool singular;
  };

  /// h(k) and |g(k)| (the scale of the kernel's round-off) at real k >= 0.
  using Sample = std::function<void(double k, Complex& h, double& g_abs)>;

  /// Builds on [0, k_top]. @param k_ref the smallest |k_S| of the materials [rad/m] (the
  /// round-off grows like (k/k_ref)^2). @param max_width widest panel below twice the last
  /// breakpoint [rad/m].
  RemainderInterpolant(const Sample& sample, std::vector<Breakpoint> breakpoints, double k_top, double k_ref,
                       double max_width);

  bool ok() const { return ok_; }
  double k_top() const { return k_top_; }
  std::size_t num_panels() const { return panels_.size(); }
  /// h(k) for 0 <= k <= k_top (requires ok()).
  Complex operator()(double k) const;
  /// The same, with the panel looked up first at `hint` (the panel of the previous call,
  /// updated): O(1) for k in order, as along a quadrature panel; the same value.
  Complex operator()(double k, std::size_t& hint) const;

 private:
  struct Panel {
    double a, b;
    int sing;  ///< -1: branch point at a, +1: at b, 0: none
    std::array<Complex, kNodes> c;
  };
  bool Fit(const Sample& sample, Panel& p) const;
  Complex At(std::size_t i, double k) const;
  void Refine(const Sample& sample, double a, double b, int sing, int depth);

  std::vector<Panel> panels_;  ///< sorted, contiguous from 0 to k_top
  std::vector<double> ends_;   ///< panels_[i].b
  double k_top_ = 0.0, k_ref_ = 1.0;
  bool ok_ = true;
};

}  // namespace railvib::soil::internal
