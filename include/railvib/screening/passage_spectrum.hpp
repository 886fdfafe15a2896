// The train's passage spectrum (axle comb) and its passage frequencies
// ([Kouroussis2015] section 3.2, Eqs. (6)-(9); REFERENCE-DATA.md section 1).
//
// A train of axles with static loads N_k [N] at positions x_k [m], measured from
// the nose backwards (x_k >= 0 grows towards the rear, as vehicle::Axles gives
// them), runs at constant speed v [m/s]. At a fixed point axle k arrives t_k = x_k/v
// after the first reference point, so the load sequence Σ_k N_k δ(t - x_k/v) has the
// Fourier transform (convention of core/fft.hpp, X(f) = ∫ x e^{-i2πft} dt)
//
//   S(f) = Σ_k N_k exp(-i 2π f x_k / v)     [N]
//
// For a regular layout it factorises: identical cars of length L_c, two bogies L_b
// apart per car, two axles L_a apart per bogie give
//   S = N e^{-iω x_0/v} (Σ_c e^{-iω c L_c/v}) (1 + e^{-iω L_b/v}) (1 + e^{-iω L_a/v}),
// with peaks at multiples of f_c = v/L_c and zeros of the wheelbase factor,
// |1 + e^{-iω L_a/v}| = 2|cos(π f L_a/v)|, at odd multiples of v/(2 L_a).
#pragma once

#include <vector>

#include "railvib/core/types.hpp"

namespace railvib::screening {

/// The passage frequencies of [Kouroussis2015] Eqs. (6)-(9) at one speed.
struct PassageFrequencies {
  double axle{};         ///< f_a = v/L_a [Hz], Eq. (6)
  double bogie{};        ///< f_b = v/L_b [Hz], Eq. (7)
  double carriage{};     ///< f_c = v/L_c [Hz], Eq. (8)
  double sleeper{};      ///< f_s = v/L [Hz], Eq. (9), L the sleeper spacing
};

/// A passage frequency v/length [Hz]. @param speed v [m/s]; @param length [m].
/// @throws ConfigError unless both are positive and finite.
double PassageFrequencyHz(double speed, double length);

/// f_a, f_b, f_c, f_s at speed v [m/s] from L_a, L_b, L_c and the sleeper spacing L [m].
/// @throws ConfigError unless all are positive and finite.
PassageFrequencies ComputePassageFrequencies(double speed, double axle_spacing,
                                             double bogie_distance, double carriage_length,
                                             double sleeper_spacing);

/// Zeros of the wheelbase factor |cos(π f L_a/v)|: (2 m + 1) v / (2 L_a) [Hz], m = order >= 0.
double WheelbaseZeroHz(double speed, double axle_spacing, int order = 0);

/// S(f_j) = Σ_k N_k exp(-i 2π f_j x_k / v) [N] on the frequencies `freq` [Hz].
/// @param axle_positions x_k [m] from the nose backwards;
/// @param axle_loads N_k [N], same length;
/// @param speed v [m/s] > 0.
/// @throws ConfigError on mismatched lengths, no axles, or v <= 0.
CVec AxleCombSpectrum(const std::vector<double>& axle_positions,
                      const std::vector<double>& axle_loads, double speed, const Vec& freq);

/// The unit-load axle sequence spectrum Σ_k exp(-i 2π f x_k / v) [-] (all N_k = 1),
/// the "train passage excitation" curve of the paper's Fig. 8.
CVec AxleSequenceSpectrum(const std::vector<double>& axle_positions, double speed,
                          const Vec& freq);

}  // namespace railvib::screening
