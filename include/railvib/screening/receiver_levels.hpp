// Indicators of the ground velocity at a receiver that respond to the vehicle
// (issue 13), next to the classic ones, for `screen`, `sensitivity` and `tune`
// (REFERENCE-DATA.md section 5 for the standards). Every indicator is an AMPLITUDE A
// (m/s, or a dimensionless rms ratio), so that one definition serves all:
// elasticities are d ln A / d ln p, levels are 20 log10(A / A_ref) [dB] and a
// doubling of a parameter with elasticity e changes the level by 20 log10(2) e =
// 6.02 e dB.
//
//  ppv          PPV = max_t |v(t)| [m/s] ([Kouroussis2015] Eq. 10); mostly set by
//               the quasi-static axle loads at 10-20 m, so it barely sees the
//               suspension.
//  pnorm        the p-norm ((1/n) sum |v_j|^12)^(1/12) [m/s], a smooth surrogate of PPV.
//  running-rms  max_t of the 1-s running rms [m/s] (ISO 2631-1 running rms).
//  vdb          L_v = 20 log10(max running rms / 2.54e-8 m/s) [VdB] (FTA): the same
//               amplitude as running-rms, reported in VdB.
//  kbf          KB_Fmax [m/s] (DIN 4150-2: KB high-pass at 5.6 Hz, tau = 0.125 s);
//               reported in mm/s.
//  band-max     the largest one-third octave band level over a band range (default
//               8-80 Hz), as the band's PASS-BY rms sqrt(E_b / T_p) [m/s]: E_b the
//               band energy of the whole record (core/bands.hpp) and T_p = (x_last -
//               x_first axle) / v the time the axles take to pass. DECISION: the
//               energy of a transient does not depend on the record length once the
//               record holds it, and T_p is a property of the train and speed only,
//               so the level is the same for the screening and the verification
//               records (which differ in length) and for any record settings; a
//               record-length rms would move with them. Level in dB re 1e-9 m/s
//               (ISO 1683).
//  dynamic-share the part of the response that the vehicle dynamics adds: with V the
//               full response and V_qs the response to the moving static axle loads
//               of the same vehicle (excitation axle-loads; the screening is linear,
//               so V - V_qs is exactly the response to the dynamic wheel loads),
//                 E_dyn = sum_b E_b(V - V_qs),   E_qs = sum_b E_b(V_qs),
//               over EVERY band of the result (1 Hz to the screening's highest
//               frequency), the amplitude is the rms ratio A = sqrt(E_dyn / E_qs)
//               [-], its level 10 log10(E_dyn / E_qs) [dB], and the reported FRACTION
//               is E_dyn / (E_dyn + E_qs) in [0, 1] (the dynamic share of the
//               energy; equal to E_dyn / E_full when the two parts are uncorrelated).
//               DECISION: not over the band-max range: above 8 Hz the quasi-static
//               part is negligible at 10-20 m (E_qs / E_dyn ~ 1e-3 to 1e-5 for a
//               Thalys at Mevergnies, and exactly 0 where the screening's kernel
//               truncation drops it), so the share there is 1 whatever the vehicle.
//               Zero for the axle-loads excitation.
// Tuning and sensitivities divide the m/s indicators by the static axle load N
// (the paper's PPV/N), so the load itself is divided out; dynamic-share is a ratio
// and is used as it is.
//
// Smooth surrogate of band-max for the optimiser: the largest band is not
// differentiable where two bands are equal (often at a minimax optimum), so the
// tuning objective uses the band p-norm (sum_b A_b^12)^(1/12) over the range
// (between max A_b and n^(1/12) max A_b: at most +1.7 dB for the 11 bands of
// 8-80 Hz); reports use the true maximum.
#pragma once

#include <string>
#include <vector>

#include "railvib/core/bands.hpp"
#include "railvib/core/types.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/vehicle/vehicle_params.hpp"

namespace railvib::screening {

/// The indicators of the file comment.
enum class Indicator { kPpv, kPNorm, kRunningRms, kVdb, kKbF, kBandMax, kDynamicShare };
/// "ppv" | "pnorm" | "running-rms" | "vdb" | "kbf" | "band-max" | "dynamic-share".
const char* IndicatorName(Indicator i);
/// @throws ConfigError listing the accepted names.
Indicator ParseIndicator(const std::string& name);
/// Every indicator, in enum order.
std::vector<Indicator> AllIndicators();
/// SI unit of the amplitude: "m/s" or "1".
const char* IndicatorUnit(Indicator i);
/// True for the m/s indicators, which tuning and sensitivities divide by N.
bool IndicatorPerAxleLoad(Indicator i);
/// The report level of an amplitude: PPV, pnorm, running rms and KB_F in mm/s;
/// L_v in VdB; band-max in dB re 1e-9 m/s; dynamic-share in dB (10 log10 E_dyn/E_qs).
double IndicatorReportValue(Indicator i, double amplitude);
const char* IndicatorReportUnit(Indicator i);  ///< "mm/s", "VdB", "dB re 1e-9 m/s", "dB"

/// Default p of the band p-norm surrogate of band-max (file comment).
inline constexpr double kBandPNormExponent = 12.0;
/// Default p of the time p-norm surrogate of PPV.
inline constexpr double kTimePNormExponent = 12.0;

/// Band range of band-max: nominal one-third octave centres [Hz].
struct BandRange {
  double lowest{8.0};    ///< nominal centre of the lowest band [Hz]
  double highest{80.0};  ///< nominal centre of the highest band [Hz]
};
/// @throws ConfigError naming lowest_hz / highest_hz if either is not a nominal
/// one-third octave centre, lowest > highest, or highest is above `max_freq` [Hz]
/// (the screening's band limit).
void Validate(const BandRange& r, double max_freq);

/// Indicators of one receiver (file comment).
struct ReceiverLevels {
  double distance{};           ///< d [m]
  double ppv{};                ///< [m/s]
  double pnorm{};              ///< [m/s]
  double max_running_rms{};    ///< [m/s]
  double vdb{};                ///< [VdB]
  double kb_fmax{};            ///< [m/s]
  double passage_time{};       ///< T_p [s]
  Vec band_pass_by_rms{};      ///< sqrt(E_b / T_p) for every band of the result [m/s]
  double band_max{};           ///< the largest of band_pass_by_rms in the range [m/s]
  double band_max_frequency{};  ///< its nominal centre [Hz]
  double band_max_level{};     ///< 20 log10(band_max / 1e-9 m/s) [dB]; NaN unless band_max_resolved
  /// band_max is at least kBandResolutionFraction x PPV: above the ground transfer's
  /// numerical floor. Below it (e.g. the moving axle loads' field above a few hertz far
  /// from the track, which is evanescent: e^-700 at 300 m) the computed band is round-off
  /// and reports no level.
  bool band_max_resolved{};
  double band_smooth_max{};    ///< (sum_b A_b^12)^(1/12) over the range [m/s] (objective surrogate)
  bool has_dynamic_share{};    ///< false for the axle-loads excitation
  double quasi_static_energy{};  ///< E_qs over every band [(m/s)^2 s]
  double dynamic_energy{};     ///< E_dyn over every band [(m/s)^2 s]
  double dynamic_rms_ratio{};  ///< sqrt(E_dyn / E_qs) [-]
  double dynamic_fraction{};   ///< E_dyn / (E_dyn + E_qs) [-]
};

/// A band's pass-by rms below this fraction of the receiver's PPV is below what the
/// screening resolves: the ground transfer's quadrature and remainder sums carry an
/// absolute error of about 1e-6 of the static field's scale (soil/greens_function.hpp
/// rel_tol; docs/ground-transfer.md), and the PPV is of that scale or above [-].
inline constexpr double kBandResolutionFraction = 1e-6;

/// Whether a band's rms (pass-by or over the record) is resolved: above 0 and at least
/// kBandResolutionFraction x the receiver's PPV. Below, the band is round-off and has no
/// level (the outputs leave it out: an empty cell, a JSON null, no point in a plot).
inline bool BandResolved(double band_rms, double ppv) {
  return band_rms > 0.0 && band_rms >= kBandResolutionFraction * ppv;
}

/// The amplitude of indicator i (file comment) [m/s] or [-].
double IndicatorAmplitude(const ReceiverLevels& r, Indicator i);

/// T_p = (x_last - x_first axle) / v [s]. @pre speed > 0, vehicle validated.
double PassageTime(const vehicle::VehicleParams& vehicle, double speed);

/// Levels of every receiver of `full`. `axle_loads` is the same vehicle, speed and
/// distances with the axle-loads excitation (nullptr: no dynamic share; also none
/// when `full` is itself the axle-loads case). @throws ConfigError for a bad range,
/// InternalError if the two results are on different grids.
std::vector<ReceiverLevels> ComputeReceiverLevels(const ScreeningResult& full, const ScreeningResult* axle_loads,
                                                  double passage_time, const BandRange& range);

/// The same, running the axle-loads case on `screen` itself when `full` has dynamic
/// loads (cheap: the site caches are warm and there are no dynamic loads).
std::vector<ReceiverLevels> ComputeReceiverLevels(const Screening& screen, const vehicle::VehicleParams& vehicle,
                                                  const ScreeningCase& c, const ScreeningResult& full,
                                                  const BandRange& range);

/// Levels of a velocity history v(t_j), t_j = j dt, of any record length (the
/// verification's ground response): everything but the dynamic share. The bands are
/// those of `bands_of_record` (the screening's). @throws ConfigError on empty v.
ReceiverLevels LevelsOfVelocity(const Vec& velocity, double dt, double distance, double passage_time,
                                const std::vector<bands::ThirdOctaveBand>& bands_of_record, const BandRange& range);

}  // namespace railvib::screening
