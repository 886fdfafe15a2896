// One-sided PSDs of the vertical rail unevenness, as pointwise scalar-templated
// laws (so Ceres can autodiff them), and their band integrals.
//
// Units (decision in unevenness_params.hpp): wavenumbers φ, Ω are ANGULAR [rad/m],
// PSDs are one-sided in m²/(rad/m), and the variance over a band is ∫ H dφ [m²].
// For a wheel running at speed v the same unevenness has the temporal one-sided PSD
// S(f) = (2π/v) H(2π f / v) [m²/Hz] (same variance, f in Hz).
#pragma once

#include "railvib/unevenness/unevenness_params.hpp"

namespace railvib::unevenness {

/// [Kouroussis2015] Eq. (3) (Garg & Dukkipati 1984):
///   H(φ) = A φ2² (φ² + φ1²) / (φ⁴ (φ² + φ2²))   [m²/(rad/m)]
/// @param wavenumber φ > 0 [rad/m]
/// @param roughness_constant A [m]
/// @param cutoff_1 φ1 [rad/m]
/// @param cutoff_2 φ2 [rad/m]
template <typename T>
T GargDukkipatiPsd(const T& wavenumber, const T& roughness_constant, const T& cutoff_1,
                   const T& cutoff_2) {
  const T phi2 = wavenumber * wavenumber;
  return roughness_constant * cutoff_2 * cutoff_2 * (phi2 + cutoff_1 * cutoff_1) /
         (phi2 * phi2 * (phi2 + cutoff_2 * cutoff_2));
}

/// FRA-class PSD in SI form (REFERENCE-DATA.md 3.2):
///   S(Ω) = k A_v Ωc² / (Ω² (Ω² + Ωc²))   [m²/(rad/m)]
/// @param wavenumber Ω > 0 [rad/m]
/// @param roughness A_v [m² rad/m]
/// @param cutoff Ωc [rad/m]
/// @param scale k [-]
template <typename T>
T FraPsd(const T& wavenumber, const T& roughness, const T& cutoff, const T& scale) {
  const T omega2 = wavenumber * wavenumber;
  return scale * roughness * cutoff * cutoff / (omega2 * (omega2 + cutoff * cutoff));
}

/// The PSD of `p.psd_model` at `wavenumber` [rad/m], not band-limited (0 for "none")
/// [m²/(rad/m)]. @pre wavenumber > 0.
double RailPsd(const UnevennessParams& p, double wavenumber);

/// Band-limited temporal PSD seen by a wheel at speed v:
///   S(f) = (2π/v) H(2π f/v) for 2π/λ_max <= 2π f/v <= 2π/λ_min, else 0   [m²/Hz]
/// @param speed v > 0 [m/s]; @param freq f [Hz].
double WheelUnevennessPsd(const UnevennessParams& p, double speed, double freq);

/// ∫_{min_wavenumber}^{max_wavenumber} H(φ) dφ [m²], by composite 8-point
/// Gauss-Legendre quadrature in ln φ, panels doubled until two successive results
/// agree to 1e-14 relative (the integrands are smooth rational functions).
/// @throws ConfigError unless 0 < min_wavenumber <= max_wavenumber.
double UnevennessVariance(const UnevennessParams& p, double min_wavenumber,
                          double max_wavenumber);

/// Variance over the params' band 2π/λ_max .. 2π/λ_min [m²]; 0 for "none".
/// (Paper medium class: 1.19e-8 m².)
double UnevennessVariance(const UnevennessParams& p);

/// sqrt(UnevennessVariance(p)) [m] (paper medium class: 109 µm).
double UnevennessRms(const UnevennessParams& p);

}  // namespace railvib::unevenness
