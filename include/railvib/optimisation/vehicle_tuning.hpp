// The suspension-tuning problem of `railvib tune` (DESIGN.md "Optimisation
// (Ceres)"): the vehicle-specific objective and ride constraints on top of the
// physics-free optimiser of optimisation/suspension_tuning.hpp.
//
// Unknowns. Chosen bogie-type fields (k1, d1, k2, d2, m_w, m_b, I_b, m_c, R_w).
// DECISION: with scope kAll (default) every bogie type of the train is scaled by
// the same factor p / p_ref, p_ref the value of the FIRST bogie type, so the
// parameter value and its bounds are those of the first type and the ratios
// between types (power car vs trailer) are kept; scope kFirst changes only the
// first type (and constrains only it). Default bounds: the start value times
// [1/4, 4], and for R_w also within the preset's range [0.2, 0.7] m
// (vehicle_params.hpp), so that a tuned preset always loads.
//
// Objective (to minimise; 1/2 sum r_i^2):
//   r_sd = sqrt(w_sd) q_sd(p) / q_sd(p_start),   s over speeds, d over distances,
//   q_sd = (1/S) sum_seeds L(v_sd,seed) / N,      N the largest static axle load,
// so each term is 1 at the start and the weights are relative. L is the level
// indicator (screening/receiver_levels.hpp; the default band-max, the largest
// one-third octave band over 8-80 Hz, by its smooth surrogate; dynamic-share is a
// ratio and is not divided by N). q_sd is a MEAN over the S seeds; its standard
// error is sd_seeds / sqrt(S).
// Common random numbers: the SAME seeds (unevenness realisations) at every
// evaluation, so the objective is a deterministic function of p; averaging over a
// few seeds keeps the optimum from fitting one realisation.
// One Screening object per site is shared by every evaluation: only the vehicle
// part of the screening is re-evaluated (screening/screening.hpp, caching).
//
// Ride and running constraints (penalties, relative violations, weight w_pen):
//   car body bounce frequency within [car_body_min_freq, car_body_max_freq],
//   bogie bounce and bogie pitch frequencies <= bogie_max_freq (if > 0),
//   static secondary deflection m_c g / k2 <= max_secondary_deflection (if > 0),
// per constrained bogie type, from CoupledBogie::Modes() (track-coupled, front
// wheel at midspan, as `railvib modes`). Defaults per vehicle class:
//   passenger: car body 0.8-1.6 Hz (ride comfort), bogie modes <= 15 Hz, m_c g/k2 <= 0.20 m;
//   freight:   car body 0.8-6.0 Hz (stiff, often single-stage suspensions and the
//              empty/loaded range), no bogie-mode limit, m_c g/k2 <= 0.10 m.
// Constraints hold at the optimum: a quadratic penalty leaves a violation of order
// (objective gradient) / w_pen, so after each solve whose optimum violates a
// constraint by more than kRideConstraintTolerance (relative) the penalty weight
// grows by kPenaltyGrowth and the solve restarts from there (at most
// kMaxPenaltyRounds rounds); TuningResult::constraints_met says whether that
// succeeded.
//
// Significance (TuningResult::significance). Per seed k the combined level
//   G_k = 10 log10( sum_sd w_sd (L_sd,k / N)^2 / sum_sd w_sd (q_sd,ref)^2 ) [dB],
// L the REPORTED indicator (the true band maximum, not its surrogate) and q_ref its
// mean over the seeds at the start; the change Delta_k = G_k(after) - G_k(before)
// is paired (same seeds before and after), so its 95 % interval is
// mean +- t(0.975, S-1) sd(Delta) / sqrt(S) (Student t); the seed-to-seed spread
// is sd_k(G_k(before)), what another unevenness realisation does to the level.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "railvib/optimisation/suspension_tuning.hpp"
#include "railvib/screening/coupled_bogie.hpp"
#include "railvib/screening/receiver_levels.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/screening/track_receptance.hpp"
#include "railvib/vehicle/vehicle_params.hpp"

namespace railvib::optimisation {

enum class SuspensionParameter {
  kPrimaryStiffness,   ///< k1
  kPrimaryDamping,     ///< d1
  kSecondaryStiffness, ///< k2
  kSecondaryDamping,   ///< d2
  kWheelsetMass,       ///< m_w
  kBogieMass,          ///< m_b
  kBogiePitchInertia,  ///< I_b
  kCarBodyMass,        ///< m_c
  kWheelRadius         ///< R_w (through the Hertz coefficient, Jenkins)
};
/// Every parameter, in enum order.
std::vector<SuspensionParameter> AllSuspensionParameters();
/// "k1", "d1", "k2", "d2", "m_w", "m_b", "I_b", "m_c", "R_w".
const char* SuspensionParameterName(SuspensionParameter p);
/// "N/m", "N s/m", "kg", "kg m^2", "m".
const char* SuspensionParameterUnit(SuspensionParameter p);
/// The same unit as a CSV column suffix: "N_per_m", "N_s_per_m", "kg", "kg_m2", "m".
const char* SuspensionParameterUnitSuffix(SuspensionParameter p);
/// True for m_c, m_b, m_w: they set the static axle load.
bool IsMassParameter(SuspensionParameter p);
/// @throws ConfigError listing the accepted names.
SuspensionParameter ParseSuspensionParameter(const std::string& name);
double& Field(vehicle::BogieTypeParams& t, SuspensionParameter p);
double Field(const vehicle::BogieTypeParams& t, SuspensionParameter p);

enum class BogieScope { kAll, kFirst };
enum class VehicleClass { kPassenger, kFreight };
/// kFreight if the vehicle's name or description contains "freight" (any case).
VehicleClass GuessVehicleClass(const vehicle::VehicleParams& v);
const char* VehicleClassName(VehicleClass c);  ///< "passenger" | "freight"

/// The indicators that tuning can minimise (screening/receiver_levels.hpp).
using LevelIndicator = screening::Indicator;

struct RideConstraints {
  double car_body_min_freq{0.8};            ///< [Hz]
  double car_body_max_freq{1.6};            ///< [Hz]
  double bogie_max_freq{15.0};              ///< bogie bounce and pitch limit [Hz] (<= 0: none)
  double max_secondary_deflection{0.20};    ///< m_c g / k2 limit [m] (<= 0: none)
  /// First w_pen (relative to the O(1) level terms). The quadratic penalty's optimum
  /// violates by about (level gradient) / w_pen: ~0.5 % at 100, so a second round
  /// follows (file comment); ~0.05 % at 1e3, inside kRideConstraintTolerance.
  /// Measured on the default tune: 34 objective evaluations in 2 rounds from 100, 29
  /// in one round from 1e3 and from 1e4 (a stiffer penalty, -1.05 instead of -1.07 dB).
  double penalty_weight{1000.0};
};
RideConstraints DefaultRideConstraints(VehicleClass c);

/// Number of constraint residuals per constrained bogie type.
inline constexpr int kNumConstraintsPerType = 4;  // car body window, bogie bounce, pitch, deflection
/// "car body bounce window", "bogie bounce limit", "bogie pitch limit", "secondary static deflection".
const char* ConstraintName(int index_in_type);

/// Largest relative violation of a ride constraint accepted at the optimum [-]:
/// 0.1 % (1.6016 Hz against 1.6 Hz), below the accuracy of the linearised modal
/// model (the track-coupled modes move by more between a wheel at midspan and above
/// a sleeper) and of any ride limit, and far above the modes' convergence (1e-10).
inline constexpr double kRideConstraintTolerance = 1e-3;
/// Growth of the penalty weight between constraint rounds, and the rounds allowed.
inline constexpr double kPenaltyGrowth = 100.0;
inline constexpr int kMaxPenaltyRounds = 4;

struct TuningSetup {
  std::vector<SuspensionParameter> parameters{};
  BogieScope scope{BogieScope::kAll};
  std::vector<double> speeds{};             ///< [m/s]
  std::vector<double> distances{};          ///< [m]
  std::vector<double> weights{};            ///< w_sd, speed-major (s * D + d); empty: all 1
  std::vector<std::uint64_t> seeds{1, 2, 3};
  screening::Excitation excitation{screening::Excitation::kFull};
  LevelIndicator indicator{LevelIndicator::kBandMax};
  screening::BandRange band_range{};        ///< of band-max
  RideConstraints constraints{};
};

/// Default bounds of parameter q of start value p0 (file comment). @pre p0 > 0.
std::pair<double, double> DefaultBounds(SuspensionParameter q, double p0);

/// `base` with the parameters set to p (values of the first bogie type; with kAll
/// every type is scaled by p_j / first type's value). @pre every value > 0.
vehicle::VehicleParams ApplySuspensionParameters(const vehicle::VehicleParams& base,
                                                 const std::vector<SuspensionParameter>& parameters,
                                                 BogieScope scope, const std::vector<double>& p);

/// Modes and static deflection of one bogie type.
struct BogieTypeRide {
  std::string type{};
  double car_body_freq{}, bogie_bounce_freq{}, bogie_pitch_freq{};  ///< f0 of the car body and bogie modes [Hz]
  std::vector<screening::CoupledMode> modes{};
  double secondary_deflection{};  ///< m_c g / k2 [m]
};

/// Everything one evaluation computes. Terms i = s * D + d (speed-major).
struct TuningEvaluation {
  std::vector<double> level{};        ///< q_sd (objective indicator / N, mean over seeds)
  std::vector<double> level_std_error{};  ///< standard error of q_sd over the seeds
  std::vector<double> reported{};     ///< the reported indicator / N (true band max), mean over seeds
  std::vector<double> reported_std_error{};
  /// reported indicator / N per seed: reported_per_seed[k][i] [m/s/N] or [-]
  std::vector<std::vector<double>> reported_per_seed{};
  std::vector<double> ppv_per_axle_load{};  ///< PPV/N [m/s/N], mean over seeds
  std::vector<double> ppv{};          ///< PPV [m/s], mean over seeds
  double axle_load{};                 ///< N [N]
  /// levels of every receiver: receivers[s][k][d] (speed, seed, distance)
  std::vector<std::vector<std::vector<screening::ReceiverLevels>>> receivers{};
  std::vector<BogieTypeRide> ride{};  ///< per bogie type (all types)
  std::vector<double> constraint_violations{};  ///< per constrained type x kNumConstraintsPerType
  double max_constraint_violation() const;
};

class SuspensionObjective {
 public:
  /// @pre vehicle validated; `screen` and `track` outlive this object.
  SuspensionObjective(const screening::Screening& screen, const screening::TrackReceptance& track,
                      vehicle::VehicleParams vehicle, TuningSetup setup);

  /// The vehicle with the parameters set to p (values of the first bogie type).
  vehicle::VehicleParams Apply(const std::vector<double>& p) const;
  /// Memoised for the last few p (bitwise-equal).
  TuningEvaluation Evaluate(const std::vector<double>& p) const;
  /// Number of evaluations actually computed (not memoised).
  int num_evaluations() const { return num_evaluations_; }
  /// Residuals (file comment); sizes num_residuals().
  bool Residuals(const std::vector<double>& p, std::vector<double>& r) const;
  /// Only the constraint rows of the residuals (the modes, no screening); the level
  /// rows of r are left as they are. @pre r.size() == num_residuals().
  bool ConstraintResiduals(const std::vector<double>& p, std::vector<double>& r) const;
  /// The constraint rows: the cheap rows for the optimiser (suspension_tuning.hpp).
  std::vector<bool> constraint_rows() const;
  int num_residuals() const;
  /// Start values p_ref (first bogie type).
  std::vector<double> start() const;
  const TuningSetup& setup() const { return setup_; }
  const vehicle::VehicleParams& vehicle() const { return base_; }
  /// Indices of the bogie types the constraints apply to.
  const std::vector<int>& constrained_types() const { return constrained_; }
  /// Start values of the reported indicator (q_ref of the file comment), per term.
  const std::vector<double>& reference_reported() const { return reference_reported_; }
  /// w_pen, changed between constraint rounds.
  void set_penalty_weight(double w) { penalty_weight_ = w; }
  double penalty_weight() const { return penalty_weight_; }

 private:
  std::vector<double> Violations(const std::vector<BogieTypeRide>& ride) const;
  /// The axle-load run of dynamic-share's reference at speed index s for the vehicle v
  /// with the static axle loads `loads`, from the cache of recent ones or run now.
  const screening::ScreeningResult* AxleLoadReference(const vehicle::VehicleParams& v,
                                                      const std::vector<double>& loads, std::size_t s) const;
  const screening::Screening& screen_;
  const screening::TrackReceptance& track_;
  vehicle::VehicleParams base_;
  TuningSetup setup_;
  std::vector<double> reference_level_;  // q_sd at the start
  std::vector<double> reference_reported_;
  double penalty_weight_{};
  // Axle-load reference runs for dynamic-share, by speed and static axle loads.
  mutable std::vector<std::pair<std::vector<double>, screening::ScreeningResult>> axle_load_runs_;
  std::vector<int> constrained_;
  // The last evaluations (the start, the optimum), so reports cost no extra runs.
  mutable std::vector<std::pair<std::vector<double>, TuningEvaluation>> memo_;
  mutable int num_evaluations_ = 0;
  std::vector<double> start_p_;
  TuningEvaluation start_evaluation_;
};

/// Modes and static deflection of every bogie type of `v` (front wheel at midspan).
std::vector<BogieTypeRide> RideOf(const vehicle::VehicleParams& v, const screening::TrackReceptance& track,
                                  double sleeper_spacing);

/// A paired before/after comparison over seeds (file comment, "Significance").
struct PairedChange {
  int num_seeds{};
  double confidence{0.95};
  double mean{};             ///< mean of Delta_k [dB] (negative: lower after)
  double std_error{};        ///< sd(Delta) / sqrt(S) [dB] (0 for one seed)
  double ci_lower{}, ci_upper{};        ///< confidence interval [dB] (= mean for one seed)
  double seed_spread{};      ///< sd over seeds of G_k(before) [dB]
  bool has_interval{};       ///< S >= 2
  bool significant{};        ///< the interval excludes 0
  bool exceeds_seed_spread{};  ///< |mean| > seed_spread
  /// One plain sentence: significant or not, and against the seed-to-seed spread.
  std::string verdict{};
};
/// The comparison of per-seed combined levels G_k before and after [dB] (same seeds).
/// @throws ConfigError for different or empty sizes.
PairedChange ComparePairedLevels(const std::vector<double>& before_db, const std::vector<double>& after_db,
                                 double confidence = 0.95);
/// G_k of the file comment from per-seed terms x[k][i], weights w_i (empty: 1) and
/// the reference q_ref,i.
std::vector<double> CombinedLevelsDb(const std::vector<std::vector<double>>& per_seed,
                                     const std::vector<double>& weights, const std::vector<double>& reference);

struct TuningResult {
  vehicle::VehicleParams initial_vehicle{}, tuned_vehicle{};
  std::vector<SuspensionParameter> parameters{};
  LogLeastSquaresResult optimiser{};  ///< the last round's (initial_* fields: the first round's start)
  TuningEvaluation before{}, after{};
  /// Elasticity of the objective at the start, per parameter: the w-weighted mean
  /// over the terms of d ln q_sd / d ln p_j (from the optimiser's first Jacobian).
  std::vector<double> start_elasticities{};
  PairedChange significance{};        ///< screening, the reported indicator
  int penalty_rounds{};               ///< solves made (1 + the rounds that raised w_pen)
  double final_penalty_weight{};
  bool converged{};                   ///< the last solve reports CONVERGENCE
  bool constraints_met{};             ///< every violation <= kRideConstraintTolerance at the optimum
  /// Objective evaluations actually computed (each: speeds x seeds screening runs and
  /// the modes), including the start; the optimiser's count includes cache hits.
  int num_objective_evaluations{};
};

/// Default bounds when none are given: the start value times [1/4, 4].
inline constexpr double kDefaultBoundFactor = 4.0;

/// Tunes `vehicle` (file comment). `bounds` (absolute values of the first bogie
/// type) per parameter, {0, 0} for the default. @throws ConfigError for bad
/// setups (no speeds, a zero start value, weights of the wrong size, ...).
TuningResult TuneSuspension(const screening::Screening& screen, const screening::TrackReceptance& track,
                            const vehicle::VehicleParams& vehicle, const TuningSetup& setup,
                            const std::vector<std::pair<double, double>>& bounds = {},
                            const LogLeastSquaresSettings& options = {});

}  // namespace railvib::optimisation
