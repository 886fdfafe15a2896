// The closed-form part of the surface Green's function's wavenumber kernel, and its
// transforms into the two domains where the ground transfer needs them
// (docs/ground-transfer.md; [Kouroussis2015] section 2.4).
//
// The kernel g(k, omega) [m^3/N] (greens_function.hpp) of the vertical surface
// displacement under a vertical surface point load is split, at each frequency, as
//   g(k) = s(k) + h(k),
// where s holds every part of g that makes G long-ranged and has closed-form transforms,
// and the remainder h is bounded, smooth but for square-root branch points at k_P and k_S,
// and O(k^-5) at large k:
//   s(k) = C [ (k^2 + a^2)^{-1/2} + c2 (k^2 + a^2)^{-3/2} ]                  (static, 1/r)
//        + D [ (k^2 + a_d^2)^{-1/2} - (k^2 + e^2)^{-1/2} ]                      (layered only)
//        + sum_p 2 k_p rho_p (k_p^2 + a^2)^2 / ((k^2 - k_p^2) (k^2 + a^2)^2)    (surface waves)
//   - C = (1 - nu)/mu* and a = Re k_S of the top material: g -> C/k at large k and as
//     omega -> 0 (Boussinesq); a > 0 only regularises the subtraction at small k.
//   - c2 makes h = O(k^-5) (the k^-3 term of g's expansion, greens_function.hpp).
//   - D = C_deep - C (layered): for k << 1/H (H the total thickness of the layers) g is
//     the deep half-space's, (1 - nu_d)/(mu*_d k); this term carries that long-range
//     static field (a_d = Re k_S of the half-space, e = 1/H), and c2 is adjusted for its
//     k^-3 tail.
//   - p: simple poles k_p (Im k_p < 0) of g with residues rho_p: the Rayleigh pole
//     k_R = k_S c_S/c_R of a homogeneous half-space; for a layered soil the trapped
//     surface-wave poles found near the real axis (greens_function.cpp). Each term has
//     the residue rho_p at k_p and decays as k^-6.
// The split is an identity whatever the choice of a, e or the poles: it decides only
// how short-ranged the remainder's transform is, not the value of G.
//
// Transforms of s (closed forms; y > 0, r > 0):
//   RealSpace(r) = (1/2 pi) int_0^inf s(k) J0(k r) k dk
//     = (1/2 pi) { C e^{-a r} (1/r + c2/a) + D (e^{-a_d r} - e^{-e r})/r
//                  + sum_p 2 k_p rho_p [-(i pi/2) H0^(2)(k_p r) - K0(a r) - (k_p^2 + a^2) r K1(a r)/(2a)] }
//     (Gradshteyn & Ryzhik 6.554.1, 6.565.4, 6.532.4 and its a-derivative);
//   Mixed(k_x, y) = int G_s(sqrt(x^2 + y^2)) e^{-i k_x x} dx
//                 = (1/pi) int_0^inf s(sqrt(k_x^2 + q^2)) cos(q y) dq
//     = (1/pi) { C [K0(b y) + c2 (y/b) K1(b y)] + D [K0(b_d y) - K0(b_e y)]
//                + sum_p 2 k_p rho_p [P(c_p) - P(b) - (k_p^2 + a^2) P3(b)] },
//     b = sqrt(k_x^2 + a^2), b_d = sqrt(k_x^2 + a_d^2), b_e = sqrt(k_x^2 + e^2),
//     c_p = sqrt(k_x^2 - k_p^2) (Re c_p >= 0), P(z) = pi e^{-z y}/(2 z),
//     P3(b) = pi (1 + b y) e^{-b y}/(4 b^3)
//     (G&R 3.754.2, 3.771.2 and 3.729.1 after partial fractions in q^2 of the pole term,
//     whose denominators are (q^2 + c_p^2) and (q^2 + b^2), (c_p^2 - b^2 = -(k_p^2 + a^2))).
// Mixed is the 2.5-D (mixed-domain) transfer: a vertical line load e^{-i k_x x} along
// the x axis gives the surface displacement Mixed(k_x, y) e^{-i k_x x} at offset y.
#pragma once

#include <span>
#include <vector>

#include "railvib/core/types.hpp"

namespace railvib::soil {

/// A simple pole of the kernel g(k): k_p with Im k_p <= 0, and the residue of g there.
struct GreensPole {
  Complex wavenumber{};  ///< k_p [rad/m]
  Complex residue{};     ///< rho_p [m^2/N]
};

/// The closed-form part s(k) of g(k) at one frequency; see the file comment.
struct GreensSplit {
  double omega = 0.0;      ///< [rad/s]
  Complex c_inf{};         ///< C = (1 - nu)/mu* of the top material [m^2/N]
  double a = 0.0;          ///< Re k_S of the top material [rad/m] (0 only at omega = 0)
  Complex c2{};            ///< [rad^2/m^2]
  Complex c_deep{};        ///< D = C_deep - C (layered soils; 0 otherwise) [m^2/N]
  double a_deep = 0.0;     ///< Re k_S of the half-space under the layers [rad/m]
  double e_deep = 0.0;     ///< 1/H, H the total thickness of the layers [rad/m]
  std::vector<GreensPole> poles;

  /// s(k) at real k >= 0 [m^3/N].
  Complex AtK(double k) const;
  /// The contribution of s to G(r): (1/2 pi) int s J0(k r) k dk [m/N]. @pre r > 0.
  Complex RealSpace(double r) const;
  /// The contribution of s to the mixed-domain G~(k_x, y) [m^2/N]. @pre y > 0; k_x != 0
  /// when omega = 0 (the static line load diverges logarithmically).
  Complex Mixed(double kx, double y) const;
  /// Mixed(k_x, y1) + Mixed(k_x, y2) (the two rail seats), sharing what does not depend on y.
  Complex MixedSum(double kx, double y1, double y2) const;
  /// out[n] = Mixed(k_x, ys[n]) for each distance, the same values as one by one.
  void MixedAt(double kx, std::span<const double> ys, std::span<Complex> out) const;
};

}  // namespace railvib::soil
