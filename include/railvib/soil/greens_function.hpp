// Surface-to-surface vertical Green's function of a viscoelastic (layered) half-space
// ([Kouroussis2015] section 2.4: the soil is linear and horizontally invariant, so the
// ground response to all sleeper forces is a superposition of one G(r, omega)).
//
// Quantity. G(r, omega) [m/N] is the complex amplitude of the vertical surface
// displacement at horizontal distance r from a unit vertical harmonic point load
// F(t) = Re(1 N e^{+i omega t}) on the surface. Time convention e^{+i omega t}
// (the one of core/fft.hpp): outgoing waves go as e^{i(omega t - k r)}, material damping
// makes Im k < 0, and the response to an impulse is h(t) = (1/2 pi) ∫ G e^{+i omega t} d omega.
// Displacement is positive in the direction of the load (into the soil).
//
// Materials. Lamé constants are complex: mu* = mu (1 + i omega beta) for damping_model
// "viscous" ([Kouroussis2015] Table 4, E (1 + i omega beta) with nu unchanged) and
// mu* = mu (1 + 2 i xi) for "hysteretic"; the same factor multiplies lambda. Then
// k_S^2 = rho omega^2 / mu*, k_P^2 = rho omega^2 / (lambda* + 2 mu*).
//
// Kernel. G(r) = (1/2 pi) ∫_0^∞ g(k) J0(k r) k dk, with
//   homogeneous: g(k) = k_S^2 nu_P / (mu* D(k)),  D = 4 k^2 nu_P nu_S - (2 k^2 - k_S^2)^2,
//   nu_{P,S} = sqrt(k^2 - k_{P,S}^2), Re nu >= 0 (Lamb 1904; e.g. Kausel, Fundamental
//   Solutions in Elastodynamics, 2006, ch. 10); layered: g(k) = surface vertical flexibility
//   of the assembled exact stiffness matrices of the layers and the half-space
//   (Kausel & Roësset 1981, BSSA 71(6), "Stiffness matrices for layered soils"),
//   written here with the P/SV plane-wave basis (see layered_kernel.hpp).
//   At k -> ∞, g -> (1 - nu)/(mu* k) (1 + b/k^2 + O(k^-4)) with the top material's
//   constants, and for omega -> 0 G -> (1 - nu)/(2 pi mu r) (Boussinesq 1885).
//
// Method (wavenumber integration on the real axis with analytic subtractions):
//   g = s + h with the closed-form split s of greens_split.hpp: the static terms
//   C [(k^2 + a^2)^{-1/2} + c2 (k^2 + a^2)^{-3/2}] (C = (1 - nu)/mu*, a = Re k_S, c2 such
//   that h = O(k^-5)), for a layered soil the deep half-space's static term, and the
//   Rayleigh pole of a half-space (rho_R = k_S^2 nu_P / (mu* D'(k_R)) the residue of g at
//   k_R = k_S c_S/c_R; exact also for zero damping, where the pole sits on the real
//   axis). Its transform GreensSplit::RealSpace is added in closed form (or left out:
//   GreensPart::kRemainder);
//   the remainder h (bounded; square-root branch points at k_P, k_S) is integrated
//   numerically up to a cutoff K:
//     - Gauss-Legendre panels (gauss_points nodes) with breakpoints at Re k_P, Re k_S,
//       Re k_R, and the change of variable k = k_b -+ L u^2 on panels touching a branch
//       point (removes the square-root singularity);
//     - adaptive bisection of each panel until |Q(panel) - Q(two halves)| of ∫ h k dk is
//       <= rel_tol * scale * width / K, with scale = ∫|h| k dk + 2 pi |C| / r_max;
//     - then each panel is split to width <= periods_per_panel * 2 pi / r_max so that the
//       rule integrates J0(k r) at the largest distance (12 points per 2 periods);
//     - the tail beyond K is added analytically by two integrations by parts,
//       -h(K) K J1(K r)/r - K h'(K) J0(K r)/r^2 (for K r >= 12), and K is raised (x1.25
//       from min_cutoff_over_ks * Re k_S) until the estimated remaining tail error is
//       <= rel_tol * scale at the smallest distance.
//   The uniform-grid path splits the distances into blocks that double in distance, each
//   with its own K and panel width, and recurs e^{i k r} along r (J0 by its Hankel
//   expansion for k r >= 12); the expansion's sums go by non-uniform FFTs
//   (uniform_hankel_sum.hpp).
//   For layered soils the trapped surface-wave poles (dispersive: found at each frequency
//   by the search of layered_poles.hpp, Newton on 1/g at complex k, residues by circle
//   integrals) are subtracted the same way; poles the search leaves (modes at cut-off,
//   heavily damped ones) are resolved by the adaptive bisection, which needs material
//   damping > 0 (checked). A layered soil's remainder h is evaluated, in every panel and
//   plan and in MixedRemainder, from one piecewise Chebyshev interpolant per frequency
//   (remainder_interpolant.hpp: built on first use from one adaptive scan of the kernel,
//   to 1e-10 of the largest |g| on each panel or the kernel's own round-off; the direct
//   kernel beyond its end or where its build gives up).
//   Error: the absolute error of G is about rel_tol * scale / (2 pi); with the defaults
//   it is below 1e-5 (|G| + G_static(r)) over 0.5-150 m and 0.05-150 Hz for the
//   Mevergnies soil (test_greens_function.cpp pins this against a reference with
//   rel_tol 1e-10, 12 nodes per half period), and Pekeris' step response is reproduced.
//
// Limits: r > 0; omega >= 0 (omega = 0 returns the static solution: Boussinesq for a
// half-space; for a layered soil G at static_freq, since the P/SV stiffness matrices
// degenerate as omega -> 0, see layered_kernel.hpp). Large r at high frequency
// gives values that are exponentially small (material damping); they are accurate in
// absolute terms (about rel_tol times the remainder scale), not relatively.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "railvib/core/archive.hpp"
#include "railvib/core/types.hpp"
#include "railvib/soil/greens_split.hpp"
#include "railvib/soil/soil_params.hpp"

namespace railvib::soil {

/// Version of a layered soil's wavenumber method, in the cache keys of the Green's tables
/// and of the screening's transfers (homogeneous keys do not carry it): 2 the trapped poles
/// in the split; 3 the remainder interpolant (remainder_interpolant.hpp); 4 the table's
/// Hankel sums by transform (uniform_hankel_sum.hpp) and the moving loads' q-integrals at
/// both rail seats on shared panels (changes within the quadrature tolerance); 5 the
/// transform's Gaussian spreading over 8 grid points a side instead of 10 (its error 1.6e-9
/// instead of 2.6e-11 of the summed terms); 6 the remainder table at the given
/// points_per_wavelength (12 per Rayleigh wavelength of the slowest material) instead of
/// twice that (PPV changes by 2e-5, docs/ground-transfer.md); 7 the uniform-grid
/// evaluation's plans on blocks of rows that double in distance (was 8 equal blocks); 8 the
/// trapped poles' Newton test at 1e-10 instead of 1e-13 (layered_poles.cpp: at 1e-13 a pole
/// could be lost at one evaluation of a frequency and kept at another, so that the table's
/// remainder and the ground transfer's closed form disagreed by the whole pole there); 9 the
/// kernel's condensation in 2x2 blocks without the 4x4 solve (layered_kernel.hpp; PPV
/// within 1e-9).
inline constexpr int kLayeredMethodVersion = 9;

/// Version of a half-space's table method, in the same cache keys (homogeneous soils):
/// 1 (unversioned keys) the Hankel sums of the table summed directly; 2 those sums by
/// transform (uniform_hankel_sum.hpp), as for a layered soil since its method 4
/// (changes within the quadrature tolerance: PPV by < 1e-10, docs/ground-transfer.md); 3 the
/// transform's spreading over 8 grid points a side (as kLayeredMethodVersion 5); 4 the
/// plans on blocks that double in distance (as kLayeredMethodVersion 7).
inline constexpr int kHalfSpaceMethodVersion = 4;

/// Numerical controls of the wavenumber integral (see the file comment for their role).
struct GreensSettings {
  double rel_tol = 1e-6;           ///< adaptive panel and tail tolerance [-]
  int gauss_points = 12;           ///< Gauss-Legendre nodes per panel [-]
  double periods_per_panel = 2.0;  ///< max panel width in periods 2 pi / r_max of J0 [-]
  double min_cutoff_over_ks = 3.0; ///< first cutoff K, in units of the largest Re k_S [-]
  double max_cutoff_over_ks = 400.0;  ///< cutoff never raised beyond this [-]
  int max_bisections = 40;         ///< bisection depth limit per initial panel [-]
  int max_panels = 20000;          ///< adaptive panels per frequency; beyond: NumericalError [-]
  double static_freq = 0.05;       ///< frequency used for omega = 0 in layered soils [Hz]
};

/// The keys of the [screening.ground.greens] preset table: the wavenumber quadrature's
/// accuracy, e.g. a tighter rel_tol for a convergence check. Every key is in the Green's
/// table's and the transfers' cache keys.
template <class Archive>
void Serialize(Archive& a, GreensSettings& s) {
  a.Value("rel_tol", s.rel_tol, Bound{0.0, 1.0, false, false},
          "relative tolerance of the adaptive panels and the tail of the wavenumber integral");
  a.Value("gauss_points", s.gauss_points, Bound::Range(2.0, 64.0), "Gauss-Legendre nodes per panel");
  a.Value("periods_per_panel", s.periods_per_panel, Bound::Positive(),
          "largest panel width, in periods 2 pi / r_max of J0");
  a.Value("min_cutoff_over_ks", s.min_cutoff_over_ks, Bound::Above(1.0),
          "first cutoff of the integral, in units of the largest Re k_S");
  a.Value("max_cutoff_over_ks", s.max_cutoff_over_ks, Bound::Above(1.0),
          "the cutoff is never raised beyond this (at least min_cutoff_over_ks)");
  a.Value("max_bisections", s.max_bisections, Bound::Range(0.0, 1000.0), "bisection depth limit per initial panel");
  a.Value("max_panels", s.max_panels, Bound::Range(1.0, 1e9),
          "adaptive panels per frequency; beyond them the evaluation fails (NumericalError)");
  a.Value("static_freq_Hz", s.static_freq, Bound::OpenClosed(0.0, 1.0),
          "a layered soil's response at f = 0 is taken at this frequency");
}

/// Bounds (Serialize) and max_cutoff_over_ks >= min_cutoff_over_ks.
/// @throws ConfigError naming the key (under `prefix`), its value and the allowed range.
/// (Inline: the preset loader's fuzz target links the settings' checks without the soil's
/// numerics.)
inline void Validate(const GreensSettings& s, const std::string& prefix = "greens") {
  ValidateBounds(s, prefix);
  if (!(s.max_cutoff_over_ks >= s.min_cutoff_over_ks)) {
    std::ostringstream m;
    m << "key '" << JoinKey(prefix, "max_cutoff_over_ks") << "' = " << s.max_cutoff_over_ks
      << " is below '" << JoinKey(prefix, "min_cutoff_over_ks") << "' = " << s.min_cutoff_over_ks
      << ": the cutoff starts at the minimum and is raised up to the maximum";
    throw ConfigError(m.str());
  }
}

/// Complex material constants of one layer (or the half-space) at one frequency.
struct ComplexMaterial {
  Complex mu{};      ///< mu* [Pa]
  Complex lambda{};  ///< lambda* [Pa]
  double density{};  ///< rho [kg/m^3]
  double poisson_ratio{};  ///< nu [-]
  Complex kp{};      ///< k_P = omega sqrt(rho / (lambda* + 2 mu*)), Im <= 0 [rad/m]
  Complex ks{};      ///< k_S = omega sqrt(rho / mu*), Im <= 0 [rad/m]
};

/// Complex material of `layer` at angular frequency omega [rad/s] under `damping_model`.
ComplexMaterial MakeComplexMaterial(const SoilLayerParams& layer, const std::string& damping_model,
                                    double omega);

/// Rayleigh-to-shear wavenumber ratio k_R / k_S = c_S / c_R (> 1) of a Poisson ratio nu:
/// x = c_R / c_S is the root in (0.6, 1) of (2 - x^2)^2 = 4 sqrt(1 - g2 x^2) sqrt(1 - x^2),
/// g2 = c_S^2 / c_P^2 = (1 - 2 nu) / (2 (1 - nu)) (Rayleigh 1885), found by bisection.
double RayleighSlownessRatio(double poisson_ratio);

/// Which part of G an evaluation returns: all of it, or the transform of the remainder
/// h = g - s of the closed-form split (greens_split.hpp), G_h = G - GreensSplit::RealSpace.
enum class GreensPart { kFull, kRemainder };

class GreensFunction {
 public:
  /// @throws ConfigError if the soil is invalid (Validate) or layered without damping.
  explicit GreensFunction(const SoilParams& soil, GreensSettings options = {});
  ~GreensFunction();
  GreensFunction(GreensFunction&&) noexcept;
  GreensFunction& operator=(GreensFunction&&) noexcept;

  /// G(r, omega) [m/N]. @param r distance [m] > 0. @param omega [rad/s] >= 0.
  Complex operator()(double r, double omega) const;

  /// G at many distances and one frequency; `out` has r.size() entries. One wavenumber
  /// plan serves all r (panel width set by max r, cutoff by min r).
  void Evaluate(double omega, std::span<const double> r, std::span<Complex> out,
                GreensPart part = GreensPart::kFull) const;

  /// G at r_i = r0 + i dr, i = 0 .. out.size()-1 (the table's fast path: rows are split
  /// into blocks with their own plan, and e^{i k r} is recurred along r).
  void EvaluateUniform(double omega, double r0, double dr, std::span<Complex> out,
                       GreensPart part = GreensPart::kFull) const;

  /// The closed-form split of the kernel at omega (greens_split.hpp); at omega = 0 for a
  /// layered soil, the split at static_freq (as the evaluations use).
  GreensSplit Split(double omega) const;

  /// The remainder's mixed-domain transform G~_h(k_x, y) = (1/pi) int_0^inf h(sqrt(k_x^2 +
  /// q^2)) cos(q y) dq [m^2/N] (G~ = GreensSplit::Mixed + G~_h), by Gauss-Legendre panels
  /// in q (width <= pi/y, for layers up to 2 pi/y within 0.1 Re k_S; square-root maps at
  /// the branch points q_c = sqrt(Re k_c^2 - k_x^2) of the half-space, adaptive bisection to
  /// an absolute error rel_tol |C|), up to Q = max(12 max(|k_x|, Re k_S), 30/y) (layers: 6
  /// instead of 12, and at least 10/h_min) with a two-term integration-by-parts tail. Exactly 0 where it is below e^{-40} of the static scale
  /// (evanescent: sqrt(k_x^2 - k_w^2) y > 40, k_w the largest wavenumber of the soil).
  /// Beyond the shear wavenumber (the moving constant load's k_x = omega/v) its integrand
  /// is smooth, whereas a real-space sum of G_h cancels to a few per mille of its terms.
  /// @param y > 0 [m]; omega > 0 [rad/s].
  Complex MixedRemainder(double kx, double y, double omega) const;
  /// The same at several distances y[n] and one k_x (the two rail seats of a sleeper):
  /// the remainder is evaluated once per node, on the panels of the largest y (finer than
  /// the others need), and a panel is accepted once every distance's integral is.
  /// Equal to the single-distance form for one y. @pre 1 <= y.size() <= kMaxMixedDistances,
  /// out.size() == y.size().
  static constexpr std::size_t kMaxMixedDistances = 2;
  void MixedRemainder(double kx, std::span<const double> y, double omega, std::span<Complex> out) const;

  /// Kernel g(k, omega) [m^3/N] at real wavenumber k [rad/m] >= 0.
  Complex Kernel(double k, double omega) const;

  /// The remainder h(k) = g(k) - s(k) [m^3/N] at real k >= 0 as the wavenumber integrals
  /// (Evaluate, MixedRemainder) use it: for a layered soil from the frequency's piecewise
  /// Chebyshev interpolant (built on first use, one per frequency; error <= 1e-10 max |g|
  /// per panel, or the kernel's round-off), where it covers k; otherwise Kernel - Split.
  Complex Remainder(double k, double omega) const;
  /// Panels of the layered remainder interpolant at omega (0: a half-space, or its build
  /// gave up and h is evaluated directly), and its upper end k_top [rad/m] in *k_top.
  std::size_t RemainderInterpolantPanels(double omega, double* k_top = nullptr) const;

  /// Wavenumber that carries the far field at omega: the Rayleigh wavenumber of the
  /// half-space (homogeneous) or of the top material (layered: a phase reference only).
  Complex RayleighWavenumber(double omega) const;

  bool layered() const;
  const SoilParams& soil() const;
  const GreensSettings& options() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace railvib::soil
