// A fit of a site's unevenness PSD law to a measured profile's PSD, so that a measured
// track becomes a site preset (`railvib profile`; DESIGN.md "Optimisation (Ceres)").
//
// Data: Welch's estimate (unevenness/profile_psd.hpp) averaged over one-third-octave
// wavelength bands, Ĥ_b = ∫_b Ĥ dφ / Δφ_b, for each band of [λ_min, λ_max] that holds
// a bin. Model: the band mean of the law, M_b(θ) = ∫_b H(φ; θ) dφ / Δφ_b (8-point
// Gauss-Legendre in ln φ: exact to round-off for these smooth laws on a band of
// ln 10^(1/10) = 0.23), H the law of the start preset's psd_model:
//   garg_dukkipati  [Kouroussis2015] Eq. (3), θ = ln A, ln φ1, ln φ2;
//   fra             k A_v Ωc² / (Ω² (Ω² + Ωc²)), θ = ln A_v, ln Ωc (k held: only k A_v
//                   is identifiable).
// A start preset without a law ("none") starts from the paper's medium class.
//
// Log-space weighted least squares: r_b = (ln Ĥ_b - β_b - ln M_b(θ)) / σ_b, with the
// χ² error model of profile_psd.hpp (ν_b degrees of freedom): ln(Ĥ_b / H_b) has mean
// β_b = ψ(ν_b/2) - ln(ν_b/2) and variance σ_b² = ψ'(ν_b/2) (ψ the digamma function),
// so the fit is unbiased and each band counts by its own error. Cut-off wavenumbers
// below the band (φ1 = 0.023 and φ2 = 0.131 rad/m of the paper's class lie below
// 2π/10 m = 0.63 rad/m) change the band's shape by a few per cent only, so each
// cut-off also has a prior residual ln(θ/θ_0) / ln(kPriorFactor), θ_0 the start
// preset's: a factor kPriorFactor at one standard deviation, which holds what the band
// does not determine at the preset's value and yields to what it does. Ceres
// (Levenberg-Marquardt, dense QR) stops when the cost changes by less than 1e-12
// relative, the gradient is below 1e-12, or after 200 iterations.
#pragma once

#include <string>
#include <vector>

#include "railvib/unevenness/profile_psd.hpp"
#include "railvib/unevenness/unevenness_params.hpp"

namespace railvib::optimisation {

/// The prior on the cut-off wavenumbers: a factor of 10 at one standard deviation.
inline constexpr double kPriorFactor = 10.0;

struct UnevennessFitBand {
  unevenness::WavelengthBand band;
  double measured_mean_psd{};  ///< Ĥ_b [m²/(rad/m)]
  double fitted_mean_psd{};    ///< M_b(θ) at the solution [m²/(rad/m)]
  double start_mean_psd{};     ///< M_b of the start preset [m²/(rad/m)]
  double degrees_of_freedom{}; ///< ν_b [-]
};

struct UnevennessFitResult {
  unevenness::UnevennessParams params;      ///< the start preset's, with the fitted values
  std::vector<std::string> fitted_keys;     ///< the [unevenness] keys fitted
  std::vector<UnevennessFitBand> bands;     ///< the bands fitted
  double rms_weighted_residual{};           ///< sqrt(Σ r_b² / num bands) of the data [-]
  std::string solver_report;
};

/// Fits the law of `start` (file comment) to `psd` over the bands of
/// [min_wavelength, max_wavelength]. @throws ConfigError if fewer bands than
/// parameters hold data; NumericalError if Ceres fails.
UnevennessFitResult FitUnevennessPsd(const unevenness::ProfilePsdEstimate& psd,
                                     const unevenness::UnevennessParams& start, double min_wavelength,
                                     double max_wavelength);

/// The digamma function ψ(x) and its derivative ψ'(x), x > 0 (recurrence to x >= 10,
/// then the asymptotic series; relative error below 1e-12).
double Digamma(double x);
double Trigamma(double x);

}  // namespace railvib::optimisation
