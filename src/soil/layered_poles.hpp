// The trapped surface-wave poles of a layered soil's kernel g(k) at one frequency, and
// their residues (internal header; docs/ground-transfer.md, "Layered soils").
//
// Layers over a half-space guide surface waves (the Rayleigh-type modes of the profile):
// simple poles k_p of g below the real wavenumber axis (Im k_p < 0, material damping),
// with Re k_p between the half-space's shear wavenumber (cut-off: slower modes leak into
// the half-space and leave the proper Riemann sheet) and the slowest material's Rayleigh
// wavenumber. Each pole is a surface wave whose field decays along the surface only like
// r^{-1/2} e^{Im k_p r}: subtracting it (greens_split.hpp) in closed form is what keeps the
// remainder short-ranged in real space, as the Rayleigh pole does for a half-space.
//
// Search, at angular frequency omega:
//   1. |g|^2 on a geometric grid of real k in (Re k_S,hs, 1.15 max_m k_R,m], with a relative
//      step of a third of the least damped material's |Im k_S| / Re k_S (a pole's peak is
//      about that wide); each interior local maximum marks a pole.
//   2. Near a pole 1/|g|^2 is a parabola in k, ((k - Re k_p)^2 + Im k_p^2)/|rho|^2: the
//      parabola through the maximum and its neighbours gives the first estimate of k_p.
//   3. Newton on f = 1/g in the complex plane (f analytic there, on the principal branch of
//      every vertical wavenumber; layered_kernel.hpp), to |dk| <= 1e-10 |k| (100 times the
//      kernel round-off's floor on the step, so the test is decided the same way at
//      nearby frequencies and under round-off).
//   4. The residue rho_p = (1/2 pi i) closed integral of g dk on a circle of radius
//      |Im k_p|/2 around k_p (trapezoidal rule, spectrally accurate for an analytic g(k)(k - k_p)).
// A pole is kept when Newton converges within a few peak widths of its start, below the
// axis, and right of the half-space's S branch point (whose branch cut runs to the left of
// Re k_S); the circle's radius is also at most half its distance to that branch point.
// Poles that fail (modes at cut-off) stay in the remainder, which is integrated as before.
#pragma once

#include <vector>

#include "layered_kernel.hpp"
#include "railvib/soil/greens_split.hpp"

namespace railvib::soil::internal {

/// Upper end of the pole search: no trapped pole is sought (or lies) beyond this factor
/// times the slowest material's Rayleigh wavenumber [-]. The mixed-domain remainder's
/// smooth regime starts there too (GreensFunction::MixedRemainder's k_w).
inline constexpr double kPoleSearchMargin = 1.15;

/// The trapped poles of the layered kernel (layers surface first, over `half_space`) at the
/// frequency of their materials, sorted by Re k_p. `rayleigh_ratios` are k_R/k_S of the
/// layers then the half-space (RayleighSlownessRatio of each Poisson ratio).
std::vector<GreensPole> FindTrappedPoles(const std::vector<LayerMaterial>& layers,
                                         const ComplexMaterial& half_space,
                                         const std::vector<double>& rayleigh_ratios);

}  // namespace railvib::soil::internal
