// Exact stiffness matrices of layered soil in the wavenumber domain; see layered_kernel.hpp.
#include "layered_kernel.hpp"

#include <array>
#include <cmath>

namespace railvib::soil::internal {
namespace {

// The algebra in plain (re, im) pairs: std::complex's operator* checks every product for
// NaN (a call to __muldc3 behind a branch) and Eigen's fixed-size complex matrices add
// row swaps and temporaries; with them the kernel's 2x2 solves cost about twice as much.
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

/// X = B A^{-1} for 2 x 2 matrices in closed form: B adj(A) / det A (a pivoted
/// elimination costs twice as much; for a 2 x 2 both carry the same cancellation in det A,
/// the P/SV basis degeneracy of layered_kernel.hpp).
Mat<2> TimesInverse(const Mat<2>& b, const Mat<2>& a) {
  const Cx det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
  const Cx inv = Reciprocal(det);
  Mat<2> x;
  for (int r = 0; r < 2; ++r) {
    x[r][0] = (b[r][0] * a[1][1] - b[r][1] * a[1][0]) * inv;
    x[r][1] = (b[r][1] * a[0][0] - b[r][0] * a[0][1]) * inv;
  }
  return x;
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
    const Mat<2> dt = TimesInverse(t, d);  // K = -T D^{-1}
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) s[r][c] = -dt[r][c];
  }
  for (auto it = layers.rbegin(); it != layers.rend(); ++it) {
    const Waves w = MakeWaves(k, it->m);
    const Cx ep = ExpNeg(w.nu_p, it->thickness);
    const Cx es = ExpNeg(w.nu_s, it->thickness);
    // The layer's waves in 2 x 2 blocks (columns P, S; E = diag(e_P, e_S)): displacements
    // u(0) = P a_d + Q E a_u, u(h) = P E a_d + Q a_u, nodal forces f(0) = A a_d + B E a_u,
    // f(h) = -A E a_d - B a_u (down-going amplitudes a_d referred to the top, up-going a_u
    // to the bottom; the file comment's waves).
    const Mat<2> pm = {{{-w.ik, w.nu_s}, {-w.nu_p, -w.ik}}};
    const Mat<2> qm = {{{-w.ik, -w.nu_s}, {w.nu_p, -w.ik}}};
    const Cx txz_pd = 2.0 * (w.ik * w.mu * w.nu_p), tzz_p = w.mu * w.two_k2_ks2;
    const Cx txz_s = -(w.mu * w.two_k2_ks2), tzz_sd = 2.0 * (w.ik * w.mu * w.nu_s);
    const Mat<2> am = {{{-txz_pd, -txz_s}, {-tzz_p, -tzz_sd}}};
    const Mat<2> bm = {{{txz_pd, -txz_s}, {-tzz_p, tzz_sd}}};
    // The bottom node carries no external load: f(h) + S u(h) = 0, i.e.
    // (S P - A) E a_d + (S Q - B) a_u = 0, so a_u = R a_d with R = (B - S Q)^{-1} (S P - A) E.
    // Then S <- (A + B E R)(P + Q E R)^{-1}: Kausel & Roesset's condensation of the bottom
    // node, S <- K_tt - K_tb (K_bb + S)^{-1} K_bt with K = T D^{-1}, without the 4 x 4 solve.
    Mat<2> lhs, rhs;  // B - S Q and (S P - A) E
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) {
        lhs[r][c] = bm[r][c] - (s[r][0] * qm[0][c] + s[r][1] * qm[1][c]);
        const Cx e = c == 0 ? ep : es;
        rhs[r][c] = ((s[r][0] * pm[0][c] + s[r][1] * pm[1][c]) - am[r][c]) * e;
      }
    // R = lhs^{-1} rhs (closed form), then E R (rows scaled).
    const Cx det = lhs[0][0] * lhs[1][1] - lhs[0][1] * lhs[1][0];
    const Cx inv = Reciprocal(det);
    Mat<2> er;
    for (int c = 0; c < 2; ++c) {
      er[0][c] = ep * ((lhs[1][1] * rhs[0][c] - lhs[0][1] * rhs[1][c]) * inv);
      er[1][c] = es * ((lhs[0][0] * rhs[1][c] - lhs[1][0] * rhs[0][c]) * inv);
    }
    Mat<2> num, den;  // A + B E R and P + Q E R
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) {
        num[r][c] = am[r][c] + (bm[r][0] * er[0][c] + bm[r][1] * er[1][c]);
        den[r][c] = pm[r][c] + (qm[r][0] * er[0][c] + qm[r][1] * er[1][c]);
      }
    s = TimesInverse(num, den);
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
