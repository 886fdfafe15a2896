// Exact stiffness matrices of layered soil in the wavenumber domain; see layered_kernel.hpp.
#include "layered_kernel.hpp"

#include <array>
#include <cmath>
#include <utility>

namespace railvib::soil::internal {
namespace {

// The algebra in plain (re, im) pairs: std::complex's operator* checks every product for
// NaN (a call to __muldc3 behind a branch) and Eigen's fixed-size complex matrices add
// row swaps and temporaries; with them the kernel's 4x4 and 2x2 solves cost about twice
// as much. The operations and their order are those of the Eigen version before
// (Kausel & Roesset's condensation, the same pivots): the values agree to round-off.
struct Cx {
  double re, im;
};
inline Cx operator+(Cx a, Cx b) { return {a.re + b.re, a.im + b.im}; }
inline Cx operator-(Cx a, Cx b) { return {a.re - b.re, a.im - b.im}; }
inline Cx operator-(Cx a) { return {-a.re, -a.im}; }
inline Cx operator*(Cx a, Cx b) { return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; }
inline Cx operator*(double s, Cx a) { return {s * a.re, s * a.im}; }
inline double Norm(Cx a) { return a.re * a.re + a.im * a.im; }
/// conj(a) / |a|^2 (the pivots' reciprocal, as the Eigen version computed it).
inline Cx Reciprocal(Cx a) {
  const double n = Norm(a);
  return {a.re / n, -a.im / n};
}
inline Cx ToCx(Complex z) { return {z.real(), z.imag()}; }

template <int N>
using Mat = std::array<std::array<Cx, N>, N>;

struct Waves {
  Cx nu_p, nu_s, ik, two_k2_ks2, mu;
};

Waves MakeWaves(double k, const ComplexMaterial& m) {
  Waves w;
  w.nu_p = ToCx(RadiatingSqrt(k, m.kp * m.kp));
  w.nu_s = ToCx(RadiatingSqrt(k, m.ks * m.ks));
  w.ik = {0.0, k};
  w.two_k2_ks2 = ToCx(2.0 * k * k - m.ks * m.ks);
  w.mu = ToCx(m.mu);
  return w;
}

// Complex k (the pole search): the principal roots, Re nu >= 0. Near the real axis with
// Re k above every branch point this is the continuation of the radiating branch.
Waves MakeWaves(Complex k, const ComplexMaterial& m) {
  Waves w;
  w.nu_p = ToCx(std::sqrt(k * k - m.kp * m.kp));
  w.nu_s = ToCx(std::sqrt(k * k - m.ks * m.ks));
  w.ik = ToCx(Complex(0.0, 1.0) * k);
  w.two_k2_ks2 = ToCx(2.0 * k * k - m.ks * m.ks);
  w.mu = ToCx(m.mu);
  return w;
}

/// e^{-z h} (exp of the real part times the phasor of the imaginary part).
inline Cx ExpNeg(Cx z, double h) {
  const double mag = std::exp(-z.re * h), ph = -z.im * h;
  return {mag * std::cos(ph), mag * std::sin(ph)};
}

/// X = B A^{-1} for N x N matrices, by Gaussian elimination with partial pivoting on
/// A^T X^T = B^T (pivots chosen by |.|^2, rows scaled by the pivot's reciprocal: no
/// library complex division or hypot).
template <int N>
Mat<N> TimesInverse(const Mat<N>& b, const Mat<N>& a) {
  Mat<N> m, x;  // m = a^T, x = b^T
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) {
      m[r][c] = a[c][r];
      x[r][c] = b[c][r];
    }
  for (int c = 0; c < N; ++c) {
    int p = c;
    double best = Norm(m[c][c]);
    for (int r = c + 1; r < N; ++r)
      if (const double v = Norm(m[r][c]); v > best) {
        best = v;
        p = r;
      }
    if (p != c) {
      std::swap(m[p], m[c]);
      std::swap(x[p], x[c]);
    }
    const Cx inv{m[c][c].re / best, -m[c][c].im / best};
    for (int r = c + 1; r < N; ++r) {
      const Cx f = m[r][c] * inv;
      for (int j = c + 1; j < N; ++j) m[r][j] = m[r][j] - f * m[c][j];
      for (int j = 0; j < N; ++j) x[r][j] = x[r][j] - f * x[c][j];
    }
  }
  for (int c = N - 1; c >= 0; --c) {
    const Cx inv = Reciprocal(m[c][c]);
    for (int j = 0; j < N; ++j) {
      Cx v = x[c][j];
      for (int q = c + 1; q < N; ++q) v = v - m[c][q] * x[q][j];
      x[c][j] = v * inv;
    }
  }
  Mat<N> out;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) out[r][c] = x[c][r];
  return out;
}

template <class K>
Complex Flexibility(K k, const std::vector<LayerMaterial>& layers, const ComplexMaterial& half_space) {
  // Half-space: the two down-going waves.
  Mat<2> s;
  {
    const Waves w = MakeWaves(k, half_space);
    const Mat<2> d = {{{-w.ik, w.nu_s},      // u_x of P down, S down
                       {-w.nu_p, -w.ik}}};   // u_z
    const Mat<2> t = {{{2.0 * (w.ik * w.mu * w.nu_p), -(w.mu * w.two_k2_ks2)},  // sigma_xz
                       {w.mu * w.two_k2_ks2, 2.0 * (w.ik * w.mu * w.nu_s)}}};   // sigma_zz
    const Mat<2> dt = TimesInverse<2>(t, d);  // K = -T D^{-1}
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) s[r][c] = -dt[r][c];
  }
  for (auto it = layers.rbegin(); it != layers.rend(); ++it) {
    const Waves w = MakeWaves(k, it->m);
    const Cx ep = ExpNeg(w.nu_p, it->thickness);
    const Cx es = ExpNeg(w.nu_s, it->thickness);
    // Columns: P down, S down, P up, S up. Rows: u_x(0), u_z(0), u_x(h), u_z(h).
    const Cx ik_ep = w.ik * ep, ik_es = w.ik * es, nus_es = w.nu_s * es, nup_ep = w.nu_p * ep;
    const Mat<4> d = {{{-w.ik, w.nu_s, -ik_ep, -nus_es},
                       {-w.nu_p, -w.ik, nup_ep, -ik_es},
                       {-ik_ep, nus_es, -w.ik, -w.nu_s},
                       {-nup_ep, -ik_es, w.nu_p, -w.ik}}};
    const Cx txz_pd = 2.0 * (w.ik * w.mu * w.nu_p), tzz_p = w.mu * w.two_k2_ks2;
    const Cx txz_s = -(w.mu * w.two_k2_ks2), tzz_sd = 2.0 * (w.ik * w.mu * w.nu_s);
    // Rows: -t_xz(0), -t_zz(0), +t_xz(h), +t_zz(h); up-going waves flip sigma_xz (P) and
    // sigma_zz (S).
    const Cx txz_pd_ep = txz_pd * ep, txz_s_es = txz_s * es, tzz_p_ep = tzz_p * ep, tzz_sd_es = tzz_sd * es;
    const Mat<4> t = {{{-txz_pd, -txz_s, txz_pd_ep, -txz_s_es},
                       {-tzz_p, -tzz_sd, -tzz_p_ep, tzz_sd_es},
                       {txz_pd_ep, txz_s_es, -txz_pd, txz_s},
                       {tzz_p_ep, tzz_sd_es, tzz_p, -tzz_sd}}};
    const Mat<4> kl = TimesInverse<4>(t, d);  // K = T D^{-1}
    // Condense the bottom node (no external load): S <- K_tt - K_tb (K_bb + S)^{-1} K_bt.
    // K_tb (K_bb + S)^{-1} by TimesInverse, then times K_bt.
    Mat<2> kbb, ktb;
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) {
        kbb[r][c] = kl[2 + r][2 + c] + s[r][c];
        ktb[r][c] = kl[r][2 + c];
      }
    const Mat<2> x = TimesInverse<2>(ktb, kbb);
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) s[r][c] = kl[r][c] - (x[r][0] * kl[2][c] + x[r][1] * kl[3][c]);
  }
  // (S^{-1})_zz = S_xx / det S.
  const Cx det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
  const Cx g = s[0][0] * Cx{det.re, -det.im};
  const double n = Norm(det);
  return {g.re / n, g.im / n};
}

}  // namespace

Complex LayeredSurfaceFlexibility(double k, const std::vector<LayerMaterial>& layers,
                                  const ComplexMaterial& half_space) {
  return Flexibility(k, layers, half_space);
}

Complex LayeredSurfaceFlexibility(Complex k, const std::vector<LayerMaterial>& layers,
                                  const ComplexMaterial& half_space) {
  return Flexibility(k, layers, half_space);
}

}  // namespace railvib::soil::internal
