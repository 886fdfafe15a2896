// Time-domain surface responses of the soil: vertical displacement at distance r due to
// a unit vertical impulse (1 N s) and a unit step (1 N from t = 0) at the surface, by
// inverse FFT of G(r, f_k) (core/fft.hpp: x(t) = ∫ X(f) e^{+i 2 pi f t} df, the
// e^{+i omega t} convention of greens_function.hpp).
//
//   impulse h(t_j) = InverseFft(w_k G(r, f_k)),  f_k = k df, k = 0 .. K, n = 2K samples,
//                    dt = 1 / (2 K df) [m/(N s)]
//   step    u(t_j) = ∫_0^{t_j} h dt (trapezoidal rule) [m/N]
// w_k is a cosine low-pass taper over the top `taper_fraction` of the band (w = 1 below
// (1 - taper_fraction) f_max, half a cosine period down to 0 at f_max) against Gibbs
// ringing; taper_fraction = 0 keeps the raw band-limited inverse. The DFT is periodic in
// 1/df: choose df so that 1/df is well beyond the arrival of the Rayleigh wave.
#pragma once

#include <span>
#include <vector>

#include "railvib/core/types.hpp"
#include "railvib/soil/greens_function.hpp"
#include "railvib/soil/greens_table.hpp"

namespace railvib::soil {

struct TimeResponseSettings {
  double taper_fraction = 0.2;  ///< share of the band with the cosine taper [-], in [0, 1]
};

struct SurfaceTimeResponse {
  std::vector<double> distances;    ///< r_j [m]
  Vec time;                         ///< t_i = i dt [s]
  Mat impulse;                      ///< h(t_i, r_j) [m/(N s)], one column per distance
  Mat step;                         ///< u(t_i, r_j) [m/N], one column per distance
};

/// From spectra: column j of `spectra` holds G(r_j, f_k), k = 0 .. K (K >= 1).
/// @throws ConfigError if sizes disagree, df <= 0 or taper_fraction is outside [0, 1].
SurfaceTimeResponse TimeResponseFromSpectra(std::span<const double> distances, const CMat& spectra,
                                            double df, const TimeResponseSettings& options = {});

/// Evaluates G(r_j, k df), k = 0 .. num_freqs-1, with `g` and inverts it.
SurfaceTimeResponse SurfaceTimeResponses(const GreensFunction& g, std::span<const double> distances,
                                         double df, std::size_t num_freqs,
                                         const TimeResponseSettings& options = {});

/// Same from a table (its own frequency grid).
SurfaceTimeResponse SurfaceTimeResponses(const GreensTable& table, std::span<const double> distances,
                                         const TimeResponseSettings& options = {});

}  // namespace railvib::soil
