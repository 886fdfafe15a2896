// Surface vertical flexibility of horizontal layers over a half-space in the wavenumber
// domain, by exact (dynamic) stiffness matrices: Kausel & Roësset (1981), "Stiffness
// matrices for layered soils", BSSA 71(6) 1743-1761, written in the P/SV plane-wave
// basis (internal header).
//
// Fields e^{i(omega t - k x)}, z down. In each material the four P/SV plane waves are
//   P down (phi = e^{-nu_P z}): u = (-i k, -nu_P),  t = (2 i k mu nu_P,  mu (2k^2 - k_S^2))
//   P up   (phi = e^{+nu_P z}): u = (-i k, +nu_P),  t = (-2 i k mu nu_P, mu (2k^2 - k_S^2))
//   S down (psi = e^{-nu_S z}): u = (nu_S, -i k),   t = (-mu (2k^2 - k_S^2), 2 i k mu nu_S)
//   S up   (psi = e^{+nu_S z}): u = (-nu_S, -i k),  t = (-mu (2k^2 - k_S^2), -2 i k mu nu_S)
// with u = (u_x, u_z) and t = (sigma_xz, sigma_zz). Down-going amplitudes are referred to
// the top of a layer and up-going ones to its bottom, so only decaying exponentials
// e^{-nu h} appear (numerically stable for any k h). A layer's 4x4 stiffness is
// K = T D^{-1} with D the nodal displacements and T the nodal forces (-t at the top,
// +t at the bottom) of the four waves; the half-space has K = -T D^{-1} of the two
// down-going waves. Nodes are condensed from the bottom up, S <- K_tt - K_tb (K_bb + S)^{-1}
// K_bt, which is computed without forming K (layered method 9): with S the stiffness below
// a layer, the bottom node's balance gives the up-going amplitudes a_u = R a_d,
// R = (B - S Q)^{-1} (S P - A) E, and then S <- (A + B E R)(P + Q E R)^{-1}, in 2x2 blocks
// (P, Q the down- and up-going waves' displacements, A, B their nodal forces, E =
// diag(e^{-nu_P h}, e^{-nu_S h})): three 2x2 solves a layer instead of a 4x4 and a 2x2,
// 3.7 times faster. The surface flexibility for a unit downward traction is (S_0^{-1})_zz.
//
// The 2-D plane-strain kernel equals the axisymmetric one of the Hankel representation
// (rotational symmetry of the 3-D Fourier transform), so it is the g(k) of G(r).
//
// Limit: the P and S waves of a material become nearly parallel when k >> |k_S|
// (omega -> 0), which costs about 2 log10(k/|k_S|) digits; at k/|k_S| = 1e3 about 6. The
// two condensations agree to 1e-15 of |g| (1 + (k/|k_S|)^2) above 10 Hz and to 1e-10 (one
// layer) and 2e-9 (two layers) at 0.03 Hz.
#pragma once

#include <vector>

#include "railvib/core/types.hpp"
#include "railvib/soil/greens_function.hpp"
#include "principal_sqrt.hpp"

namespace railvib::soil::internal {

/// sqrt(k^2 - k_c^2) on the radiating branch: Re >= 0, and +i|.| when purely imaginary.
inline Complex RadiatingSqrt(double k, Complex kc2) {
  // z = k^2 - kc2 has Im z >= 0 (Im kc2 <= 0); principal root, written out (no hypot,
  // no branch handling of std::sqrt): Re >= 0 and Im >= 0, +i|.| on the negative axis.
  const double x = k * k - kc2.real();
  const double y = -kc2.imag() > 0.0 ? -kc2.imag() : 0.0;
  return PrincipalSqrtUpper(x, y);
}

struct LayerMaterial {
  ComplexMaterial m;
  double thickness{};  ///< [m]; unused for the half-space
};

/// (S_0^{-1})_zz [m^3/N] at wavenumber k for layers (surface first) over `half_space`.
Complex LayeredSurfaceFlexibility(double k, const std::vector<LayerMaterial>& layers,
                                  const ComplexMaterial& half_space);
/// The same at complex k, on the principal branch of every nu (Re nu >= 0): the analytic
/// continuation of the real-axis kernel into Im k < 0 where Re k exceeds the real parts of
/// the half-space's branch points (where the trapped surface-wave poles lie).
Complex LayeredSurfaceFlexibility(Complex k, const std::vector<LayerMaterial>& layers,
                                  const ComplexMaterial& half_space);

}  // namespace railvib::soil::internal
