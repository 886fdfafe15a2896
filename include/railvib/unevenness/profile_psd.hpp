// The PSD of a uniformly sampled rail profile by Welch's method, in the units of the
// site's Eq. (3) PSD (rail_psd.hpp, decision in unevenness_params.hpp): angular
// wavenumbers φ [rad/m] and a one-sided PSD in m²/(rad/m), so that ∫ Ĥ dφ is the
// variance; and the profile's rms in one-third-octave wavelength bands.
//
// Estimator (Welch 1967). Segments of n samples, each starting `step` = n (1 - overlap)
// samples after the last (whole segments only); each segment's least-squares line
// removed, then the periodic Hann window w_j = (1 - cos(2π j/n)) / 2; with the FFT
// X_k = dx Σ_j w_j h_j e^{-i 2π jk/n} (fft.hpp),
//   Ĥ(φ_k) = c_k |X_k|² / (2π dx Σ_j w_j²),  φ_k = 2π k / (n dx),  k = 1 .. n/2,
// c_k = 2 (one-sided; 1 at the Nyquist bin), averaged over the segments. The line
// removal takes out the mean and the long wavelengths' slope within each segment
// (measured profiles carry much more long-wave than band content).
//
// Error model. For a profile that is locally a Gaussian stationary process and a bin
// away from k = 0 and n/2, ν Ĥ/H is about χ² with ν = 2K / (1 + 2 Σ_{m=1}^{K-1}
// (1 - m/K) ρ_m) degrees of freedom, K segments, ρ_m = (Σ_j w_j w_{j+m step})² /
// (Σ_j w_j²)² (Welch 1967 eq. 10; Percival & Walden 1993 eq. 292b): ν ≈ 1.9 K for Hann
// and 50 % overlap. A band sum Σ_i c_i Ĥ_i (c_i the bin widths inside the band) is
// then about χ² with ν_b = ν (Σ c_i H_i)² / Σ_i Σ_l c_i c_l H_i H_l r_{|i-l|}, r_d the
// correlation of two periodogram bins d apart, |Σ_j w_j² e^{-i2πjd/n}|² / (Σ_j w_j²)²
// (1, 0.44, 0.028, 0 for Hann). Bias: Hann leakage, negligible for the smooth PSDs of
// rail profiles at the band's wavenumbers when segments hold several λ_max.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "railvib/core/types.hpp"

namespace railvib::unevenness {

struct WelchSettings {
  std::size_t segment_samples{};  ///< n [-], >= 16 and at most the number of samples
  double overlap{0.5};            ///< fraction of a segment shared with the next, [0, 0.9]
};

struct ProfilePsdEstimate {
  std::vector<double> wavenumber;  ///< φ_k = k Δφ, k = 1 .. n/2 [rad/m]
  std::vector<double> psd;         ///< Ĥ(φ_k) [m²/(rad/m)], one-sided
  double wavenumber_step{};        ///< Δφ = 2π / (n dx) [rad/m]
  double dx{};                     ///< sample spacing [m]
  std::size_t segment_samples{};   ///< n [-]
  std::size_t num_segments{};      ///< K [-]
  double degrees_of_freedom{};     ///< ν of one bin (file comment) [-]
  std::vector<double> bin_correlation;  ///< r_d, d = 0, 1, ...: correlation of bins d apart [-]
};

/// Welch's estimate (file comment). @param h samples h(x_0 + j dx) [m];
/// @param dx spacing [m] > 0. @throws ConfigError on bad settings or too few samples.
ProfilePsdEstimate WelchPsd(const Vec& h, double dx, const WelchSettings& settings);

/// ∫ Ĥ dφ over [min_wavenumber, max_wavenumber] [m²]: each bin counts with the width of
/// [φ_k - Δφ/2, φ_k + Δφ/2] inside the interval.
double BandVariance(const ProfilePsdEstimate& psd, double min_wavenumber, double max_wavenumber);

/// ν_b of that band sum (file comment) [-]; 0 if the band holds no bin.
double BandDegreesOfFreedom(const ProfilePsdEstimate& psd, double min_wavenumber, double max_wavenumber);

/// A one-third-octave wavelength band (base 10, as ISO 3095 rail roughness): centre
/// λ_m = 10^(x/10) m, edges λ_m 10^(∓1/20), the nominal label the R10 number.
struct WavelengthBand {
  int index{};                ///< x [-]
  double centre{};            ///< λ_m [m]
  double shortest{};          ///< λ_m 10^(-1/20) [m]
  double longest{};           ///< λ_m 10^(+1/20) [m]
  double nominal{};           ///< the R10 label value [m]
  std::string label;          ///< e.g. "6.3"
  double min_wavenumber() const;  ///< 2π / longest [rad/m]
  double max_wavenumber() const;  ///< 2π / shortest [rad/m]
};

/// The bands whose centres lie in [min_wavelength, max_wavelength] (ends included up to
/// a relative 1e-9), longest first. @throws ConfigError unless 1 mm <= min < max <= 100 km.
std::vector<WavelengthBand> ThirdOctaveWavelengthBands(double min_wavelength, double max_wavelength);

}  // namespace railvib::unevenness
