// Private to the screening: the site- and speed-dependent transfer of moving
// loads into track and ground responses (screening.hpp, steps 1-2).
//
// Lines and wavenumbers. A moving load of frequency Omega_n = v n dphi (the
// unevenness line n, dphi = 2 pi / L_p, L_p = N L) gives at response frequency
// omega_k the Floquet wavenumber kappa = omega_k / v - n dphi. Only the
// principal zone |kappa| <= pi / L is kept (n within N/2 of n_c = omega_k /
// (v dphi)): the aliased Floquet harmonics kappa +- 2 pi / L carry less than
// 3e-4 of the principal one where the ground transfer is significant (|kappa| <
// 1 rad/m) and about 2.5e-2 at |kappa| = 3 rad/m where Phi itself is ten times
// smaller; checked in tests/unit/screening/test_moving_load.cpp.
//
// Phi(kappa, omega) is tabulated per frequency on kKappaSamples points over
// the zone and interpolated by cubic (Catmull-Rom) splines (relative error
// below 1e-4, tested). The sleeper sum W_n(omega) over the infinite track
// and its ground transfer come from soil::GroundTransfer (the ring of N bays: one FFT
// over the sleepers for all lines; the constant-load line n = 0 by its own wavenumber
// integral, see ground_transfer.hpp).
#pragma once

#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "railvib/core/progress.hpp"
#include "railvib/core/types.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/soil/ground_transfer.hpp"
#include "railvib/track/floquet_bay.hpp"

namespace railvib::screening::internal {

/// A range of absolute line indices n = begin .. begin + length - 1.
struct Window {
  long begin = 0;
  int length = 0;
  std::size_t offset = 0;  ///< into the owner's values array
};

struct ReceiverTransfer {
  double distance = 0.0;
  std::optional<soil::TrackSection> section;  ///< the dynamic lines' finite section, if any
  /// Whether the dynamic lines (windows, values) are built: an axle-loads run needs only
  /// the line n = 0, so they are built on the first run with dynamic loads.
  bool has_dynamic = false;
  std::vector<Window> windows;   ///< one per frequency bin (when has_dynamic)
  /// Psi_n = i omega Phi(kappa_n) W_n over each window, concatenated, in single
  /// precision: the receiver sums stream these (~13 MB per receiver in double, more
  /// than the cache holds for four), and float's relative rounding, 6e-8, is far
  /// below the kernel_tolerance (1e-5) at which the windows already cut Psi.
  std::vector<std::complex<float>> values;
  /// Psi of the moving constant load's line n = 0 at every bin, i omega Phi W(omega/v) [m/s N^-1 ...]
  CVec psi_static;
  /// The static moving-load reference (soil/static_moving_load.hpp) at this receiver per
  /// unit one-rail wheel load: U_B(omega_k, y+) + U_B(omega_k, y-) [m s/N] ...
  CVec static_spectrum;
  /// ... and its velocity shapes g(t_i - a/v) for the axles of the last train screened
  /// (static_delays a/v [s]), one column per axle [m/s/N]; rebuilt when the delays change.
  std::vector<double> static_delays;
  double static_t0 = 0.0;  ///< [s] time of the shapes' first sample
  Mat static_shapes;
};

/// Phi's samples over the principal zone at one frequency (kKappaSamples + 3 points, see
/// InterpolateZone): ballast force and rail deflection above sleeper 0.
struct ZoneSamples {
  CVec ballast, rail;
};

struct SpeedTransfer {
  double speed = 0.0;
  int num_samples = 0;           ///< time samples of the record
  double dt = 0.0, df = 0.0;
  int num_bins = 0;              ///< k = 0 .. num_bins-1 (f <= max_freq)
  int period_bays = 0;           ///< N
  double dphi = 0.0;             ///< 2 pi / L_p [rad/m]
  std::vector<ZoneSamples> zones; ///< [k] -> the track's samples (SampleTrack), which the lines interpolate
  std::vector<long> first_line;  ///< [k] -> n_c - N/2, the first line index of the principal zone (SetLines)
  /// ZoneLines of the ballast force and the rail at every bin, for the track spectra. The
  /// first run that asks for them interpolates them bin by bin (a one-off command then
  /// does not pay for storing about 60 MB per speed); the second stores them for the
  /// runs after it.
  int track_spectra_runs = 0;
  std::vector<CVec> track_lines_ballast, track_lines_rail;
  /// The moving constant load's line n = 0 at every bin, solved at kappa = omega_k/v itself
  /// (outside the principal zone above v/(2L), where the zone tables do not hold it; the
  /// sleepers' discreteness still gives it a ground response through the transfer's aliases).
  CVec phi_static_ballast, phi_static_rail;
  std::deque<ReceiverTransfer> receivers;  // deque: references stay valid as receivers are added
};

/// Fills zones and phi_static_* for a speed: the track's solves (the costly part, cached
/// on disk, transfer_cache.hpp).
void SampleTrack(const track::FloquetBay& bay, SpeedTransfer& s, int num_threads);
/// Fills first_line.
void SetLines(SpeedTransfer& s);
/// Phi over the principal zone's N lines first_line[k] .. first_line[k] + N - 1 at bin k,
/// interpolated from `zone` (s.zones[k].ballast or .rail): the ballast force or the rail
/// deflection above sleeper 0 per unit moving load. (Interpolated where used rather than
/// stored: N values per bin are about 60 MB per speed.)
void ZoneLines(const SpeedTransfer& s, int k, const CVec& zone, double sleeper_spacing, CVec& out);

/// The receiver at `distance`: the moving constant loads' line n = 0 (psi_static), and,
/// if `dynamic`, the dynamic lines (AddDynamicLines).
ReceiverTransfer BuildReceiverTransfer(const SpeedTransfer& s, const soil::GroundTransfer& ground,
                                       double kernel_tolerance, double distance,
                                       const std::optional<soil::TrackSection>& section, int num_threads,
                                       bool dynamic = true, const ProgressFn& progress = {});

/// Builds r's dynamic lines: W over the infinite track (or r.section) on the ring of
/// every bin, then the Psi windows. No-op if r.has_dynamic.
void AddDynamicLines(const SpeedTransfer& s, const soil::GroundTransfer& ground, double kernel_tolerance,
                     ReceiverTransfer& r, int num_threads, const ProgressFn& progress = {});

/// Cubic interpolation of Phi over the zone, exposed for tests: samples at
/// kappa_m = -pi/L + (m - 1) dk, m = 0 .. kKappaSamples + 2.
inline constexpr int kKappaSamples = 128;
Complex InterpolateZone(const CVec& samples, double kappa, double sleeper_spacing);
ZoneSamples SampleZone(const track::FloquetBay& bay, double omega, double speed);

}  // namespace railvib::screening::internal
