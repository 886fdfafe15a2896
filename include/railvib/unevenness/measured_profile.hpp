// A measured rail profile: samples h_i [m] at positions x_i [m] along the track
// (strictly increasing), given as vectors (reading the file is io/'s job).
//
// Evaluate(x) interpolates linearly between samples; outside [x_0, x_last] it throws,
// since a silent extension would put a step into the wheel's input: check the run's
// wheel positions against x_min()/x_max() once before the run.
//
// For the frequency-domain path, SpectralLines() resamples the profile on a uniform
// grid x_min + j dx (linear interpolation), j = 0 .. N-1, N = floor((x_max - x_min)/dx) + 1,
// takes its DFT over the length L = N dx (the profile is treated as periodic with
// period L) and returns the lines k with 2π/λ_max <= 2πk/L <= 2π/λ_min, as
//   h(x) ≈ Σ_k a_k cos(2πk/L · x + φ_k)  (absolute x, the mean and the other
//   wavelengths removed), the same form as Eq. (4) (profile.hpp).
//
// For a run, ConditionProfile turns the record into the PeriodicProfile that both
// solution paths read (periodic_profile.hpp), on the run's period L_p (the screening's
// N sleeper bays) and the tool's grid x_j = -L_p/2 + j dx, dx = L_p / M, M =
// ProfileGridSize(L_p, λ_min):
//  1. Placement: the record's x_m becomes the track coordinate x = x_m - origin (x = 0
//     the receivers' foot point); the period window is [-L_p/2, L_p/2].
//  2. Resampling: linear interpolation of the record at the grid points it covers. With
//     `repeat`, the record (after step 3 on its own ends) is repeated end to end,
//     period x_last - x_first, over the whole window.
//  3. Mean and trend: over the stretch U of the window that the record covers, the
//     straight line through its two end values is subtracted (end matching: the
//     periodic extension is then continuous, where a least-squares line would leave a
//     jump at the joint whose 1/k spectrum reaches every line of the band), then the
//     mean of the grid values over U. For a record that covers the whole window and is
//     already periodic (a file written with --profile-out), both steps change only the
//     k = 0 line.
//  4. Taper: if U is shorter than the window, its ends are tapered to zero by half
//     cosines over λ_max (a discontinuity-free joint), and the rest of the period is 0.
//  5. Band limit: the lines k_min .. k_max of the FFT of one period (BandLineIndices of
//     [λ_min, λ_max]; λ_min is raised to twice the record's median sample spacing, the
//     shortest wavelength the record resolves, with a note).
// The passage's span (needed_begin .. needed_end, in track coordinates) must lie in the
// window and, unless the record covers the whole window or is repeated, at least λ_max
// inside U (outside the tapers); else ConfigError. A record that covers the whole window
// is used over one period only (its part beyond the window is not).
#pragma once

#include <string>
#include <vector>

#include "railvib/unevenness/periodic_profile.hpp"
#include "railvib/unevenness/profile.hpp"

namespace railvib::unevenness {

class MeasuredProfile {
 public:
  /// @param x positions [m], strictly increasing, finite, at least 2;
  /// @param h profile heights [m], finite, same length as x.
  /// @throws ConfigError naming the first offending sample.
  MeasuredProfile(std::vector<double> x, std::vector<double> h);

  /// Linear interpolation of h at x [m]. @throws ConfigError outside [x_min, x_max].
  double Evaluate(double x) const;

  /// The profile as lines a cos(w x + φ) with wavelengths in [min_wavelength,
  /// max_wavelength], from a uniform resampling at step dx (file comment).
  /// @param dx resampling step [m] (> 0, at most half of min_wavelength);
  /// @param min_wavelength, max_wavelength [m].
  /// @throws ConfigError on bad arguments.
  std::vector<SpectralLine> SpectralLines(double dx, double min_wavelength,
                                          double max_wavelength) const;

  double x_min() const { return x_.front(); }  ///< first sample position [m]
  double x_max() const { return x_.back(); }   ///< last sample position [m]
  const std::vector<double>& x() const { return x_; }  ///< positions [m]
  const std::vector<double>& h() const { return h_; }  ///< heights [m]

 private:
  std::vector<double> x_;
  std::vector<double> h_;
};

/// How ConditionProfile makes a record one period of a run (file comment).
struct ProfileConditioning {
  double period{};          ///< L_p [m] > 0: the run's profile period (screening::ProfilePeriod)
  double min_wavelength{};  ///< λ_min of the band kept [m] > 0
  double max_wavelength{};  ///< λ_max of the band kept [m], > λ_min, <= period / 2
  double origin{};          ///< the record's x_m at the track's x = 0 [m]
  double needed_begin{};    ///< first track position the passage needs [m]
  double needed_end{};      ///< last track position the passage needs [m]
  bool repeat{false};       ///< repeat the record end to end to cover the period
};

/// What ConditionProfile did, for the report.
struct ConditionedProfile {
  PeriodicProfile profile;     ///< the lines the run reads
  double used_begin{};         ///< the track stretch U of measured data used [m]
  double used_end{};           ///< [m]
  double trend_slope{};        ///< slope of the end-matching line removed [m/m]
  double mean_removed{};       ///< the record's mean level over U, removed with the line [m]
  double min_wavelength{};     ///< λ_min of the lines kept [m] (>= the requested one)
  double max_wavelength{};     ///< λ_max of the lines kept [m]
  double median_spacing{};     ///< the record's median sample spacing [m]
  bool tapered{false};         ///< U shorter than the period: ends tapered over λ_max
  double repeats{1.0};         ///< times the record is laid end to end over the period (1: not repeated)
  std::vector<std::string> notes;  ///< what a user should know (band raised, record beyond the window)
};

/// The record as one period of a run (file comment). @throws ConfigError naming the
/// stretch the record covers, the one the passage needs and what to do (a longer
/// record, --profile-repeat, a longer unevenness.profile_period_m).
ConditionedProfile ConditionProfile(const MeasuredProfile& record, const ProfileConditioning& c);

}  // namespace railvib::unevenness
