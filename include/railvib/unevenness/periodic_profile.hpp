// A rail profile of period L_p written as the lines of its Fourier series, the one
// form of the unevenness that both solution paths read ([Kouroussis2015] Eq. (4)):
//
//   h(x) = Σ_{k = k_0}^{k_0 + n - 1} a_k cos(k Δφ x + φ_k),   Δφ = 2π / L_p,
//
// x the track coordinate [m] (x = 0 the receivers' foot point, screening.hpp), h the
// rail's vertical profile [m] in the sense the contact law of Eq. (2) takes it, the
// lines contiguous in k (a line may have a_k = 0). Two sources give one:
//   - RandomProfile (profile.hpp): Eq. (4) with a_k = sqrt(2 Δφ H(kΔφ)) and random
//     phases from a seed;
//   - a measured profile conditioned onto the same period (measured_profile.hpp
//     ConditionProfile): resampled, mean and trend removed, band-limited, and taken
//     as the FFT of one period.
// The screening (screening.hpp) reads the lines, the time domain (train_track_run.hpp)
// samples one period; so a profile of either kind is the same h(x) in both.
//
// Frequency-domain use: a wheel at x(t) = x_w + v t sees line k as a sinusoid of
// angular frequency ω_k = v k Δφ (freq_hz = v k Δφ / 2π) and complex amplitude
// a_k e^{i(φ_k + k Δφ x_w)}: h(t) = Re Σ_k LineComplexAmplitude(line_k, x_w) e^{i ω_k t}.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "railvib/core/types.hpp"

namespace railvib::unevenness {

/// One discrete line of an unevenness profile: a cos(wavenumber · x + phase).
struct SpectralLine {
  double wavenumber{};  ///< k Δφ [rad/m]
  double amplitude{};   ///< a_k [m]
  double phase{};       ///< φ_k [rad]
};

/// Temporal frequency at which a wheel at speed v sees the line: v k Δφ / (2π) [Hz].
double LineFrequencyHz(const SpectralLine& line, double speed);

/// Complex amplitude a_k e^{i(φ_k + k Δφ x_w)} [m] of the line as seen by a wheel at
/// x(t) = x_w + v t, so that its contribution is Re(c e^{i ω_k t}), ω_k = v k Δφ.
/// @param wheel_position x_w at t = 0 [m].
Complex LineComplexAmplitude(const SpectralLine& line, double wheel_position);

/// The line indices k of a band on the grid Δφ = 2π/period: k_min = ceil(2π/λ_max / Δφ),
/// k_max = floor(2π/λ_min / Δφ), ends included up to a relative 1e-9, k_min >= 1.
/// @param period L_p [m]; @param min_wavelength λ_min, @param max_wavelength λ_max [m].
/// @returns {k_min, k_max}; k_max < k_min if the band holds no line.
std::pair<std::int64_t, std::int64_t> BandLineIndices(double period, double min_wavelength, double max_wavelength);

/// The samples per period on which a profile of band λ_min is resampled and written
/// (measured_profile.hpp, io profile files): the smallest even fast FFT size of at
/// least kProfileSamplesPerMinWavelength × period / λ_min, so that dx = period / M
/// is at most λ_min / 16.
inline constexpr double kProfileSamplesPerMinWavelength = 16.0;
std::size_t ProfileGridSize(double period, double min_wavelength);

class PeriodicProfile {
 public:
  /// A perfect rail (no lines): h = 0, period 0.
  PeriodicProfile() = default;

  /// Lines k = first_index .. first_index + n - 1 of period L_p.
  /// @param period L_p [m] > 0; @param first_index k_0 >= 1;
  /// @param amplitudes a_k [m] >= 0 and finite; @param phases φ_k [rad], finite, same length.
  /// @throws ConfigError naming the first bad value.
  PeriodicProfile(double period, std::int64_t first_index, const std::vector<double>& amplitudes,
                  const std::vector<double>& phases);

  /// The lines k_min .. k_max of one period sampled at x_j = x_0 + j L_p / M, j = 0..M-1
  /// (the FFT of the period): with X_k = dx Σ_j h_j e^{-i 2π jk/M}, a_k = 2 |X_k| / L_p
  /// and φ_k = arg X_k - k Δφ x_0. Exact for a profile whose lines all lie in
  /// [k_min, k_max] and below M/2.
  /// @param samples h_j [m], M >= 2 samples; @throws ConfigError unless 1 <= k_min and
  /// k_max < M/2 (k_max < k_min gives a perfect rail of this period).
  static PeriodicProfile FromPeriodSamples(double period, double x0, const Vec& samples, std::int64_t k_min,
                                           std::int64_t k_max);

  /// h(x) = Σ_k a_k cos(k Δφ x + φ_k) [m], direct sum. @param x [m].
  double Evaluate(double x) const;

  /// h at each x [m].
  Vec Evaluate(const Vec& x) const;

  /// h(x_0 + j dx), j = 0 .. num_points-1 [m], by a complex rotation recurrence
  /// (no trigonometric call per point; agrees with Evaluate to ~1e-12 rms over 10⁶ points).
  Vec Sample(double x0, double dx, std::size_t num_points) const;

  /// h at x_j = j L_p / M, j = 0 .. M-1, one whole period, by one inverse FFT
  /// (exactly the same series). @throws ConfigError unless M > 2 k_max.
  Vec SamplePeriod(std::size_t num_points) const;

  /// Variance of h over a period: Σ a_k²/2 [m²].
  double Variance() const;

  /// The lines, in increasing wavenumber (contiguous k).
  const std::vector<SpectralLine>& lines() const { return lines_; }
  /// Δφ [rad/m] (0 for a perfect rail built by the default constructor).
  double wavenumber_step() const { return wavenumber_step_; }
  /// L_p = 2π/Δφ [m], the period of h (0 for the default perfect rail).
  double period() const;
  /// Index k of the first line (wavenumber k_min Δφ).
  std::int64_t first_index() const { return first_index_; }
  /// Index of the last line (first_index() - 1 if there is none).
  std::int64_t last_index() const { return first_index_ + static_cast<std::int64_t>(lines_.size()) - 1; }

 protected:
  std::vector<SpectralLine> lines_{};
  double wavenumber_step_{};
  std::int64_t first_index_{};
};

}  // namespace railvib::unevenness
