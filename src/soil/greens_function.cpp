// Surface vertical Green's function by wavenumber integration; see greens_function.hpp
// for the formulation, the subtractions and the error control.
#include "railvib/soil/greens_function.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <sstream>

#include "bessel.hpp"
#include "layered_kernel.hpp"
#include "layered_poles.hpp"
#include "remainder_interpolant.hpp"
#include "uniform_hankel_sum.hpp"
#include "railvib/core/error.hpp"
#include "railvib/soil/greens_split.hpp"

namespace railvib::soil {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// Gauss-Legendre nodes and weights on [0, 1] (Newton on P_n, Golub-Welsch accuracy).
struct GaussRule {
  std::vector<double> x, w;
};

// MixedRemainder's wide panels (its smooth regime, k_x beyond every wave): nodes per
// panel, the panel's largest phase W y [rad] (n > W y / 2 + 15) and how far beyond the
// slowest wave's wavenumber k_x must lie [-] for the integrand to count as smooth.
constexpr int kWideGaussPoints = 48;
constexpr double kWidePanelPhase = 60.0;
constexpr double kSmoothMargin = 1.02;
// MixedRemainder's upper end Q, in units of max(k_x, the largest Re k_S) [-]: beyond it the
// two-term integration-by-parts tail (error O(h(Q) (5/Q)^2 / y^3)). A layered soil's is
// lower (its q nodes cost the interpolant; measured on the test site: halving it from 12
// moves the screening's PPV by < 1e-9, docs/ground-transfer.md).
constexpr double kQMaxOverKs = 12.0;
constexpr double kLayeredQMaxOverKs = 6.0;
// The remainder interpolant of a layered soil (remainder_interpolant.hpp): its widest
// panel below the breakpoints, in units of the largest Re k_S [-], and its upper end beyond
// the table's largest cutoff (max_cutoff_over_ks Re k_S, or 40 / h_min) [-].
constexpr double kInterpWidthOverKs = 0.1;
constexpr double kInterpTopMargin = 1.5;
// Two angular frequencies within this relative distance share their trapped poles and
// remainder interpolant (2 pi (k df) and (2 pi df) k differ in the last bit) [-].
constexpr double kSameOmega = 1e-12;

/// The entry of `memo` at omega (within kSameOmega), or nullptr.
template <class V>
const V* FindOmega(const std::map<double, V>& memo, double omega) {
  auto it = memo.lower_bound(omega * (1.0 - kSameOmega));
  if (it != memo.end() && it->first <= omega * (1.0 + kSameOmega)) return &it->second;
  return nullptr;
}

GaussRule MakeGaussRule(int n) {
  GaussRule g;
  g.x.resize(n);
  g.w.resize(n);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int j = 2; j <= n; ++j) {
        const double p2 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p0) / j;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    g.x[n - 1 - i] = 0.5 * (1.0 + z);
    g.w[n - 1 - i] = 1.0 / ((1.0 - z * z) * dp * dp);  // = 2/((1-z^2)P'^2) / 2
  }
  return g;
}

/// A quadrature panel [a, b]; `sing` = -1 (+1) maps k = a + (b-a)u^2 (k = b - (b-a)u^2)
/// to cluster nodes at a square-root branch point at a (b).
struct Panel {
  double a, b;
  int sing;
};

/// Nodes k_j and coefficients c_j = w_j k_j h(k_j) of the remainder integral.
struct Plan {
  std::vector<double> k;
  std::vector<Complex> c;
  double cutoff{};      ///< K [rad/m]
  Complex h_cut{};      ///< h(K) [m^3/N]
  Complex dh_cut{};     ///< h'(K) [m^4/N]

  /// Two integration-by-parts terms of the truncated tail ∫_K^∞ h J0(k r) k dk
  /// = -h(K) K J1(K r)/r - K h'(K) J0(K r)/r^2 + O(h K^2 (K r)^{-7/2}); used for K r >= 12,
  /// where the expansion is asymptotic.
  Complex Tail(double r) const {
    const double x = cutoff * r;
    if (x < internal::kAsymptoticThreshold) return 0.0;
    return -h_cut * cutoff * internal::BesselJ1(x) / r - cutoff * dh_cut * internal::BesselJ0(x) / (r * r);
  }
};

}  // namespace

ComplexMaterial MakeComplexMaterial(const SoilLayerParams& layer, const std::string& damping_model,
                                    double omega) {
  ComplexMaterial m;
  const double mu = ShearModulus(layer);
  const double nu = layer.poisson_ratio;
  const double lambda = 2.0 * mu * nu / (1.0 - 2.0 * nu);
  const Complex factor = damping_model == "hysteretic"
                             ? Complex(1.0, 2.0 * layer.hysteretic_damping_ratio)
                             : Complex(1.0, omega * layer.viscous_damping);
  m.mu = mu * factor;
  m.lambda = lambda * factor;
  m.density = layer.density;
  m.poisson_ratio = nu;
  // sqrt of a number with Im <= 0 has Im <= 0 (principal branch).
  m.ks = std::sqrt(layer.density * omega * omega / m.mu);
  m.kp = std::sqrt(layer.density * omega * omega / (m.lambda + 2.0 * m.mu));
  if (omega == 0.0) m.ks = m.kp = 0.0;
  return m;
}

double RayleighSlownessRatio(double nu) {
  // x = c_R / c_S solves (2 - x^2)^2 = 4 sqrt(1 - g2 x^2) sqrt(1 - x^2), g2 = c_S^2/c_P^2.
  const double g2 = (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu));
  auto f = [g2](double x) {
    const double x2 = x * x;
    return (2.0 - x2) * (2.0 - x2) - 4.0 * std::sqrt(1.0 - g2 * x2) * std::sqrt(1.0 - x2);
  };
  double lo = 0.6, hi = 1.0;  // f(0.6) < 0 < f(1) for 0 <= nu < 0.5
  for (int i = 0; i < 200 && hi - lo > 1e-16; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < 0.0 ? lo : hi) = mid;
  }
  return 1.0 / (0.5 * (lo + hi));
}

struct GreensFunction::Impl {
  SoilParams soil;
  GreensSettings opt;
  GaussRule gauss;
  GaussRule gauss_wide;         ///< MixedRemainder's rule for wide panels of a smooth integrand
  double rayleigh_ratio = 1.0;  ///< k_R / k_S of the top material
  std::vector<double> rayleigh_ratios;  ///< k_R / k_S of the layers, then the half-space
  // The trapped poles of a layered soil per angular frequency (their search costs a scan of
  // the kernel; every call at that frequency needs the same poles).
  mutable std::mutex pole_mutex;
  mutable std::map<double, std::vector<GreensPole>> pole_memo;
  // The remainder interpolant of a layered soil per angular frequency (one scan of the
  // kernel serves every q-integral, alias, receiver and the Hankel plans at that frequency).
  mutable std::mutex interp_mutex;
  mutable std::map<double, std::shared_ptr<const internal::RemainderInterpolant>> interp_memo;

  std::vector<GreensPole> TrappedPoles(double omega, const std::vector<internal::LayerMaterial>& layers,
                                       const ComplexMaterial& half_space) const {
    {
      std::lock_guard lock(pole_mutex);
      if (const auto* p = FindOmega(pole_memo, omega)) return *p;
    }
    std::vector<GreensPole> p = internal::FindTrappedPoles(layers, half_space, rayleigh_ratios);
    std::lock_guard lock(pole_mutex);
    if (const auto* q = FindOmega(pole_memo, omega)) return *q;
    return pole_memo.emplace(omega, std::move(p)).first->second;
  }

  struct Frequency {
    double omega;
    std::vector<internal::LayerMaterial> layers;
    ComplexMaterial half_space;
    const ComplexMaterial& top() const { return layers.empty() ? half_space : layers.front().m; }
    double max_ks_re = 0.0;
    double min_ks_abs = 0.0;  ///< smallest |k_S| of all materials [rad/m]
    double max_kr_re = 0.0;   ///< largest Re k_R = (k_R/k_S) Re k_S of all materials [rad/m]
    GreensSplit sub;
    /// Layered soils: the remainder interpolant, fetched on first use (Impl::Interp).
    mutable std::shared_ptr<const internal::RemainderInterpolant> interp;
    mutable bool interp_fetched = false;
  };

  /// The remainder interpolant of f (layered soils; nullptr for a half-space or when its
  /// build gave up), built on the first call at this frequency.
  const internal::RemainderInterpolant* Interp(const Frequency& f) const {
    if (f.layers.empty()) return nullptr;
    if (!f.interp_fetched) {
      f.interp_fetched = true;
      {
        std::lock_guard lock(interp_mutex);
        if (const auto* p = FindOmega(interp_memo, f.omega)) f.interp = *p;
      }
      if (!f.interp) {
        auto built = std::make_shared<const internal::RemainderInterpolant>(BuildInterp(f));
        std::lock_guard lock(interp_mutex);
        if (const auto* p = FindOmega(interp_memo, f.omega))
          f.interp = *p;
        else
          f.interp = interp_memo.emplace(f.omega, std::move(built)).first->second;
      }
    }
    return f.interp && f.interp->ok() ? f.interp.get() : nullptr;
  }

  internal::RemainderInterpolant BuildInterp(const Frequency& f) const {
    std::vector<internal::RemainderInterpolant::Breakpoint> bp = {{f.half_space.kp.real(), true},
                                                                  {f.half_space.ks.real(), true}};
    double h_min = f.layers.front().thickness;
    for (const auto& l : f.layers) {
      bp.push_back({l.m.kp.real(), false});
      bp.push_back({l.m.ks.real(), false});
      h_min = std::min(h_min, l.thickness);
    }
    for (const GreensPole& p : f.sub.poles) bp.push_back({p.wavenumber.real(), false});
    const double k_top = kInterpTopMargin * std::max(opt.max_cutoff_over_ks * f.max_ks_re, 40.0 / h_min);
    auto sample = [&](double k, Complex& h, double& g_abs) {
      const Complex g = Kernel(k, f);
      h = g - f.sub.AtK(k);
      g_abs = std::sqrt(std::norm(g));  // the tolerance's scale: no need for hypot's care
    };
    return internal::RemainderInterpolant(sample, std::move(bp), k_top, f.min_ks_abs,
                                          kInterpWidthOverKs * f.max_ks_re);
  }

  Frequency MakeFrequency(double omega) const {
    Frequency f;
    f.omega = omega;
    f.half_space = MakeComplexMaterial(soil.half_space, soil.damping_model, omega);
    f.max_ks_re = f.half_space.ks.real();
    f.min_ks_abs = std::abs(f.half_space.ks);
    f.max_kr_re = rayleigh_ratios.back() * f.half_space.ks.real();
    for (std::size_t i = 0; i < soil.layers.size(); ++i) {
      const auto& l = soil.layers[i];
      f.layers.push_back({MakeComplexMaterial(l, soil.damping_model, omega), l.thickness});
      f.max_ks_re = std::max(f.max_ks_re, f.layers.back().m.ks.real());
      f.min_ks_abs = std::min(f.min_ks_abs, std::abs(f.layers.back().m.ks));
      f.max_kr_re = std::max(f.max_kr_re, rayleigh_ratios[i] * f.layers.back().m.ks.real());
    }
    const ComplexMaterial& top = f.top();
    const double nu = top.poisson_ratio;
    const double g2 = (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu));
    const Complex ks2 = top.ks * top.ks;
    // g = (1-nu)/(mu* k) (1 + b/k^2 + O(k^-4)), b = k_S^2 [-g2/2 + (1-g2)/4 + 1/(2(1-g2))]
    // (expansion of g in 1/k^2; checked numerically in test_greens_function.cpp).
    const Complex b = ks2 * (-0.5 * g2 + 0.25 * (1.0 - g2) + 0.5 / (1.0 - g2));
    f.sub.omega = omega;
    f.sub.c_inf = (1.0 - nu) / top.mu;
    f.sub.a = top.ks.real();
    f.sub.c2 = b + 0.5 * f.sub.a * f.sub.a;
    if (soil.layers.empty()) {
      const ComplexMaterial& m = f.half_space;
      const Complex k = rayleigh_ratio * m.ks, k2 = k * k;
      const Complex nu_p = std::sqrt(k2 - m.kp * m.kp), nu_s = std::sqrt(k2 - ks2);
      const Complex dprime = 8.0 * k * nu_p * nu_s + 4.0 * k2 * k * (nu_s / nu_p + nu_p / nu_s) -
                             8.0 * k * (2.0 * k2 - ks2);
      if (omega > 0.0) f.sub.poles.push_back({k, ks2 * nu_p / (m.mu * dprime)});
    } else {
      // The deep half-space's static field beyond the layers (greens_split.hpp): D, a_d,
      // e = 1/H, and c2 corrected for the k^-3 tail D (e^2 - a_d^2) / (2 k^3) of that term.
      double depth = 0.0;
      for (const auto& l : soil.layers) depth += l.thickness;
      const ComplexMaterial& hs = f.half_space;
      f.sub.c_deep = (1.0 - hs.poisson_ratio) / hs.mu - f.sub.c_inf;
      f.sub.a_deep = hs.ks.real();
      f.sub.e_deep = 1.0 / depth;
      f.sub.c2 -= 0.5 * (f.sub.c_deep / f.sub.c_inf) *
                  (f.sub.e_deep * f.sub.e_deep - f.sub.a_deep * f.sub.a_deep);
      if (omega > 0.0) f.sub.poles = TrappedPoles(omega, f.layers, f.half_space);
    }
    return f;
  }

  Complex Kernel(double k, const Frequency& f) const {
    if (!f.layers.empty()) return internal::LayeredSurfaceFlexibility(k, f.layers, f.half_space);
    const ComplexMaterial& m = f.half_space;
    const Complex ks2 = m.ks * m.ks;
    const Complex nu_p = internal::RadiatingSqrt(k, m.kp * m.kp);
    const Complex nu_s = internal::RadiatingSqrt(k, ks2);
    const Complex kp2 = m.kp * m.kp;
    const double k2 = k * k;
    Complex d;
    if (k2 > 4.0 * std::norm(m.ks)) {
      // D = 4k^2 (nu_P nu_S - k^2) + k_S^2 (4k^2 - k_S^2) with
      // nu_P nu_S - k^2 = (k_P^2 k_S^2 - k^2 (k_P^2 + k_S^2)) / (nu_P nu_S + k^2):
      // avoids the cancellation of the two 4k^4 terms (relative loss (k/k_S)^2).
      d = 4.0 * k2 * (kp2 * ks2 - k2 * (kp2 + ks2)) / (nu_p * nu_s + k2) + ks2 * (4.0 * k2 - ks2);
    } else {
      const Complex t = 2.0 * k2 - ks2;
      d = 4.0 * k2 * nu_p * nu_s - t * t;
    }
    const Complex den = m.mu * d;  // num / den without the library's scaled complex division
    return ks2 * nu_p * std::conj(den) / std::norm(den);
  }

  /// h = g - s at k; a layered soil's from its interpolant where it covers k.
  Complex Remainder(double k, const Frequency& f) const {
    if (const internal::RemainderInterpolant* in = Interp(f); in && k <= in->k_top()) return (*in)(k);
    return Kernel(k, f) - f.sub.AtK(k);
  }
  /// h at k, and |g| (the scale of the kernel's round-off) in *g_abs when given.
  Complex Remainder(double k, const Frequency& f, double* g_abs) const {
    if (const internal::RemainderInterpolant* in = Interp(f); in && k <= in->k_top()) {
      const Complex h = (*in)(k);
      if (g_abs) *g_abs = std::abs(h + f.sub.AtK(k));
      return h;
    }
    const Complex g = Kernel(k, f);
    if (g_abs) *g_abs = std::abs(g);
    return g - f.sub.AtK(k);
  }

  /// Appends the nodes and weights (Jacobian included) of panel p.
  void PanelNodes(const Panel& p, std::vector<double>& k, std::vector<double>& w) const {
    PanelNodes(p, gauss, k, w);
  }
  static void PanelNodes(const Panel& p, const GaussRule& gauss, std::vector<double>& k, std::vector<double>& w) {
    const double len = p.b - p.a;
    for (std::size_t i = 0; i < gauss.x.size(); ++i) {
      const double u = gauss.x[i];
      if (p.sing == 0) {
        k.push_back(p.a + len * u);
        w.push_back(len * gauss.w[i]);
      } else {
        k.push_back(p.sing < 0 ? p.a + len * u * u : p.b - len * u * u);
        w.push_back(2.0 * len * u * gauss.w[i]);
      }
    }
  }

  struct PanelEval {
    std::vector<double> k, w;
    std::vector<Complex> h;
    Complex sum{};
    double abs_sum{};
    double abs_g_sum{};  ///< sum |w k g|: the scale of the round-off in h = g - s
  };
  PanelEval EvalPanel(const Panel& p, const Frequency& f) const {
    PanelEval e;
    PanelNodes(p, e.k, e.w);
    e.h.resize(e.k.size());
    for (std::size_t i = 0; i < e.k.size(); ++i) {
      double g_abs = 0.0;
      e.h[i] = Remainder(e.k[i], f, &g_abs);
      const Complex v = e.w[i] * e.k[i] * e.h[i];
      e.sum += v;
      e.abs_sum += std::abs(v);
      e.abs_g_sum += e.w[i] * e.k[i] * g_abs;
    }
    return e;
  }

  static std::pair<Panel, Panel> Split(const Panel& p) {
    if (p.sing == 0) {
      const double m = 0.5 * (p.a + p.b);
      return {{p.a, m, 0}, {m, p.b, 0}};
    }
    // Split at u = 1/2 of the mapping: keeps the singular half mapped.
    const double len = p.b - p.a;
    if (p.sing < 0) {
      const double m = p.a + 0.25 * len;
      return {{p.a, m, -1}, {m, p.b, 0}};
    }
    const double m = p.b - 0.25 * len;
    return {{p.a, m, 0}, {m, p.b, +1}};
  }

  /// Bisects p until |Q(p) - Q(halves)| <= tol_per_k * width for ∫ h k dk; appends
  /// the accepted panels (the estimate is the error of the panel's own rule).
  void Refine(const Panel& p, const PanelEval& whole, const Frequency& f, double tol_per_k,
              int depth, std::vector<Panel>& out) const {
    const auto [left, right] = Split(p);
    PanelEval el = EvalPanel(left, f), er = EvalPanel(right, f);
    const double err = std::abs(el.sum + er.sum - whole.sum);
    // Differences at the round-off level of h = g - s cannot be reduced further. The
    // layered kernel loses a factor (k/|k_S|)^2 of the least-slow material (P/SV basis
    // degeneracy, layered_kernel.hpp); the closed-form homogeneous one does not.
    // Near a pole of the layered kernel its relative round-off grows like the condition of
    // the stiffness matrix; a panel whose two estimates agree to kRelativeFloor of its own
    // magnitude is converged as far as double precision allows.
    constexpr double kRoundOff = 1e-14;       // [-] relative to sum |w k g| of the halves
    constexpr double kRelativeFloor = 1e-10;  // [-] relative to sum |w k h| of the halves
    const double k_mid = 0.5 * (p.a + p.b);
    const double cond = f.layers.empty() ? 1.0 : 1.0 + (k_mid / f.min_ks_abs) * (k_mid / f.min_ks_abs);
    if (err <= tol_per_k * (p.b - p.a) || err <= kRoundOff * cond * (el.abs_g_sum + er.abs_g_sum) ||
        err <= kRelativeFloor * (el.abs_sum + er.abs_sum) || depth >= opt.max_bisections) {
      out.push_back(p);
      return;
    }
    if (out.size() >= static_cast<std::size_t>(opt.max_panels)) {
      std::ostringstream s;
      s << "soil Green's function: the wavenumber integral did not converge at f = "
        << f.omega / kTwoPi << " Hz within max_panels = " << opt.max_panels
        << " (rel_tol = " << opt.rel_tol << "); the kernel is too noisy or too sharp here";
      throw NumericalError(s.str());
    }
    Refine(left, el, f, tol_per_k, depth + 1, out);
    Refine(right, er, f, tol_per_k, depth + 1, out);
  }

  /// Initial panels on [0, cutoff] with breakpoints and branch-point mapping.
  std::vector<Panel> InitialPanels(const Frequency& f, double cutoff, double max_width) const {
    std::vector<double> bp = {0.0, cutoff};
    std::vector<double> singular;
    for (double s : {f.half_space.kp.real(), f.half_space.ks.real()}) {
      singular.push_back(s);
      if (s > 0.0 && s < cutoff) bp.push_back(s);
    }
    for (const GreensPole& p : f.sub.poles)
      if (p.wavenumber.real() < cutoff) bp.push_back(p.wavenumber.real());
    std::sort(bp.begin(), bp.end());
    bp.erase(std::unique(bp.begin(), bp.end()), bp.end());
    auto is_singular = [&](double x) {
      return std::find(singular.begin(), singular.end(), x) != singular.end();
    };
    std::vector<Panel> panels;
    for (std::size_t i = 0; i + 1 < bp.size(); ++i) {
      const double a = bp[i], b = bp[i + 1];
      const bool sa = is_singular(a), sb = is_singular(b);
      int n = static_cast<int>(std::ceil((b - a) / max_width));
      if (sa && sb) n = std::max(n, 2);
      n = std::max(n, 1);
      const double w = (b - a) / n;
      for (int j = 0; j < n; ++j) {
        Panel p{a + j * w, j == n - 1 ? b : a + (j + 1) * w, 0};
        if (j == 0 && sa) p.sing = -1;
        if (j == n - 1 && sb) p.sing = +1;
        panels.push_back(p);
      }
    }
    return panels;
  }

  /// Frequency-level part of the quadrature: panels that resolve h (adaptive bisection,
  /// no width limit) up to the cutoff needed at r_min, and the error scale.
  struct PanelSet {
    std::vector<Panel> panels;  ///< sorted, contiguous from 0 to cutoff
    double scale{};             ///< error reference [m^2/N]
  };

  /// Estimate of the tail error at distance r: |h(K)| K^2 times 1/3 (K r < 12, no
  /// correction: ∫_K^∞ K^5 k^-4 dk) or 20 sqrt(2/pi) (K r)^{-7/2} (the first neglected
  /// integration-by-parts term after Plan::Tail, for h ~ k^-5).
  static double TailError(double h_abs, double cutoff, double r) {
    const double x = cutoff * r;
    const double factor = x < internal::kAsymptoticThreshold
                              ? 1.0 / 3.0
                              : 20.0 * std::sqrt(2.0 / kPi) * std::pow(x, -3.5);
    return h_abs * cutoff * cutoff * factor;
  }

  double TailCutoff(const Frequency& f, double r_min, double scale) const {
    const double ks_ref = f.max_ks_re;
    double cutoff = opt.min_cutoff_over_ks * ks_ref;
    double cap = opt.max_cutoff_over_ks * ks_ref;
    if (!f.layers.empty()) {
      // The layer terms decay like e^{-2 k h}: h = g - s follows k^-5 only for k h >> 1.
      double h_min = f.layers.front().thickness;
      for (const auto& l : f.layers) h_min = std::min(h_min, l.thickness);
      cutoff = std::max(cutoff, 10.0 / h_min);
      cap = std::max(cap, 40.0 / h_min);
    }
    // Raise (x1.25) until the tail error estimate at r_min is below tolerance.
    for (;;) {
      const double tail = TailError(std::abs(Remainder(cutoff, f)), cutoff, r_min);
      if (tail <= opt.rel_tol * scale || cutoff >= cap) return cutoff;
      cutoff *= 1.25;
    }
  }

  PanelSet MakePanelSet(const Frequency& f, double r_min, double r_max) const {
    PanelSet set;
    // Error scale: ∫|h| k dk (coarse pass) plus the static-like magnitude
    // 2 pi |(1 - nu)/(mu* r_max)| of G at the largest distance.
    const double first = opt.min_cutoff_over_ks * f.max_ks_re;
    set.scale = 2.0 * std::abs(f.sub.c_inf) / r_max;
    for (const Panel& p : InitialPanels(f, first, first / 16.0)) set.scale += EvalPanel(p, f).abs_sum;
    const double cutoff = TailCutoff(f, r_min, set.scale);
    const double tol_per_k = opt.rel_tol * set.scale / cutoff;
    for (const Panel& p : InitialPanels(f, cutoff, cutoff / 16.0))
      Refine(p, EvalPanel(p, f), f, tol_per_k, 0, set.panels);
    return set;
  }

  /// Nodes for distances in [r_min, r_max]: the panel set cut at this block's cutoff and
  /// subdivided to width <= periods_per_panel * 2 pi / r_max.
  Plan MakePlan(const Frequency& f, const PanelSet& set, double r_min, double r_max) const {
    const double cutoff = TailCutoff(f, r_min, set.scale);
    const double max_width = opt.periods_per_panel * kTwoPi / r_max;
    Plan plan;
    // The plan ends at the first panel boundary >= cutoff.
    plan.cutoff = set.panels.back().b;
    for (const Panel& p : set.panels)
      if (p.b >= cutoff) { plan.cutoff = p.b; break; }
    constexpr double kStep = 1e-4;  // relative step of the central difference for h'(K)
    plan.h_cut = Remainder(plan.cutoff, f);
    plan.dh_cut = (Remainder(plan.cutoff * (1.0 + kStep), f) - Remainder(plan.cutoff * (1.0 - kStep), f)) /
                  (2.0 * kStep * plan.cutoff);
    std::vector<double> k, w;
    // A layered soil's h from its interpolant, the panel found from the previous node's (the
    // nodes run in order): the values of Remainder(k, f).
    const internal::RemainderInterpolant* interp = Interp(f);
    std::size_t hint = 0;
    auto h_at = [&](double kk) {
      if (interp && kk <= interp->k_top()) return (*interp)(kk, hint);
      return Remainder(kk, f);
    };
    for (const Panel& p : set.panels) {
      if (p.a >= plan.cutoff) break;
      const int n = std::max(1, static_cast<int>(std::ceil((p.b - p.a) / max_width)));
      const double len = (p.b - p.a) / n;
      for (int j = 0; j < n; ++j) {
        Panel q{p.a + j * len, j == n - 1 ? p.b : p.a + (j + 1) * len, 0};
        if (j == 0 && p.sing < 0) q.sing = -1;
        if (j == n - 1 && p.sing > 0) q.sing = +1;
        k.clear();
        w.clear();
        PanelNodes(q, k, w);
        for (std::size_t i = 0; i < k.size(); ++i) {
          plan.k.push_back(k[i]);
          plan.c.push_back(w[i] * k[i] * h_at(k[i]));
        }
      }
    }
    return plan;
  }

  double Static(double r) const {
    // Boussinesq (1885): w = (1 - nu) / (2 pi mu r) for a unit point load.
    return (1.0 - soil.half_space.poisson_ratio) / (kTwoPi * ShearModulus(soil.half_space) * r);
  }

  double EffectiveOmega(double omega) const {
    if (omega > 0.0) return omega;
    return kTwoPi * opt.static_freq;
  }

  struct MixedIntegral;  // GreensFunction::MixedRemainder's wavenumber integral (below)
};

namespace {

void CheckDistance(double r) {
  if (!(r > 0.0) || !std::isfinite(r)) {
    std::ostringstream s;
    s << "Green's function distance r = " << r << " m is outside the allowed range (0, inf)";
    throw ConfigError(s.str());
  }
}
void CheckOmega(double omega) {
  if (!(omega >= 0.0) || !std::isfinite(omega)) {
    std::ostringstream s;
    s << "Green's function angular frequency omega = " << omega
      << " rad/s is outside the allowed range [0, inf)";
    throw ConfigError(s.str());
  }
}

}  // namespace

GreensFunction::GreensFunction(const SoilParams& soil, GreensSettings options)
    : impl_(std::make_unique<Impl>()) {
  Validate(soil);
  if (!soil.layers.empty()) {
    auto damped = [&](const SoilLayerParams& l) {
      return soil.damping_model == "hysteretic" ? l.hysteretic_damping_ratio > 0.0
                                                : l.viscous_damping > 0.0;
    };
    bool ok = damped(soil.half_space);
    for (const auto& l : soil.layers) ok = ok && damped(l);
    if (!ok)
      throw ConfigError(
          "soil: a layered profile needs material damping > 0 in every layer and in the "
          "half-space (key '" + std::string(soil.damping_model == "hysteretic"
                                                ? "hysteretic_damping_ratio"
                                                : "viscous_damping_s") +
          "'): its dispersive poles are integrated on the real wavenumber axis");
  }
  Validate(options);
  impl_->soil = soil;
  impl_->opt = options;
  impl_->gauss = MakeGaussRule(options.gauss_points);
  impl_->gauss_wide = MakeGaussRule(kWideGaussPoints);
  const SoilLayerParams& top = soil.layers.empty() ? soil.half_space : soil.layers.front();
  impl_->rayleigh_ratio = RayleighSlownessRatio(top.poisson_ratio);
  for (const auto& l : soil.layers) impl_->rayleigh_ratios.push_back(RayleighSlownessRatio(l.poisson_ratio));
  impl_->rayleigh_ratios.push_back(RayleighSlownessRatio(soil.half_space.poisson_ratio));
}

GreensFunction::~GreensFunction() = default;
GreensFunction::GreensFunction(GreensFunction&&) noexcept = default;
GreensFunction& GreensFunction::operator=(GreensFunction&&) noexcept = default;

bool GreensFunction::layered() const { return !impl_->soil.layers.empty(); }
const SoilParams& GreensFunction::soil() const { return impl_->soil; }
const GreensSettings& GreensFunction::options() const { return impl_->opt; }

Complex GreensFunction::Kernel(double k, double omega) const {
  CheckOmega(omega);
  const auto f = impl_->MakeFrequency(impl_->EffectiveOmega(omega));
  return impl_->Kernel(k, f);
}

Complex GreensFunction::Remainder(double k, double omega) const {
  CheckOmega(omega);
  if (omega == 0.0 && !layered()) return 0.0;  // Boussinesq: the split is all of g
  const auto f = impl_->MakeFrequency(impl_->EffectiveOmega(omega));
  return impl_->Remainder(k, f);
}

std::size_t GreensFunction::RemainderInterpolantPanels(double omega, double* k_top) const {
  CheckOmega(omega);
  if (!layered()) return 0;
  const auto f = impl_->MakeFrequency(impl_->EffectiveOmega(omega));
  const internal::RemainderInterpolant* in = impl_->Interp(f);
  if (k_top) *k_top = in ? in->k_top() : 0.0;
  return in ? in->num_panels() : 0;
}

Complex GreensFunction::RayleighWavenumber(double omega) const {
  CheckOmega(omega);
  const SoilLayerParams& top = layered() ? impl_->soil.layers.front() : impl_->soil.half_space;
  return impl_->rayleigh_ratio * MakeComplexMaterial(top, impl_->soil.damping_model, omega).ks;
}

Complex GreensFunction::operator()(double r, double omega) const {
  Complex out;
  Evaluate(omega, std::span<const double>(&r, 1), std::span<Complex>(&out, 1));
  return out;
}

GreensSplit GreensFunction::Split(double omega) const {
  CheckOmega(omega);
  if (omega == 0.0 && !layered()) {  // Boussinesq: the static term alone
    GreensSplit s;
    s.c_inf = (1.0 - impl_->soil.half_space.poisson_ratio) / ShearModulus(impl_->soil.half_space);
    return s;
  }
  return impl_->MakeFrequency(impl_->EffectiveOmega(omega)).sub;
}

Complex GreensFunction::MixedRemainder(double kx, double y, double omega) const {
  Complex out;
  MixedRemainder(kx, std::span<const double>(&y, 1), omega, std::span<Complex>(&out, 1));
  return out;
}

// GreensFunction::MixedRemainder's integral, (1/pi) int_0^inf h(sqrt(k_x^2 + q^2)) cos(q y) dq,
// at one k_x and up to kMaxMixedDistances distances, in its stages: the distances whose
// integral is not negligible, the breakpoints and Q, the panels' widths, the adaptive
// Gauss panels (with their phase tables and the layered kernel's round-off floor) and the
// tail beyond Q.
struct GreensFunction::Impl::MixedIntegral {
  using Vals = std::array<Complex, kMaxMixedDistances>;
  using Abs = std::array<double, kMaxMixedDistances>;
  // A layered kernel carries round-off of about kLayeredRoundOff relative to |g| (the
  // P/SV basis, layered_kernel.hpp), which the subtraction h = g - s keeps: a panel whose
  // halves agree to that level of sum |w g| is converged as far as double precision allows.
  // (A half-space's closed form has no such floor.)
  static constexpr double kLayeredRoundOff = 1e-12;  // [-]
  // cos(q y) at a plain panel's nodes q = a + w u_i as cos(a y) cos(w u_i y) - sin(a y)
  // sin(w u_i y): one sincos per panel and distance and a table per rule and nominal
  // width w (a segment's panels and their halves share their widths), not a cos per node
  // and distance. A plain panel's nodes are a + w u_i with w its nominal width (b - a up to
  // the last bit); the phase differs from cos(fl(q y))'s by round-off (~1e-16 q y).
  // Mapped panels (at the branch points) take a cos per node.
  struct PhaseTable {
    const GaussRule* rule;
    double w;
    std::array<std::vector<double>, kMaxMixedDistances> c, s;  ///< cos, sin(w u_i y_n)
  };

  const Impl& im;
  const Frequency& f;
  double kx;                                           ///< |k_x|
  std::array<double, kMaxMixedDistances> yv{};         ///< the distances that count
  std::array<std::size_t, kMaxMixedDistances> at{};    ///< their index among the given ones
  std::size_t ny = 0;
  double y_min = 0.0, y_max = 0.0;
  double k_wave = 0.0;                                 ///< k_w: beyond it no wave (SelectDistances)
  std::vector<std::pair<double, bool>> bp;             ///< breakpoints (q, singular)
  double q_max = 0.0, tol = 0.0;
  double wide_from = 0.0, wide_width = 0.0, narrow_width = 0.0;
  bool layered_floor = false;
  const internal::RemainderInterpolant* interp = nullptr;
  std::size_t hint = 0;
  std::vector<double> k_nodes, w_nodes;
  std::vector<PhaseTable> tables;

  MixedIntegral(const Impl& impl, const Frequency& freq, double k_x)
      : im(impl), f(freq), kx(k_x), layered_floor(!freq.layers.empty()) {}

  // The distances whose integral is not negligible; false if none.
  bool SelectDistances(std::span<const double> ys) {
    // Largest wavenumber at which the soil still carries a wave (the slowest material's
    // Rayleigh wavenumber and the poles): beyond it the integrand decays like
    // e^{-sqrt(k_x^2 - k_w^2) y}.
    double k_w = f.layers.empty() ? f.max_kr_re : internal::kPoleSearchMargin * f.max_kr_re;
    for (const GreensPole& p : f.sub.poles) k_w = std::max(k_w, p.wavenumber.real());
    constexpr double kEvanescentExponent = 40.0;  // e^{-40} = 4e-18 of the static scale
    for (std::size_t n = 0; n < ys.size(); ++n)
      if (!(kx > k_w && std::sqrt(kx * kx - k_w * k_w) * ys[n] > kEvanescentExponent)) {
        yv[ny] = ys[n];
        at[ny++] = n;
      }
    if (ny == 0) return false;
    y_min = *std::min_element(yv.begin(), yv.begin() + ny);
    y_max = *std::max_element(yv.begin(), yv.begin() + ny);
    k_wave = k_w;
    interp = im.Interp(f);  // built on first use: only where an integral is needed
    return true;
  }
  // Breakpoints: the half-space's branch points (square-root type in q too), and Q, where
  // h has decayed (h = O(k^-5) beyond a few k_S) and Q y >= 30 so that the
  // integration-by-parts tail is asymptotic.
  void Breakpoints() {
    bp = {{0.0, false}};
    for (double kc : {f.half_space.kp.real(), f.half_space.ks.real()})
      if (kc > kx) bp.push_back({std::sqrt(kc * kc - kx * kx), true});
    const double q_factor = f.layers.empty() ? kQMaxOverKs : kLayeredQMaxOverKs;
    q_max = std::max(q_factor * std::max(kx, f.max_ks_re), 30.0 / y_min);
    if (!f.layers.empty()) {
      double h_min = f.layers.front().thickness;
      for (const auto& l : f.layers) h_min = std::min(h_min, l.thickness);
      q_max = std::max(q_max, 10.0 / h_min);
    }
    q_max = std::max(q_max, bp.back().first * 1.5);
    bp.push_back({q_max, false});
    std::sort(bp.begin(), bp.end());
    tol = im.opt.rel_tol * std::abs(f.sub.c_inf);
  }

  // Wide panels where the integrand is smooth (the remainder is regular at the poles of
  // the split, and singular only at the half-space's P and S branch points):
  //  - beyond every wave's wavenumber (the moving constant load, k_x = omega/v > k_w)
  //    it is analytic in the strip |Im q| < sqrt(k_x^2 - k_w^2) and the whole path is
  //    smooth; for layers too, whose trapped poles are in the split (their search ends
  //    at internal::kPoleSearchMargin times the slowest Rayleigh wavenumber, and so does k_w);
  //  - otherwise beyond twice the last branch point q_c, at least q_c from it.
  // A Gauss rule of n nodes integrates e^{i q y} over a width W to round-off once
  // n > W y / 2 + 15, so W y <= kWidePanelPhase keeps a wide panel and its halves
  // accurate; W is also held below the distance to the nearest singularity. Elsewhere
  // panels of pi/y. With several distances, the panels are the largest one's (finer
  // than the others need) and a panel is accepted when every distance's integral is.
  void PanelWidths() {
    wide_from = q_max;
    double wide_distance = 0.0;
    if (bp.size() == 2 && kx > kSmoothMargin * k_wave) {
      wide_from = 0.0;
      wide_distance = std::sqrt(kx * kx - k_wave * k_wave);
    } else if (bp.size() > 2 && bp[bp.size() - 2].second && 2.0 * bp[bp.size() - 2].first < q_max) {
      wide_distance = bp[bp.size() - 2].first;
      wide_from = 2.0 * wide_distance;
      bp.insert(bp.end() - 1, {wide_from, false});
    }
    wide_width = std::min(kWidePanelPhase / y_max, std::max(kPi / y_max, wide_distance));
    // Narrow panels: half a period of cos(q y); a layered soil's (whose h costs the
    // interpolant) up to a whole period where that stays below the interpolant's widest
    // panel (its resolution of h's own structure).
    narrow_width =
        f.layers.empty() ? kPi / y_max
                         : std::min(kTwoPi / y_max, std::max(kPi / y_max, kInterpWidthOverKs * f.max_ks_re));
  }

  // h at k = sqrt(kx^2 + q^2), as Impl::Remainder (a layered soil's interpolant, its panel
  // found from the previous node's: the q nodes of a panel run in order).
  Complex H(double q) {
    const double k = std::sqrt(kx * kx + q * q);
    if (interp && k <= interp->k_top()) return (*interp)(k, hint);
    return im.Kernel(k, f) - f.sub.AtK(k);
  }
  // h by Impl::Remainder itself (the tail's samples).
  Complex HAt(double q) const { return im.Remainder(std::sqrt(kx * kx + q * q), f); }

  void NodesOf(const Panel& p) {
    k_nodes.clear();
    w_nodes.clear();
    Impl::PanelNodes(p, p.a >= wide_from ? im.gauss_wide : im.gauss, k_nodes, w_nodes);
  }

  const PhaseTable& TableOf(const GaussRule& rule, double w) {
    for (const PhaseTable& t : tables)
      if (t.rule == &rule && t.w == w) return t;
    PhaseTable t{&rule, w, {}, {}};
    for (std::size_t n = 0; n < ny; ++n) {
      t.c[n].resize(rule.x.size());
      t.s[n].resize(rule.x.size());
      for (std::size_t i = 0; i < rule.x.size(); ++i) {
        const double ph = w * rule.x[i] * yv[n];
        t.c[n][i] = std::cos(ph);
        t.s[n][i] = std::sin(ph);
      }
    }
    tables.push_back(std::move(t));
    return tables.back();
  }

  // Integrates h(sqrt(kx^2+q^2)) cos(q y) over a panel (nodes of Impl::PanelNodes in q; a
  // plain panel's at its nominal width w).
  Vals PanelSum(const Panel& p, double w) {
    const GaussRule& rule = p.a >= wide_from ? im.gauss_wide : im.gauss;
    Vals v{};
    if (p.sing != 0) {
      NodesOf(p);
      for (std::size_t i = 0; i < k_nodes.size(); ++i) {
        const Complex wh = w_nodes[i] * H(k_nodes[i]);
        for (std::size_t n = 0; n < ny; ++n) v[n] += wh * std::cos(k_nodes[i] * yv[n]);
      }
      return v;
    }
    const PhaseTable& t = TableOf(rule, w);
    std::array<double, kMaxMixedDistances> ca{}, sa{};
    for (std::size_t n = 0; n < ny; ++n) {
      ca[n] = std::cos(p.a * yv[n]);
      sa[n] = std::sin(p.a * yv[n]);
    }
    for (std::size_t i = 0; i < rule.x.size(); ++i) {
      const Complex wh = (w * rule.w[i]) * H(p.a + w * rule.x[i]);
      for (std::size_t n = 0; n < ny; ++n) v[n] += wh * (ca[n] * t.c[n][i] - sa[n] * t.s[n][i]);
    }
    return v;
  }

  // sum |w g cos| over a panel's nodes: the round-off floor, needed only where a panel
  // misses the absolute tolerance (so computed then).
  Abs AbsG(const Panel& p) {
    NodesOf(p);
    Abs a{};
    for (std::size_t i = 0; i < k_nodes.size(); ++i) {
      double g_abs = 0.0;
      (void)im.Remainder(std::sqrt(kx * kx + k_nodes[i] * k_nodes[i]), f, &g_abs);
      for (std::size_t n = 0; n < ny; ++n) a[n] += w_nodes[i] * g_abs * std::abs(std::cos(k_nodes[i] * yv[n]));
    }
    return a;
  }

  // The nominal widths of a panel's halves (Impl::Split: a mapped panel's plain part is
  // three quarters of it).
  static std::pair<double, double> HalfWidths(const Panel& p, double w) {
    if (p.sing == 0) return {0.5 * w, 0.5 * w};
    return p.sing < 0 ? std::pair{0.25 * w, 0.75 * w} : std::pair{0.75 * w, 0.25 * w};
  }

  // The panel's integral by bisection until its halves agree with `whole`.
  Vals Refine(const Panel& p, double w, const Vals& whole, int depth) {
    const auto [l, r] = Impl::Split(p);
    const auto [wl, wr] = HalfWidths(p, w);
    const Vals a = PanelSum(l, wl);
    const Vals b = PanelSum(r, wr);
    Vals ab{};
    const double abs_tol = tol * (p.b - p.a) / q_max;
    bool converged = true;
    for (std::size_t n = 0; n < ny; ++n) {
      ab[n] = a[n] + b[n];
      converged = converged && std::norm(ab[n] - whole[n]) <= abs_tol * abs_tol;
    }
    if (!converged && layered_floor) {
      const Abs abs_a = AbsG(l), abs_b = AbsG(r);
      converged = true;
      for (std::size_t n = 0; n < ny; ++n) {
        const double err_tol = std::max(abs_tol, kLayeredRoundOff * (abs_a[n] + abs_b[n]));
        converged = converged && std::norm(ab[n] - whole[n]) <= err_tol * err_tol;
      }
    }
    if (converged || depth >= im.opt.max_bisections) return ab;
    const Vals left = Refine(l, wl, a, depth + 1), right = Refine(r, wr, b, depth + 1);
    for (std::size_t n = 0; n < ny; ++n) ab[n] = left[n] + right[n];
    return ab;
  }

  // The integral over [0, Q]: each segment between breakpoints in panels of its width.
  Vals Integrate() {
    Vals sum{};
    for (std::size_t i = 0; i + 1 < bp.size(); ++i) {
      const double a = bp[i].first, b = bp[i + 1].first;
      if (!(b > a)) continue;
      const double max_width = a >= wide_from ? wide_width : narrow_width;
      const int n = std::max(1, static_cast<int>(std::ceil((b - a) / max_width)));
      const double w = (b - a) / n;  // the panels' nominal width
      for (int j = 0; j < n; ++j) {
        Panel p{a + (b - a) * j / n, j == n - 1 ? b : a + (b - a) * (j + 1) / n, 0};
        if (j == 0 && bp[i].second) p.sing = -1;
        if (j == n - 1 && bp[i + 1].second) p.sing = +1;
        const Vals v = Refine(p, w, PanelSum(p, w), 0);
        for (std::size_t m = 0; m < ny; ++m) sum[m] += v[m];
      }
    }
    return sum;
  }

  // Adds the tail beyond Q by two integrations by parts, -h(Q) sin(Qy)/y - h'(Q) cos(Qy)/y^2
  // (h' by central difference; h = O(q^-5) makes the next term O(Q^-7)), and writes
  // out[at[n]] = sum / pi.
  void AddTailAndWrite(Vals& sum, std::span<Complex> out) const {
    constexpr double kStep = 1e-4;
    const Complex h_q = HAt(q_max);
    const Complex dh = (HAt(q_max * (1.0 + kStep)) - HAt(q_max * (1.0 - kStep))) / (2.0 * kStep * q_max);
    for (std::size_t n = 0; n < ny; ++n) {
      const double y = yv[n];
      sum[n] += -h_q * std::sin(q_max * y) / y - dh * std::cos(q_max * y) / (y * y);
      out[at[n]] = sum[n] / kPi;
    }
  }
};

void GreensFunction::MixedRemainder(double kx, std::span<const double> ys, double omega,
                                    std::span<Complex> out) const {
  CheckOmega(omega);
  RAILVIB_DEMAND(ys.size() == out.size() && !ys.empty() && ys.size() <= kMaxMixedDistances,
                 "MixedRemainder: 1 .. kMaxMixedDistances distances, as many outputs");
  for (double y : ys)
    if (!(y > 0.0) || !std::isfinite(y)) CheckDistance(y);
  std::fill(out.begin(), out.end(), Complex(0.0, 0.0));
  if (omega == 0.0 && !layered()) return;  // Boussinesq: the split is all of g
  const Impl& im = *impl_;
  const auto f = im.MakeFrequency(im.EffectiveOmega(omega));
  Impl::MixedIntegral integral(im, f, std::abs(kx));
  if (!integral.SelectDistances(ys)) return;
  integral.Breakpoints();
  integral.PanelWidths();
  Impl::MixedIntegral::Vals sum = integral.Integrate();
  integral.AddTailAndWrite(sum, out);
}

void GreensFunction::Evaluate(double omega, std::span<const double> r, std::span<Complex> out,
                              GreensPart part) const {
  RAILVIB_DEMAND(out.size() == r.size(), "Evaluate: output size must equal the number of distances");
  CheckOmega(omega);
  if (r.empty()) return;
  for (double x : r) CheckDistance(x);
  if (omega == 0.0 && !layered()) {
    const auto f = impl_->MakeFrequency(0.0);
    for (std::size_t i = 0; i < r.size(); ++i)
      out[i] = part == GreensPart::kRemainder
                   ? Complex(0.0, 0.0)
                   : (1.0 - impl_->soil.half_space.poisson_ratio) / (kTwoPi * f.half_space.mu * r[i]);
    return;
  }
  const auto f = impl_->MakeFrequency(impl_->EffectiveOmega(omega));
  const auto [mn, mx] = std::minmax_element(r.begin(), r.end());
  const auto set = impl_->MakePanelSet(f, *mn, *mx);
  const Plan plan = impl_->MakePlan(f, set, *mn, *mx);
  for (std::size_t i = 0; i < r.size(); ++i) {
    Complex sum = plan.Tail(r[i]);
    for (std::size_t j = 0; j < plan.k.size(); ++j) sum += plan.c[j] * internal::BesselJ0(plan.k[j] * r[i]);
    out[i] = sum / kTwoPi;
    if (part == GreensPart::kFull) out[i] += f.sub.RealSpace(r[i]);
  }
}

void GreensFunction::EvaluateUniform(double omega, double r0, double dr, std::span<Complex> out,
                                     GreensPart part) const {
  CheckOmega(omega);
  const std::size_t n = out.size();
  if (n == 0) return;
  CheckDistance(r0);
  if (n > 1 && !(dr > 0.0)) throw ConfigError("EvaluateUniform: dr must be > 0");
  if (omega == 0.0 && !layered()) {
    const auto f = impl_->MakeFrequency(0.0);
    for (std::size_t i = 0; i < n; ++i)
      out[i] = part == GreensPart::kRemainder
                   ? Complex(0.0, 0.0)
                   : (1.0 - impl_->soil.half_space.poisson_ratio) /
                         (kTwoPi * f.half_space.mu * (r0 + static_cast<double>(i) * dr));
    return;
  }
  const auto f = impl_->MakeFrequency(impl_->EffectiveOmega(omega));
  // Blocks of rows, each with a plan for its own [r_min, r_max]: the panel count scales
  // with r_max (the panel width) and with the cutoff at r_min, so near rows do not pay for
  // the far ones. The blocks double in distance (r_b ~ 2 r_a, at least kRowsPerBlockMin
  // rows; the transform's blocks of uniform_hankel_sum.hpp are the same), so that the
  // nodes of a block grow with its distance: a block of a fixed share of the rows (8 of
  // them before method versions 7 / 4) gave its nearest rows the nodes of its farthest,
  // summed directly at the near rows (k r < 12) or spread by the transform. The layered
  // test site's table: 32 % less CPU time (docs/ground-transfer.md).
  constexpr std::size_t kRowsPerBlockMin = 24;
  const auto set = impl_->MakePanelSet(f, r0, r0 + static_cast<double>(n - 1) * dr);
  std::vector<std::size_t> block_row = {0};  // first row of each block, then n
  for (;;) {
    const std::size_t a = block_row.back();
    const double r_a = r0 + static_cast<double>(a) * dr;
    const std::size_t b = a + std::max<std::size_t>(kRowsPerBlockMin, static_cast<std::size_t>(std::ceil(r_a / dr)));
    if (b + kRowsPerBlockMin > n) break;  // the rest joins this block
    block_row.push_back(b);
  }
  block_row.push_back(n);
  for (std::size_t b = 0; b + 1 < block_row.size(); ++b) {
    const std::size_t i0 = block_row[b], i1 = block_row[b + 1];
    const double rb0 = r0 + static_cast<double>(i0) * dr;
    const double rb1 = r0 + static_cast<double>(i1 - 1) * dr;
    const Plan plan = impl_->MakePlan(f, set, rb0, rb1);
    const std::span<Complex> rows = out.subspan(i0, i1 - i0);
    for (std::size_t i = i0; i < i1; ++i) rows[i - i0] = plan.Tail(r0 + static_cast<double>(i) * dr);
    // The rows by the transform (uniform_hankel_sum.hpp), for layered soils and half-spaces.
    internal::UniformHankelSum(plan.k, plan.c, r0, dr, i0, rows, true);
    for (std::size_t i = i0; i < i1; ++i) {
      const double r = r0 + static_cast<double>(i) * dr;
      out[i] = out[i] / kTwoPi;
      if (part == GreensPart::kFull) out[i] += f.sub.RealSpace(r);
    }
  }
}

}  // namespace railvib::soil
