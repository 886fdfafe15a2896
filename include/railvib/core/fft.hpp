// Real FFT (FFTW3) between a real time series and its one-sided spectrum, scaled
// so that the spectrum approximates the continuous Fourier transform.
//
// Convention (used everywhere in railvib; screening builds spectra in it and
// inverts them with InverseFft, the verification path goes the other way):
//
//   continuous:  X(f) = ∫ x(t) e^{-i 2π f t} dt,     x(t) = ∫ X(f) e^{+i 2π f t} df
//   discrete:    x_j = x(t_j), t_j = j dt, j = 0 .. n-1 (time origin at the first sample)
//                f_k = k df, df = 1 / (n dt), k = 0 .. n/2 (one-sided, n/2 + 1 bins)
//                X_k = dt Σ_j x_j e^{-i 2π j k / n}                 ≈ X(f_k)
//                x_j = df Σ_{k=-n/2+1}^{n/2} X_k e^{+i 2π j k / n}  (X_{-k} = conj(X_k))
//
// So X_k has the unit of x times seconds (e.g. m/s -> m), InverseFft(ForwardFft(x))
// returns x, and Parseval reads Σ_j x_j² dt = df Σ_k w_k |X_k|², w_0 = 1,
// w_{n/2} = 1 for even n, else w_k = 2 (SpectrumEnergy). A series that starts at
// t_0 ≠ 0 has X(f) = e^{-i 2π f t_0} X_k. The DFT treats the series as periodic
// with period n dt: pad with zeros to keep transients from wrapping round.
//
// Plans are created once per size (FFTW_ESTIMATE | FFTW_UNALIGNED) and cached;
// plan creation is serialised by a mutex (FFTW's planner is not thread-safe) and
// execution uses FFTW's new-array execute functions, which are thread-safe, so
// these functions may be called concurrently. Only railvib's own planning is
// guarded: other code in the process must not call the FFTW planner concurrently.
#pragma once

#include <cstddef>

#include "railvib/core/types.hpp"

namespace railvib::fft {

/// A one-sided spectrum X_k ≈ X(f_k), f_k = k df, of a real series of
/// `num_samples` samples at interval `dt` (see the file comment for scaling).
struct OneSidedSpectrum {
  CVec values{};               ///< X_k, k = 0 .. num_samples/2 [unit of x · s]
  std::size_t num_samples{};   ///< n, length of the real series [-]
  double dt{};                 ///< sampling interval of the real series [s]

  /// Frequency step df = 1 / (n dt) [Hz].
  double df() const { return 1.0 / (static_cast<double>(num_samples) * dt); }
  /// Bin frequency f_k = k df [Hz].
  double frequency(std::size_t k) const { return static_cast<double>(k) * df(); }
};

/// Number of one-sided bins n/2 + 1 for a real series of n samples.
constexpr std::size_t NumOneSidedBins(std::size_t num_samples) { return num_samples / 2 + 1; }

/// Frequency step df = 1 / (n dt) [Hz]. @pre n > 0, dt > 0.
double FrequencyStep(std::size_t num_samples, double dt);

/// One-sided frequency grid f_k = k df, k = 0 .. n/2 [Hz]. @pre n > 0, dt > 0.
Vec OneSidedFrequencies(std::size_t num_samples, double dt);

/// Weight w_k of bin k in one-sided sums over positive and negative frequencies:
/// 1 for k = 0 and for k = n/2 when n is even, else 2.
double OneSidedWeight(std::size_t k, std::size_t num_samples);

/// Smallest n' >= n of the form 2^a 3^b 5^c 7^d (fast FFTW sizes).
std::size_t GoodFftSize(std::size_t n);

/// Forward transform X_k = dt Σ_j x_j e^{-i 2π j k/n} ≈ X(f_k).
/// @param x  real series x_j = x(j dt) [any unit]
/// @param dt sampling interval [s]
/// @throws ConfigError if x is empty or dt <= 0 or not finite.
OneSidedSpectrum ForwardFft(const Vec& x, double dt);

/// Inverse transform x_j = df Σ_k X_k e^{+i 2π j k/n} (Hermitian extension), the exact
/// inverse of ForwardFft. The imaginary parts of X_0 and (for even n) X_{n/2} are
/// ignored, as a real series cannot have them.
/// @throws ConfigError if values.size() != n/2 + 1 or dt <= 0.
Vec InverseFft(const OneSidedSpectrum& spectrum);

/// Energy ∫ |x(t)|² dt ≈ df Σ_k w_k |X_k|² (Parseval; equals Σ_j x_j² dt exactly for a
/// spectrum from ForwardFft) [unit² · s].
double SpectrumEnergy(const OneSidedSpectrum& spectrum);

/// The continuous transform X(f_k) = ∫_W x(t) e^{-i 2π f_k t} dt over a time window
/// W = [window_begin, window_end), f_k = k df, k = 0 .. num_bins-1, of samples x_j at
/// t_j = t0 + j dt read as a piecewise-constant signal (sample j holds over its cell
/// [t_j - dt/2, t_j + dt/2)): X(f_k) = Σ_j x_j |cell_j ∩ W| e^{-i 2π f_k t_j}, with the
/// absolute time t_j in the phase (unlike ForwardFft, whose origin is the first sample).
/// Unlike ForwardFft it takes any df and any window, so records of two sampling
/// intervals transform onto one grid and window. Exact to the sampling for a band-limited
/// x(t) well below the Nyquist frequency 1/(2 dt), apart from the window's edge cells.
/// Cost O(samples in W x num_bins).
/// @throws ConfigError if dt <= 0 or df <= 0 or either is not finite.
CVec WindowTransform(const Vec& x, double t0, double dt, double window_begin, double window_end, double df,
                     std::size_t num_bins);

}  // namespace railvib::fft
