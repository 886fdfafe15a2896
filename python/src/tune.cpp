// railvib.tune: `railvib tune` (optimisation/vehicle_tuning.hpp) on a cached Screening,
// with the CLI's options as keyword arguments and its before/after table as rows.
#include <chrono>
#include <cmath>
#include <cstdio>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "common.hpp"
#include "presets.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/parallel.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/toml_archive.hpp"
#include "railvib/optimisation/vehicle_tuning.hpp"
#include "railvib/screening/receiver_levels.hpp"
#include "railvib/study/tune_report.hpp"
#include "railvib/study/tuning_confirmation.hpp"
#include "screening_access.hpp"

namespace railvib::python {

screening::BandRange BandRangeArg(const std::string& what, py::handle v) {
  if (py::isinstance<py::str>(v)) {  // "LOWEST:HIGHEST", as the CLI's --bands (src/cli/tuning_cli.cpp)
    const std::string text = v.cast<std::string>();
    const auto colon = text.find(':');
    if (colon == std::string::npos)
      throw ConfigError(what + " '" + text + "': expected LOWEST:HIGHEST band centres in Hz, e.g. 8:80");
    const std::optional<double> lo = io::ParseFiniteDouble(text.substr(0, colon));
    const std::optional<double> hi = io::ParseFiniteDouble(text.substr(colon + 1));
    if (!lo || !hi) throw ConfigError(what + " '" + text + "': expected two numbers LOWEST:HIGHEST, e.g. 8:80");
    return {*lo, *hi};
  }
  const std::vector<double> x = NumbersArg(what, v);
  if (x.size() != 2) throw py::type_error(what + ": expected 'LOWEST:HIGHEST' or (lowest_hz, highest_hz)");
  return {x[0], x[1]};
}

namespace {

namespace opt = optimisation;

struct TuneResult {
  opt::TuningResult result;
  opt::TuningSetup setup;
  std::string vehicle_source;
  std::string vehicle_class, scope, indicator;
  double seconds = 0.0;
  std::vector<study::TuneRow> rows;
  std::optional<study::Confirmation> confirmation;  // --verify of `railvib tune`
  std::vector<std::string> failures;  // why `railvib tune` would exit 1
};

py::dict PairedDict(const opt::PairedChange& p) {  // WritePaired of src/cli/cmd_tune.cpp
  py::dict d;
  d["num_seeds"] = p.num_seeds;
  d["confidence"] = p.confidence;
  d["change_db"] = p.mean;
  d["std_error_db"] = p.std_error;
  d["ci_lower_db"] = p.ci_lower;
  d["ci_upper_db"] = p.ci_upper;
  d["seed_spread_db"] = p.seed_spread;
  d["significant"] = p.significant;
  d["exceeds_seed_spread"] = p.exceeds_seed_spread;
  d["verdict"] = p.verdict;
  return d;
}

std::pair<double, double> RangeArg(const std::string& what, py::handle v) {
  const std::vector<double> x = NumbersArg(what, v);
  if (x.size() != 2) throw py::type_error(what + ": expected (lower, upper)");
  if (!(x[0] > 0.0 && x[1] >= x[0])) throw ConfigError(what + " (" + GeneralNumber(x[0]) + ", " + GeneralNumber(x[1]) + "): need 0 < lower <= upper");
  return {x[0], x[1]};
}

std::vector<std::uint64_t> SeedsArg(py::handle seeds_arg) {
  std::vector<std::uint64_t> seeds;
  for (py::handle s : py::iter(seeds_arg)) seeds.push_back(SeedArg("seeds", s));
  if (seeds.empty()) throw ConfigError("seeds: give at least one seed");
  return seeds;
}

// The vehicle class (`vehicle_class`, or guessed from the vehicle) and its default ride
// constraints into setup, with the given overrides, checked as `railvib tune` checks them.
opt::VehicleClass RideConstraintsOf(const vehicle::VehicleParams& vehicle, const std::string& vehicle_class,
                                    py::object car_body_hz, py::object bogie_max_hz,
                                    py::object max_secondary_deflection, py::object penalty_weight,
                                    opt::TuningSetup& setup) {
  opt::VehicleClass vclass = opt::GuessVehicleClass(vehicle);
  if (vehicle_class == "passenger") vclass = opt::VehicleClass::kPassenger;
  else if (vehicle_class == "freight") vclass = opt::VehicleClass::kFreight;
  else if (vehicle_class != "auto")
    throw ConfigError("vehicle_class '" + vehicle_class + "': accepted values are auto, passenger, freight");
  setup.constraints = opt::DefaultRideConstraints(vclass);
  if (!car_body_hz.is_none())
    std::tie(setup.constraints.car_body_min_freq, setup.constraints.car_body_max_freq) = RangeArg("car_body_hz", car_body_hz);
  if (!bogie_max_hz.is_none()) setup.constraints.bogie_max_freq = bogie_max_hz.cast<double>();
  if (!max_secondary_deflection.is_none())
    setup.constraints.max_secondary_deflection = max_secondary_deflection.cast<double>();
  if (!penalty_weight.is_none()) {
    const double w = penalty_weight.cast<double>();
    if (!(w >= 0.0)) throw ConfigError("penalty_weight must be >= 0");
    setup.constraints.penalty_weight = w;
  }
  return vclass;
}

// The bounds per tuned parameter ({0, 0}: the default) from {name: (lower, upper)}.
std::vector<std::pair<double, double>> BoundsOf(py::object bounds_arg, const opt::TuningSetup& setup) {
  std::vector<std::pair<double, double>> bounds(setup.parameters.size(), {0.0, 0.0});
  if (!bounds_arg.is_none()) {
    for (auto item : bounds_arg.cast<py::dict>()) {
      const std::string name = py::str(item.first);
      const auto q = opt::ParseSuspensionParameter(name);
      std::size_t j = 0;
      while (j < setup.parameters.size() && setup.parameters[j] != q) ++j;
      if (j == setup.parameters.size()) throw ConfigError("bounds: " + name + " is not in params");
      bounds[j] = RangeArg("bounds " + name, item.second);
    }
  }
  return bounds;
}

std::shared_ptr<TuneResult> Tune(py::handle vehicle_arg, py::handle site_arg, py::handle speeds, py::handle distances,
                                 std::vector<std::string> params, py::object bounds_arg, py::object weights,
                                 py::handle seeds_arg, const std::string& scope, const std::string& vehicle_class,
                                 py::object car_body_hz, py::object bogie_max_hz, py::object max_secondary_deflection,
                                 py::object penalty_weight, const std::string& indicator, py::handle bands,
                                 const std::string& excitation, int max_iterations, double step, bool verbose,
                                 bool verify, py::object progress, py::handle screening_preset,
                                 py::handle screening_overrides) {
  auto out = std::make_shared<TuneResult>();
  const auto vehicle_obj = VehicleObject(vehicle_arg);
  vehicle_obj->Validate();
  const vehicle::VehicleParams vehicle = vehicle_obj->params;
  out->vehicle_source = vehicle_obj->source;
  ScreeningRef screen = ScreeningOf(site_arg, screening_preset, screening_overrides);

  // The options of `railvib tune`, checked as it checks them.
  opt::TuningSetup& setup = out->setup;
  for (const auto& name : params) setup.parameters.push_back(opt::ParseSuspensionParameter(name));
  if (scope != "all" && scope != "first") throw ConfigError("scope '" + scope + "': accepted values are all, first");
  setup.scope = scope == "all" ? opt::BogieScope::kAll : opt::BogieScope::kFirst;
  setup.speeds = NumbersArg("speeds_m_per_s", speeds);
  CheckPositive("speeds_m_per_s", setup.speeds);
  setup.distances = NumbersArg("distances_m", distances);
  CheckPositive("distances_m", setup.distances);
  if (!weights.is_none()) setup.weights = NumbersArg("weights", weights);
  setup.seeds = SeedsArg(seeds_arg);
  setup.excitation = screening::ParseExcitation(excitation);
  setup.indicator = screening::ParseIndicator(indicator);
  setup.band_range = BandRangeArg("bands", bands);
  if (verify && setup.indicator == screening::Indicator::kDynamicShare)
    throw ConfigError("verify: the dynamic-share indicator has no time-domain counterpart (the nonlinear run "
                      "has no separate axle-load part); verify another indicator");
  const opt::VehicleClass vclass = RideConstraintsOf(vehicle, vehicle_class, car_body_hz, bogie_max_hz,
                                                     max_secondary_deflection, penalty_weight, setup);
  if (max_iterations < 1) throw ConfigError("max_iterations must be >= 1");
  const std::vector<std::pair<double, double>> bounds = BoundsOf(bounds_arg, setup);
  out->vehicle_class = opt::VehicleClassName(vclass);
  out->scope = scope;
  out->indicator = screening::IndicatorName(setup.indicator);

  Interrupt interrupt(progress);
  opt::LogLeastSquaresSettings lo;
  lo.max_iterations = max_iterations;
  lo.log_step = step;
  lo.verbose = verbose;
  lo.cancel = [&interrupt] { return interrupt.Poll(); };
  try {
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    const screening::TrackReceptance track(screen->site().track);
    out->result = opt::TuneSuspension(*screen, track, vehicle, setup, bounds, lo);
    out->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (setup.weights.empty()) setup.weights.assign(setup.speeds.size() * setup.distances.size(), 1.0);
    if (verify)
      out->confirmation = study::ConfirmInTimeDomain(
          *screen, out->result, setup, out->result.before.reported,
          [&interrupt](std::size_t pair, std::size_t num_pairs, const std::string&, double f) {
            interrupt.Check((static_cast<double>(pair) + f) / static_cast<double>(num_pairs));
          });
  } catch (const opt::Cancelled&) {
    interrupt.Rethrow();
    throw;
  } catch (const Interrupt::Interrupted&) {
    interrupt.Rethrow();
    throw;
  }
  out->rows = study::TuneRows(out->setup, out->result, out->confirmation ? &*out->confirmation : nullptr);
  out->failures = study::TuneFailures(out->result);
  return out;
}

py::list RowDicts(const TuneResult& t, bool csv) {
  py::list rows;
  for (const auto& r : t.rows) {
    py::dict d;
    d["section"] = r.section;
    d["quantity"] = r.quantity;
    d["unit"] = r.unit;
    d["before"] = r.before;
    d["after"] = r.after;
    d["before_std_error"] = r.before_se;
    d["after_std_error"] = r.after_se;
    if (csv) {
      d["change_percent"] = r.change_percent();
      d["change_db"] = r.change_db();
    }
    rows.append(d);
  }
  return rows;
}

using TuneResultClass = py::class_<TuneResult, std::shared_ptr<TuneResult>>;

// TuneResult: the vehicles before and after, the tuned parameters, their optimum and bounds.
void BindTuneResultParameters(TuneResultClass& c) {
  c
      .def_property_readonly(
          "initial_vehicle",
          [](const TuneResult& t) { return std::make_shared<VehiclePreset>(t.result.initial_vehicle, t.vehicle_source); },
          "the railvib.Vehicle tuned")
      .def_property_readonly(
          "tuned_vehicle",
          [](const TuneResult& t) {
            auto v = t.result.tuned_vehicle;
            v.description += " (suspension tuned by railvib tune)";
            return std::make_shared<VehiclePreset>(v, "tuned " + t.vehicle_source);
          },
          "the tuned railvib.Vehicle (its description says so, as the CLI's tuned_<name>.toml)")
      .def_property_readonly(
          "parameters",
          [](const TuneResult& t) {
            std::vector<std::string> v;
            for (auto p : t.result.parameters) v.push_back(opt::SuspensionParameterName(p));
            return v;
          },
          "the tuned parameters ('k1', 'd1', ...)")
      .def_property_readonly(
          "optimum",
          [](const TuneResult& t) {
            py::dict d;
            for (std::size_t j = 0; j < t.result.parameters.size(); ++j)
              d[opt::SuspensionParameterName(t.result.parameters[j])] = t.result.optimiser.optimum[j];
            return d;
          },
          "{parameter: value at the optimum} (SI: N/m, N s/m, kg, kg m^2; the first bogie type's value)")
      .def_property_readonly(
          "bounds",
          [](const TuneResult& t) {
            py::dict d;
            for (std::size_t j = 0; j < t.result.parameters.size(); ++j)
              d[opt::SuspensionParameterName(t.result.parameters[j])] =
                  py::make_tuple(t.result.optimiser.lower[j], t.result.optimiser.upper[j]);
            return d;
          },
          "{parameter: (lower, upper)}")
      .def_property_readonly(
          "at_bound",
          [](const TuneResult& t) {
            py::dict d;
            for (std::size_t j = 0; j < t.result.parameters.size(); ++j)
              d[opt::SuspensionParameterName(t.result.parameters[j])] = static_cast<bool>(t.result.optimiser.at_bound[j]);
            return d;
          },
          "{parameter: whether the optimum lies on a bound}");
}

// TuneResult: convergence, the ride constraints, the optimiser's counts, costs and reports.
void BindTuneResultOutcome(TuneResultClass& c) {
  c
      .def_property_readonly("converged", [](const TuneResult& t) { return t.result.converged; },
                             "the last solve reports CONVERGENCE")
      .def_property_readonly("constraints_met", [](const TuneResult& t) { return t.result.constraints_met; },
                             "every ride constraint holds at the optimum within constraint_tolerance")
      .def_property_readonly("max_constraint_violation",
                             [](const TuneResult& t) { return t.result.after.max_constraint_violation(); },
                             "largest relative violation of a ride constraint at the optimum [-]")
      .def_property_readonly_static("constraint_tolerance", [](py::object) { return opt::kRideConstraintTolerance; },
                                    "largest relative violation accepted [-]")
      .def_property_readonly("penalty_rounds", [](const TuneResult& t) { return t.result.penalty_rounds; })
      .def_property_readonly("final_penalty_weight", [](const TuneResult& t) { return t.result.final_penalty_weight; })
      .def_property_readonly(
          "failures", [](const TuneResult& t) { return t.failures; },
          "why `railvib tune` would exit 1 (not converged, a ride constraint violated); empty when ok")
      .def_property_readonly("ok", [](const TuneResult& t) { return t.failures.empty(); },
                             "converged with the ride constraints met (the CLI's exit status 0)")
      .def_property_readonly("iterations", [](const TuneResult& t) { return t.result.optimiser.num_iterations; })
      .def_property_readonly("evaluations", [](const TuneResult& t) { return t.result.num_objective_evaluations; },
                             "objective evaluations computed (each: speeds x seeds screening re-evaluations)")
      .def_property_readonly("initial_cost", [](const TuneResult& t) { return t.result.optimiser.initial_cost; })
      .def_property_readonly("final_cost", [](const TuneResult& t) { return t.result.optimiser.final_cost; })
      .def_property_readonly("ceres_brief_report", [](const TuneResult& t) { return t.result.optimiser.brief_report; })
      .def_property_readonly("ceres_full_report", [](const TuneResult& t) { return t.result.optimiser.full_report; })
      .def_property_readonly("vehicle_class", [](const TuneResult& t) { return t.vehicle_class; })
      .def_property_readonly("indicator", [](const TuneResult& t) { return t.indicator; })
      .def_property_readonly("seconds", [](const TuneResult& t) { return t.seconds; }, "wall time of the tuning [s]");
}

// TuneResult: the elasticities at the start, the paired change over the seeds and the
// confirmation in the time domain.
void BindTuneResultStatistics(TuneResultClass& c) {
  c
      .def_property_readonly(
          "start_elasticities",
          [](const TuneResult& t) {
            py::dict d;
            for (std::size_t j = 0; j < t.result.parameters.size(); ++j)
              d[opt::SuspensionParameterName(t.result.parameters[j])] = t.result.start_elasticities[j];
            return d;
          },
          "{parameter: d ln(objective) / d ln p at the start} [-] (a doubling: 6.02 x this in dB)")
      .def_property_readonly(
          "significance", [](const TuneResult& t) { return PairedDict(t.result.significance); },
          "the paired change of the combined level over the seeds, as `railvib tune --json`: change_db, "
          "std_error_db, ci_lower_db, ci_upper_db, seed_spread_db [dB], significant, verdict, ...")
      .def_property_readonly(
          "verification",
          [](const TuneResult& t) -> py::object {
            if (!t.confirmation) return py::none();
            py::dict d;
            d["time_domain"] = PairedDict(t.confirmation->td);
            d["screening_same_runs"] = PairedDict(t.confirmation->scr);
            d["confirmed"] = t.confirmation->confirmed();
            d["seconds"] = t.confirmation->seconds;
            return d;
          },
          "with verify=True, as `railvib tune --verify --json`: the paired change [dB] in the time domain and in "
          "the screening of the same runs, and whether the time domain confirms the improvement");
}

// TuneResult: the before/after table as rows, records and a DataFrame, and its repr.
void BindTuneResultTable(TuneResultClass& c) {
  c
      .def_property_readonly(
          "rows", [](const TuneResult& t) { return RowDicts(t, false); },
          "the before/after table of `railvib tune --json`: [{section, quantity, unit, before, after, "
          "before_std_error, after_std_error}]")
      .def(
          "to_records", [](const TuneResult& t) { return RowDicts(t, true); },
          "the rows of the CLI's before_after.csv: section, quantity, unit, before, after, before_std_error, "
          "after_std_error, change_percent, change_db")
      .def(
          "to_dataframe",
          [](const TuneResult& t) {
            Table table;
            const auto s = table.AddText("section"), q = table.AddText("quantity"), u = table.AddText("unit");
            const auto b = table.AddNumbers("before"), a = table.AddNumbers("after"),
                       bse = table.AddNumbers("before_std_error"), ase = table.AddNumbers("after_std_error"),
                       cp = table.AddNumbers("change_percent"), cd = table.AddNumbers("change_db");
            for (const auto& r : t.rows) {
              table.Texts(s).push_back(r.section);
              table.Texts(q).push_back(r.quantity);
              table.Texts(u).push_back(r.unit);
              table.Numbers(b).push_back(r.before);
              table.Numbers(a).push_back(r.after);
              table.Numbers(bse).push_back(r.before_se);
              table.Numbers(ase).push_back(r.after_se);
              table.Numbers(cp).push_back(r.change_percent());
              table.Numbers(cd).push_back(r.change_db());
            }
            return table.DataFrame();
          },
          "to_records() as a pandas.DataFrame")
      .def("__repr__", [](const TuneResult& t) {
        std::string s = "<railvib.TuneResult " + t.result.initial_vehicle.name + ":";
        for (std::size_t j = 0; j < t.result.parameters.size(); ++j)
          s += std::string(" ") + opt::SuspensionParameterName(t.result.parameters[j]) + " " +
               GeneralNumber(opt::Field(t.result.initial_vehicle.bogie_types.front(), t.result.parameters[j])) + " -> " +
               GeneralNumber(t.result.optimiser.optimum[j]);
        return s + ", cost " + GeneralNumber(t.result.optimiser.initial_cost) + " -> " + GeneralNumber(t.result.optimiser.final_cost) + ">";
      });
}

// railvib.tune, with the CLI's options as keyword arguments.
void BindTuneFunction(py::module_& m) {
  m.def("tune", &Tune, py::arg("vehicle") = "thalys", py::arg("site") = "mevergnies", py::kw_only(),
        py::arg("speeds_m_per_s") = std::vector<double>{100.0 / 3.6, 150.0 / 3.6},
        py::arg("distances_m") = std::vector<double>{10.0, 20.0},
        py::arg("params") = std::vector<std::string>{"k1", "d1", "k2", "d2"}, py::arg("bounds") = py::none(),
        py::arg("weights") = py::none(), py::arg("seeds") = std::vector<int>{1, 2, 3}, py::arg("scope") = "all",
        py::arg("vehicle_class") = "auto", py::arg("car_body_hz") = py::none(), py::arg("bogie_max_hz") = py::none(),
        py::arg("max_secondary_deflection_m") = py::none(), py::arg("penalty_weight") = py::none(),
        py::arg("indicator") = "band-max", py::arg("bands") = "8:80", py::arg("excitation") = "full",
        py::arg("max_iterations") = opt::LogLeastSquaresSettings{}.max_iterations, py::arg("step") = opt::kDefaultLogStep,
        py::arg("verbose") = false, py::arg("verify") = false, py::arg("progress") = py::none(),
        py::arg("screening") = py::none(), py::arg("screening_overrides") = py::none(),
        "`railvib tune`: suspension tuning for low ground vibration (optimisation/vehicle_tuning.hpp). Minimises "
        "sum_sd w_sd (q_sd / q_sd,start)^2 + ride-constraint penalties over the chosen bogie parameters "
        "(log-parameters, bounds, Levenberg-Marquardt, finite differences), q the mean over the seeds of the "
        "level indicator / N.\n\n"
        "site: a railvib.Screening (its caches are reused and kept), a railvib.Site, or a preset name or path.\n"
        "screening, screening_overrides: the numerical settings of a new Screening of the site, as "
        "railvib.Screening takes them (the CLI's --screening and --set-screening).\n"
        "speeds_m_per_s [m/s], distances_m [m]; params: of 'k1', 'd1', 'k2', 'd2', 'm_w', 'm_b', 'I_b', 'm_c', 'R_w'.\n"
        "bounds: {name: (lower, upper)} of the first bogie type's value in SI units (default: start x [1/4, 4]).\n"
        "weights: per (speed, distance), speed-major. seeds: unevenness seeds averaged at every evaluation.\n"
        "scope: 'all' (every bogie type scaled together) or 'first'. vehicle_class: 'auto', 'passenger', "
        "'freight' (default ride constraints); car_body_hz (lower, upper) [Hz], bogie_max_hz [Hz] (0: none), "
        "max_secondary_deflection_m [m] (0: none), penalty_weight override them.\n"
        "indicator: as `railvib tune --indicator` ('band-max', the largest one-third octave band of `bands`, "
        "'dynamic-share', 'kbf', 'vdb', 'running-rms', 'ppv', 'pnorm'); bands: 'LOWEST:HIGHEST' or "
        "(lowest, highest) nominal band centres [Hz]. step: finite-difference step in ln(parameter).\n"
        "verify: also run the initial and tuned vehicles through the time-domain verification at every speed "
        "and seed (the two runs of a (speed, seed) on two threads).\n"
        "progress: optional callable(fraction) for the verify runs.\n"
        "Releases the GIL; Ctrl-C is polled after every Levenberg-Marquardt iteration and during the verify runs. "
        "Returns a railvib.TuneResult; where the CLI exits 1 (not converged, a ride constraint violated) its "
        "`failures` say why and `ok` is False.");
}

}  // namespace

void RegisterTune(py::module_& m) {
  auto c = TuneResultClass(
      m, "TuneResult", "What `railvib tune` reports: the tuned vehicle, the optimiser's result and the before/after table.");
  BindTuneResultParameters(c);
  BindTuneResultOutcome(c);
  BindTuneResultStatistics(c);
  BindTuneResultTable(c);
  BindTuneFunction(m);
}

}  // namespace railvib::python
