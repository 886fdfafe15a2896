// One verification case (DESIGN.md "The verification path"; issue 5): the full
// nonlinear time-domain run of a train (timedomain/train_track_run.hpp) and its
// ground response (timedomain/ground_response.hpp), and the screening
// (screening/screening.hpp) of the same vehicle, site, speed, receivers,
// excitation and unevenness seed. The time domain's dynamic loads exist only on its
// finite FE section, so the comparison is made with a screening whose dynamic loads
// are summed over that same section (ScreeningCase::dynamic_section; the constant
// loads' field is on the infinite track in both): like for like, it tests the
// vehicle/track dynamics. The screening on the infinite track (what `railvib screen`
// gives) is reported beside it, and section_ppv_ratio says what the finite section
// leaves out. Compared receiver by receiver:
//   - PPV ratio, time domain over screening;
//   - per one-third octave band 2-80 Hz the level difference 10 log10(E_td / E_scr)
//     of the band energies E = integral of |V(f)|^2 over the band, on the screening's
//     grid f_k = k df. E_scr is from the screening's spectrum V_scr(f_k). E_td is from
//     V_scr(f_k) + D(f_k), with D the continuous transform of the difference of the two
//     records, v_td(t) - v_scr(t), over the window both cover (fft::WindowTransform; a
//     zero difference outside it). Not from an FFT of either record: the quasi-static
//     field's slow 1/t^2 tail outlasts a record, and its cut ends would leak into the
//     weak bands; the two records' difference has no such tail, since both paths share
//     the quasi-static field. Not from the time domain's own spectrum either: its grid is
//     1/(record length) of its records, which fits the screening's only when the record
//     interval divides the screening's record (a time step that does not gives another
//     grid), and on two grids a sharp line of the axle pattern near a band edge, where
//     the quasi-static field dominates, falls in or out of a band on one grid only
//     (measured: 4-6 dB in the 2 Hz band of the ICE at 150 km/h, 0.01 dB on one grid).
//     Bands more than 60 dB below the largest band of either path (kComparisonFloor)
//     get no level difference (NaN): the constant loads' field is evanescent there and
//     what is left is numerical noise of either path.
// The time-domain ground response uses the screening's frequency step, band limit and
// ground transfer (soil/ground_transfer.hpp), so both paths share one ground component
// and differ only in the vehicle/track model. Their quasi-static far fields are the same
// computation (the finite FE section is continued by the steady Floquet loads,
// ground_response.hpp): the independent check of that part is the moving-load oracle
// (tests/unit/soil/test_ground_transfer.cpp), not this comparison.
//
// This is the one place that sets up that comparison: `railvib verify`, `railvib
// tune --verify` and the validation report all call it. It is the comparison layer
// (docs/architecture.md), above both paths, which never include each other.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "railvib/core/bands.hpp"
#include "railvib/core/types.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/site/excitation.hpp"
#include "railvib/timedomain/ground_response.hpp"
#include "railvib/timedomain/train_track_run.hpp"

namespace railvib::comparison {

/// Lowest and highest one-third octave band centres of the comparison (issue 5) [Hz].
inline constexpr double kComparisonLowestBandHz = 2.0;
inline constexpr double kComparisonHighestBandHz = 80.0;
/// Band energies below this fraction of the largest band (-60 dB) are not compared [-].
inline constexpr double kComparisonFloor = 1e-6;

struct VerificationCase {
  double speed = 0.0;                        ///< v [m/s]
  std::vector<double> distances{10.0, 20.0};  ///< receivers d [m] from the track centre line
  site::Excitation excitation = site::Excitation::kFull;
  std::uint64_t seed = 1;                    ///< unevenness realisation, the same for both paths
  /// The rail profile of both paths instead of the seed's realisation (excitation full;
  /// ScreeningCase::profile): one unevenness::PeriodicProfile, so both see the same h(x).
  std::optional<unevenness::PeriodicProfile> profile{};
  /// Settings of the time-domain run; its max_freq is replaced by the screening's.
  timedomain::TrainTrackSettings train_track{};
  /// Settings of the run's ground response; its max_freq, ground transfer and tables are
  /// replaced by the screening's, and so (compare) are its df and lead_time.
  timedomain::GroundSettings ground{};
  /// false: the time domain only (the run and its ground response); no screening and
  /// no comparison (VerificationResult::screening and receivers stay empty).
  bool compare = true;
};

/// The verification's own numerical settings, the [verification] preset table
/// (presets/verification/default.toml): the run's keys, and the ground response's under
/// [verification.ground].
struct VerificationSettings {
  timedomain::TrainTrackSettings train_track{};
  timedomain::GroundSettings ground{};
};
template <class Archive>
void Serialize(Archive& a, VerificationSettings& s) {
  Serialize(a, s.train_track);
  a.Table("ground", s.ground, "the ground response of the run (timedomain/ground_response.hpp)");
}

/// `s` as RunVerification runs it: max_freq (of the run and of its ground response) and
/// the ground transfer taken from the screening's settings `ss` (df and lead_time, when
/// compared, come from the screening's run).
VerificationSettings AsRunWith(VerificationSettings s, const screening::ScreeningSettings& ss);

/// The keys of `s` that RunVerification takes from the screening's settings `ss` instead
/// (max_freq, the ground transfer and, compared, df and lead_time) must be at their
/// defaults or equal to the screening's, so that no value given is silently replaced.
/// @throws ConfigError naming the key (under `prefix`), its value and the screening's key.
void CheckTakenFromScreening(const VerificationSettings& s, const screening::ScreeningSettings& ss, bool compare,
                             const std::string& prefix = "verification");

struct ReceiverComparison {
  double distance = 0.0;               ///< d [m]
  double ppv_ratio = 0.0;              ///< PPV time domain / PPV screening on the section [-]
  /// PPV of the screening on the run's section / on the infinite track [-]: the share of
  /// the dynamic field that the finite section carries.
  double section_ppv_ratio = 0.0;
  /// The time domain's spectrum on the screening's grid f_k = k df: the screening's
  /// spectrum plus the transform of the records' difference (file comment) [m/s/Hz].
  CVec spectrum;
  Vec band_energy;                     ///< time domain, per comparison band [(m/s)^2 s]
  Vec screening_band_energy;           ///< screening, per comparison band [(m/s)^2 s]
  /// 10 log10(band_energy / screening_band_energy) [dB]; NaN where either is below
  /// kComparisonFloor of the largest band energy.
  Vec level_difference;
  double max_abs_level_difference = 0.0;     ///< over the finite bands [dB]
  double worst_band_frequency = 0.0;   ///< centre of the band where it occurs [Hz]; 0 if none
};

struct VerificationResult {
  screening::ScreeningResult screening;          ///< on the infinite track
  screening::ScreeningResult screening_section;  ///< dynamic loads on the run's section (the comparison's)
  timedomain::TrainTrackResult run;
  timedomain::GroundResult ground;
  std::vector<bands::ThirdOctaveBand> comparison_bands;  ///< 2-80 Hz
  std::vector<ReceiverComparison> receivers;             ///< one per distance, in order
  double screening_wall_time = 0.0;    ///< wall time of the two screenings [s]
  double ground_wall_time = 0.0;       ///< wall time of the ground response [s] (the run's own is run.wall_time)
  /// Every warning of the three computations, each prefixed with its source.
  std::vector<std::string> warnings;
};

/// Runs both paths for `vehicle` (validated) on `screen`'s site and compares them.
/// The case and the time-domain settings are checked before either path runs.
/// @throws ConfigError (bad case or settings); NumericalError (divergence, Newton
/// failure or an energy-balance violation of the time-domain run).
VerificationResult RunVerification(const screening::Screening& screen, const vehicle::VehicleParams& vehicle,
                                   const VerificationCase& c);

/// Band energies E_b = integral over band b of |V(f)|^2 df from a spectrum V(f_k) on the
/// grid f_k = k df (both paths share it; every bin counts as an interior one), the
/// comparison's measure of each path. Not from an FFT of a finite record: the
/// quasi-static field's 1/t^2 tail outlasts any record, and its cut ends would leak into
/// the weak bands.
Vec BandEnergiesOf(const CVec& spectrum, double df, const std::vector<bands::ThirdOctaveBand>& b);

}  // namespace railvib::comparison
