// railvib.verify: `railvib verify` (comparison/verification.hpp), the nonlinear
// time-domain run compared with the screening of the same case.
#include <cmath>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "railvib/study/verify_report.hpp"
#include "common.hpp"
#include "presets.hpp"
#include "railvib/core/error.hpp"
#include "railvib/comparison/verification.hpp"
#include "screening_access.hpp"

namespace railvib::python {

namespace {

using timedomain::TrainTrackSettings;

struct VerifyResult {
  comparison::VerificationResult v;
  vehicle::VehicleParams vehicle;
  std::string site_name;
  std::uint64_t seed = 0;
  bool compare = true;
  std::vector<double> distances;
};

// Stacks rows of per-receiver vectors.
template <class R, class F>
py::array_t<double> Rows(const std::vector<R>& receivers, F f) {
  std::vector<const Vec*> rows;
  for (const auto& r : receivers) rows.push_back(&f(r));
  return Stack(rows);
}
template <class R, class F>
py::array_t<std::complex<double>> CRows(const std::vector<R>& receivers, F f) {
  std::vector<const CVec*> rows;
  for (const auto& r : receivers) rows.push_back(&f(r));
  return Stack(rows);
}

py::object FiniteOrNone(double x) { return std::isfinite(x) ? py::object(py::float_(x)) : py::object(py::none()); }

// `railvib verify --json` (the CLI's own code, study/verify_report.cpp) as a dict.
py::dict Summary(const VerifyResult& r) {
  const auto& run = r.v.run;
  study::CaseKey key;
  key.vehicle = r.vehicle.name;
  key.site = r.site_name;
  key.excitation = screening::ExcitationName(run.excitation);
  if (run.excitation == screening::Excitation::kFull) key.seed = r.seed;
  key.speed = run.speed;
  return py::module_::import("json").attr("loads")(study::VerifyJson(key, r.v, r.compare));
}

// The verify --out summary.csv and bands.csv (src/cli/cmd_verify.cpp).
Table SummaryTable(const VerifyResult& r) {
  Table t;
  const auto vehicle = t.AddText("vehicle"), speed = t.AddNumbers("speed_m_per_s"), dist = t.AddNumbers("distance_m"),
             ppv = t.AddNumbers("ppv_m_per_s"), ppvn = t.AddNumbers("ppv_per_axle_load_m_per_s_per_N");
  std::size_t sppv = 0, ratio = 0, srms = 0, skb = 0;
  if (r.compare) {
    sppv = t.AddNumbers("screening_ppv_m_per_s");
    ratio = t.AddNumbers("ppv_ratio");
  }
  const auto rms = t.AddNumbers("rms_m_per_s");
  if (r.compare) srms = t.AddNumbers("screening_rms_m_per_s");
  const auto kb = t.AddNumbers("kb_fmax_m_per_s");
  if (r.compare) skb = t.AddNumbers("screening_kb_fmax_m_per_s");
  for (std::size_t k = 0; k < r.distances.size(); ++k) {
    const auto& g = r.v.ground.receivers[k];
    t.Texts(vehicle).push_back(r.vehicle.name);
    t.Numbers(speed).push_back(r.v.run.speed);
    t.Numbers(dist).push_back(r.distances[k]);
    t.Numbers(ppv).push_back(g.indicators.ppv);
    t.Numbers(ppvn).push_back(g.ppv_per_axle_load);
    t.Numbers(rms).push_back(g.indicators.rms);
    t.Numbers(kb).push_back(g.indicators.kb_fmax);
    if (r.compare) {
      const auto& s = r.v.screening.receivers[k];
      t.Numbers(sppv).push_back(s.indicators.ppv);
      t.Numbers(ratio).push_back(r.v.receivers[k].ppv_ratio);
      t.Numbers(srms).push_back(s.indicators.rms);
      t.Numbers(skb).push_back(s.indicators.kb_fmax);
    }
  }
  return t;
}

Table BandsTable(const VerifyResult& r) {
  if (!r.compare) throw ConfigError("table 'bands' compares with the screening: this run had compare=False");
  Table t;
  const auto dist = t.AddNumbers("distance_m"), centre = t.AddNumbers("band_center_hz"),
             label = t.AddText("band_label_hz"), e = t.AddNumbers("energy_m2_per_s"),
             se = t.AddNumbers("screening_energy_m2_per_s"), ld = t.AddNumbers("level_difference_db");
  const auto& bands = r.v.comparison_bands;
  for (std::size_t k = 0; k < r.distances.size(); ++k)
    for (std::size_t b = 0; b < bands.size(); ++b) {
      const auto i = static_cast<Eigen::Index>(b);
      const auto& c = r.v.receivers[k];
      t.Numbers(dist).push_back(r.distances[k]);
      t.Numbers(centre).push_back(bands[b].center);
      t.Texts(label).push_back(bands[b].label);
      t.Numbers(e).push_back(c.band_energy(i));
      t.Numbers(se).push_back(c.screening_band_energy(i));
      t.Numbers(ld).push_back(c.level_difference(i));  // NaN below the comparison floor (CSV: empty)
    }
  return t;
}

Table TableOf(const VerifyResult& r, const std::string& name) {
  if (name == "summary") return SummaryTable(r);
  if (name == "bands") return BandsTable(r);
  throw ConfigError("table '" + name + "' is not one of the accepted values: summary, bands");
}

// Keyword arguments onto TrainTrackSettings fields. A value given is checked, never
// replaced by the default (as the CLI): 0 means "the default" in the library for dt,
// elements_per_bay and record_rate_hz, so an explicit 0 (or less) is refused here.
void ApplyRunOptions(TrainTrackSettings& ts, const py::kwargs& kw) {
  py::object obj = py::cast(ts);
  for (auto item : kw) {
    const std::string name = py::str(item.first);
    if (!py::hasattr(py::type::of(obj), name.c_str()) || name == "progress")
      throw py::type_error("verify: no option '" + name + "' (the fields of railvib.TrainTrackSettings)");
    if (name == "dt" || name == "elements_per_bay" || name == "record_rate_hz") {
      const double x = item.second.cast<double>();
      if (!(x > 0.0))
        throw ConfigError("train/track settings: " + name + " = " + GeneralNumber(x) +
                          " is outside the allowed range (0, inf) (leave it out for the default)");
    }
    obj.attr(name.c_str()) = item.second;
  }
  ts = obj.cast<TrainTrackSettings>();
}

std::shared_ptr<VerifyResult> Verify(py::handle vehicle_arg, py::handle site_arg, py::handle speed_arg,
                                     py::handle distances_arg, const std::string& excitation, py::handle seed_arg,
                                     bool compare, py::object settings, py::object progress,
                                     py::handle screening_preset, py::handle screening_overrides, py::kwargs kw) {
  auto out = std::make_shared<VerifyResult>();
  const std::uint64_t seed = SeedArg("seed", seed_arg);
  out->vehicle = VehicleArg(vehicle_arg);
  ScreeningRef screen = ScreeningOf(site_arg, screening_preset, screening_overrides);
  out->site_name = screen.site_object()->name();
  const std::vector<double> speed = NumbersArg("speed_m_per_s", speed_arg);
  if (speed.size() != 1) throw py::type_error("speed_m_per_s: one speed [m/s]");
  out->distances = NumbersArg("distances_m", distances_arg);
  CheckPositive("distances_m", out->distances);
  out->seed = seed;
  out->compare = compare;

  comparison::VerificationCase vc;
  vc.speed = speed.front();
  vc.distances = out->distances;
  vc.excitation = screening::ParseExcitation(excitation);
  vc.seed = seed;
  vc.compare = compare;
  if (!settings.is_none()) vc.train_track = settings.cast<TrainTrackSettings>();
  vc.train_track.max_freq = screen->settings().max_freq;
  ApplyRunOptions(vc.train_track, kw);
  {  // every input checked before either path runs (as `railvib verify`)
    screening::ScreeningCase sc;
    sc.speed = vc.speed;
    sc.distances = vc.distances;
    screening::CheckCase(screen->site(), screen->settings(), sc);
    timedomain::CheckTrainTrackSettings(out->vehicle, vc.speed, vc.excitation, vc.train_track);
  }
  Interrupt interrupt(progress);
  vc.train_track.progress = [&interrupt](double f) { interrupt.Check(f); };
  try {
    py::gil_scoped_release release;
    out->v = comparison::RunVerification(*screen, out->vehicle, vc);
  } catch (const Interrupt::Interrupted&) {
    interrupt.Rethrow();
    throw;
  }
  if (!out->v.warnings.empty()) {
    py::module_ warnings = py::module_::import("warnings");
    for (const auto& w : out->v.warnings) warnings.attr("warn")(w, py::handle(PyExc_RuntimeWarning), 2);
  }
  return out;
}

py::dict ScreeningArrays(const screening::ScreeningResult& s) {
  py::dict d;
  std::vector<double> t;
  const std::size_t n = s.receivers.empty() ? 0 : static_cast<std::size_t>(s.receivers[0].velocity.size());
  for (std::size_t i = 0; i < n; ++i) t.push_back(s.time(i));
  d["time_s"] = Array(t);
  d["velocity_m_per_s"] = Rows(s.receivers, [](const auto& r) -> const Vec& { return r.velocity; });
  d["freq_hz"] = Array(s.freq);
  d["spectrum_m_per_s_per_hz"] = CRows(s.receivers, [](const auto& r) -> const CVec& { return r.spectrum; });
  std::vector<double> ppv, ppvn;
  for (const auto& r : s.receivers) {
    ppv.push_back(r.indicators.ppv);
    ppvn.push_back(r.ppv_per_axle_load);
  }
  d["ppv_m_per_s"] = Array(ppv);
  d["ppv_per_axle_load_m_per_s_per_N"] = Array(ppvn);
  return d;
}

void BindTrainTrackSettings(py::module_& m) {
  auto c = py::class_<TrainTrackSettings>(
      m, "TrainTrackSettings",
      "Settings of the time-domain run of railvib.verify (timedomain/train_track_run.hpp); the field names are "
      "those its error messages give. max_freq_hz is replaced by the screening's.");
  c.def(py::init([](py::kwargs kw) {
          TrainTrackSettings ts;
          py::object obj = py::cast(ts);
          for (auto item : kw) {
            const std::string name = py::str(item.first);
            if (!py::hasattr(py::type::of(obj), name.c_str()))
              throw py::type_error("TrainTrackSettings: no setting '" + name + "'");
            obj.attr(name.c_str()) = item.second;
          }
          return obj.cast<TrainTrackSettings>();
        }),
        "Defaults, then the given fields (keyword arguments).")
      .def_readwrite("flexible_length", &TrainTrackSettings::flexible_length, "L_flex [m], centred on x = 0")
      .def_readwrite("transition_length", &TrainTrackSettings::transition_length, "L_tr [m], each end")
      .def_readwrite("transition_scale", &TrainTrackSettings::transition_scale,
                     "S, support factor at the outer end of a transition [-]")
      .def_readwrite("elements_per_bay", &TrainTrackSettings::elements_per_bay, "N_n in [1, 32]; 0: the site's")
      .def_readwrite("dt", &TrainTrackSettings::dt, "time step [s]; 0: the default (1/(20 f), rounded down)")
      .def_readwrite("max_freq_hz", &TrainTrackSettings::max_freq, "highest frequency of interest [Hz]")
      .def_readwrite("record_rate_hz", &TrainTrackSettings::record_rate,
                     "recording rate [Hz] in [2.5 max_freq_hz, 1/dt]; 0: 8 max_freq_hz")
      .def_readwrite("lead_in_length", &TrainTrackSettings::lead_in_length,
                     "the nose this far before the FE section at the start [m]")
      .def_readwrite("unevenness_ramp_length", &TrainTrackSettings::unevenness_ramp_length,
                     "each wheel's unevenness faded in over this travel [m]; 0: no fade")
      .def_readwrite("run_out_time", &TrainTrackSettings::run_out_time,
                     "time simulated after the tail leaves the FE section [s]")
      .def_readwrite("max_duration", &TrainTrackSettings::max_duration, "stop after this simulated time [s]; 0: all")
      .def_readwrite("newton_tolerance", &TrainTrackSettings::newton_tolerance,
                     "contact force change / static wheel load [-]")
      .def_readwrite("max_newton_iterations", &TrainTrackSettings::max_newton_iterations, "per step, >= 1")
      .def_readwrite("max_mean_newton_fraction", &TrainTrackSettings::max_mean_newton_fraction,
                     "the run fails when the mean iterations per step exceed this fraction of the maximum [-]")
      .def_readwrite("statistics_clearance", &TrainTrackSettings::statistics_clearance,
                     "contact statistics this far inside the flexible section's ends [m]")
      .def_readwrite("statistics_settling_time", &TrainTrackSettings::statistics_settling_time,
                     "... or this long of travel after the wheel enters it, if longer [s]")
      .def_readwrite("energy_tolerance", &TrainTrackSettings::energy_tolerance, "relative energy residual allowed [-]")
      .def_readwrite("energy_check_interval", &TrainTrackSettings::energy_check_interval, "steps between energy checks")
      .def_readwrite("divergence_displacement", &TrainTrackSettings::divergence_displacement,
                     "|displacement| beyond this is divergence [m]")
      .def_readwrite("penalty_stiffness", &TrainTrackSettings::penalty_stiffness,
                     "rail end clamps (w [N/m] and theta [N m/rad])");
}

using VerifyResultClass = py::class_<VerifyResult, std::shared_ptr<VerifyResult>>;

// VerifyResult: the summary, the receivers and the time domain's ground response.
void BindVerifyGround(VerifyResultClass& c) {
  c
      .def_property_readonly("summary", &Summary,
                             "the CLI's `railvib verify --json`, key by key (wall times are this run's)")
      .def_property_readonly(
          "distances_m", [](const VerifyResult& r) { return Array(r.distances); }, "receivers d [m]")
      .def_property_readonly("time_s",
                             [](const VerifyResult& r) {
                               std::vector<double> t;
                               const auto& g = r.v.ground;
                               const std::size_t n = g.receivers.empty() ? 0 : static_cast<std::size_t>(g.receivers[0].velocity.size());
                               for (std::size_t i = 0; i < n; ++i) t.push_back(g.time(i));
                               return Array(t);
                             },
                             "time of the ground response's samples [s] (the nose passes x = 0 at t = 0)")
      .def_property_readonly(
          "velocity_m_per_s",
          [](const VerifyResult& r) { return Rows(r.v.ground.receivers, [](const auto& g) -> const Vec& { return g.velocity; }); },
          "time-domain ground velocity [m/s], shape (receivers, samples)")
      .def_property_readonly("freq_hz", [](const VerifyResult& r) { return Array(r.v.ground.freq); },
                             "frequencies of the time domain's spectra [Hz]")
      .def_property_readonly(
          "spectrum_m_per_s_per_hz",
          [](const VerifyResult& r) {
            return CRows(r.v.ground.receivers, [](const auto& g) -> const CVec& { return g.spectrum; });
          },
          "time-domain V(f) [m/s/Hz], complex, shape (receivers, bins)")
      .def_property_readonly(
          "ppv_m_per_s",
          [](const VerifyResult& r) {
            std::vector<double> v;
            for (const auto& g : r.v.ground.receivers) v.push_back(g.indicators.ppv);
            return Array(v);
          },
          "time-domain PPV [m/s] per receiver")
      .def_property_readonly(
          "ppv_per_axle_load_m_per_s_per_N",
          [](const VerifyResult& r) {
            std::vector<double> v;
            for (const auto& g : r.v.ground.receivers) v.push_back(g.ppv_per_axle_load);
            return Array(v);
          },
          "time-domain PPV/N [m/s/N] per receiver");
}

// VerifyResult: the comparison with the screening: PPV ratios, band energies and levels, the
// screening's own arrays.
void BindVerifyComparison(VerifyResultClass& c) {
  c
      .def_property_readonly(
          "ppv_ratio",
          [](const VerifyResult& r) {
            std::vector<double> v;
            for (const auto& c : r.v.receivers) v.push_back(c.ppv_ratio);
            return Array(v);
          },
          "PPV time domain / PPV screening on the run's section [-] (empty with compare=False)")
      .def_property_readonly(
          "section_ppv_ratio",
          [](const VerifyResult& r) {
            std::vector<double> v;
            for (const auto& c : r.v.receivers) v.push_back(c.section_ppv_ratio);
            return Array(v);
          },
          "PPV of the screening on the run's section / on the infinite track [-]")
      .def_property_readonly(
          "band_center_hz",
          [](const VerifyResult& r) {
            std::vector<double> v;
            for (const auto& b : r.v.comparison_bands) v.push_back(b.center);
            return Array(v);
          },
          "centres of the comparison's one-third octave bands, 2-80 Hz [Hz]")
      .def_property_readonly(
          "band_energy_m2_per_s",
          [](const VerifyResult& r) { return Rows(r.v.receivers, [](const auto& c) -> const Vec& { return c.band_energy; }); },
          "time-domain band energies [(m/s)^2 s], shape (receivers, bands)")
      .def_property_readonly(
          "screening_band_energy_m2_per_s",
          [](const VerifyResult& r) {
            return Rows(r.v.receivers, [](const auto& c) -> const Vec& { return c.screening_band_energy; });
          },
          "the screening's band energies [(m/s)^2 s]")
      .def_property_readonly(
          "level_difference_db",
          [](const VerifyResult& r) {
            return Rows(r.v.receivers, [](const auto& c) -> const Vec& { return c.level_difference; });
          },
          "10 log10(E_td / E_screening) per band [dB]; NaN below the comparison floor (-60 dB)")
      .def_property_readonly(
          "screening", [](const VerifyResult& r) -> py::object {
            if (!r.compare) return py::none();
            return ScreeningArrays(r.v.screening);
          },
          "the screening on the infinite track: {time_s, velocity_m_per_s, freq_hz, spectrum_m_per_s_per_hz, "
          "ppv_m_per_s, ppv_per_axle_load_m_per_s_per_N}")
      .def_property_readonly(
          "screening_section", [](const VerifyResult& r) -> py::object {
            if (!r.compare) return py::none();
            return ScreeningArrays(r.v.screening_section);
          },
          "the screening with its dynamic loads on the run's section (the comparison's), same keys");
}

// VerifyResult: the run's records (contact and ballast forces, rail deflection), the tables
// and its repr.
void BindVerifyRun(VerifyResultClass& c) {
  c
      .def_property_readonly(
          "record_time_s",
          [](const VerifyResult& r) {
            std::vector<double> t;
            for (std::size_t i = 0; i < r.v.run.num_records(); ++i) t.push_back(r.v.run.record_time(i));
            return Array(t);
          },
          "times of the run's records [s]")
      .def_property_readonly("contact_force_N", [](const VerifyResult& r) { return Array(r.v.run.contact_force); },
                             "contact force of every wheel [N], shape (records, wheels)")
      .def_property_readonly("rail_deflection_m", [](const VerifyResult& r) { return Array(r.v.run.rail_deflection); },
                             "rail deflection at x = 0 [m] per record, positive downward")
      .def_property_readonly("ballast_force_N", [](const VerifyResult& r) { return Array(r.v.run.ballast_force); },
                             "one-rail ballast force at every sleeper of the FE model [N], shape (records, sleepers)")
      .def_property_readonly("sleeper_x_m", [](const VerifyResult& r) { return Array(r.v.run.sleeper_x); },
                             "sleeper positions of the FE model [m]")
      .def_property_readonly("wheel_offset_m", [](const VerifyResult& r) { return Array(r.v.run.wheel_offset); },
                             "a_k, each wheel's offset behind the nose [m]")
      .def_property_readonly("warnings", [](const VerifyResult& r) { return r.v.warnings; })
      .def(
          "to_records", [](const VerifyResult& r, const std::string& t) { return TableOf(r, t).Records(); },
          py::arg("table") = "summary",
          "The rows of `railvib verify --out`'s summary.csv ('summary') or bands.csv ('bands') as dicts.")
      .def(
          "to_dataframe", [](const VerifyResult& r, const std::string& t) { return TableOf(r, t).DataFrame(); },
          py::arg("table") = "summary", "to_records(table) as a pandas.DataFrame")
      .def("__repr__", [](const VerifyResult& r) {
        return "<railvib.VerifyResult " + r.vehicle.name + " at " + GeneralNumber(r.v.run.speed) + " m/s: " +
               std::to_string(r.v.run.num_steps) + " steps" + (r.compare ? ", compared with the screening" : "") + ">";
      });
}

// railvib.verify, with the CLI's options as keyword arguments.
void BindVerifyFunction(py::module_& m) {
  m.def("verify", &Verify, py::arg("vehicle") = "thalys", py::arg("site") = "mevergnies", py::kw_only(),
        py::arg("speed_m_per_s"), py::arg("distances_m") = std::vector<double>{10.0, 20.0},
        py::arg("excitation") = "full", py::arg("seed") = 1, py::arg("compare") = true,
        py::arg("settings") = py::none(), py::arg("progress") = py::none(), py::arg("screening") = py::none(),
        py::arg("screening_overrides") = py::none(),
        "`railvib verify`: the whole train over a flexible FE track section (Newmark, nonlinear Hertz contact "
        "with loss of contact) and its ground vibration, compared with the screening of the same vehicle, site, "
        "speed, receivers, excitation and seed (comparison/verification.hpp).\n\n"
        "site: a railvib.Screening (its caches and settings are used), a railvib.Site, or a preset name or path.\n"
        "screening, screening_overrides: the numerical settings of a new Screening of the site, as "
        "railvib.Screening takes them (the CLI's --screening and --set-screening).\n"
        "speed_m_per_s [m/s]; distances_m [m]; seed: the unevenness realisation of both paths.\n"
        "compare=False: the time domain alone (no screening, no comparison; the CLI's --no-compare).\n"
        "settings: railvib.TrainTrackSettings; its fields may also be given as keyword arguments, e.g. dt=5e-4, "
        "elements_per_bay=2, flexible_length=120, record_rate_hz=400, max_newton_iterations=30 (the CLI's "
        "--dt, --elements-per-bay, --flexible-length, --record-rate, --max-newton-iterations). A value given is "
        "checked, never replaced by the default.\n"
        "progress: optional callable(fraction) called during the run.\n"
        "Releases the GIL; Ctrl-C is polled every few hundred time steps (and takes effect after the ground "
        "response and the screening, which have no cancel hook). Returns a railvib.VerifyResult.");
}

}  // namespace

void RegisterVerify(py::module_& m) {
  BindTrainTrackSettings(m);
  auto c = VerifyResultClass(
      m, "VerifyResult",
      "What `railvib verify` reports: the time-domain run, its ground response and (with compare=True) the "
      "screening of the same case, compared receiver by receiver. Arrays are numpy copies in SI units.");
  BindVerifyGround(c);
  BindVerifyComparison(c);
  BindVerifyRun(c);
  BindVerifyFunction(m);
}

}  // namespace railvib::python
