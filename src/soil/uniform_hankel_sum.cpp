// Fast Hankel sums on a uniform distance grid; see uniform_hankel_sum.hpp.
#include "uniform_hankel_sum.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include <Eigen/Dense>

#include "bessel.hpp"
#include "railvib/core/complex_fft.hpp"

namespace railvib::soil::internal {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kTerms = 10;  // Hankel's expansion to the x^-9 term (bessel.hpp)

// Gaussian gridding: oversampling ratio R = 2 and kSpread grid points on each side of a
// node; Greengard & Lee's error estimate e^{-pi kSpread (R - 1)/(R - 1/2)} is 5e-8 for 8
// (8e-10 for 10, 4e-7 for 7). Measured against the direct sum (test_uniform_hankel_sum.cpp,
// relative to the summed terms' scale): 1.6e-9 for 8, 600 times below the wavenumber
// quadrature's tolerance (1e-6 of its scale); 2.6e-11 for 10 (the value before
// kLayeredMethodVersion 5, with 25 % more spreading work); 1.4e-8 for 7 (only 70 times below).
constexpr int kSpread = 8;
constexpr double kOversampling = 2.0;
// A term m of the expansion is dropped for a node where a_m (k r_a)^-m, relative to the
// leading term 1, is below this (the expansion itself stops at 1e-9 relative at x = 12).
constexpr double kTermFloor = 1e-13;
// Rows between exact re-evaluations of the recurred phasors e^{ikr} of the direct sum.
constexpr std::size_t kResync = 64;
// The transform pays where its cost (spreading, FFTs) is below the direct sum's; these
// are the relative costs per node-row pair of the direct sum, per grid point of the
// spreading and per N log2 N of an FFT (measured ratios on x86-64, bench_soil) [-].
constexpr double kDirectCost = 6.0;
constexpr double kSpreadCost = 1.0;
constexpr double kFftCost = 2.5;
// Smallest block of rows given to the transform [-].
constexpr std::size_t kMinTransformRows = 32;

/// Two doubles as one vector (GCC/Clang vector extension: SSE2 on x86-64, NEON on arm64).
using Pair = double __attribute__((vector_size(16)));
inline Pair LoadPair(const double* p) {
  Pair v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void StorePair(double* p, Pair v) { std::memcpy(p, &v, sizeof v); }

/// The coefficients beta_m of P0 + i Q0 = sum_m beta_m x^-m (bessel.hpp's kHankelA, signs
/// of A&S 9.2.9-10): m even p_m = (-1)^{m/2} a_m, m odd q_m = (-1)^{(m+1)/2} a_m.
Complex Beta(int m) {
  const double a = kHankelA[m];
  if (m % 2 == 0) return (m / 2) % 2 == 0 ? a : -a;
  return Complex(0.0, ((m + 1) / 2) % 2 == 0 ? a : -a);
}

/// Smallest 2^a 3^b 5^c >= n, even.
std::size_t NiceSize(std::size_t n) {
  n = std::max<std::size_t>(n, 2);
  for (std::size_t m = n + (n % 2);; m += 2) {
    std::size_t r = m;
    for (std::size_t p : {2u, 3u, 5u})
      while (r % p == 0) r /= p;
    if (r == 1) return m;
  }
}

struct Nodes {
  const double* k;
  const double* cr;
  const double* ci;
  const double* inv_k;
  const double* amp;  ///< sqrt(1/(pi k))
};

/// out[i - a] += sum over nodes [0, m) of c_j J0(k_j r_i), rows a <= i < b: the series
/// below k r = 12, the expansion with recurred phasors above (the operations, and so the
/// round-off, of the table build before the transform).
void DirectRows(const Nodes& nd, std::size_t m_nodes, double r0, double dr, std::size_t a, std::size_t b,
                Complex* out) {
  if (m_nodes == 0 || b <= a) return;
  using Eigen::ArrayXd;
  const auto m = static_cast<Eigen::Index>(m_nodes);
  // Local copies (not maps of the caller's arrays): with them the compiler vectorises the
  // expansion's loop as it did in the table build before the transform (20 % faster).
  const ArrayXd k = Eigen::Map<const ArrayXd>(nd.k, m), cr = Eigen::Map<const ArrayXd>(nd.cr, m),
                ci = Eigen::Map<const ArrayXd>(nd.ci, m), inv_k = Eigen::Map<const ArrayXd>(nd.inv_k, m),
                amp = Eigen::Map<const ArrayXd>(nd.amp, m);
  ArrayXd wr(m), wi(m), zr(m), zi(m), jv(m), tmp(m);
  for (Eigen::Index j = 0; j < m; ++j) {
    wr[j] = std::cos(k[j] * dr);  // cos and sin of one argument: fused into sincos
    wi[j] = std::sin(k[j] * dr);
  }
  // Nodes [0, split) use the series at this row (k r < 12).
  std::size_t split = m_nodes;
  for (std::size_t i = a; i < b; ++i) {
    const double r = r0 + static_cast<double>(i) * dr;
    if ((i - a) % kResync == 0) {
      for (Eigen::Index j = 0; j < m; ++j) {
        zr[j] = std::cos(k[j] * r);
        zi[j] = std::sin(k[j] * r);
      }
    }
    const double kt = kAsymptoticThreshold / r;
    while (split > 0 && k[static_cast<Eigen::Index>(split) - 1] >= kt) --split;
    Complex sum = out[i - a];
    const Eigen::Index s = static_cast<Eigen::Index>(split);
    if (s > 0) {
      // Series part (k r < 12), Horner in t = (k r)^2 on the whole segment.
      auto t = tmp.head(s);
      t = k.head(s) * r;
      t = t * t;
      auto acc = jv.head(s);
      acc.setConstant(kJ0Series.c[kJ0SeriesTerms - 1]);
      for (int q = kJ0SeriesTerms - 2; q >= 0; --q) acc = acc * t + kJ0Series.c[q];
      sum += Complex((cr.head(s) * acc).sum(), (ci.head(s) * acc).sum());
    }
    // Asymptotic part (k r >= 12), fused with the phasor update; two partial sums.
    {
      const double inv_r = 1.0 / r, amp_r = 1.0 / std::sqrt(r);
      double* zr_p = zr.data();
      double* zi_p = zi.data();
      const double *wr_p = wr.data(), *wi_p = wi.data(), *ik_p = inv_k.data(), *am_p = amp.data(),
                   *cr_p = cr.data(), *ci_p = ci.data();
      auto j0_at = [&](Eigen::Index j) {
        const double ix = ik_p[j] * inv_r, u = ix * ix;
        const double p = 1.0 + u * (-kHankelA[2] + u * (kHankelA[4] + u * (-kHankelA[6] + u * kHankelA[8])));
        const double q = ix * (-kHankelA[1] + u * (kHankelA[3] + u * (-kHankelA[5] + u * (kHankelA[7] - u * kHankelA[9]))));
        const double c = zr_p[j], sn = zi_p[j];
        // cos(x - pi/4) = (cos x + sin x)/sqrt2, sin(x - pi/4) = (sin x - cos x)/sqrt2;
        // the 1/sqrt2 is folded into amp.
        return am_p[j] * amp_r * (p * (c + sn) - q * (sn - c));
      };
      double sr0 = 0.0, sr1 = 0.0, si0 = 0.0, si1 = 0.0;  // two independent partial sums
      Eigen::Index j = s;
      for (; j + 1 < m; j += 2) {
        const double a0 = j0_at(j), a1 = j0_at(j + 1);
        sr0 += cr_p[j] * a0;
        si0 += ci_p[j] * a0;
        sr1 += cr_p[j + 1] * a1;
        si1 += ci_p[j + 1] * a1;
      }
      if (j < m) {
        const double a0 = j0_at(j);
        sr0 += cr_p[j] * a0;
        si0 += ci_p[j] * a0;
      }
      sum += Complex(sr0 + sr1, si0 + si1);
      for (Eigen::Index j = 0; j < m; ++j) {  // e^{ik(r+dr)} = e^{ikr} e^{ik dr}
        const double c = zr_p[j];
        zr_p[j] = c * wr_p[j] - zi_p[j] * wi_p[j];
        zi_p[j] = c * wi_p[j] + zi_p[j] * wr_p[j];
      }
    }
    out[i - a] = sum;
  }
}

// The transform's grid on rows a .. b-1 (file comment): modes, oversampled grid, its step,
// the Gaussian's width tau, the row of mode 0 and the first row's distance.
struct TransformGrid {
  std::size_t rows = 0, modes = 0, grid_n = 0;
  double h = 0.0, tau = 0.0, half = 0.0, r_c = 0.0, r_a = 0.0;
};

TransformGrid MakeTransformGrid(double r0, double dr, std::size_t a, std::size_t b) {
  TransformGrid t;
  t.rows = b - a;
  t.modes = NiceSize(t.rows);
  t.grid_n = static_cast<std::size_t>(kOversampling * static_cast<double>(t.modes));
  t.h = kTwoPi / static_cast<double>(t.grid_n);
  t.tau = kPi * kSpread / (static_cast<double>(t.modes) * static_cast<double>(t.modes) * kOversampling *
                           (kOversampling - 0.5));
  t.half = static_cast<double>(t.modes / 2);
  t.r_c = r0 + (static_cast<double>(a) + t.half) * dr;  // row of mode 0
  t.r_a = r0 + static_cast<double>(a) * dr;
  return t;
}

constexpr int kWidth = 2 * kSpread;

// Per far node: its spreading weights e^{-(xi_l - x_j)^2/(4 tau)} at l = start + p,
// p = 0 .. kWidth-1, its base strengths z_j Re c_j and z_j Im c_j (z_j = e^{i k_j r_c}
// k_j^-1/2 sqrt(pi)), and k_j r_a (the terms it needs).
struct SpreadNodes {
  std::vector<double> weight;
  std::vector<std::size_t> start;
  std::vector<Complex> base_r, base_i;
  std::vector<double> xa;
};

SpreadNodes MakeSpreadNodes(const Nodes& nd, const std::vector<std::size_t>& far, double dr, const TransformGrid& t) {
  const std::size_t nf = far.size();
  SpreadNodes s;
  s.weight.resize(nf * kWidth);
  s.start.resize(nf);
  s.base_r.resize(nf);
  s.base_i.resize(nf);
  s.xa.resize(nf);
  std::vector<double> e3(kWidth);
  for (int p = 0; p < kWidth; ++p) {
    const double x = (p + 1 - kSpread) * t.h;
    e3[static_cast<std::size_t>(p)] = std::exp(-x * x / (4.0 * t.tau));
  }
  for (std::size_t n = 0; n < nf; ++n) {
    const std::size_t j = far[n];
    double x = std::fmod(nd.k[j] * dr, kTwoPi);
    if (x < 0.0) x += kTwoPi;
    auto l0 = static_cast<std::size_t>(x / t.h);
    if (l0 >= t.grid_n) l0 = t.grid_n - 1;
    const double delta = x - static_cast<double>(l0) * t.h;  // in [0, h)
    const double e1 = std::exp(-delta * delta / (4.0 * t.tau)), e2 = std::exp(delta * t.h / (2.0 * t.tau));
    // p = 1 - kSpread .. kSpread: w = e1 e2^p e3(p); e2^p by powers from p = 0 both ways.
    double* w = s.weight.data() + n * kWidth;
    double up = 1.0;
    for (int p = 0; p <= kSpread; ++p) {
      w[p + kSpread - 1] = e1 * up * e3[static_cast<std::size_t>(p + kSpread - 1)];
      up *= e2;
    }
    // e2^-p by products of 1/e2 (a chain of divisions before, one per power; the powers
    // agree to round-off).
    const double inv_e2 = 1.0 / e2;
    double down = inv_e2;
    for (int p = -1; p >= 1 - kSpread; --p) {
      w[p + kSpread - 1] = e1 * down * e3[static_cast<std::size_t>(p + kSpread - 1)];
      down *= inv_e2;
    }
    s.start[n] = (l0 + t.grid_n - (kSpread - 1)) % t.grid_n;
    const Complex z = std::polar(nd.amp[j] * std::sqrt(kPi), nd.k[j] * t.r_c);  // k^-1/2 e^{ik r_c}
    s.base_r[n] = nd.cr[j] * z;
    s.base_i[n] = nd.ci[j] * z;
    s.xa[n] = nd.k[j] * t.r_a;
  }
  return s;
}

// Term m's strengths base k_j^-m spread onto the grids g_r and g_i (zeroed first), the
// nodes whose term m is below kTermFloor left out (m > 0). False if no node needs it.
bool SpreadTerm(const SpreadNodes& s, int m, const std::vector<double>& inv_k_pow, const std::vector<double>& inv_x_pow,
                std::vector<Complex>& grid_r, std::vector<Complex>& grid_i) {
  const std::size_t grid_n = grid_r.size();
  std::fill(grid_r.begin(), grid_r.end(), Complex(0.0, 0.0));
  std::fill(grid_i.begin(), grid_i.end(), Complex(0.0, 0.0));
  bool any = false;
  const double am = kHankelA[m];
  for (std::size_t n = 0; n < s.start.size(); ++n) {
    if (m > 0 && am * inv_x_pow[n] < kTermFloor) continue;
    any = true;
    const Complex sa = s.base_r[n] * inv_k_pow[n], sb = s.base_i[n] * inv_k_pow[n];
    const double* w = s.weight.data() + n * kWidth;
    const std::size_t l0 = s.start[n];
    if (l0 + kWidth <= grid_n) {
      // (re, im) pairs as two-lane vectors: the same products and sums, element by
      // element, as `ga[p] += w[p] * sa`, which the compiler left scalar.
      double* ga = reinterpret_cast<double*>(grid_r.data() + l0);
      double* gb = reinterpret_cast<double*>(grid_i.data() + l0);
      const Pair va = {sa.real(), sa.imag()}, vb = {sb.real(), sb.imag()};
      for (int p = 0; p < kWidth; ++p) {
        const Pair wp = {w[p], w[p]};
        StorePair(ga + 2 * p, LoadPair(ga + 2 * p) + wp * va);
        StorePair(gb + 2 * p, LoadPair(gb + 2 * p) + wp * vb);
      }
    } else {
      for (int p = 0; p < kWidth; ++p) {
        const std::size_t l = (l0 + static_cast<std::size_t>(p)) % grid_n;
        grid_r[l] += w[p] * sa;
        grid_i[l] += w[p] * sb;
      }
    }
  }
  return any;
}

// H_g = cp g_r,g + conj(cp g_r,-g) + i (cp g_i,g + conj(cp g_i,-g)), cp = beta+ of the
// term (file comment of TransformRows), its products written out (std::complex's
// operator* checks each for NaN, which kept this loop as costly as the spreading).
void CombineTerm(const Complex& cp, const std::vector<Complex>& grid_r, const std::vector<Complex>& grid_i,
                 std::vector<Complex>& grid_h) {
  const std::size_t grid_n = grid_r.size();
  const double pr = cp.real(), pi = cp.imag();
  auto mul = [&](const Complex& x, double& re, double& im) {
    re = pr * x.real() - pi * x.imag();
    im = pr * x.imag() + pi * x.real();
  };
  for (std::size_t g = 0; g < grid_n; ++g) {
    const std::size_t mg = g == 0 ? 0 : grid_n - g;  // -g modulo N
    double ar, ai, br, bi, cr, ci, dr, di;
    mul(grid_r[g], ar, ai);
    mul(grid_r[mg], br, bi);
    mul(grid_i[g], cr, ci);
    mul(grid_i[mg], dr, di);
    const Complex hr(ar + br, ai + -bi), hi(cr + dr, ci + -di);  // cp g + conj(cp g_-)
    grid_h[g] = Complex(hr.real() - hi.imag(), hr.imag() + hi.real());  // hr + i hi
  }
}

/// out[i - a] += the expansion's sum over the nodes `far` (all with k r_a >= 12) at rows
/// a <= i < b, by Gaussian gridding (file comment).
///
/// With the grids g_r, g_i of the strengths Re c_j z_j k_j^-m and Im c_j z_j k_j^-m and
/// their DFTs A_r, A_i (sum_g g_g w^{lg}, w = e^{2 pi i/N}), F_m^+ = A_r + i A_i and
/// conj(F_m^-) = A_r - i A_i, so the term's
///   beta+ F_m^+ + conj(beta+) F_m^- = 2 Re(beta+ A_r) + 2 i Re(beta+ A_i),
/// beta+ = e^{-i pi/4} beta_m, and 2 Re(beta+ A_l) is the DFT of beta+ g_g +
/// conj(beta+ g_{-g}) (conj(A_l) = sum_g conj(g_{-g}) w^{lg}). So one DFT of H_g
/// (CombineTerm) gives the term at every row (two DFTs, of c and conj(c), before).
void TransformRows(const Nodes& nd, const std::vector<std::size_t>& far, double r0, double dr, std::size_t a,
                   std::size_t b, Complex* out) {
  const TransformGrid t = MakeTransformGrid(r0, dr, a, b);
  const std::size_t rows = t.rows, grid_n = t.grid_n, nf = far.size();
  const SpreadNodes nodes = MakeSpreadNodes(nd, far, dr, t);
  std::vector<Complex> grid_r(grid_n), grid_i(grid_n), grid_h(grid_n);
  std::vector<Complex> sum_m(rows, Complex(0.0, 0.0));
  // r^-m for the rows, updated term by term.
  std::vector<double> inv_r(rows), r_pow(rows, 1.0);
  for (std::size_t i = 0; i < rows; ++i) inv_r[i] = 1.0 / (r0 + static_cast<double>(a + i) * dr);
  std::vector<double> deconv(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    const double mode = static_cast<double>(i) - t.half;
    deconv[i] = std::exp(mode * mode * t.tau) / (static_cast<double>(grid_n) * std::sqrt(t.tau / kPi));
  }
  const Complex rot_p = std::polar(1.0, -0.25 * kPi);
  std::vector<double> inv_k_pow(nf, 1.0);  // k_j^-m
  std::vector<double> inv_x_pow(nf, 1.0);  // (k_j r_a)^-m
  for (int m = 0; m < kTerms; ++m) {
    if (m > 0)
      for (std::size_t n = 0; n < nf; ++n) {
        inv_k_pow[n] *= nd.inv_k[far[n]];
        inv_x_pow[n] /= nodes.xa[n];
      }
    if (!SpreadTerm(nodes, m, inv_k_pow, inv_x_pow, grid_r, grid_i)) break;  // the terms' floors fall with m
    CombineTerm(rot_p * Beta(m), grid_r, grid_i, grid_h);
    fft::ComplexDft(grid_h.data(), grid_n, fft::Direction::kBackward);
    for (std::size_t i = 0; i < rows; ++i) {
      const auto mode = static_cast<std::ptrdiff_t>(i) - static_cast<std::ptrdiff_t>(t.modes / 2);
      const std::size_t l = mode >= 0 ? static_cast<std::size_t>(mode) : grid_n - static_cast<std::size_t>(-mode);
      sum_m[i] += r_pow[i] * (grid_h[l] * deconv[i]);
      r_pow[i] *= inv_r[i];
    }
  }
  const double scale = std::sqrt(2.0 / kPi) * 0.5;
  for (std::size_t i = 0; i < rows; ++i) out[i] += scale * std::sqrt(inv_r[i]) * sum_m[i];
}

}  // namespace

void UniformHankelSum(std::span<const double> k, std::span<const Complex> c, double r0, double dr,
                      std::size_t first, std::span<Complex> out, bool fast) {
  const std::size_t m = k.size(), n = first + out.size();
  if (m == 0 || out.empty()) return;
  auto row = [&](std::size_t i) { return out.data() + (i - first); };
  std::vector<double> cr(m), ci(m), inv_k(m), amp(m);
  for (std::size_t j = 0; j < m; ++j) {
    cr[j] = c[j].real();
    ci[j] = c[j].imag();
    inv_k[j] = 1.0 / k[j];
    amp[j] = std::sqrt(inv_k[j]) / std::sqrt(kPi);  // sqrt(2/(pi k)) / sqrt(2)
  }
  const Nodes nd{k.data(), cr.data(), ci.data(), inv_k.data(), amp.data()};
  if (!fast) {
    DirectRows(nd, m, r0, dr, first, n, row(first));
    return;
  }
  // Blocks of rows [a, b) with r_b <= 2 r_a (at least kMinTransformRows rows).
  std::vector<std::size_t> far;
  for (std::size_t a = first; a < n;) {
    const double r_a = r0 + static_cast<double>(a) * dr;
    std::size_t b = a + std::max<std::size_t>(kMinTransformRows, static_cast<std::size_t>(std::ceil(r_a / dr)));
    if (b + kMinTransformRows > n) b = n;
    b = std::min(b, n);
    // Nodes with k r_a >= 12 (the expansion at every row of the block) go to the
    // transform, the others stay direct.
    const double kt = kAsymptoticThreshold / r_a;
    far.clear();
    std::vector<std::size_t> direct;
    for (std::size_t j = 0; j < m; ++j) (k[j] >= kt ? far : direct).push_back(j);
    const std::size_t rows = b - a;
    const double modes = static_cast<double>(NiceSize(rows));
    const double transform_cost =
        static_cast<double>(far.size()) * kTerms * 2.0 * (2 * kSpread) * kSpreadCost +
        kTerms * 2.0 * kFftCost * kOversampling * modes * std::log2(kOversampling * modes);
    const double direct_cost = kDirectCost * static_cast<double>(far.size()) * static_cast<double>(rows);
    if (rows < kMinTransformRows || far.empty() || transform_cost >= direct_cost) {
      DirectRows(nd, m, r0, dr, a, b, row(a));
    } else {
      // The direct nodes: gathered in their order (the series switch is per node).
      std::vector<double> dk(direct.size()), dcr(direct.size()), dci(direct.size()), dik(direct.size()),
          damp(direct.size());
      for (std::size_t q = 0; q < direct.size(); ++q) {
        const std::size_t j = direct[q];
        dk[q] = k[j];
        dcr[q] = cr[j];
        dci[q] = ci[j];
        dik[q] = inv_k[j];
        damp[q] = amp[j];
      }
      const Nodes dn{dk.data(), dcr.data(), dci.data(), dik.data(), damp.data()};
      DirectRows(dn, direct.size(), r0, dr, a, b, row(a));
      TransformRows(nd, far, r0, dr, a, b, row(a));
    }
    a = b;
  }
}

}  // namespace railvib::soil::internal
