#include "railvib/optimisation/vehicle_tuning.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"
#include "railvib/core/units.hpp"
#include "railvib/optimisation/attenuation_fit.hpp"
#include "railvib/vehicle/bogie_model.hpp"

namespace railvib::optimisation {

namespace {
constexpr SuspensionParameter kAllParameters[] = {
    SuspensionParameter::kPrimaryStiffness, SuspensionParameter::kPrimaryDamping,
    SuspensionParameter::kSecondaryStiffness, SuspensionParameter::kSecondaryDamping,
    SuspensionParameter::kWheelsetMass, SuspensionParameter::kBogieMass, SuspensionParameter::kBogiePitchInertia,
    SuspensionParameter::kCarBodyMass, SuspensionParameter::kWheelRadius};
// The preset's range of the wheel radius R_w [m] (vehicle_params.hpp, Bound::Range;
// test_suspension_tuning.cpp checks that presets at these values validate).
constexpr double kWheelRadiusMin = 0.2, kWheelRadiusMax = 0.7;

std::string Lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

const char* SuspensionParameterName(SuspensionParameter p) {
  switch (p) {
    case SuspensionParameter::kPrimaryStiffness: return "k1";
    case SuspensionParameter::kPrimaryDamping: return "d1";
    case SuspensionParameter::kSecondaryStiffness: return "k2";
    case SuspensionParameter::kSecondaryDamping: return "d2";
    case SuspensionParameter::kWheelsetMass: return "m_w";
    case SuspensionParameter::kBogieMass: return "m_b";
    case SuspensionParameter::kBogiePitchInertia: return "I_b";
    case SuspensionParameter::kCarBodyMass: return "m_c";
    case SuspensionParameter::kWheelRadius: return "R_w";
  }
  return "?";
}

std::vector<SuspensionParameter> AllSuspensionParameters() {
  return {std::begin(kAllParameters), std::end(kAllParameters)};
}

bool IsMassParameter(SuspensionParameter p) {
  return p == SuspensionParameter::kWheelsetMass || p == SuspensionParameter::kBogieMass ||
         p == SuspensionParameter::kCarBodyMass;
}

const char* SuspensionParameterUnitSuffix(SuspensionParameter p) {
  switch (p) {
    case SuspensionParameter::kPrimaryStiffness:
    case SuspensionParameter::kSecondaryStiffness: return "N_per_m";
    case SuspensionParameter::kPrimaryDamping:
    case SuspensionParameter::kSecondaryDamping: return "N_s_per_m";
    case SuspensionParameter::kWheelsetMass:
    case SuspensionParameter::kBogieMass:
    case SuspensionParameter::kCarBodyMass: return "kg";
    case SuspensionParameter::kBogiePitchInertia: return "kg_m2";
    case SuspensionParameter::kWheelRadius: return "m";
  }
  return "?";
}

std::pair<double, double> DefaultBounds(SuspensionParameter q, double p0) {
  double lo = p0 / kDefaultBoundFactor, hi = p0 * kDefaultBoundFactor;
  if (q == SuspensionParameter::kWheelRadius) {
    lo = std::clamp(lo, kWheelRadiusMin, kWheelRadiusMax);
    hi = std::clamp(hi, kWheelRadiusMin, kWheelRadiusMax);
  }
  return {lo, hi};
}

const char* ConstraintName(int index_in_type) {
  switch (index_in_type) {
    case 0: return "car body bounce window";
    case 1: return "bogie bounce limit";
    case 2: return "bogie pitch limit";
    case 3: return "secondary static deflection";
    default: return "?";
  }
}

double TuningEvaluation::max_constraint_violation() const {
  double m = 0.0;
  for (double g : constraint_violations) m = std::max(m, g);
  return m;
}

const char* SuspensionParameterUnit(SuspensionParameter p) {
  switch (p) {
    case SuspensionParameter::kPrimaryStiffness:
    case SuspensionParameter::kSecondaryStiffness: return "N/m";
    case SuspensionParameter::kPrimaryDamping:
    case SuspensionParameter::kSecondaryDamping: return "N s/m";
    case SuspensionParameter::kWheelsetMass:
    case SuspensionParameter::kBogieMass: return "kg";
    case SuspensionParameter::kBogiePitchInertia: return "kg m^2";
    case SuspensionParameter::kCarBodyMass: return "kg";
    case SuspensionParameter::kWheelRadius: return "m";
  }
  return "?";
}

SuspensionParameter ParseSuspensionParameter(const std::string& name) {
  for (auto p : kAllParameters)
    if (name == SuspensionParameterName(p)) return p;
  throw ConfigError("tuning parameter '" + name + "': accepted values are k1, d1, k2, d2, m_w, m_b, I_b, m_c, R_w");
}

double& Field(vehicle::BogieTypeParams& t, SuspensionParameter p) {
  switch (p) {
    case SuspensionParameter::kPrimaryStiffness: return t.primary_stiffness;
    case SuspensionParameter::kPrimaryDamping: return t.primary_damping;
    case SuspensionParameter::kSecondaryStiffness: return t.secondary_stiffness;
    case SuspensionParameter::kSecondaryDamping: return t.secondary_damping;
    case SuspensionParameter::kWheelsetMass: return t.wheelset_mass;
    case SuspensionParameter::kBogieMass: return t.bogie_mass;
    case SuspensionParameter::kBogiePitchInertia: return t.bogie_pitch_inertia;
    case SuspensionParameter::kCarBodyMass: return t.car_body_mass;
    case SuspensionParameter::kWheelRadius: return t.wheel_radius;
  }
  throw InternalError("Field: unknown parameter");
}

double Field(const vehicle::BogieTypeParams& t, SuspensionParameter p) {
  return Field(const_cast<vehicle::BogieTypeParams&>(t), p);
}

VehicleClass GuessVehicleClass(const vehicle::VehicleParams& v) {
  const bool freight = Lower(v.name).find("freight") != std::string::npos ||
                       Lower(v.description).find("freight") != std::string::npos;
  return freight ? VehicleClass::kFreight : VehicleClass::kPassenger;
}

const char* VehicleClassName(VehicleClass c) { return c == VehicleClass::kFreight ? "freight" : "passenger"; }

RideConstraints DefaultRideConstraints(VehicleClass c) {
  RideConstraints r;
  if (c == VehicleClass::kFreight) {
    r.car_body_min_freq = 0.8;
    r.car_body_max_freq = 6.0;
    r.bogie_max_freq = 0.0;
    r.max_secondary_deflection = 0.10;
  }
  return r;
}

std::vector<BogieTypeRide> RideOf(const vehicle::VehicleParams& v, const screening::TrackReceptance& track,
                                  double sleeper_spacing) {
  std::vector<BogieTypeRide> out;
  const double x_front = track.centre() + 0.5 * sleeper_spacing;  // midspan, as `railvib modes`
  for (const auto& type : v.bogie_types) {
    const auto placement = std::find_if(v.bogies.begin(), v.bogies.end(),
                                        [&](const vehicle::BogiePlacement& b) { return b.type == type.name; });
    const double axle_spacing = placement != v.bogies.end() ? placement->axle_spacing : v.nominal.axle_spacing;
    const vehicle::BogieModel bogie(type, axle_spacing);
    const screening::CoupledBogie coupled(bogie, vehicle::HertzCoefficient(v.contact, type), &track, x_front);
    BogieTypeRide r;
    r.type = type.name;
    r.modes = coupled.Modes();
    for (const auto& m : r.modes) {
      if (m.label == screening::ModeLabel::kCarBodyBounce) r.car_body_freq = m.f0;
      if (m.label == screening::ModeLabel::kBogieBounce) r.bogie_bounce_freq = m.f0;
      if (m.label == screening::ModeLabel::kBogiePitch) r.bogie_pitch_freq = m.f0;
    }
    r.secondary_deflection = type.car_body_mass * units::kGravity / type.secondary_stiffness;
    out.push_back(std::move(r));
  }
  return out;
}

SuspensionObjective::SuspensionObjective(const screening::Screening& screen, const screening::TrackReceptance& track,
                                         vehicle::VehicleParams vehicle, TuningSetup setup)
    : screen_(screen), track_(track), base_(std::move(vehicle)), setup_(std::move(setup)) {
  if (setup_.parameters.empty()) throw ConfigError("tune: no parameters (TuningSetup::parameters is empty)");
  if (setup_.speeds.empty()) throw ConfigError("tune: no speeds (TuningSetup::speeds is empty)");
  if (setup_.distances.empty()) throw ConfigError("tune: no distances (TuningSetup::distances is empty)");
  if (setup_.seeds.empty()) throw ConfigError("tune: no seeds (TuningSetup::seeds is empty)");
  screening::Validate(setup_.band_range, screen_.settings().max_freq);
  if (setup_.indicator == LevelIndicator::kDynamicShare && setup_.excitation == screening::Excitation::kAxleLoads)
    throw ConfigError("tune: the dynamic-share indicator needs dynamic loads (TuningSetup::excitation full or smooth, not axle-loads)");
  if (!(setup_.constraints.penalty_weight >= 0.0) || !std::isfinite(setup_.constraints.penalty_weight))
    throw ConfigError("tune: penalty_weight " + std::to_string(setup_.constraints.penalty_weight) + " must be >= 0");
  penalty_weight_ = setup_.constraints.penalty_weight;
  const std::size_t num_levels = setup_.speeds.size() * setup_.distances.size();
  if (setup_.weights.empty()) setup_.weights.assign(num_levels, 1.0);
  if (setup_.weights.size() != num_levels)
    throw ConfigError("tune: " + std::to_string(setup_.weights.size()) + " weights for " +
                      std::to_string(setup_.speeds.size()) + " speeds x " + std::to_string(setup_.distances.size()) +
                      " distances: give one weight per (speed, distance), speed-major, or none");
  for (double w : setup_.weights)
    if (!(w >= 0.0) || !std::isfinite(w)) throw ConfigError("tune: weight " + std::to_string(w) + " must be >= 0");
  for (std::size_t i = 0; i < setup_.parameters.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (setup_.parameters[i] == setup_.parameters[j])
        throw ConfigError(std::string("tune: parameter ") + SuspensionParameterName(setup_.parameters[i]) +
                          " given twice");
  for (auto q : setup_.parameters)
    for (const auto& t : base_.bogie_types)
      if (!(Field(t, q) > 0.0))
        throw ConfigError(std::string("tune: ") + SuspensionParameterName(q) + " of bogie type '" + t.name + "' is " +
                          std::to_string(Field(t, q)) +
                          ": tuning works on log-parameters and needs a positive start value");
  if (setup_.scope == BogieScope::kFirst) constrained_ = {0};
  else
    for (int i = 0; i < static_cast<int>(base_.bogie_types.size()); ++i) constrained_.push_back(i);
  start_evaluation_ = Evaluate(start());
  start_p_ = start();  // after the evaluation: Evaluate returns start_evaluation_ for it
  reference_level_ = start_evaluation_.level;
  reference_reported_ = start_evaluation_.reported;
  for (std::size_t i = 0; i < reference_level_.size(); ++i)
    if (!(reference_level_[i] > 0.0) || !(reference_reported_[i] > 0.0))
      throw ConfigError("tune: the " + std::string(screening::IndicatorName(setup_.indicator)) + " level at speed " +
                        std::to_string(setup_.speeds[i / setup_.distances.size()]) + " m/s, distance " +
                        std::to_string(setup_.distances[i % setup_.distances.size()]) +
                        " m is zero at the start: nothing to minimise");
  // A band max below the screening's resolution is round-off: no suspension change can be
  // read from it (screening::BandResolved).
  if (setup_.indicator == LevelIndicator::kBandMax)
    for (std::size_t s = 0; s < start_evaluation_.receivers.size(); ++s)
      for (const auto& seed : start_evaluation_.receivers[s])
        for (std::size_t d = 0; d < seed.size(); ++d)
          if (!seed[d].band_max_resolved)
            throw ConfigError("tune: the band max at speed " + GeneralNumber(setup_.speeds[s]) + " m/s, distance " +
                              GeneralNumber(setup_.distances[d]) + " m is below the screening's resolution (" +
                              GeneralNumber(screening::kBandResolutionFraction) +
                              " of the receiver's PPV) at the start: it is round-off and cannot respond to "
                              "the suspension; choose nearer distances, another band_range, or the "
                              "full excitation");
}

std::vector<double> SuspensionObjective::start() const {
  std::vector<double> p;
  for (auto q : setup_.parameters) p.push_back(Field(base_.bogie_types.front(), q));
  return p;
}

int SuspensionObjective::num_residuals() const {
  return static_cast<int>(setup_.speeds.size() * setup_.distances.size() +
                          constrained_.size() * kNumConstraintsPerType);
}

vehicle::VehicleParams ApplySuspensionParameters(const vehicle::VehicleParams& base,
                                                 const std::vector<SuspensionParameter>& parameters,
                                                 BogieScope scope, const std::vector<double>& p) {
  if (p.size() != parameters.size())
    throw InternalError("ApplySuspensionParameters: " + std::to_string(p.size()) + " values for " +
                        std::to_string(parameters.size()) + " parameters");
  vehicle::VehicleParams v = base;
  const std::size_t num_types = scope == BogieScope::kAll ? v.bogie_types.size() : 1;
  for (std::size_t j = 0; j < parameters.size(); ++j) {
    const auto q = parameters[j];
    const double factor = p[j] / Field(base.bogie_types.front(), q);
    for (std::size_t t = 0; t < num_types; ++t)
      Field(v.bogie_types[t], q) = t == 0 ? p[j] : Field(base.bogie_types[t], q) * factor;
  }
  return v;
}

vehicle::VehicleParams SuspensionObjective::Apply(const std::vector<double>& p) const {
  return ApplySuspensionParameters(base_, setup_.parameters, setup_.scope, p);
}

namespace {

double Mean(const std::vector<double>& x) {
  double m = 0.0;
  for (double v : x) m += v;
  return x.empty() ? 0.0 : m / static_cast<double>(x.size());
}

// Sample standard deviation (n - 1); 0 for fewer than two values.
double StdDev(const std::vector<double>& x) {
  if (x.size() < 2) return 0.0;
  const double m = Mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

std::vector<double> StaticLoads(const vehicle::VehicleParams& v) {
  std::vector<double> loads;
  for (const auto& a : vehicle::Axles(v)) loads.push_back(a.static_load);
  return loads;
}

// The mean over the seeds of each term's objective and reported level, with their standard
// errors, into e (its reported_per_seed filled).
void AddSeedStatistics(const std::vector<std::vector<double>>& objective_per_seed, std::size_t num_terms,
                       TuningEvaluation& e) {
  const std::size_t num_seeds = objective_per_seed.size();
  const double root_s = std::sqrt(static_cast<double>(num_seeds));
  for (std::size_t i = 0; i < num_terms; ++i) {
    std::vector<double> obj, rep;
    for (std::size_t k = 0; k < num_seeds; ++k) {
      obj.push_back(objective_per_seed[k][i]);
      rep.push_back(e.reported_per_seed[k][i]);
    }
    e.level.push_back(Mean(obj));
    e.level_std_error.push_back(StdDev(obj) / root_s);
    e.reported.push_back(Mean(rep));
    e.reported_std_error.push_back(StdDev(rep) / root_s);
  }
}

}  // namespace

const screening::ScreeningResult* SuspensionObjective::AxleLoadReference(const vehicle::VehicleParams& v,
                                                                      const std::vector<double>& loads,
                                                                      std::size_t s) const {
  const screening::ScreeningResult* reference = nullptr;
  std::vector<double> key = loads;
  key.push_back(setup_.speeds[s]);
  for (const auto& [k, r] : axle_load_runs_)
    if (k == key) reference = &r;
  if (!reference) {
    screening::ScreeningCase c;
    c.speed = setup_.speeds[s];
    c.distances = setup_.distances;
    c.excitation = screening::Excitation::kAxleLoads;
    c.track_spectra = false;
    constexpr std::size_t kMaxReferences = 8;
    if (axle_load_runs_.size() == kMaxReferences) axle_load_runs_.erase(axle_load_runs_.begin());
    axle_load_runs_.emplace_back(key, screen_.Run(v, c));
    reference = &axle_load_runs_.back().second;
  }
  return reference;
}

TuningEvaluation SuspensionObjective::Evaluate(const std::vector<double>& p) const {
  if (!start_p_.empty() && p == start_p_) return start_evaluation_;
  for (const auto& [q, e] : memo_)
    if (q == p) return e;
  ++num_evaluations_;
  const vehicle::VehicleParams v = Apply(p);
  TuningEvaluation e;
  const std::size_t num_d = setup_.distances.size(), num_s = setup_.speeds.size();
  const std::size_t num_seeds = setup_.seeds.size();
  const std::size_t num_terms = num_s * num_d;
  const bool per_n = screening::IndicatorPerAxleLoad(setup_.indicator);
  const bool needs_reference = setup_.indicator == LevelIndicator::kDynamicShare;
  std::vector<std::vector<double>> objective_per_seed(num_seeds, std::vector<double>(num_terms, 0.0));
  e.reported_per_seed.assign(num_seeds, std::vector<double>(num_terms, 0.0));
  e.ppv_per_axle_load.assign(num_terms, 0.0);
  e.ppv.assign(num_terms, 0.0);
  e.receivers.assign(num_s, {});
  const std::vector<double> loads = needs_reference ? StaticLoads(v) : std::vector<double>{};
  for (std::size_t s = 0; s < num_s; ++s) {
    // The axle-load reference of dynamic-share depends on the vehicle only through
    // its static axle loads: one run per speed and set of loads.
    const screening::ScreeningResult* reference = needs_reference ? AxleLoadReference(v, loads, s) : nullptr;
    const double tp = screening::PassageTime(v, setup_.speeds[s]);
    for (std::size_t k = 0; k < num_seeds; ++k) {
      screening::ScreeningCase c;
      c.speed = setup_.speeds[s];
      c.distances = setup_.distances;
      c.excitation = setup_.excitation;
      c.seed = setup_.seeds[k];
      c.track_spectra = false;
      const auto res = screen_.Run(v, c);
      e.axle_load = res.axle_load;
      auto levels = screening::ComputeReceiverLevels(res, reference, tp, setup_.band_range);
      const double scale = per_n ? 1.0 / res.axle_load : 1.0;
      for (std::size_t d = 0; d < num_d; ++d) {
        const auto& lv = levels[d];
        const double reported = screening::IndicatorAmplitude(lv, setup_.indicator);
        double objective = reported;
        if (setup_.indicator == LevelIndicator::kBandMax) objective = lv.band_smooth_max;  // smooth surrogate
        objective_per_seed[k][s * num_d + d] = objective * scale;
        e.reported_per_seed[k][s * num_d + d] = reported * scale;
        e.ppv_per_axle_load[s * num_d + d] += res.receivers[d].ppv_per_axle_load / static_cast<double>(num_seeds);
        e.ppv[s * num_d + d] += res.receivers[d].indicators.ppv / static_cast<double>(num_seeds);
      }
      e.receivers[s].push_back(std::move(levels));
    }
  }
  AddSeedStatistics(objective_per_seed, num_terms, e);
  e.ride = RideOf(v, track_, screen_.site().track.support.sleeper_spacing);
  e.constraint_violations = Violations(e.ride);
  constexpr std::size_t kMemoSize = 4;
  if (memo_.size() == kMemoSize) memo_.erase(memo_.begin());
  memo_.emplace_back(p, e);
  return e;
}

std::vector<double> SuspensionObjective::Violations(const std::vector<BogieTypeRide>& ride) const {
  const auto& rc = setup_.constraints;
  std::vector<double> g;
  for (int t : constrained_) {
    const auto& r = ride[static_cast<std::size_t>(t)];
    g.push_back(WindowViolation(r.car_body_freq, rc.car_body_min_freq, rc.car_body_max_freq));
    g.push_back(rc.bogie_max_freq > 0 ? UpperLimitViolation(r.bogie_bounce_freq, rc.bogie_max_freq) : 0);
    g.push_back(rc.bogie_max_freq > 0 ? UpperLimitViolation(r.bogie_pitch_freq, rc.bogie_max_freq) : 0);
    g.push_back(rc.max_secondary_deflection > 0
                    ? UpperLimitViolation(r.secondary_deflection, rc.max_secondary_deflection)
                    : 0);
  }
  return g;
}

bool SuspensionObjective::ConstraintResiduals(const std::vector<double>& p, std::vector<double>& r) const {
  RAILVIB_DEMAND(r.size() == static_cast<std::size_t>(num_residuals()), "ConstraintResiduals: residual size");
  const auto g = Violations(RideOf(Apply(p), track_, screen_.site().track.support.sleeper_spacing));
  const std::size_t first = setup_.speeds.size() * setup_.distances.size();
  const double sw = std::sqrt(penalty_weight_);
  for (std::size_t k = 0; k < g.size(); ++k) r[first + k] = sw * g[k];
  return true;
}

std::vector<bool> SuspensionObjective::constraint_rows() const {
  std::vector<bool> rows(static_cast<std::size_t>(num_residuals()), true);
  std::fill(rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(setup_.speeds.size() * setup_.distances.size()),
            false);
  return rows;
}

bool SuspensionObjective::Residuals(const std::vector<double>& p, std::vector<double>& r) const {
  const TuningEvaluation e = Evaluate(p);
  r.resize(static_cast<std::size_t>(num_residuals()));
  std::size_t k = 0;
  for (std::size_t i = 0; i < e.level.size(); ++i)
    r[k++] = std::sqrt(setup_.weights[i]) * e.level[i] / reference_level_[i];
  const double sw = std::sqrt(penalty_weight_);
  for (double g : e.constraint_violations) r[k++] = sw * g;
  return true;
}

std::vector<double> CombinedLevelsDb(const std::vector<std::vector<double>>& per_seed,
                                     const std::vector<double>& weights, const std::vector<double>& reference) {
  std::vector<double> out;
  for (const auto& x : per_seed) {
    if (x.size() != reference.size() || (!weights.empty() && weights.size() != x.size()))
      throw ConfigError("CombinedLevelsDb: terms, weights and reference differ in size");
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double w = weights.empty() ? 1.0 : weights[i];
      num += w * x[i] * x[i];
      den += w * reference[i] * reference[i];
    }
    out.push_back(den > 0.0 && num > 0.0 ? 10.0 * std::log10(num / den) : 0.0);
  }
  return out;
}

PairedChange ComparePairedLevels(const std::vector<double>& before_db, const std::vector<double>& after_db,
                                 double confidence) {
  if (before_db.empty() || before_db.size() != after_db.size())
    throw ConfigError("paired comparison: " + std::to_string(before_db.size()) + " levels before and " +
                      std::to_string(after_db.size()) + " after; need the same seeds, at least one");
  if (!(confidence > 0.0 && confidence < 1.0))
    throw ConfigError("paired comparison: confidence " + std::to_string(confidence) + " must be in (0, 1)");
  PairedChange c;
  c.num_seeds = static_cast<int>(before_db.size());
  c.confidence = confidence;
  std::vector<double> delta;
  for (std::size_t k = 0; k < before_db.size(); ++k) delta.push_back(after_db[k] - before_db[k]);
  c.mean = Mean(delta);
  c.seed_spread = StdDev(before_db);
  c.has_interval = c.num_seeds >= 2;
  char buf[320];
  if (!c.has_interval) {
    c.ci_lower = c.ci_upper = c.mean;
    std::snprintf(buf, sizeof buf,
                  "%+.2f dB on one seed: no confidence interval and no seed-to-seed spread (give two or more seeds)",
                  c.mean);
    c.verdict = buf;
    return c;
  }
  c.std_error = StdDev(delta) / std::sqrt(static_cast<double>(c.num_seeds));
  const double t = StudentTQuantile(0.5 + 0.5 * confidence, c.num_seeds - 1.0);
  c.ci_lower = c.mean - t * c.std_error;
  c.ci_upper = c.mean + t * c.std_error;
  c.significant = c.ci_lower > 0.0 || c.ci_upper < 0.0;
  c.exceeds_seed_spread = std::abs(c.mean) > c.seed_spread;
  const int pct = static_cast<int>(std::lround(100.0 * confidence));
  if (!c.significant)
    std::snprintf(buf, sizeof buf,
                  "%+.2f dB, %d%% interval [%+.2f, %+.2f] dB over %d seeds: NOT significant (the interval includes 0; "
                  "the change is within the seed-to-seed uncertainty)",
                  c.mean, pct, c.ci_lower, c.ci_upper, c.num_seeds);
  else if (!c.exceeds_seed_spread)
    std::snprintf(buf, sizeof buf,
                  "%+.2f dB, %d%% interval [%+.2f, %+.2f] dB over %d seeds: significant for these seeds, but WITHIN the "
                  "seed-to-seed spread of the level (%.2f dB): another unevenness realisation moves the level more",
                  c.mean, pct, c.ci_lower, c.ci_upper, c.num_seeds, c.seed_spread);
  else
    std::snprintf(buf, sizeof buf,
                  "%+.2f dB, %d%% interval [%+.2f, %+.2f] dB over %d seeds: significant, and larger than the "
                  "seed-to-seed spread of the level (%.2f dB)",
                  c.mean, pct, c.ci_lower, c.ci_upper, c.num_seeds, c.seed_spread);
  c.verdict = buf;
  return c;
}

TuningResult TuneSuspension(const screening::Screening& screen, const screening::TrackReceptance& track,
                            const vehicle::VehicleParams& vehicle, const TuningSetup& setup,
                            const std::vector<std::pair<double, double>>& bounds,
                            const LogLeastSquaresSettings& options) {
  SuspensionObjective objective(screen, track, vehicle, setup);
  if (!bounds.empty() && bounds.size() != setup.parameters.size())
    throw ConfigError("tune: " + std::to_string(bounds.size()) + " bounds for " +
                      std::to_string(setup.parameters.size()) + " parameters");
  std::vector<BoundedParameter> params;
  const auto p0 = objective.start();
  for (std::size_t j = 0; j < p0.size(); ++j) {
    const auto [lo, hi] = DefaultBounds(setup.parameters[j], p0[j]);
    BoundedParameter b{SuspensionParameterName(setup.parameters[j]), p0[j], lo, hi};
    if (!bounds.empty() && (bounds[j].first > 0.0 || bounds[j].second > 0.0)) {
      b.lower = bounds[j].first;
      b.upper = bounds[j].second;
      if (setup.parameters[j] == SuspensionParameter::kWheelRadius &&
          (b.lower < kWheelRadiusMin || b.upper > kWheelRadiusMax))
        throw ConfigError("tune: bounds of R_w [" + std::to_string(b.lower) + ", " + std::to_string(b.upper) +
                          "] m must lie within the preset's range [0.2, 0.7] m (key wheel_radius_m)");
    }
    params.push_back(b);
  }
  const ResidualFunction f = [&](const std::vector<double>& p, std::vector<double>& r) {
    return objective.Residuals(p, r);
  };
  CheapResiduals cheap;
  cheap.rows = objective.constraint_rows();
  cheap.evaluate = [&](const std::vector<double>& p, std::vector<double>& r) {
    return objective.ConstraintResiduals(p, r);
  };
  TuningResult out;
  out.initial_vehicle = vehicle;
  out.parameters = setup.parameters;
  // Penalty rounds (file comment): restart from the optimum with a larger weight
  // while a constraint is violated beyond the tolerance.
  LogLeastSquaresResult first;
  int iterations = 0, evaluations = 0;
  for (int round = 0; round < kMaxPenaltyRounds; ++round) {
    out.optimiser = MinimiseLogLeastSquares(f, objective.num_residuals(), params, options, &cheap);
    iterations += out.optimiser.num_iterations;
    evaluations += out.optimiser.num_evaluations;
    if (round == 0) first = out.optimiser;
    out.penalty_rounds = round + 1;
    const TuningEvaluation at = objective.Evaluate(out.optimiser.optimum);
    if (at.max_constraint_violation() <= kRideConstraintTolerance || objective.penalty_weight() == 0.0) break;
    if (round + 1 == kMaxPenaltyRounds) break;
    objective.set_penalty_weight(objective.penalty_weight() * kPenaltyGrowth);
    for (std::size_t j = 0; j < params.size(); ++j) params[j].initial = out.optimiser.optimum[j];
  }
  out.final_penalty_weight = objective.penalty_weight();
  // Report the whole run from the first round's start.
  out.optimiser.initial = first.initial;
  out.optimiser.initial_residuals = first.initial_residuals;
  out.optimiser.initial_cost = first.initial_cost;
  out.optimiser.initial_jacobian = first.initial_jacobian;
  out.optimiser.num_iterations = iterations;
  out.optimiser.num_evaluations = evaluations;
  out.converged = out.optimiser.converged;
  out.tuned_vehicle = objective.Apply(out.optimiser.optimum);
  out.before = objective.Evaluate(first.initial);
  out.after = objective.Evaluate(out.optimiser.optimum);
  // Start values that were clamped into the bounds: "before" is the preset itself.
  if (first.initial != p0) out.before = objective.Evaluate(p0);
  out.constraints_met = out.after.max_constraint_violation() <= kRideConstraintTolerance;
  // Elasticities at the start: d ln r_i / d x_j = J_ij / r_i for the level terms.
  const std::size_t num_terms = out.before.level.size();
  for (std::size_t j = 0; j < p0.size(); ++j) {
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < num_terms && j < first.initial_jacobian.size(); ++i) {
      const double r = first.initial_residuals[i];
      if (r == 0.0) continue;
      num += objective.setup().weights[i] * first.initial_jacobian[j][i] / r;
      den += objective.setup().weights[i];
    }
    out.start_elasticities.push_back(den > 0.0 ? num / den : 0.0);
  }
  out.significance = ComparePairedLevels(
      CombinedLevelsDb(out.before.reported_per_seed, objective.setup().weights, objective.reference_reported()),
      CombinedLevelsDb(out.after.reported_per_seed, objective.setup().weights, objective.reference_reported()));
  out.num_objective_evaluations = objective.num_evaluations();
  return out;
}

}  // namespace railvib::optimisation
