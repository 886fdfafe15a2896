// Piecewise Chebyshev interpolant of the layered kernel's remainder; see
// remainder_interpolant.hpp.
#include "remainder_interpolant.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

namespace railvib::soil::internal {
namespace {

constexpr int kN = RemainderInterpolant::kNodes;

struct ChebTables {
  std::array<double, kN> t;            ///< nodes cos(pi (j + 1/2) / n) in [-1, 1]
  std::array<std::array<double, kN>, kN> cos_mj;  ///< cos(pi m (j + 1/2) / n)
  ChebTables() {
    for (int j = 0; j < kN; ++j) t[j] = std::cos(std::numbers::pi * (j + 0.5) / kN);
    for (int m = 0; m < kN; ++m)
      for (int j = 0; j < kN; ++j) cos_mj[m][j] = std::cos(std::numbers::pi * m * (j + 0.5) / kN);
  }
};
const ChebTables& Tables() {
  static const ChebTables t;
  return t;
}

/// k of the panel at t in [-1, 1] (u = (t + 1)/2 on a mapped panel).
double KAt(double a, double b, int sing, double t) {
  const double len = b - a;
  if (sing == 0) return a + 0.5 * len * (t + 1.0);
  const double u = 0.5 * (t + 1.0);
  return sing < 0 ? a + len * u * u : b - len * u * u;
}

/// (re, im) as one two-lane vector (GCC/Clang vector extension).
using Pair = double __attribute__((vector_size(16)));

/// sum_m c_m T_m(t) by Clenshaw's recurrence, on (re, im) pairs: the same operations per
/// component as on std::complex (whose real-times-complex products the compiler left scalar).
template <class C>
Complex Clenshaw(const C& c, double t) {
  auto load = [&](int m) {
    Pair v;
    std::memcpy(&v, &c[m], sizeof v);
    return v;
  };
  Pair b1 = {0.0, 0.0}, b2 = {0.0, 0.0};
  const double t2s = 2.0 * t;
  const Pair t2 = {t2s, t2s}, tt = {t, t};
  for (int m = kN - 1; m >= 1; --m) {
    const Pair b0 = t2 * b1 - b2 + load(m);
    b2 = b1;
    b1 = b0;
  }
  const Pair r = load(0) + tt * b1 - b2;
  return {r[0], r[1]};
}

}  // namespace

RemainderInterpolant::RemainderInterpolant(const Sample& sample, std::vector<Breakpoint> bp, double k_top,
                                           double k_ref, double max_width)
    : k_top_(k_top), k_ref_(k_ref > 0.0 ? k_ref : 1.0) {
  if (!(k_top > 0.0) || !(max_width > 0.0)) {
    ok_ = false;
    return;
  }
  bp.push_back({0.0, false});
  std::erase_if(bp, [&](const Breakpoint& p) { return !(p.k >= 0.0 && p.k < k_top); });
  std::sort(bp.begin(), bp.end(), [](const Breakpoint& x, const Breakpoint& y) { return x.k < y.k; });
  // Merge coincident breakpoints (singular wins).
  std::vector<Breakpoint> merged;
  for (const Breakpoint& p : bp) {
    if (!merged.empty() && p.k == merged.back().k) {
      merged.back().singular = merged.back().singular || p.singular;
      continue;
    }
    merged.push_back(p);
  }
  const double uniform_end = std::min(k_top, std::max(2.0 * merged.back().k, merged.back().k + max_width));
  merged.push_back({uniform_end, false});
  for (std::size_t i = 0; i + 1 < merged.size() && ok_; ++i) {
    const double a = merged[i].k, b = merged[i + 1].k;
    if (!(b > a)) continue;
    const bool sa = merged[i].singular, sb = merged[i + 1].singular;
    int n = std::max(1, static_cast<int>(std::ceil((b - a) / max_width)));
    if (sa && sb) n = std::max(n, 2);
    const double w = (b - a) / n;
    for (int j = 0; j < n && ok_; ++j) {
      const double pa = a + j * w, pb = j == n - 1 ? b : a + (j + 1) * w;
      const int sing = (j == 0 && sa) ? -1 : (j == n - 1 && sb) ? +1 : 0;
      Refine(sample, pa, pb, sing, 0);
    }
  }
  for (double a = uniform_end; a < k_top && ok_;) {
    const double b = std::min(k_top, kGeometricRatio * a);
    Refine(sample, a, b, 0, 0);
    a = b;
  }
  if (!ok_) {
    panels_.clear();
    return;
  }
  ends_.reserve(panels_.size());
  for (const Panel& p : panels_) ends_.push_back(p.b);
}

bool RemainderInterpolant::Fit(const Sample& sample, Panel& p) const {
  const ChebTables& tab = Tables();
  std::array<Complex, kN> f;
  double scale = 0.0;
  for (int j = 0; j < kN; ++j) {
    double g_abs = 0.0;
    sample(KAt(p.a, p.b, p.sing, tab.t[j]), f[j], g_abs);
    scale = std::max(scale, g_abs);
  }
  for (int m = 0; m < kN; ++m) {
    Complex c = 0.0;
    for (int j = 0; j < kN; ++j) c += f[j] * tab.cos_mj[m][j];
    p.c[m] = c * (2.0 / kN);
  }
  p.c[0] *= 0.5;
  // The centre t = 0 is not a node (kN even): the interpolant against the direct h there.
  Complex h_mid;
  double g_mid = 0.0;
  sample(KAt(p.a, p.b, p.sing, 0.0), h_mid, g_mid);
  scale = std::max(scale, g_mid);
  const double cond = 1.0 + (p.b / k_ref_) * (p.b / k_ref_);
  const double tol = std::max(kRelTol, kRoundOff * cond) * scale;
  const double tail = std::abs(p.c[kN - 1]) + std::abs(p.c[kN - 2]);
  const double mid = std::abs(Clenshaw(p.c, 0.0) - h_mid);
  return std::isfinite(tail) && std::isfinite(mid) && tail <= tol && mid <= tol;
}

void RemainderInterpolant::Refine(const Sample& sample, double a, double b, int sing, int depth) {
  if (!ok_) return;
  Panel p{a, b, sing, {}};
  const bool fits = Fit(sample, p);
  if (fits || depth >= kMaxDepth) {
    if (!fits && !(std::isfinite(std::abs(p.c[0])))) ok_ = false;
    panels_.push_back(p);
    if (panels_.size() > static_cast<std::size_t>(kMaxPanels)) ok_ = false;
    return;
  }
  if (panels_.size() + 2 > static_cast<std::size_t>(kMaxPanels)) {
    ok_ = false;
    return;
  }
  const double len = b - a;
  if (sing == 0) {
    const double m = 0.5 * (a + b);
    Refine(sample, a, m, 0, depth + 1);
    Refine(sample, m, b, 0, depth + 1);
  } else if (sing < 0) {  // u = 1/2 of the map: the singular quarter stays mapped
    const double m = a + 0.25 * len;
    Refine(sample, a, m, -1, depth + 1);
    Refine(sample, m, b, 0, depth + 1);
  } else {
    const double m = b - 0.25 * len;
    Refine(sample, a, m, 0, depth + 1);
    Refine(sample, m, b, +1, depth + 1);
  }
}

Complex RemainderInterpolant::operator()(double k) const {
  std::size_t i = static_cast<std::size_t>(std::upper_bound(ends_.begin(), ends_.end(), k) - ends_.begin());
  if (i >= panels_.size()) i = panels_.size() - 1;
  return At(i, k);
}

Complex RemainderInterpolant::operator()(double k, std::size_t& hint) const {
  // The panel upper_bound would find: the first with b > k (the last one beyond k_top).
  std::size_t i = hint;
  const std::size_t n = panels_.size();
  auto is_it = [&](std::size_t j) { return j < n && (ends_[j] > k || j == n - 1) && (j == 0 || ends_[j - 1] <= k); };
  if (!is_it(i)) {
    if (is_it(i + 1)) {
      ++i;
    } else {
      i = static_cast<std::size_t>(std::upper_bound(ends_.begin(), ends_.end(), k) - ends_.begin());
      if (i >= n) i = n - 1;
    }
  }
  hint = i;
  return At(i, k);
}

Complex RemainderInterpolant::At(std::size_t i, double k) const {
  const Panel& p = panels_[i];
  const double len = p.b - p.a;
  double t;
  if (p.sing == 0) {
    t = 2.0 * (k - p.a) / len - 1.0;
  } else {
    const double x = p.sing < 0 ? (k - p.a) / len : (p.b - k) / len;
    t = 2.0 * std::sqrt(std::max(x, 0.0)) - 1.0;
  }
  return Clenshaw(p.c, std::clamp(t, -1.0, 1.0));
}

}  // namespace railvib::soil::internal
