// The screening path ([Kouroussis2015] sections 2-5 in the frequency domain;
// DESIGN.md "The screening path"): the linearised vehicle/track/soil model,
// one answer per vehicle, site, speed and receiver distances.
//
// Frame and conventions. Track coordinate x along the line, the receiver's foot
// point at x = 0, receivers at distance d from the track centre line; the train
// runs towards +x and its nose passes x = 0 at t = 0, so axle k (a_k behind the
// nose) is at x_k(t) = v t - a_k and sees the unevenness h(x_k(t)) of the site's
// RandomProfile(seed) (same realisation as the verification path). Vertical
// quantities positive downward; time convention exp(+i omega t).
//
// Method (all exact for the linear model except where stated):
//  1. Moving loads on the periodic track. A load g e^{i Omega t} moving at v gives,
//     at response frequency omega, a Floquet-periodic track response with
//     wavenumber kappa = (omega - Omega) / v; one sleeper bay with the propagation
//     constant exp(-i kappa L) gives it exactly: the ballast force at sleeper j is
//     Phi(kappa, omega) exp(-i kappa x_j) (track/floquet_bay.hpp). Omega = 0 is
//     the quasi-static (moving axle load) case.
//  2. Ground. Each sleeper force acts on the soil as two point loads at the rail
//     seats (y = +-gauge/2), so the receiver velocity is
//     V(omega) = i omega Phi(kappa, omega) W(kappa, omega), with
//     W(kappa, omega) = sum_j exp(-i kappa x_j) [G(r_j+, omega) + G(r_j-, omega)]
//     over every sleeper of the infinite track: soil/ground_transfer.hpp, exact by
//     Poisson summation into wavenumbers for the long-range parts (no cut at a
//     distance); the moving constant loads' kappa = omega/v by the remainder's own
//     wavenumber integral, the dynamic lines' kappa all at once by one FFT over the
//     sleepers (the profile period is a whole number of sleeper bays).
//  3. Dynamic loads. Each unevenness line (Eq. 4, wavenumber phi_n, Omega_n =
//     v phi_n) excites every bogie; the contact forces follow from the
//     track-coupled receptances (C_v + C_t + C_H) g = -h, with the vehicle
//     receptance C_v, the linearised Hertz compliance C_H, and the track
//     receptance C_t of the rail at midspan (point and cross terms within a
//     bogie) — APPROXIMATION: the fixed-point receptance at midspan stands for
//     the moving one; bogies couple only through the ground, not through the
//     rail. Optionally the sleeper-passage parametric excitation enters as an
//     equivalent unevenness (the variation of the static rail deflection along
//     a bay under the wheel load). Identical bogies make the sum over axles
//     separable: V_dyn(omega) = sum_w S_w(omega) sum_n c_n Gamma_w(Omega_n)
//     Psi(kappa_n, omega), with S_w the axle comb of wheel w of the bogies.
//  4. Indicators from the inverse FFT: PPV (Eq. 10), PPV/N, one-third octave
//     bands, rms, 1-s running rms and VdB, KB_Fmax. The record is periodic in time, so
//     the static field of the axle loads (soil/static_moving_load.hpp), whose velocity
//     decays only like 1/t^2, is taken out of the spectrum before the inverse FFT and
//     added back in closed form at each sample: no wrap-around of the quasi-static
//     tail into the record.
//
// Speed range. Below 0.5 c_R (c_R the slowest material's Rayleigh speed) the soil's
// dynamic amplification of the quasi-static field is moderate; the track's foundation
// (frequency-independent, [Kouroussis2015] ref. [28]) does not feel it, so beyond that
// the results carry a warning, and from c_R on (no subsonic steady state; the
// decoupled track/soil model does not hold) the screening refuses the speed.
//
// Caching. Everything that depends only on the site, the speed and the
// distances (Floquet tables, sleeper sums W, the transfer Psi, the track
// receptance at the contact points, the Green's table) is computed once per
// Screening object and (site, speed, distances); re-running with other vehicle
// parameters re-evaluates only the vehicle part.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "railvib/core/bands.hpp"
#include "railvib/core/blob_store.hpp"
#include "railvib/core/indicators.hpp"
#include "railvib/core/types.hpp"
#include "railvib/screening/passage_spectrum.hpp"
#include "railvib/site/excitation.hpp"
#include "railvib/site/site_params.hpp"
#include "railvib/soil/ground_transfer.hpp"
#include "railvib/track/track_params.hpp"
#include "railvib/unevenness/periodic_profile.hpp"
#include "railvib/vehicle/vehicle_params.hpp"

namespace railvib::screening {

/// The excitation mode, shared with the time domain (site/excitation.hpp).
using site::Excitation;
using site::ExcitationName;
using site::ParseExcitation;

/// Numerical settings of the screening (defaults suit 1-100 Hz studies).
struct ScreeningSettings {
  double max_freq = 100.0;           ///< highest frequency of the ground response [Hz]
  double sample_rate = 256.0;        ///< time histories' sampling rate [Hz] (> 2 max_freq)
  /// The record starts when the nose is record_lead, or record_lead_per_distance times
  /// the farthest receiver's distance, before x = 0 (the larger), and ends as long after
  /// the tail has passed [m].
  double record_lead = 150.0;
  double record_lead_per_distance = 6.0;  ///< [-]
  double kernel_tolerance = 1e-5;    ///< |Psi| below this fraction of its maximum is dropped [-]
  bool parametric_excitation = true; ///< include the sleeper-passage excitation (smooth, full)
  soil::GroundTransferSettings ground{};  ///< the remainder sum of the ground transfer
  int num_threads = 0;               ///< 0: hardware concurrency
  /// Keep the Green's tables and the track and receiver transfers in a store for later
  /// processes (core/blob_store.hpp: e.g. io's directory store; soil/greens_table.hpp,
  /// screening/transfer_cache.hpp); the runs are identical either way.
  bool use_disk_cache = true;
  std::shared_ptr<const BlobStore> store{};  ///< that store; nullptr: the program's DefaultBlobStore()
  /// The Green's tables kept in memory, shared with whoever else holds this pointer (e.g.
  /// the other Screenings of a study, and a verification's time-domain run); nullptr:
  /// the Screening makes its own. Not a numerical setting: it changes no result.
  std::shared_ptr<soil::GreensTableCache> tables{};
  /// Receivers whose ground transfers a run keeps in memory (several MB each: 6-17 MB for
  /// the Thalys at 150 km/h, more for nearer receivers): a run with more receivers takes
  /// them in batches of this many and lets each batch's transfers go before the next (a
  /// later run, or a retune, reads them again from the disk cache); 0: no limit. Not a
  /// numerical setting: it changes no result (each receiver's arithmetic is the same).
  int max_receivers_in_memory = 64;
  /// Called during the first run on a site and speed, which builds the transfers (a
  /// warm run reads them): the stage ("Green's table", "receiver at 40 m") and the
  /// fraction of it done. Not a numerical setting: it changes no result.
  std::function<void(const std::string& stage, double fraction)> progress{};
};

/// The numerical settings as the [screening] preset table (presets/screening/default.toml,
/// `railvib preset dump default`, `--screening` and `--set-screening`): every field that
/// can change a result. Not listed: the disk cache (RAILVIB_CACHE_DIR, identical results
/// either way), max_receivers_in_memory and the progress callback.
template <class Archive>
void Serialize(Archive& a, ScreeningSettings& s) {
  a.Value("max_freq_Hz", s.max_freq, Bound::OpenClosed(0.0, 1000.0), "highest frequency of the ground response");
  a.Value("sample_rate_Hz", s.sample_rate, Bound::OpenClosed(0.0, 4000.0),
          "sampling rate of the time histories (more than twice max_freq_Hz)");
  a.Value("record_lead_m", s.record_lead, Bound::Positive(),
          "the record starts when the nose is this far before x = 0 (or record_lead_per_distance x the farthest receiver)");
  a.Value("record_lead_per_distance", s.record_lead_per_distance, Bound::NonNegative(),
          "record lead per metre of the farthest receiver's distance");
  a.Value("kernel_tolerance", s.kernel_tolerance, Bound::OpenClosed(0.0, 0.01),
          "|Psi| below this fraction of its maximum is dropped from the receiver transfers");
  a.Value("parametric_excitation", s.parametric_excitation,
          "include the sleeper-passage (parametric) excitation in the smooth and full excitations");
  a.Value("num_threads", s.num_threads, Bound::Range(0.0, 1024.0), "threads (0: the hardware's)");
  a.Table("ground", s.ground, "the ground transfer's remainder sum (soil/ground_transfer.hpp)");
}

/// Bounds (Serialize) and the cross-field rule sample_rate > 2 max_freq.
/// @throws ConfigError naming the key, its value and the allowed range.
void Validate(const ScreeningSettings& s);

/// Farthest receiver distance the screening accepts [m].
inline constexpr double kMaxReceiverDistance = 300.0;

/// Speeds the screening accepts [m/s] (18 and 540 km/h; the site's Rayleigh speed may
/// set a lower limit, see the file comment). The record covers the train and the lead
/// at speed v, so its length grows as 1/v.
inline constexpr double kMinSpeed = 5.0;
inline constexpr double kMaxSpeed = 150.0;

/// Smallest receiver distance from the track centre line [m]: 1 m outside the rail seat.
double MinReceiverDistance(const track::TrackParams& track);
/// Largest receiver distance [m] (kMaxReceiverDistance).
double MaxReceiverDistance(const ScreeningSettings& settings);

/// One screening case.
struct ScreeningCase {
  double speed = 0.0;                    ///< v [m/s]
  std::vector<double> distances{5.0, 10.0, 20.0, 40.0};  ///< d [m] from the track centre line
  Excitation excitation = Excitation::kFull;
  std::uint64_t seed = 1;                ///< unevenness realisation (unless `profile` is given)
  /// The rail profile (excitation full), instead of the site's realisation of `seed`
  /// (unevenness::RunProfile); its period must be ProfilePeriod(site). E.g. a measured
  /// profile (unevenness/measured_profile.hpp ConditionProfile).
  std::optional<unevenness::PeriodicProfile> profile{};
  bool track_spectra = true;             ///< also compute rail deflection and ballast force spectra
  /// The dynamic loads' ground transfer over this finite section only, as the
  /// time-domain verification's FE section carries them (the constant loads' line stays on
  /// the infinite track, as the verification continues it); unset: the infinite track.
  std::optional<soil::TrackSection> dynamic_section{};
  /// The record covers at least [first, second] [s] (the verification asks for its run's
  /// span, so that both paths share one frequency grid); unset: the passage and the lead.
  std::optional<std::pair<double, double>> record_span{};
};

struct ReceiverResult {
  double distance = 0.0;                      ///< d [m]
  Vec velocity;                               ///< v_z(t_i) [m/s], t_i = t0 + i dt
  CVec spectrum;                              ///< V(f_k) [m/s/Hz] (continuous FT), k = 0..K
  indicators::VibrationIndicators indicators;
  double ppv_per_axle_load = 0.0;             ///< PPV / N [m/s/N]
  Vec band_rms;                               ///< one-third octave band rms [m/s]
};

struct ScreeningResult {
  double speed = 0.0;            ///< v [m/s]
  Excitation excitation{};
  double dt = 0.0;               ///< [s]
  double t0 = 0.0;               ///< time of the first sample (nose passes x = 0 at t = 0) [s]
  double df = 0.0;               ///< [Hz]
  std::vector<double> freq;      ///< f_k = k df [Hz], k = 0..K (K: highest bin <= max_freq)
  double axle_load = 0.0;        ///< N [N], the largest static axle load of the train
  PassageFrequencies passage{};
  CVec passage_spectrum;         ///< sum_k N_k exp(-i 2pi f a_k / v) [N], on freq
  CVec rail_deflection;          ///< rail deflection at x = 0 (above a sleeper) [m/Hz]
  CVec ballast_force;            ///< ballast force at the sleeper at x = 0 [N/Hz] (one rail seat)
  std::vector<double> contact_line_freq;     ///< dynamic contact force lines of the first wheel [Hz]
  std::vector<double> contact_line_amplitude;    ///< their amplitudes [N]
  std::vector<bands::ThirdOctaveBand> bands;
  std::vector<ReceiverResult> receivers;
  std::vector<std::string> warnings;     ///< e.g. speed close to the soil's Rayleigh speed

  double time(std::size_t i) const { return t0 + static_cast<double>(i) * dt; }
};

/// The period L_p [m] of the profile lines the screening takes on the site: the site's
/// unevenness.profile_period_m, or 1024 sleeper bays for a perfect rail (psd_model
/// "none"). @throws ConfigError unless it is a whole number of bays, a multiple of 64.
double ProfilePeriod(const site::SiteParams& site);

/// The track stretch [m] (x = 0 the receivers' foot point) whose profile the case's
/// receivers feel: the record lead either side of x = 0 (ScreeningSettings: the larger
/// of record_lead and record_lead_per_distance x the farthest distance). Loads beyond
/// it reach the receivers only at the record's ends. A measured profile must cover it.
std::pair<double, double> ProfileSpan(const ScreeningSettings& settings, const ScreeningCase& c);

/// Checks a case against the site and the settings before anything is computed: the
/// speed in [kMinSpeed, kMaxSpeed], at least one distance, each in
/// [MinReceiverDistance, MaxReceiverDistance], and a given profile's period
/// (ProfilePeriod). Screening::Run calls it too.
/// @throws ConfigError naming the field (speed, distances, profile), the value and the range.
void CheckCase(const site::SiteParams& site, const ScreeningSettings& settings, const ScreeningCase& c);

/// What Screening::Run of a case costs, estimated before it runs. Run caches, per
/// speed and record length, the track transfer (2 bins x lines complex values) and
/// per receiver its transfer (at most bins x lines single-precision complex values),
/// plus one Green's table per record length; those caches dominate the memory.
struct CostEstimate {
  int num_samples = 0;         ///< time samples of the record (a power of two)
  int num_bins = 0;            ///< frequency bins 0 .. max_freq
  int num_lines = 0;           ///< wavenumber lines per bin (the profile period in sleeper bays)
  std::size_t num_receivers = 0;
  double cache_memory = 0.0;   ///< the caches this (speed, record length) adds, an upper bound [B]
  double seconds = 0.0;        ///< CPU time of a first run, rough (calibrated on a 2024 workstation core) [s]
};

class Screening {
 public:
  /// @pre site validated. Builds nothing yet; site/speed caches fill on first Run.
  explicit Screening(const site::SiteParams& site, ScreeningSettings settings = {});
  ~Screening();
  Screening(Screening&&) noexcept;
  Screening& operator=(Screening&&) noexcept;

  /// Screens `vehicle` (validated) for one case. Site/speed/distance-dependent
  /// parts are cached, so a second call with other vehicle parameters and the
  /// same speed and distances re-evaluates only the vehicle part.
  /// @throws ConfigError (bad case), NumericalError.
  ScreeningResult Run(const vehicle::VehicleParams& vehicle, const ScreeningCase& c) const;

  /// The cost of a first Run of `c` (nothing cached), without computing anything.
  /// Runs of the same speed and record length share the caches (CostEstimate).
  /// @throws ConfigError as CheckCase.
  CostEstimate EstimateCost(const vehicle::VehicleParams& vehicle, const ScreeningCase& c) const;

  const site::SiteParams& site() const;
  const ScreeningSettings& settings() const;

  /// What the caches (file comment) hold: how many of each part have been built. A
  /// re-run with other vehicle parameters and the same speed and distances builds none,
  /// so the counts tell a caller (the Python binding's tests) that a what-if reused them.
  struct CacheStats {
    std::size_t num_speed_transfers = 0;     ///< track transfers, one per (speed, record length)
    std::size_t num_receiver_transfers = 0;  ///< receiver transfers, over all speeds
    std::size_t num_ground_transfers = 0;    ///< ground transfers, one per (df, bins)
    std::size_t num_contact_tables = 0;      ///< track receptance tables, one per wheelbase
    std::size_t num_disk_loads = 0;          ///< track and receiver transfers read from the disk cache
    std::size_t num_disk_saves = 0;          ///< ... and written to it
  };
  CacheStats cache_stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace railvib::screening
