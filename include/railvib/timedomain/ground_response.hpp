// Ground vibration of the verification path ([Kouroussis2015] section 2.4, DESIGN.md
// "The verification path"): the ballast forces of a train/track run
// (timedomain/train_track_run.hpp) through the ground transfer that the screening uses
// (soil/ground_transfer.hpp).
//
// The run's FE track is finite: beyond its flexible section the train rides a rigid
// rail and loads no sleeper. A receiver far from the track feels the train's static
// loads from hundreds of metres away (the quasi-static field falls off like 1/r and its
// sum along the line diverges logarithmically as f -> 0), so the run's own forces cannot
// make the far field. The ground input is therefore split into
//   - the steady quasi-static part: the train's static wheel loads moving at v on the
//     infinite periodic track, F^qs_j(omega) = S(omega) Phi(omega/v, omega) e^{-i omega x_j/v}
//     (S = sum_k P_k e^{-i omega a_k/v} the comb of the one-rail static wheel loads,
//     Phi the Floquet ballast force of track/floquet_bay.hpp for the run's rail mesh),
//     through GroundTransfer::Floquet over every sleeper of the infinite line; and
//   - the run's dynamic part, dF_s = F_s - F^qs_s at the sleepers of the flexible
//     section (vehicle dynamics, unevenness, sleeper passage, the nonlinear contact and
//     the mismatch of the time-domain quasi-static response with the Floquet one),
//     weighted by w_s = 1 inside the section and a cosine taper to 0 ending
//     window_clearance before each end (soil::TrackSection: the entry into the section
//     leaves no spike, and the ringing ends are left out), through
//     GroundTransfer::SleeperGreens.
// V_j(f) = i 2 pi f { sum_s w_s dF_s(f) [G(r_s+) + G(r_s-)] + S Phi W(omega/v) }.
// The dynamic loads outside the flexible section are not in the run; at receivers that
// see the section under a small angle that is a limitation of the finite section, which
// the screening (infinite track) does not have.
//
// F_s(f) is the FFT (core/fft.hpp convention) of the recorded series, zero-padded,
// divided by the transfer function H(f) = (1/D) sum_{m=0}^{D-1} exp(-i 2 pi f m dt) of the
// boxcar the run records with (D steps of dt per record). Frequencies above max_freq
// are dropped (the screening's band limit). As in the screening, the static field of the
// wheel loads (soil/static_moving_load.hpp) is taken out of the spectrum before the
// inverse FFT and added back at each sample, so the quasi-static 1/t^2 tail does not
// wrap round the periodic record. Samples t_i = t0 + i dt cover lead_time before the
// run's first record, the record and padding_time after it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "railvib/core/bands.hpp"
#include "railvib/core/indicators.hpp"
#include "railvib/core/types.hpp"
#include "railvib/site/site_params.hpp"
#include "railvib/soil/ground_transfer.hpp"
#include "railvib/timedomain/train_track_run.hpp"

namespace railvib::timedomain {

struct GroundSettings {
  double max_freq = 100.0;         ///< highest frequency kept [Hz]
  double padding_time = 2.0;       ///< zeros appended to the record [s]
  double lead_time = 0.0;          ///< time before the run's first record covered by the output [s] >= 0
  /// The run's dynamic forces enter with weight 1 up to window_clearance + window_taper
  /// before each end of the flexible section, a cosine to 0 over window_taper, and 0 in
  /// the last window_clearance (the ends ring when the loads enter) [m].
  double window_taper = 20.0;
  double window_clearance = 10.0;  ///< [m]
  /// Frequency step to use [Hz] (e.g. the screening's, to share its tables); 0, or a
  /// record 1/df too short or not a whole number of samples: chosen here.
  double df = 0.0;
  soil::GroundTransferSettings ground{};  ///< the ground transfer's remainder sum
  unsigned num_threads = 0;        ///< 0: hardware concurrency
  /// The Green's tables kept in memory, shared with the caller (e.g. the screening that
  /// the run is compared with); nullptr: none kept. It changes no result.
  std::shared_ptr<soil::GreensTableCache> tables{};
};

/// The ground response's settings as the [verification.ground] preset table
/// (presets/verification/default.toml), with the bounds ComputeGroundResponse enforces.
/// railvib verify takes max_freq, the ground transfer and (compared with the screening)
/// df and lead_time from the screening (comparison/verification.hpp). Not listed: the
/// tables in memory (no result changes) and num_threads (identical results).
template <class Archive>
void Serialize(Archive& a, GroundSettings& s) {
  a.Value("max_freq_Hz", s.max_freq, Bound::Positive(), "highest frequency kept (railvib verify: the screening's)");
  a.Value("padding_time_s", s.padding_time, Bound::NonNegative(), "zeros appended to the record");
  a.Value("lead_time_s", s.lead_time, Bound::NonNegative(),
          "time before the run's first record covered by the output (railvib verify: the screening's record start)");
  a.Value("window_taper_m", s.window_taper, Bound::Positive(),
          "the run's dynamic forces fade to 0 by a cosine over this length before each clearance");
  a.Value("window_clearance_m", s.window_clearance, Bound::NonNegative(),
          "the last part of the flexible section at each end, where the dynamic forces are left out");
  a.Value("df_Hz", s.df, Bound::NonNegative(), "frequency step (0: chosen from the record; railvib verify: the screening's)");
  a.Table("ground", s.ground, "the ground transfer's remainder sum (railvib verify: the screening's [screening.ground])");
}

struct GroundReceiver {
  double distance = 0.0;                 ///< d [m]
  Vec velocity;                          ///< v_z(t_i) [m/s], positive downward
  CVec spectrum;                         ///< V(f_k) [m/s/Hz], time origin t = 0 (nose at x = 0)
  indicators::VibrationIndicators indicators;
  double ppv_per_axle_load = 0.0;        ///< PPV / N [m/s/N]
  Vec band_rms;                          ///< one-third octave band rms over the record [m/s]
  Vec band_energy;                       ///< band energies [(m/s)^2 s]
  /// Share of the run's dynamic sleeper forces dF in the band energy 1-100 Hz [-]
  /// (0: the quasi-static field alone).
  double dynamic_energy_share = 0.0;
};

struct GroundResult {
  double dt = 0.0;                       ///< [s]
  double t0 = 0.0;                       ///< time of the first sample [s]
  double df = 0.0;                       ///< [Hz]
  std::vector<double> freq;              ///< f_k = k df [Hz], k = 0..K
  std::vector<bands::ThirdOctaveBand> bands;  ///< 1-100 Hz
  std::vector<GroundReceiver> receivers;
  std::vector<std::string> warnings;
  double time(std::size_t i) const { return t0 + static_cast<double>(i) * dt; }
};

/// The section over which the run's dynamic forces enter (for the screening to match);
/// on a section shorter than 2 (window_clearance + window_taper) / 0.6 both shrink in
/// proportion to 60 % of the half length.
soil::TrackSection DynamicSection(const TrainTrackResult& run, const GroundSettings& settings);

/// Receiver velocities for a run. @param distances d [m] >= soil::MinReceiverDistance.
/// @throws ConfigError on bad distances or settings.
GroundResult ComputeGroundResponse(const site::SiteParams& site, const TrainTrackResult& run,
                                   const std::vector<double>& distances, const GroundSettings& settings = {});

}  // namespace railvib::timedomain
