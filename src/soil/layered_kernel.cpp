// Exact stiffness matrices of layered soil in the wavenumber domain; see layered_kernel.hpp.
#include "layered_kernel.hpp"

#include <Eigen/Dense>

namespace railvib::soil::internal {
namespace {

using Mat2c = Eigen::Matrix2cd;
using Mat4c = Eigen::Matrix4cd;

struct Waves {
  Complex nu_p, nu_s, ik, two_k2_ks2, mu;
};

Waves MakeWaves(double k, const ComplexMaterial& m) {
  Waves w;
  w.nu_p = RadiatingSqrt(k, m.kp * m.kp);
  w.nu_s = RadiatingSqrt(k, m.ks * m.ks);
  w.ik = Complex(0.0, k);
  w.two_k2_ks2 = 2.0 * k * k - m.ks * m.ks;
  w.mu = m.mu;
  return w;
}

// Complex k (the pole search): the principal roots, Re nu >= 0. Near the real axis with
// Re k above every branch point this is the continuation of the radiating branch.
Waves MakeWaves(Complex k, const ComplexMaterial& m) {
  Waves w;
  w.nu_p = std::sqrt(k * k - m.kp * m.kp);
  w.nu_s = std::sqrt(k * k - m.ks * m.ks);
  w.ik = Complex(0.0, 1.0) * k;
  w.two_k2_ks2 = 2.0 * k * k - m.ks * m.ks;
  w.mu = m.mu;
  return w;
}

/// X = B A^{-1} for N x N matrices, by Gaussian elimination with partial pivoting on
/// A^T X^T = B^T (pivots chosen by |.|^2, rows scaled by the pivot's reciprocal: no
/// library complex division or hypot, which dominated the kernel's cost).
template <int N>
Eigen::Matrix<Complex, N, N> TimesInverse(const Eigen::Matrix<Complex, N, N>& b,
                                          const Eigen::Matrix<Complex, N, N>& a) {
  Eigen::Matrix<Complex, N, N> m = a.transpose();
  Eigen::Matrix<Complex, N, N> x = b.transpose();
  for (int c = 0; c < N; ++c) {
    int p = c;
    double best = std::norm(m(c, c));
    for (int r = c + 1; r < N; ++r)
      if (const double v = std::norm(m(r, c)); v > best) {
        best = v;
        p = r;
      }
    if (p != c) {
      m.row(p).swap(m.row(c));
      x.row(p).swap(x.row(c));
    }
    const Complex inv = std::conj(m(c, c)) / best;
    for (int r = c + 1; r < N; ++r) {
      const Complex f = m(r, c) * inv;
      for (int j = c + 1; j < N; ++j) m(r, j) -= f * m(c, j);
      for (int j = 0; j < N; ++j) x(r, j) -= f * x(c, j);
    }
  }
  for (int c = N - 1; c >= 0; --c) {
    const Complex inv = std::conj(m(c, c)) / std::norm(m(c, c));
    for (int j = 0; j < N; ++j) {
      Complex v = x(c, j);
      for (int q = c + 1; q < N; ++q) v -= m(c, q) * x(q, j);
      x(c, j) = v * inv;
    }
  }
  return x.transpose();
}

template <class K>
Complex Flexibility(K k, const std::vector<LayerMaterial>& layers, const ComplexMaterial& half_space) {
  // Half-space: the two down-going waves.
  Mat2c s;
  {
    const Waves w = MakeWaves(k, half_space);
    Mat2c d, t;
    d << -w.ik, w.nu_s,      // u_x of P down, S down
        -w.nu_p, -w.ik;      // u_z
    t << 2.0 * w.ik * w.mu * w.nu_p, -w.mu * w.two_k2_ks2,   // sigma_xz
        w.mu * w.two_k2_ks2, 2.0 * w.ik * w.mu * w.nu_s;     // sigma_zz
    s = -TimesInverse<2>(t, d);  // K = -T D^{-1}
  }
  for (auto it = layers.rbegin(); it != layers.rend(); ++it) {
    const Waves w = MakeWaves(k, it->m);
    const Complex ep = std::exp(-w.nu_p * it->thickness);
    const Complex es = std::exp(-w.nu_s * it->thickness);
    // Columns: P down, S down, P up, S up. Rows: u_x(0), u_z(0), u_x(h), u_z(h).
    Mat4c d, t;
    d << -w.ik, w.nu_s, -w.ik * ep, -w.nu_s * es,
        -w.nu_p, -w.ik, w.nu_p * ep, -w.ik * es,
        -w.ik * ep, w.nu_s * es, -w.ik, -w.nu_s,
        -w.nu_p * ep, -w.ik * es, w.nu_p, -w.ik;
    const Complex txz_pd = 2.0 * w.ik * w.mu * w.nu_p, tzz_p = w.mu * w.two_k2_ks2;
    const Complex txz_s = -w.mu * w.two_k2_ks2, tzz_sd = 2.0 * w.ik * w.mu * w.nu_s;
    // Rows: -t_xz(0), -t_zz(0), +t_xz(h), +t_zz(h); up-going waves flip sigma_xz (P) and
    // sigma_zz (S).
    t << -txz_pd, -txz_s, txz_pd * ep, -txz_s * es,
        -tzz_p, -tzz_sd, -tzz_p * ep, tzz_sd * es,
        txz_pd * ep, txz_s * es, -txz_pd, txz_s,
        tzz_p * ep, tzz_sd * es, tzz_p, -tzz_sd;
    const Mat4c kl = TimesInverse<4>(t, d);  // K = T D^{-1}
    // Condense the bottom node (no external load): S <- K_tt - K_tb (K_bb + S)^{-1} K_bt.
    // K_tb (K_bb + S)^{-1} by TimesInverse, then times K_bt.
    const Mat2c kbb = kl.block<2, 2>(2, 2) + s;
    s = kl.block<2, 2>(0, 0) - TimesInverse<2>(Mat2c(kl.block<2, 2>(0, 2)), kbb) * kl.block<2, 2>(2, 0);
  }
  // (S^{-1})_zz = S_xx / det S.
  const Complex det = s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0);
  return s(0, 0) * std::conj(det) / std::norm(det);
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
