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
#include "railvib/timedomain/verification.hpp"
#include "screening_access.hpp"

namespace railvib::python {

namespace {

namespace opt = optimisation;

struct Row {
  std::string section, quantity, unit;
  double before = 0.0, after = 0.0;
};

struct Confirmation {  // src/cli/cmd_tune.cpp
  std::vector<double> td_before, td_after, scr_before, scr_after;  // PPV/N [m/s/N]
  int loss_of_contact_before = 0, loss_of_contact_after = 0;
  double td_change = 0.0, scr_change = 0.0;
  double seconds = 0.0;
  bool confirmed() const { return td_change < 0.0; }
};

struct TuneResult {
  opt::TuningResult result;
  opt::TuningSetup setup;
  std::string vehicle_source;
  std::string vehicle_class, scope, indicator;
  double seconds = 0.0;
  std::vector<Row> rows;
  std::optional<Confirmation> confirmation;
};

double WeightedSquares(const std::vector<double>& q, const std::vector<double>& w) {
  double sum = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) sum += (w.empty() ? 1.0 : w[i]) * q[i] * q[i];
  return sum;
}

// --verify of `railvib tune`: the initial and the tuned vehicle through the time-domain
// verification at every speed, the two runs of a speed side by side on two threads.
Confirmation Confirm(const screening::Screening& screen, const opt::TuningResult& res, const opt::TuningSetup& setup,
                     Interrupt& interrupt) {
  const auto t0 = std::chrono::steady_clock::now();
  Confirmation c;
  for (std::size_t k = 0; k < setup.speeds.size(); ++k) {
    std::vector<timedomain::VerificationResult> runs(2);
    ParallelFor(2, 2, [&](int which) {
      timedomain::VerificationCase vc;
      vc.speed = setup.speeds[k];
      vc.distances = setup.distances;
      vc.excitation = setup.excitation;
      vc.seed = setup.seeds.front();
      const double share = 1.0 / static_cast<double>(setup.speeds.size());
      vc.train_track.progress = [&, share, k](double f) { interrupt.Check(share * (static_cast<double>(k) + f)); };
      runs[static_cast<std::size_t>(which)] =
          timedomain::RunVerification(screen, which == 0 ? res.initial_vehicle : res.tuned_vehicle, vc);
    });
    for (int which = 0; which < 2; ++which) {
      const auto& ver = runs[static_cast<std::size_t>(which)];
      for (std::size_t d = 0; d < setup.distances.size(); ++d) {
        (which == 0 ? c.td_before : c.td_after).push_back(ver.ground.receivers[d].ppv_per_axle_load);
        (which == 0 ? c.scr_before : c.scr_after).push_back(ver.screening.receivers[d].ppv_per_axle_load);
      }
      (which == 0 ? c.loss_of_contact_before : c.loss_of_contact_after) += ver.run.total_loss_of_contact_events;
    }
  }
  c.td_change = WeightedSquares(c.td_after, setup.weights) / WeightedSquares(c.td_before, setup.weights) - 1.0;
  c.scr_change = WeightedSquares(c.scr_after, setup.weights) / WeightedSquares(c.scr_before, setup.weights) - 1.0;
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

// The before/after table of `railvib tune` (src/cli/cmd_tune.cpp RunTune), row by row.
std::vector<Row> Rows(const TuneResult& t) {
  const auto& res = t.result;
  const auto& r = res.optimiser;
  const auto& setup = t.setup;
  std::vector<Row> rows;
  for (std::size_t j = 0; j < res.parameters.size(); ++j)
    rows.push_back({"parameter",
                    std::string(opt::SuspensionParameterName(res.parameters[j])) + " (" +
                        res.initial_vehicle.bogie_types.front().name + ")",
                    opt::SuspensionParameterUnit(res.parameters[j]),
                    opt::Field(res.initial_vehicle.bogie_types.front(), res.parameters[j]), r.optimum[j]});
  for (std::size_t k = 0; k < res.before.ride.size(); ++k) {
    const auto &b = res.before.ride[k], &a = res.after.ride[k];
    rows.push_back({"mode", "car body bounce (" + b.type + ")", "Hz", b.car_body_hz, a.car_body_hz});
    rows.push_back({"mode", "bogie bounce (" + b.type + ")", "Hz", b.bogie_bounce_hz, a.bogie_bounce_hz});
    rows.push_back({"mode", "bogie pitch (" + b.type + ")", "Hz", b.bogie_pitch_hz, a.bogie_pitch_hz});
    for (std::size_t m = 3; m < b.modes.size(); ++m)
      rows.push_back({"mode", std::string(screening::ModeLabelName(b.modes[m].label)) + " (" + b.type + ")", "Hz",
                      b.modes[m].f0_hz, a.modes[m].f0_hz});
    rows.push_back({"static", "m_c g / k2 (" + b.type + ")", "m", b.secondary_deflection, a.secondary_deflection});
  }
  const std::size_t num_d = setup.distances.size();
  for (std::size_t s = 0; s < setup.speeds.size(); ++s)
    for (std::size_t d = 0; d < num_d; ++d) {
      char q[96];
      std::snprintf(q, sizeof q, "PPV/N at %.0f km/h, %g m", units::MpsToKmh(setup.speeds[s]), setup.distances[d]);
      rows.push_back({"level", q, "m/s/N", res.before.ppv_per_axle_load[s * num_d + d],
                      res.after.ppv_per_axle_load[s * num_d + d]});
      std::snprintf(q, sizeof q, "%s/N at %.0f km/h, %g m", opt::LevelIndicatorName(setup.indicator),
                    units::MpsToKmh(setup.speeds[s]), setup.distances[d]);
      rows.push_back({"objective", q, "m/s/N", res.before.level[s * num_d + d], res.after.level[s * num_d + d]});
    }
  rows.push_back({"objective", "cost 1/2 sum r^2 (with penalties)", "-", r.initial_cost, r.final_cost});
  if (t.confirmation) {
    const auto& c = *t.confirmation;
    for (std::size_t s = 0; s < setup.speeds.size(); ++s)
      for (std::size_t d = 0; d < num_d; ++d) {
        const std::size_t i = s * num_d + d;
        char q[112];
        std::snprintf(q, sizeof q, "PPV/N time domain at %.0f km/h, %g m", units::MpsToKmh(setup.speeds[s]),
                      setup.distances[d]);
        rows.push_back({"verify", q, "m/s/N", c.td_before[i], c.td_after[i]});
        std::snprintf(q, sizeof q, "PPV/N screening (seed %llu) at %.0f km/h, %g m",
                      static_cast<unsigned long long>(setup.seeds.front()), units::MpsToKmh(setup.speeds[s]),
                      setup.distances[d]);
        rows.push_back({"verify", q, "m/s/N", c.scr_before[i], c.scr_after[i]});
      }
    rows.push_back({"verify", "loss-of-contact events (time domain)", "-", static_cast<double>(c.loss_of_contact_before),
                    static_cast<double>(c.loss_of_contact_after)});
  }
  return rows;
}

std::pair<double, double> RangeArg(const std::string& what, py::handle v) {
  const std::vector<double> x = NumbersArg(what, v);
  if (x.size() != 2) throw py::type_error(what + ": expected (lower, upper)");
  if (!(x[0] > 0.0 && x[1] >= x[0])) throw ConfigError(what + " (" + Num(x[0]) + ", " + Num(x[1]) + "): need 0 < lower <= upper");
  return {x[0], x[1]};
}

std::shared_ptr<TuneResult> Tune(py::handle vehicle_arg, py::handle site_arg, py::handle speeds, py::handle distances,
                                 std::vector<std::string> params, py::object bounds_arg, py::object weights,
                                 py::handle seeds_arg, const std::string& scope, const std::string& vehicle_class,
                                 py::object car_body_hz, py::object bogie_max_hz, py::object max_secondary_deflection,
                                 py::object penalty_weight, const std::string& indicator, double pnorm,
                                 const std::string& excitation, int max_iterations, double step, bool verbose,
                                 bool verify, py::object progress) {
  auto out = std::make_shared<TuneResult>();
  const auto vehicle_obj = VehicleObject(vehicle_arg);
  vehicle_obj->Validate();
  const vehicle::VehicleParams vehicle = vehicle_obj->params;
  out->vehicle_source = vehicle_obj->source;
  ScreeningRef screen = ScreeningOf(site_arg);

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
  setup.seeds.clear();
  for (py::handle s : py::iter(seeds_arg)) setup.seeds.push_back(SeedArg("seeds", s));
  setup.excitation = screening::ParseExcitation(excitation);
  setup.indicator = opt::ParseLevelIndicator(indicator);
  setup.pnorm_exponent = pnorm;
  opt::VehicleClass vclass = opt::GuessVehicleClass(vehicle);
  if (vehicle_class == "passenger") vclass = opt::VehicleClass::kPassenger;
  else if (vehicle_class == "freight") vclass = opt::VehicleClass::kFreight;
  else if (vehicle_class != "auto")
    throw ConfigError("vehicle_class '" + vehicle_class + "': accepted values are auto, passenger, freight");
  setup.constraints = opt::DefaultRideConstraints(vclass);
  if (!car_body_hz.is_none())
    std::tie(setup.constraints.car_body_min_hz, setup.constraints.car_body_max_hz) = RangeArg("car_body_hz", car_body_hz);
  if (!bogie_max_hz.is_none()) setup.constraints.bogie_max_hz = bogie_max_hz.cast<double>();
  if (!max_secondary_deflection.is_none())
    setup.constraints.max_secondary_deflection = max_secondary_deflection.cast<double>();
  if (!penalty_weight.is_none()) {
    const double w = penalty_weight.cast<double>();
    if (!(w >= 0.0)) throw ConfigError("penalty_weight must be >= 0");
    setup.constraints.penalty_weight = w;
  }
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
  out->vehicle_class = opt::VehicleClassName(vclass);
  out->scope = scope;
  out->indicator = indicator;

  Interrupt interrupt(progress);
  opt::LogLeastSquaresOptions lo;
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
    if (verify) out->confirmation = Confirm(*screen, out->result, setup, interrupt);
  } catch (const opt::Cancelled&) {
    interrupt.Rethrow();
    throw;
  } catch (const Interrupt::Interrupted&) {
    interrupt.Rethrow();
    throw;
  }
  out->rows = Rows(*out);
  return out;
}

py::list RowDicts(const TuneResult& t, bool change) {
  py::list rows;
  for (const auto& r : t.rows) {
    py::dict d;
    d["section"] = r.section;
    d["quantity"] = r.quantity;
    d["unit"] = r.unit;
    d["before"] = r.before;
    d["after"] = r.after;
    if (change) d["change_percent"] = r.before != 0.0 ? 100.0 * (r.after - r.before) / r.before : 0.0;
    rows.append(d);
  }
  return rows;
}

}  // namespace

void RegisterTune(py::module_& m) {
  py::class_<TuneResult, std::shared_ptr<TuneResult>>(
      m, "TuneResult", "What `railvib tune` reports: the tuned vehicle, the optimiser's result and the before/after table.")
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
          "{parameter: whether the optimum lies on a bound}")
      .def_property_readonly("converged", [](const TuneResult& t) { return t.result.optimiser.converged; })
      .def_property_readonly("iterations", [](const TuneResult& t) { return t.result.optimiser.num_iterations; })
      .def_property_readonly("evaluations", [](const TuneResult& t) { return t.result.num_objective_evaluations; },
                             "objective evaluations computed (each: speeds x seeds screening re-evaluations)")
      .def_property_readonly("initial_cost", [](const TuneResult& t) { return t.result.optimiser.initial_cost; })
      .def_property_readonly("final_cost", [](const TuneResult& t) { return t.result.optimiser.final_cost; })
      .def_property_readonly("ceres_brief_report", [](const TuneResult& t) { return t.result.optimiser.brief_report; })
      .def_property_readonly("ceres_full_report", [](const TuneResult& t) { return t.result.optimiser.full_report; })
      .def_property_readonly("vehicle_class", [](const TuneResult& t) { return t.vehicle_class; })
      .def_property_readonly("seconds", [](const TuneResult& t) { return t.seconds; }, "wall time of the tuning [s]")
      .def_property_readonly(
          "verification",
          [](const TuneResult& t) -> py::object {
            if (!t.confirmation) return py::none();
            py::dict d;
            d["time_domain_change_of_sum_w_ppv_per_axle_load_squared"] = t.confirmation->td_change;
            d["screening_change_of_sum_w_ppv_per_axle_load_squared"] = t.confirmation->scr_change;
            d["confirmed"] = t.confirmation->confirmed();
            d["seconds"] = t.confirmation->seconds;
            return d;
          },
          "with verify=True, as `railvib tune --verify --json`: the relative change of sum w (PPV/N)^2 in the time "
          "domain and in the screening (same seed), and whether the time domain confirms the improvement")
      .def_property_readonly(
          "rows", [](const TuneResult& t) { return RowDicts(t, false); },
          "the before/after table of `railvib tune --json`: [{section, quantity, unit, before, after}]")
      .def(
          "to_records", [](const TuneResult& t) { return RowDicts(t, true); },
          "the rows of the CLI's before_after.csv: section, quantity, unit, before, after, change_percent")
      .def(
          "to_dataframe",
          [](const TuneResult& t) {
            Table table;
            const auto s = table.AddText("section"), q = table.AddText("quantity"), u = table.AddText("unit");
            const auto b = table.AddNumbers("before"), a = table.AddNumbers("after"),
                       c = table.AddNumbers("change_percent");
            for (const auto& r : t.rows) {
              table.Texts(s).push_back(r.section);
              table.Texts(q).push_back(r.quantity);
              table.Texts(u).push_back(r.unit);
              table.Numbers(b).push_back(r.before);
              table.Numbers(a).push_back(r.after);
              table.Numbers(c).push_back(r.before != 0.0 ? 100.0 * (r.after - r.before) / r.before : 0.0);
            }
            return table.DataFrame();
          },
          "to_records() as a pandas.DataFrame")
      .def("__repr__", [](const TuneResult& t) {
        std::string s = "<railvib.TuneResult " + t.result.initial_vehicle.name + ":";
        for (std::size_t j = 0; j < t.result.parameters.size(); ++j)
          s += std::string(" ") + opt::SuspensionParameterName(t.result.parameters[j]) + " " +
               Num(opt::Field(t.result.initial_vehicle.bogie_types.front(), t.result.parameters[j])) + " -> " +
               Num(t.result.optimiser.optimum[j]);
        return s + ", cost " + Num(t.result.optimiser.initial_cost) + " -> " + Num(t.result.optimiser.final_cost) + ">";
      });

  m.def("tune", &Tune, py::arg("vehicle") = "thalys", py::arg("site") = "mevergnies", py::kw_only(),
        py::arg("speeds_m_per_s") = std::vector<double>{100.0 / 3.6, 150.0 / 3.6},
        py::arg("distances_m") = std::vector<double>{10.0, 20.0},
        py::arg("params") = std::vector<std::string>{"k1", "d1", "k2", "d2"}, py::arg("bounds") = py::none(),
        py::arg("weights") = py::none(), py::arg("seeds") = std::vector<int>{1, 2, 3}, py::arg("scope") = "all",
        py::arg("vehicle_class") = "auto", py::arg("car_body_hz") = py::none(), py::arg("bogie_max_hz") = py::none(),
        py::arg("max_secondary_deflection_m") = py::none(), py::arg("penalty_weight") = py::none(),
        py::arg("indicator") = "pnorm", py::arg("pnorm") = opt::kDefaultPNormExponent, py::arg("excitation") = "full",
        py::arg("max_iterations") = 15, py::arg("step") = opt::kDefaultLogStep, py::arg("verbose") = false,
        py::arg("verify") = false, py::arg("progress") = py::none(),
        "`railvib tune`: suspension tuning for low ground vibration (optimisation/vehicle_tuning.hpp). Minimises "
        "sum_sd w_sd (q_sd / q_sd,start)^2 + ride-constraint penalties over the chosen bogie parameters "
        "(log-parameters, bounds, Levenberg-Marquardt, central differences), q the mean over the seeds of the "
        "level indicator / N.\n\n"
        "site: a railvib.Screening (its caches are reused and kept), a railvib.Site, or a preset name or path.\n"
        "speeds_m_per_s [m/s], distances_m [m]; params: of 'k1', 'd1', 'k2', 'd2', 'm_w', 'm_b', 'I_b'.\n"
        "bounds: {name: (lower, upper)} of the first bogie type's value (default: start x [1/4, 4]).\n"
        "weights: per (speed, distance), speed-major. seeds: unevenness seeds averaged at every evaluation.\n"
        "scope: 'all' (every bogie type scaled together) or 'first'. vehicle_class: 'auto', 'passenger', "
        "'freight' (default ride constraints); car_body_hz (lower, upper) [Hz], bogie_max_hz [Hz], "
        "max_secondary_deflection_m [m] (0: none), penalty_weight override them.\n"
        "indicator: 'pnorm' (smooth PPV surrogate, exponent pnorm), 'ppv', 'running-rms'. step: central "
        "difference in ln(parameter).\n"
        "verify: also run the initial and tuned vehicles through the time-domain verification at every speed "
        "(the two runs of a speed on two threads).\n"
        "progress: optional callable(fraction) for the verify runs.\n"
        "Releases the GIL; Ctrl-C is polled after every Levenberg-Marquardt iteration and during the verify runs. "
        "Returns a railvib.TuneResult.");
}

}  // namespace railvib::python
