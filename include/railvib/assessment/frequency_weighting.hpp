// Frequency weightings of ISO 2631-1 / ISO 2631-2 as defined in ISO 8041 (band
// limiting times the weighting proper), REFERENCE-DATA.md section 5. With s = i 2π f,
// ω_n = 2π f_n, Q1 = 1/√2:
//   H_h = s² / (s² + ω1 s / Q1 + ω1²)                (high-pass, band limit)
//   H_l = ω2² / (s² + ω2 s / Q1 + ω2²)               (low-pass, band limit)
//   H_t = (1 + s/ω3) / (1 + s/(Q4 ω4) + s²/ω4²)      (acceleration-velocity transition)
//   H_s = (1 + s/(Q5 ω5) + s²/ω5²) / (1 + s/(Q6 ω6) + s²/ω6²) · (ω5/ω6)²  (upward step)
//   W(f) = H_h H_l H_t H_s.
// W_m (ISO 2631-2:2003, vibration in buildings, all directions): f1 = 0.7943 Hz,
// f2 = 100 Hz, f3 = f4 = 5.684 Hz, Q4 = 0.50, no H_s. Check values [C]: |Wm(1 Hz)| =
// 0.8330, |Wm(10 Hz)| = 0.4941.
//
// The weightings are defined on ACCELERATION. They are linear and time-invariant, so
// they commute with differentiation: weighting the velocity v(t) with W gives the
// velocity whose derivative is the weighted acceleration. NS 8176's weighted velocity
// v_w is exactly this (W_m applied to velocity), and it is what WeightVelocity returns.
//
// Application in the frequency domain (exact magnitude and phase of the analogue
// filter, no bilinear warping): the record is zero-padded by kWeightingPadSeconds so
// that the causal filter's tail does not wrap round, transformed (core/fft.hpp),
// multiplied by W(f) and transformed back; the result holds the padding too, so that a
// time weighting that follows sees the filter's decay after the record.
#pragma once

#include <complex>

#include "railvib/core/types.hpp"

namespace railvib::assessment {

/// Parameters of one ISO 8041 weighting (REFERENCE-DATA.md section 5). A corner of 0
/// leaves its factor out (f3 = 0: no H_t; f5 = 0: no H_s).
struct WeightingParams {
  double f1{};     ///< high-pass band limit f1 [Hz]
  double f2{};     ///< low-pass band limit f2 [Hz]
  double f3{};     ///< transition zero f3 [Hz] (0: no H_t)
  double f4{};     ///< transition pole f4 [Hz]
  double q4{};     ///< transition quality factor Q4 [-]
  double f5{};     ///< upward step zero f5 [Hz] (0: no H_s)
  double q5{};     ///< [-]
  double f6{};     ///< upward step pole f6 [Hz]
  double q6{};     ///< [-]
};

/// W_m of ISO 2631-2:2003 (buildings, all directions).
WeightingParams WmWeighting();

/// Zero padding behind the record before the frequency-domain filter [s]: the W_m
/// band-limit high-pass (0.79 Hz, Q = 1/√2) decays as e^{-t/0.28 s}, so 8 s leave
/// e^{-28} of the tail to wrap round.
inline constexpr double kWeightingPadSeconds = 8.0;

/// W(f) = H_h H_l H_t H_s at s = i 2π f [-]. W(0) = 0.
std::complex<double> WeightingResponse(const WeightingParams& w, double freq);

/// |W(f)| [-].
double WeightingMagnitude(const WeightingParams& w, double freq);

/// The weighted velocity v_W(t_j) of v(t_j), t_j = j dt (file comment), on the
/// record plus the padding (size >= v.size()); the filter starts at rest.
/// @param v velocity [m/s]; @param dt [s]. @throws ConfigError on empty v or dt <= 0.
Vec WeightVelocity(const Vec& v, double dt, const WeightingParams& w);

}  // namespace railvib::assessment
