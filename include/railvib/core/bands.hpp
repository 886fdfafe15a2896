// One-third-octave bands, IEC 61260-1:2014 base-10 system, and band energies and
// band rms values of a one-sided spectrum (REFERENCE-DATA.md section 5).
//
// Band x (an integer; x = 0 is the 1 kHz band) has the exact mid-band frequency
// f_m = 1000 · 10^(x/10) Hz and edges f_1 = f_m 10^(-1/20), f_2 = f_m 10^(+1/20);
// its nominal label is the rounded R10 preferred number (1, 1.25, 1.6, 2, 2.5,
// 3.15, 4, 5, 6.3, 8 times a power of ten). 1 Hz is x = -30, 250 Hz is x = -6.
//
// Band filtering is done in the frequency domain with ideal rectangular filters:
// a bin f_k belongs to the band when f_1 <= f_k < f_2 (half-open, so adjacent
// bands share no bin). The band energy is, by Parseval,
//   E_b = ∫_{f_1}^{f_2} 2 |X(f)|² df ≈ df Σ_{f_k in band} w_k |X_k|²   [unit² · s]
// (w_k the one-sided weight of fft.hpp), and the band rms over the record length
// T = n dt is sqrt(E_b / T), so that Σ_b rms_b² = overall mean square when the
// bands cover the whole spectrum. This is not the IEC time-domain filter bank:
// the rectangular filter has no skirts, and its accuracy depends on df being
// small against the bandwidth (0.23 f_m; e.g. T >> 4 s for the 1 Hz band).
#pragma once

#include <string>
#include <vector>

#include "railvib/core/fft.hpp"
#include "railvib/core/types.hpp"

namespace railvib::bands {

/// One one-third-octave band (IEC 61260-1, base 10).
struct ThirdOctaveBand {
  int index{};            ///< x, with f_m = 1000 · 10^(x/10) [-]
  double center{};        ///< exact mid-band frequency f_m [Hz]
  double lower{};         ///< lower edge f_1 = f_m 10^(-1/20) [Hz]
  double upper{};         ///< upper edge f_2 = f_m 10^(+1/20) [Hz]
  double nominal{};       ///< nominal mid-band frequency (label value) [Hz]
  std::string label{};    ///< nominal label, e.g. "6.3", "31.5", "250"
};

/// The band of index x (f_m = 1000 · 10^(x/10) Hz). Valid for -60 <= x <= 20
/// (1 mHz to 100 kHz). @throws ConfigError outside that range.
ThirdOctaveBand ThirdOctaveBandOf(int index);

/// Index x of the band whose nominal label is `nominal_freq` [Hz] (e.g. 6.3 -> -22).
/// @throws ConfigError if no band has that nominal label (relative tolerance 1e-6).
int ThirdOctaveIndexOfNominal(double nominal_freq);

/// Consecutive bands from nominal `min_nominal` to `max_nominal` [Hz], inclusive;
/// the default is railvib's reporting range 1-250 Hz (25 bands).
/// @throws ConfigError if a limit is not a nominal label or min > max.
std::vector<ThirdOctaveBand> ThirdOctaveBands(double min_nominal = 1.0,
                                              double max_nominal = 250.0);

/// Band energies E_b = df Σ_{f_1 <= f_k < f_2} w_k |X_k|² [unit² · s] of a
/// one-sided spectrum in the fft.hpp convention (ideal rectangular filters).
Vec BandEnergies(const fft::OneSidedSpectrum& spectrum, const std::vector<ThirdOctaveBand>& bands);

/// Band rms values sqrt(E_b / T), T = n dt the record length [unit].
Vec BandRms(const fft::OneSidedSpectrum& spectrum, const std::vector<ThirdOctaveBand>& bands);

}  // namespace railvib::bands
