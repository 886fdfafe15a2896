#include "railvib/optimisation/sensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "railvib/core/error.hpp"

namespace railvib::optimisation {

namespace {
constexpr TrackParameter kAllTrack[] = {TrackParameter::kRailpadStiffness, TrackParameter::kRailpadDamping,
                                        TrackParameter::kSleeperMass, TrackParameter::kBallastStiffness,
                                        TrackParameter::kBallastDamping};
}  // namespace

std::vector<TrackParameter> AllTrackParameters() { return {std::begin(kAllTrack), std::end(kAllTrack)}; }

const char* TrackParameterName(TrackParameter p) {
  switch (p) {
    case TrackParameter::kRailpadStiffness: return "k_p";
    case TrackParameter::kRailpadDamping: return "d_p";
    case TrackParameter::kSleeperMass: return "m_s";
    case TrackParameter::kBallastStiffness: return "k_b";
    case TrackParameter::kBallastDamping: return "d_b";
  }
  return "?";
}

const char* TrackParameterUnit(TrackParameter p) {
  switch (p) {
    case TrackParameter::kRailpadStiffness:
    case TrackParameter::kBallastStiffness: return "N/m";
    case TrackParameter::kRailpadDamping:
    case TrackParameter::kBallastDamping: return "N s/m";
    case TrackParameter::kSleeperMass: return "kg";
  }
  return "?";
}

const char* TrackParameterUnitSuffix(TrackParameter p) {
  switch (p) {
    case TrackParameter::kRailpadStiffness:
    case TrackParameter::kBallastStiffness: return "N_per_m";
    case TrackParameter::kRailpadDamping:
    case TrackParameter::kBallastDamping: return "N_s_per_m";
    case TrackParameter::kSleeperMass: return "kg";
  }
  return "?";
}

const char* TrackParameterKey(TrackParameter p) {
  switch (p) {
    case TrackParameter::kRailpadStiffness: return "track.support.railpad_stiffness_N_per_m";
    case TrackParameter::kRailpadDamping: return "track.support.railpad_damping_N_s_per_m";
    case TrackParameter::kSleeperMass: return "track.support.sleeper_mass_kg";
    case TrackParameter::kBallastStiffness: return "track.support.ballast_stiffness_N_per_m";
    case TrackParameter::kBallastDamping: return "track.support.ballast_damping_N_s_per_m";
  }
  return "?";
}

TrackParameter ParseTrackParameter(const std::string& name) {
  for (TrackParameter p : kAllTrack)
    if (name == TrackParameterName(p)) return p;
  throw ConfigError("track parameter '" + name + "': accepted values are k_p, d_p, m_s, k_b, d_b");
}

double& Field(site::SiteParams& s, TrackParameter p) {
  switch (p) {
    case TrackParameter::kRailpadStiffness: return s.track.support.railpad_stiffness;
    case TrackParameter::kRailpadDamping: return s.track.support.railpad_damping;
    case TrackParameter::kSleeperMass: return s.track.support.sleeper_mass;
    case TrackParameter::kBallastStiffness: return s.track.support.ballast_stiffness;
    case TrackParameter::kBallastDamping: return s.track.support.ballast_damping;
  }
  throw InternalError("Field: unknown track parameter");
}

std::string ParameterLabel(const Elasticity& e) {
  return e.parameter + " (" + (e.track ? std::string("track") : e.bogie_type) + ")";
}

namespace {

// Amplitudes A[indicator][speed][seed][distance] of one vehicle on one Screening.
using Amplitudes = std::vector<std::vector<std::vector<std::vector<double>>>>;

class Evaluator {
 public:
  Evaluator(const SensitivitySetup& setup, int* runs) : setup_(setup), runs_(runs) {}

  Amplitudes Run(const screening::Screening& screen, const vehicle::VehicleParams& v) {
    const std::size_t ns = setup_.speeds.size(), nk = setup_.seeds.size(), nd = setup_.distances.size();
    Amplitudes a(setup_.indicators.size(),
                 std::vector<std::vector<std::vector<double>>>(ns, std::vector<std::vector<double>>(nk)));
    const bool needs_reference =
        std::find(setup_.indicators.begin(), setup_.indicators.end(), screening::Indicator::kDynamicShare) !=
        setup_.indicators.end();
    for (std::size_t s = 0; s < ns; ++s) {
      const screening::ScreeningResult* reference = needs_reference ? &Reference(screen, v, s) : nullptr;
      const double tp = screening::PassageTime(v, setup_.speeds[s]);
      for (std::size_t k = 0; k < nk; ++k) {
        screening::ScreeningCase c;
        c.speed = setup_.speeds[s];
        c.distances = setup_.distances;
        c.excitation = setup_.excitation;
        c.seed = setup_.seeds[k];
        c.track_spectra = false;
        if (setup_.cancel && setup_.cancel()) throw Cancelled("sensitivity: cancelled");
        const auto res = screen.Run(v, c);
        ++*runs_;
        const auto levels = screening::ComputeReceiverLevels(res, reference, tp, setup_.band_range);
        for (std::size_t i = 0; i < setup_.indicators.size(); ++i) {
          const auto ind = setup_.indicators[i];
          const double scale = setup_.per_axle_load && screening::IndicatorPerAxleLoad(ind) ? 1.0 / res.axle_load : 1.0;
          for (std::size_t d = 0; d < nd; ++d) a[i][s][k].push_back(screening::IndicatorAmplitude(levels[d], ind) * scale);
        }
      }
    }
    return a;
  }

  // A new site invalidates the references (they are per Screening object).
  void ClearReferences() { references_.clear(); }

 private:
  // The axle-loads run of `v` at speed s: it depends on the vehicle only through
  // its static axle loads (file comment).
  const screening::ScreeningResult& Reference(const screening::Screening& screen, const vehicle::VehicleParams& v,
                                              std::size_t s) {
    std::vector<double> key;
    for (const auto& ax : vehicle::Axles(v)) key.push_back(ax.static_load);
    key.push_back(static_cast<double>(s));
    auto it = references_.find(key);
    if (it != references_.end()) return *it->second;
    screening::ScreeningCase c;
    c.speed = setup_.speeds[s];
    c.distances = setup_.distances;
    c.excitation = screening::Excitation::kAxleLoads;
    c.track_spectra = false;
    ++*runs_;
    auto r = std::make_unique<screening::ScreeningResult>(screen.Run(v, c));
    return *(references_[key] = std::move(r));
  }

  const SensitivitySetup& setup_;
  int* runs_;
  std::map<std::vector<double>, std::unique_ptr<screening::ScreeningResult>> references_;
};

double Mean(const std::vector<double>& x) {
  double m = 0.0;
  for (double v : x) m += v;
  return m / static_cast<double>(x.size());
}

double StdDev(const std::vector<double>& x) {
  if (x.size() < 2) return 0.0;
  const double m = Mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

// The entries of one parameter from the amplitudes at the base and at p e^{+-h}.
void AddEntries(const Elasticity& proto, const SensitivitySetup& setup, const Amplitudes& base,
                const Amplitudes& plus, const Amplitudes& minus, std::vector<Elasticity>& out) {
  const double h = setup.log_step;
  for (std::size_t i = 0; i < setup.indicators.size(); ++i)
    for (std::size_t s = 0; s < setup.speeds.size(); ++s)
      for (std::size_t d = 0; d < setup.distances.size(); ++d) {
        Elasticity e = proto;
        e.indicator = setup.indicators[i];
        e.speed = setup.speeds[s];
        e.distance = setup.distances[d];
        std::vector<double> level;
        bool all_round_off = true;
        for (std::size_t k = 0; k < setup.seeds.size(); ++k) {
          const double ap = plus[i][s][k][d], am = minus[i][s][k][d];
          level.push_back(base[i][s][k][d]);
          const double ek = ap > 0.0 && am > 0.0 ? (std::log(ap) - std::log(am)) / (2.0 * h) : 0.0;
          e.per_seed.push_back(ek);
          if (std::abs(ek) >= kElasticityRoundOff) all_round_off = false;
        }
        if (all_round_off) {
          e.no_effect = true;
          std::fill(e.per_seed.begin(), e.per_seed.end(), 0.0);
        }
        e.level_mean = Mean(level);
        e.level_std = StdDev(level);
        e.mean = Mean(e.per_seed);
        e.std_dev = StdDev(e.per_seed);
        e.std_error = e.std_dev / std::sqrt(static_cast<double>(e.per_seed.size()));
        out.push_back(std::move(e));
      }
}

// The setup checked (speeds, distances, seeds, step, bands, indicators, the parameters'
// values), with its defaults filled in: every indicator the excitation has, every vehicle
// parameter of every bogie type when all_vehicle_parameters.
SensitivitySetup CheckedSetup(const screening::Screening& screen, const vehicle::VehicleParams& vehicle,
                              const SensitivitySetup& setup_in) {
  SensitivitySetup setup = setup_in;
  if (setup.speeds.empty()) throw ConfigError("sensitivity: no speeds (SensitivitySetup::speeds is empty)");
  if (setup.distances.empty()) throw ConfigError("sensitivity: no distances (SensitivitySetup::distances is empty)");
  if (setup.seeds.empty()) throw ConfigError("sensitivity: no seeds (SensitivitySetup::seeds is empty)");
  if (!(setup.log_step > 0.0 && setup.log_step <= 0.2))
    throw ConfigError("sensitivity: step h = " + std::to_string(setup.log_step) + " must be in (0, 0.2]");
  screening::Validate(setup.band_range, screen.settings().max_freq);
  const bool axle_loads = setup.excitation == screening::Excitation::kAxleLoads;
  if (setup.indicators.empty())
    for (auto i : screening::AllIndicators())
      if (!(axle_loads && i == screening::Indicator::kDynamicShare)) setup.indicators.push_back(i);
  for (auto i : setup.indicators)
    if (axle_loads && i == screening::Indicator::kDynamicShare)
      throw ConfigError("sensitivity: the dynamic-share indicator needs dynamic loads (excitation full or smooth)");
  if (setup.vehicle_parameters.empty() && setup.all_vehicle_parameters)
    for (int t = 0; t < static_cast<int>(vehicle.bogie_types.size()); ++t)
      for (auto q : AllSuspensionParameters()) setup.vehicle_parameters.push_back({t, q});
  for (const auto& ref : setup.vehicle_parameters) {
    if (ref.bogie_type < 0 || ref.bogie_type >= static_cast<int>(vehicle.bogie_types.size()))
      throw ConfigError("sensitivity: bogie type index " + std::to_string(ref.bogie_type) + " outside [0, " +
                        std::to_string(vehicle.bogie_types.size()) + ")");
    const auto& t = vehicle.bogie_types[static_cast<std::size_t>(ref.bogie_type)];
    if (!(Field(t, ref.parameter) > 0.0))
      throw ConfigError(std::string("sensitivity: ") + SuspensionParameterName(ref.parameter) + " of bogie type '" +
                        t.name + "' is " + std::to_string(Field(t, ref.parameter)) +
                        ": an elasticity needs a positive value (ln p)");
  }
  for (auto q : setup.track_parameters) {
    site::SiteParams s = screen.site();
    if (!(Field(s, q) > 0.0))
      throw ConfigError(std::string("sensitivity: ") + TrackParameterKey(q) + " is " + std::to_string(Field(s, q)) +
                        ": an elasticity needs a positive value (ln p)");
  }
  return setup;
}

}  // namespace

SensitivityResult ComputeSensitivities(const screening::Screening& screen, const vehicle::VehicleParams& vehicle,
                                       const SensitivitySetup& setup_in) {
  const SensitivitySetup setup = CheckedSetup(screen, vehicle, setup_in);

  SensitivityResult out;
  out.per_axle_load = setup.per_axle_load;
  out.indicators = setup.indicators;
  out.seeds = setup.seeds;
  Evaluator eval(setup, &out.num_screening_runs);
  const Amplitudes base = eval.Run(screen, vehicle);
  const double factor = std::exp(setup.log_step);

  for (const auto& ref : setup.vehicle_parameters) {
    const auto t = static_cast<std::size_t>(ref.bogie_type);
    vehicle::VehicleParams plus = vehicle, minus = vehicle;
    Field(plus.bogie_types[t], ref.parameter) *= factor;
    Field(minus.bogie_types[t], ref.parameter) /= factor;
    Elasticity proto;
    proto.parameter = SuspensionParameterName(ref.parameter);
    proto.bogie_type = vehicle.bogie_types[t].name;
    proto.unit = SuspensionParameterUnit(ref.parameter);
    proto.unit_suffix = SuspensionParameterUnitSuffix(ref.parameter);
    proto.value = Field(vehicle.bogie_types[t], ref.parameter);
    out.parameters.push_back(ParameterLabel(proto));
    AddEntries(proto, setup, base, eval.Run(screen, plus), eval.Run(screen, minus), out.entries);
  }

  for (auto q : setup.track_parameters) {
    Elasticity proto;
    proto.parameter = TrackParameterName(q);
    proto.track = true;
    proto.unit = TrackParameterUnit(q);
    proto.unit_suffix = TrackParameterUnitSuffix(q);
    site::SiteParams sp = screen.site(), sm = screen.site();
    proto.value = Field(sp, q);
    Field(sp, q) *= factor;
    Field(sm, q) /= factor;
    site::Validate(sp);
    site::Validate(sm);
    out.parameters.push_back(ParameterLabel(proto));
    Amplitudes ap, am;
    {
      const screening::Screening s_plus(sp, screen.settings());
      eval.ClearReferences();
      ap = eval.Run(s_plus, vehicle);
    }
    {
      const screening::Screening s_minus(sm, screen.settings());
      eval.ClearReferences();
      am = eval.Run(s_minus, vehicle);
    }
    eval.ClearReferences();
    out.num_site_rebuilds += 2;
    AddEntries(proto, setup, base, ap, am, out.entries);
  }
  return out;
}

std::vector<std::string> RankParameters(const SensitivityResult& r, screening::Indicator i) {
  std::vector<std::pair<double, std::string>> best;
  for (const auto& label : r.parameters) {
    double m = 0.0;
    for (const auto& e : r.entries)
      if (e.indicator == i && ParameterLabel(e) == label) m = std::max(m, std::abs(e.mean));
    best.emplace_back(m, label);
  }
  std::stable_sort(best.begin(), best.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> out;
  for (const auto& [m, label] : best) out.push_back(label);
  return out;
}

}  // namespace railvib::optimisation
