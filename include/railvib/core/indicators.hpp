// Time-domain vibration indicators of a ground velocity history v(t) [m/s] sampled
// at t_j = j dt: PPV ([Kouroussis2015] Eq. 10), rms, the 1-s running rms and its
// level in VdB (FTA) and dB re 1 nm/s (ISO 1683), and DIN 4150-2 KB_F(t), KB_Fmax
// (REFERENCE-DATA.md section 5). All results are SI (m/s); mm/s and dB are report
// formatting (core/units.hpp), except the two level functions, which return dB.
//
// The signal is taken as zero before t_0 = 0 and the filters start at rest.
//
// KB filter (DIN 4150-2:1999): KB(s) = H(s) v(s), H(s) = s / (s + ω0), ω0 = 2π·5.6 Hz,
// |H(f)| = 1/sqrt(1 + (5.6 Hz / f)²); KB_F(t) = sqrt((1/τ) ∫_0^t KB²(ξ) e^{-(t-ξ)/τ} dξ),
// τ = 0.125 s. Both are first-order linear systems, y' = (u - y)/T: the high-pass
// is KB = v - x with x' = ω0 (v - x); the running mean square is y' = (KB² - y)/τ.
// Each is discretised exactly for an input that is linear between samples
// (first-order hold), with a = dt/T:
//   y_{j+1} = e^{-a} y_j + (1 - e^{-a}) u_j + (1 - (1 - e^{-a})/a) (u_{j+1} - u_j).
// This is exact at the samples for piecewise-linear input and has no frequency
// warping; for a sinusoid the interpolation error is O((ω dt)²), so sample at
// >= 20 points per period of the highest frequency of interest.
#pragma once

#include <vector>

#include "railvib/core/bands.hpp"
#include "railvib/core/types.hpp"

namespace railvib::indicators {

/// Corner frequency f0 of the DIN 4150-2 KB high-pass [Hz].
inline constexpr double kKbCornerHz = 5.6;
/// Time constant τ of the DIN 4150-2 "Fast" exponential average [s].
inline constexpr double kKbFastTimeConstant = 0.125;
/// Averaging time of the running rms used for VdB (FTA 2018; ISO 2631-1 τ = 1 s) [s].
inline constexpr double kRunningRmsWindow = 1.0;

/// Indicators of one velocity history. Velocities in m/s.
struct VibrationIndicators {
  double ppv{};              ///< PPV = max_t |v(t)| [m/s], [Kouroussis2015] Eq. (10)
  double rms{};              ///< overall rms sqrt(mean v²) over the record [m/s]
  double max_running_rms{};  ///< max over t of the 1-s running rms [m/s]
  double vdb{};              ///< L_v = 20 log10(max_running_rms / 2.54e-8 m/s) [VdB], FTA
  double db_iso1683{};       ///< 20 log10(max_running_rms / 1e-9 m/s) [dB], ISO 1683
  double kb_fmax{};          ///< KB_Fmax = max_t KB_F(t) [m/s], DIN 4150-2 (report in mm/s)
};

/// PPV = max_j |v_j| [m/s] ([Kouroussis2015] Eq. 10). @throws ConfigError if v is empty.
double PeakParticleVelocity(const Vec& v);

/// Overall rms sqrt((1/n) Σ v_j²) [m/s]. @throws ConfigError if v is empty.
double Rms(const Vec& v);

/// Running rms with a trailing rectangular window (ISO 2631-1 Eq. 6):
/// r_j = sqrt((1/τ) Σ_{i = j-m+1}^{j} v_i² dt), m = round(τ/dt) samples, v = 0 before t_0.
/// @param v velocity [m/s]; @param dt [s]; @param window τ [s], default 1 s.
/// @returns r_j [m/s], same length as v. @throws ConfigError on empty v or dt, τ <= 0.
Vec RunningRms(const Vec& v, double dt, double window = kRunningRmsWindow);

/// max_j RunningRms(v, dt, window)_j [m/s].
double MaxRunningRms(const Vec& v, double dt, double window = kRunningRmsWindow);

/// FTA velocity level L_v = 20 log10(v_rms / 2.54e-8 m/s) [VdB]; 1 mm/s -> 91.9 VdB.
double VelocityLevelVdB(double v_rms);

/// Velocity level 20 log10(v_rms / 1e-9 m/s) [dB re 1 nm/s] (ISO 1683); 1 mm/s -> 120 dB.
double VelocityLevelDbIso1683(double v_rms);

/// |H_KB(f)| = 1 / sqrt(1 + (f0/f)²), f0 = 5.6 Hz [-], the KB weighting magnitude.
double KbWeightingMagnitude(double freq);

/// KB(t) = (H_KB * v)(t), H_KB(s) = s/(s + 2π·5.6 Hz), exact first-order-hold
/// discretisation (file comment) [m/s].
Vec KbWeightedVelocity(const Vec& v, double dt);

/// KB_F(t) = sqrt((1/τ) ∫_0^t KB²(ξ) e^{-(t-ξ)/τ} dξ), τ = 0.125 s (DIN 4150-2) [m/s].
/// @param v unweighted velocity [m/s]; @param dt [s].
Vec KbF(const Vec& v, double dt, double time_constant = kKbFastTimeConstant);

/// KB_Fmax = max_t KB_F(t) [m/s].
double KbFmax(const Vec& v, double dt);

/// All of the above from one velocity history. @throws ConfigError on empty v or dt <= 0.
VibrationIndicators ComputeVibrationIndicators(const Vec& v, double dt);

/// p-norm ((1/n) sum_j |v_j|^p)^(1/p), computed scaled by max|v| (no overflow): a
/// smooth surrogate of max|v| for p of order 10 (optimisation/suspension_tuning.hpp).
/// @throws ConfigError if v is empty or p < 1.
double PNorm(const Vec& v, double p);

/// The largest of `band_values` over the bands whose nominal centre lies in
/// [lowest_nominal, highest_nominal] [Hz] (relative tolerance 1e-6), with the
/// index of that band in `bands`.
struct BandMaximum {
  double value{};           ///< the largest value [unit of band_values]
  double nominal{};         ///< nominal centre of its band [Hz]
  int band{-1};             ///< index into `bands`
};
/// @throws ConfigError if no band lies in the range or the sizes differ.
BandMaximum MaxOverBands(const Vec& band_values, const std::vector<bands::ThirdOctaveBand>& bands,
                         double lowest_nominal, double highest_nominal);

/// Exact first-order-hold discretisation of y' = (u - y)/T, y(0) = y0 (file comment).
/// @param u input samples at interval dt; @param time_constant T [s].
Vec FirstOrderLowPass(const Vec& u, double dt, double time_constant, double y0 = 0.0);

}  // namespace railvib::indicators
