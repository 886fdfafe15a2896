// Sensitivities of the screening's vibration indicators to the vehicle (and,
// optionally, the track) parameters, for `railvib sensitivity` (issue 13): the
// elasticity
//   e = d ln A / d ln p,   A the indicator amplitude (screening/receiver_levels.hpp)
// divided by the static axle load N for the m/s indicators (as the tuning
// objective; setup.per_axle_load = false keeps A itself), per parameter, speed,
// distance, indicator and unevenness seed. A doubling of p changes the level by
// about 20 log10(2) e = 6.02 e dB.
//
// Method. Central finite differences in ln p with the relative step h (default
// 0.01, i.e. p e^{+-h}, about +-1 %):
//   e_k = (ln A_k(p e^h) - ln A_k(p e^-h)) / (2 h)    for each seed k,
// with the same seeds (common random numbers) at both ends, so the seed-to-seed
// spread is the spread of the slope, not noise of the difference. Reported: the
// mean over the seeds, their sample standard deviation and the standard error
// sd / sqrt(S). Truncation error O(h^2 e''') ~ 1e-4 relative for the smooth
// indicators; ppv, running-rms, kbf and band-max are maxima (over time or bands),
// whose slope is one-sided where the maximum moves to another sample or band within
// +-h: there the central difference gives the mean of the two slopes.
// The screening is deterministic to ~1e-13 relative, so a difference quotient of
// round-off is ~1e-11; an elasticity below kElasticityRoundOff in every seed is
// reported as exactly 0 and flagged no_effect (for example every suspension
// parameter, and the car body mass for a train of one bogie type, in the axle-loads
// excitation: the loads scale and the response per N does not change).
//
// Vehicle parameters are those of one bogie type (the other types unchanged), so a
// train of several types gives one elasticity per type. One Screening object is
// reused for every vehicle perturbation: with warm site/speed caches each
// re-evaluation costs a few ms (bench/bench_tune.cpp). The dynamic-share indicator
// needs the axle-loads response of the same vehicle, which depends on it only
// through the static axle loads: one run per speed and set of loads.
// Track parameters change the site, which needs a NEW Screening per perturbation
// (its Floquet tables and sleeper sums are rebuilt: seconds per speed, against
// milliseconds for a vehicle parameter).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "railvib/optimisation/vehicle_tuning.hpp"
#include "railvib/screening/receiver_levels.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/site/site_params.hpp"
#include "railvib/vehicle/vehicle_params.hpp"

namespace railvib::optimisation {

/// Default central-difference step h in ln p (file comment) [-].
inline constexpr double kDefaultSensitivityStep = 0.01;
/// Elasticities below this in every seed are exactly 0 (file comment) [-]:
/// 100 x the difference quotient of the screening's round-off.
inline constexpr double kElasticityRoundOff = 1e-9;

/// Track parameters of the site (track/track_params.hpp, SupportParams).
enum class TrackParameter {
  kRailpadStiffness,   ///< k_p
  kRailpadDamping,     ///< d_p
  kSleeperMass,        ///< m_s (half sleeper)
  kBallastStiffness,   ///< k_b
  kBallastDamping      ///< d_b
};
std::vector<TrackParameter> AllTrackParameters();
const char* TrackParameterName(TrackParameter p);        ///< "k_p", "d_p", "m_s", "k_b", "d_b"
const char* TrackParameterUnit(TrackParameter p);        ///< "N/m", "N s/m", "kg"
const char* TrackParameterUnitSuffix(TrackParameter p);  ///< "N_per_m", "N_s_per_m", "kg"
/// The preset key, e.g. "track.support.railpad_stiffness_N_per_m".
const char* TrackParameterKey(TrackParameter p);
/// @throws ConfigError listing the accepted names.
TrackParameter ParseTrackParameter(const std::string& name);
double& Field(site::SiteParams& s, TrackParameter p);

/// A vehicle parameter of one bogie type.
struct VehicleParameterRef {
  int bogie_type{};               ///< index into VehicleParams::bogie_types
  SuspensionParameter parameter{};
};

struct SensitivitySetup {
  /// Vehicle parameters; empty: every parameter of every bogie type.
  std::vector<VehicleParameterRef> vehicle_parameters{};
  bool all_vehicle_parameters{true};   ///< use every parameter when the list is empty
  std::vector<TrackParameter> track_parameters{};  ///< optional (a new Screening each)
  std::vector<double> speeds{};        ///< [m/s]
  std::vector<double> distances{};     ///< [m]
  std::vector<std::uint64_t> seeds{1, 2, 3};
  screening::Excitation excitation{screening::Excitation::kFull};
  /// Indicators; empty: all (without dynamic-share for the axle-loads excitation).
  std::vector<screening::Indicator> indicators{};
  screening::BandRange band_range{};
  double log_step{kDefaultSensitivityStep};  ///< h
  bool per_axle_load{true};            ///< divide the m/s indicators by N (file comment)
};

/// One elasticity (file comment).
struct Elasticity {
  std::string parameter{};         ///< "k1", ..., or a track name "k_p"
  std::string bogie_type{};        ///< the bogie type's name; empty for a track parameter
  std::string unit{};              ///< SI unit of the parameter
  std::string unit_suffix{};       ///< the same for CSV column names
  bool track{};                    ///< a track parameter
  double value{};                  ///< the parameter's base value [unit]
  screening::Indicator indicator{};
  double speed{};                  ///< [m/s]
  double distance{};               ///< [m]
  double level_mean{};             ///< A (per N if per_axle_load) at the base, mean over seeds
  double level_std{};              ///< its sample standard deviation over seeds
  double mean{};                   ///< elasticity, mean over seeds [-]
  double std_dev{};                ///< sample standard deviation over seeds (0 for one seed)
  double std_error{};              ///< std_dev / sqrt(S)
  std::vector<double> per_seed{};  ///< e_k
  bool no_effect{};                ///< |e_k| < kElasticityRoundOff for every seed: set to exactly 0
};

struct SensitivityResult {
  std::vector<Elasticity> entries{};  ///< parameter-major, then indicator, speed, distance
  std::vector<std::string> parameters{};  ///< "k1 (standard)", ..., in the order computed
  int num_screening_runs{};           ///< full-excitation runs and axle-load references
  int num_site_rebuilds{};            ///< new Screening objects (track parameters)
  bool per_axle_load{};
  std::vector<screening::Indicator> indicators{};
  std::vector<std::uint64_t> seeds{};
};

/// Computes the elasticities (file comment) for `vehicle` (validated) on `screen`'s
/// site. @throws ConfigError for a bad setup (no speeds, an unknown bogie type
/// index, a parameter that is zero and cannot be varied in ln p, a bad step or band
/// range, dynamic-share with the axle-loads excitation); NumericalError from the
/// screening.
SensitivityResult ComputeSensitivities(const screening::Screening& screen, const vehicle::VehicleParams& vehicle,
                                       const SensitivitySetup& setup);

/// The parameters of `r` ranked by their largest |mean elasticity| for indicator
/// `i` over the speeds and distances, largest first: labels as in r.parameters.
std::vector<std::string> RankParameters(const SensitivityResult& r, screening::Indicator i);

/// The label of an entry: "k1 (standard)" or "k_p (track)".
std::string ParameterLabel(const Elasticity& e);

}  // namespace railvib::optimisation
