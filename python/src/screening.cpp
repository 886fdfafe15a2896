// railvib.Screening: the screening path (screening/screening.hpp) with its caches kept
// between calls, and its results as numpy arrays and the long tables of `railvib screen
// --out` (the CLI's report code, study/screen_report.cpp, writes the files and the
// JSON, so they are the CLI's own).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "common.hpp"
#include "presets.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/optimisation/attenuation_fit.hpp"
#include "railvib/screening/receiver_levels.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/io/json.hpp"
#include "railvib/study/screen_realisations.hpp"
#include "railvib/study/screen_report.hpp"
#include "screening_access.hpp"

namespace railvib::python {

namespace {

using screening::ScreeningSettings;

// The memory a screen run may take by default [GB]: the CLI's --max-memory-gb default
// (src/cli/cmd_screen.cpp kDefaultMaxMemoryGb).
constexpr double kDefaultMaxMemoryGb = 4.0;

// One screening case and what the CLI reports with it (its CaseOutcome and ReportSettings).
// The CLI's band-max and dynamic-share columns (outcome.levels): the band levels come
// from the result alone, the dynamic share needs one more run, of the axle loads, when
// the case has dynamic loads. Both are computed on first use, on the Screening that
// made the result (kept alive by `screening`), so a what-if loop that reads only the
// PPV or the spectra pays for neither, and one that reads the band maximum does not pay
// for the axle-load run.
struct ScreenResult {
  study::CaseOutcome outcome;
  study::ReportSettings report;
  py::object screening;                   ///< the railvib.Screening that ran the case
  const screening::Screening* screen = nullptr;
  screening::ScreeningCase first_case;    ///< the case of the first seed, as run
  int levels_ready = 0;                   ///< 0: none, 1: without the dynamic share, 2: all
  std::shared_ptr<const study::AssessmentPlan> plan;  ///< assess=: the criteria (report.assessment), or null
  std::size_t num_receivers() const { return outcome.result.receivers.size(); }
};

// outcome.levels, computed once (src/cli/cmd_screen.cpp: ComputeReceiverLevels after the
// run); dynamic_share false: the band levels only (the dynamic-share fields stay 0).
const std::vector<screening::ReceiverLevels>& Levels(const ScreenResult& cs, bool dynamic_share = true) {
  auto& s = const_cast<ScreenResult&>(cs);
  const int need = dynamic_share ? 2 : 1;
  if (s.levels_ready < need) {
    if (s.screen == nullptr) throw InternalError("ScreenResult: no Screening for the band levels");
    {
      py::gil_scoped_release release;
      const auto& c = s.first_case;
      if (dynamic_share)
        s.outcome.levels =
            screening::ComputeReceiverLevels(*s.screen, s.outcome.vehicle, c, s.outcome.result, s.report.band_range);
      else
        s.outcome.levels = screening::ComputeReceiverLevels(
            s.outcome.result, nullptr, screening::PassageTime(s.outcome.vehicle, c.speed), s.report.band_range);
    }
    s.levels_ready = need;
  }
  return s.outcome.levels;
}

// ------------------------------------------------------------------ results of several cases

std::vector<const ScreenResult*> Pointers(const std::vector<std::shared_ptr<ScreenResult>>& results) {
  std::vector<const ScreenResult*> p;
  for (const auto& r : results) p.push_back(r.get());
  return p;
}

// Whether two results were assessed against the same criteria (one `railvib screen --assess`).
bool SamePlan(const study::AssessmentPlan* a, const study::AssessmentPlan* b) {
  if (a == nullptr || b == nullptr) return a == b;
  if (a->specs.size() != b->specs.size() || a->passages != b->passages) return false;
  for (std::size_t i = 0; i < a->specs.size(); ++i)
    if (a->specs[i].text != b->specs[i].text) return false;
  const auto sources = [](const study::AssessmentPlan& p) {
    return std::vector<std::string>{p.criteria.ns8176.source, p.criteria.din4150_2.source, p.criteria.din4150_3.source,
                                    p.criteria.fta.source};
  };
  return sources(*a) == sources(*b);
}

// The outcomes as the CLI reports them, the levels computed: case_index the position in
// `results` (as a case list's rows), the labels the CLI's.
std::vector<study::CaseOutcome> Outcomes(const std::vector<const ScreenResult*>& results, study::ReportSettings& rs) {
  for (const auto* r : results)
    if (r == nullptr) throw ConfigError("results: None is not a railvib.ScreenResult");
  if (results.empty()) throw ConfigError("results: give at least one railvib.ScreenResult");
  rs = results.front()->report;
  std::vector<study::CaseOutcome> out;
  for (const auto& r : results) {
    const auto& q = r->report;
    if (q.excitation != rs.excitation || q.seed != rs.seed || q.realisations != rs.realisations || q.fit != rs.fit ||
        !SamePlan(r->plan.get(), results.front()->plan.get()))
      throw ConfigError(
          "results: the CLI's report files share one excitation, seed, realisations, fit and assess setting; these "
          "results differ (write them into separate directories)");
    Levels(*r);
    out.push_back(r->outcome);
    out.back().spec.index = out.back().key.case_index = static_cast<int>(out.size()) - 1;
  }
  study::LabelCases(out);
  return out;
}

// ------------------------------------------------------------------ tables (screen --out)

// The tables of `railvib screen --out`, by the name of their file without ".csv".
const char* kTables =
    "summary, bands, time_histories, ground_spectra, track_spectra, contact_forces, attenuation_fit, assessment";

// The rows of one of the CLI's files, parsed from the text the CLI's own report code
// (study::ScreenCsvFiles) writes for this result: the same columns, order and values.
Table TableOf(const ScreenResult& s, const std::string& name) {
  static const std::vector<std::string> kTextColumns{
      "vehicle",  "site",   "overrides", "excitation", "profile",         "path",
      "model",    "criterion", "standard", "metric",  "pass", "reason", "vibration_class", "criteria_source"};
  static const std::vector<std::string> kIntegerColumns{"case_index", "seed", "realisations"};
  // "spectra" was the track spectra's file before issue 14 (now track_spectra.csv).
  const std::string file = (name == "spectra" ? std::string("track_spectra") : name) + ".csv";
  study::ReportSettings rs;
  const auto outcomes = Outcomes({&s}, rs);
  if (name == "attenuation_fit" && !rs.fit)
    throw ConfigError("table 'attenuation_fit': the result has no attenuation fit (run with fit=True)");
  if (name == "assessment" && rs.assessment == nullptr)
    throw ConfigError("table 'assessment': the result has no assessment (run with assess=[...])");
  for (const auto& [n, text] : study::ScreenCsvFiles(outcomes, rs))
    if (n == file) return Table::FromCsv(text, kTextColumns, kIntegerColumns);
  throw ConfigError("table '" + name + "' is not one of the accepted values: " + kTables);
}

void WriteScreen(const std::vector<std::shared_ptr<ScreenResult>>& results, const std::string& dir, bool plot,
                 bool force) {
  study::ReportSettings rs;
  const auto outcomes = Outcomes(Pointers(results), rs);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw ConfigError("out '" + dir + "' exists and is not a directory");
    if (!fs::is_empty(dir, ec) && !force)
      throw ConfigError("out '" + dir + "' already holds files; pass force=True to overwrite them");
  }
  // The run's numerical settings, as screen --out writes them (screening_settings.toml,
  // read back by --screening): one file, so the results must share them.
  const screening::ScreeningSettings& settings = results.front()->screen->settings();
  for (const auto& r : results)
    if (CanonicalText(r->screen->settings()) != CanonicalText(settings))
      throw ConfigError("results: the CLI's report files hold one set of screening settings "
                        "(screening_settings.toml); these results were run with different ones (write them into "
                        "separate directories)");
  rs.screening_settings = &settings;
  py::gil_scoped_release release;
  study::WriteScreenFiles(outcomes, rs, dir, plot);
}

// ------------------------------------------------------------------ Screening

}  // namespace

ScreeningProgress::~ScreeningProgress() {
  if (!Py_IsInitialized()) return;  // at exit: the objects go with the interpreter
  py::gil_scoped_acquire gil;
  error.reset();
  callable = py::object();
}

void ScreeningProgress::operator()(const std::string& stage, double fraction) {
  if (PyThread_get_thread_ident() != caller.load()) return;
  py::gil_scoped_acquire gil;
  if (error || callable.is_none()) return;
  try {
    callable(stage, fraction);
  } catch (py::error_already_set& e) {
    error.emplace(std::move(e));
  }
}

void ScreeningProgress::Begin() {
  error.reset();
  caller = PyThread_get_thread_ident();
}

void ScreeningProgress::End() {
  if (error) {
    py::error_already_set e = std::move(*error);
    error.reset();
    throw e;
  }
}

namespace {

screening::ScreeningCase CaseOf(const PyScreening& s, py::handle speed, py::handle distances,
                                const std::string& excitation) {
  screening::ScreeningCase c;
  const std::vector<double> v = NumbersArg("speed_m_per_s", speed);
  if (v.size() != 1) throw py::type_error("speed_m_per_s: one speed [m/s] (loop over speeds for several)");
  c.speed = v.front();
  c.distances = NumbersArg("distances_m", distances);
  CheckPositive("distances_m", c.distances);
  c.excitation = screening::ParseExcitation(excitation);
  screening::CheckCase(s.screen->site(), s.screen->settings(), c);
  return c;
}

py::dict CostDict(const screening::CostEstimate& e) {
  py::dict d;
  d["num_samples"] = e.num_samples;
  d["num_bins"] = e.num_bins;
  d["num_lines"] = e.num_lines;
  d["num_receivers"] = e.num_receivers;
  d["cache_bytes"] = e.cache_memory;
  d["seconds"] = e.seconds;
  return d;
}

}  // namespace

// The CLI's --assess, --criteria and --passages from run()'s assess (criteria specs, a
// list or comma-separated), criteria (criteria files, a path or a list) and passages.
study::AssessSettings AssessOptionsOf(py::handle assess, py::handle criteria, py::handle passages) {
  study::AssessSettings o;
  const auto strings = [](const char* what, py::handle v, bool split) {
    std::vector<std::string> out;
    if (v.is_none()) return out;
    const auto add = [&](const std::string& text) {
      if (!split) return out.push_back(text);
      for (std::size_t at = 0; at <= text.size();) {
        const std::size_t comma = std::min(text.find(',', at), text.size());
        if (comma > at) out.push_back(text.substr(at, comma - at));
        at = comma + 1;
      }
    };
    if (PyUnicode_Check(v.ptr()) || py::isinstance(v, py::module_::import("os").attr("PathLike")))
      add(py::str(py::module_::import("os").attr("fspath")(v)));
    else
      for (py::handle item : py::iter(v)) {
        if (!PyUnicode_Check(item.ptr()) && !py::isinstance(item, py::module_::import("os").attr("PathLike")))
          throw py::type_error(std::string(what) + ": a string or a list of strings");
        add(py::str(py::module_::import("os").attr("fspath")(item)));
      }
    return out;
  };
  o.criteria_specs = strings("assess", assess, true);
  o.criteria_files = strings("criteria", criteria, false);
  if (!passages.is_none()) {
    o.passages = passages.cast<double>();
    if (!(o.passages >= 0.0) || !std::isfinite(o.passages))
      throw ConfigError("passages " + GeneralNumber(o.passages) + " is outside the allowed range [0, inf)");
  }
  return o;
}

// The CLI's plan of the criteria, its messages naming run()'s keywords, not the CLI's flags.
study::AssessmentPlan PlanOf(const study::AssessSettings& o) {
  try {
    return study::PlanAssessment(o);
  } catch (const ConfigError& e) {
    std::string m = e.what();
    for (const auto& [flag, keyword] : {std::pair<std::string, std::string>{"--assess", "assess"},
                                        {"--criteria", "criteria"},
                                        {"--passages", "passages"}})
      for (auto at = m.find(flag); at != std::string::npos; at = m.find(flag, at)) m.replace(at, flag.size(), keyword);
    throw ConfigError(m);
  }
}

namespace {

// The run's seed, realisations and memory limit checked (as `railvib screen` checks them).
std::uint64_t CheckRunArguments(py::handle seed_arg, int realisations, double max_memory_gb) {
  if (realisations < 1 || realisations > 10000)
    throw ConfigError("realisations " + std::to_string(realisations) + ": must be in [1, 10000]");
  const std::uint64_t seed = SeedArg("seed", seed_arg);
  if (seed > kMaxSeed - static_cast<std::uint64_t>(realisations - 1))
    throw ConfigError("seed " + std::to_string(seed) + " with realisations " + std::to_string(realisations) +
                      ": the seeds seed .. seed + realisations - 1 must stay in [0, " + std::to_string(kMaxSeed) + "]");
  if (!(max_memory_gb > 0.0) || !std::isfinite(max_memory_gb))
    throw ConfigError("max_memory_gb " + GeneralNumber(max_memory_gb) + " is outside the allowed range (0, inf) GB");
  return seed;
}

// A case whose caches are estimated beyond max_memory_gb is refused; the estimate goes into the report.
void CheckCost(const screening::CostEstimate& cost, double max_memory_gb, ScreenResult& out) {
  if (cost.cache_memory > max_memory_gb * 1e9)
    throw ConfigError("estimate: up to " + GeneralNumber(cost.cache_memory / 1e9) + " GB of memory for the caches of this case (" +
                      std::to_string(cost.num_receivers) + " receivers, " + std::to_string(cost.num_bins) +
                      " frequency bins x " + std::to_string(cost.num_lines) + " wavenumber lines), beyond the limit of " +
                      GeneralNumber(max_memory_gb) + " GB (max_memory_gb): use fewer receivers or raise max_memory_gb");
  out.report.estimated_memory = cost.cache_memory;
  out.report.estimated_cpu_time = cost.seconds;
}

std::shared_ptr<ScreenResult> Run(py::object self, py::handle vehicle_arg, py::handle speed, py::handle distances,
                                  const std::string& excitation, py::handle seed_arg, int realisations, bool fit,
                                  bool track_spectra, double max_memory_gb, py::handle bands, py::handle assess,
                                  py::handle criteria, py::handle passages) {
  PyScreening& s = self.cast<PyScreening&>();
  // Every argument is checked before anything is computed (as `railvib screen` does).
  const std::uint64_t seed = CheckRunArguments(seed_arg, realisations, max_memory_gb);
  auto plan = std::make_shared<study::AssessmentPlan>(PlanOf(AssessOptionsOf(assess, criteria, passages)));
  const auto vehicle_obj = VehicleObject(vehicle_arg);
  vehicle_obj->Validate();
  auto out = std::make_shared<ScreenResult>();
  study::CaseOutcome& o = out->outcome;
  o.vehicle = vehicle_obj->params;  // a copy: the run below does not hold the GIL
  o.site = s.screen->site();
  screening::ScreeningCase sc = CaseOf(s, speed, distances, excitation);
  sc.seed = seed;
  sc.track_spectra = track_spectra;
  if (fit && sc.distances.size() < 3)
    throw ConfigError("fit needs at least 3 distances_m (2 parameters and 1 degree of freedom), got " +
                      std::to_string(sc.distances.size()));
  o.spec.vehicle = vehicle_obj->source;
  o.spec.site = s.site->source;
  o.spec.speed = sc.speed;
  out->report.excitation = screening::ExcitationName(sc.excitation);
  out->report.seed = seed;
  out->report.realisations = realisations;
  out->report.fit = fit;
  // The case key of the CLI's rows and JSON (src/cli/cmd_screen.cpp); case_index 0, or
  // the position among the results written together.
  o.key.vehicle = o.vehicle.name;
  o.key.site = o.site.name;
  o.key.excitation = out->report.excitation;
  if (sc.excitation == screening::Excitation::kFull) o.key.seed = seed;
  o.key.speed = sc.speed;
  // Bands given are checked now; the default 8:80 when the levels are first read (a
  // Screening with max_freq_hz below 80 Hz runs, and only its band-max cannot be read).
  if (!bands.is_none()) {
    out->report.band_range = BandRangeArg("bands", bands);
    screening::Validate(out->report.band_range, s.screen->settings().max_freq);
  }
  out->screening = self;
  out->screen = s.screen.get();
  out->first_case = sc;
  if (!plan->empty()) {
    out->plan = plan;
    out->report.assessment = plan.get();
  }

  const screening::CostEstimate cost = s.screen->EstimateCost(o.vehicle, sc);
  CheckCost(cost, max_memory_gb, *out);
  // The progress callback answers this thread for this run only, whatever the run throws.
  struct ProgressScope {
    ScreeningProgress* p;
    ~ProgressScope() {
      if (p) p->caller = 0;
    }
  } progress_scope{s.progress.get()};
  if (s.progress) s.progress->Begin();
  {
    // No cancel hook in the screening: Ctrl-C takes effect when the run returns (a first
    // run of a speed takes about a second, a what-if milliseconds).
    py::gil_scoped_release release;
    o.result = s.screen->Run(o.vehicle, sc);
    study::CompleteRealisations(*s.screen, sc, realisations, out->plan.get(), o);
    if (fit) {
      optimisation::AttenuationFitSettings fo;
      fo.reference_distance = 10.0;
      std::vector<double> ppv;
      for (const auto& st : o.ppv_stats) ppv.push_back(st.mean);
      o.attenuation_fit = optimisation::FitAttenuation(sc.distances, ppv, fo);
    }
  }
  if (s.progress) s.progress->End();
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  if (!o.result.warnings.empty()) {
    py::module_ warnings = py::module_::import("warnings");
    for (const auto& w : o.result.warnings) warnings.attr("warn")(w, py::handle(PyExc_RuntimeWarning), 2);
  }
  return out;
}

// ------------------------------------------------------------------ settings

template <class T, class Cls>
void KwargsInit(Cls& cls, const char* doc) {
  cls.def(py::init([](py::kwargs kw) {
            py::object obj = py::cast(T{});
            for (auto item : kw) {
              const std::string name = py::str(item.first);
              if (!py::hasattr(py::type::of(obj), name.c_str()))
                throw py::type_error(std::string(py::str(py::type::of(obj).attr("__name__"))) + ": no setting '" +
                                     name + "'");
              obj.attr(name.c_str()) = item.second;
            }
            return obj.cast<T>();
          }),
          doc);
}

template <class T>
py::dict SettingsDict(const T& v) {
  py::object obj = py::cast(v);
  py::dict d;
  for (auto name : py::type::of(obj).attr("__dict__").attr("keys")()) {
    const std::string n = py::str(name);
    if (n.rfind("_", 0) == 0) continue;
    py::object value = obj.attr(n.c_str());
    if (PyCallable_Check(value.ptr())) continue;
    if (py::hasattr(value, "to_dict")) value = value.attr("to_dict")();
    d[py::str(n)] = value;
  }
  return d;
}

void BindSettings(py::module_& m) {
  using soil::GreensSettings;
  auto q = py::class_<GreensSettings>(
      m, "GreensSettings",
      "The wavenumber quadrature of the soil's Green's functions (soil/greens_function.hpp; the table "
      "[screening.ground.greens]). Tighten rel_tol to check convergence.");
  KwargsInit<GreensSettings>(q, "Defaults, then the given fields (keyword arguments).");
  q.def_readwrite("rel_tol", &GreensSettings::rel_tol, "adaptive panel and tail tolerance [-] in (0, 1)")
      .def_readwrite("gauss_points", &GreensSettings::gauss_points, "Gauss-Legendre nodes per panel [-] in [2, 64]")
      .def_readwrite("periods_per_panel", &GreensSettings::periods_per_panel,
                     "largest panel width in periods 2 pi / r_max of J0 [-] > 0")
      .def_readwrite("min_cutoff_over_ks", &GreensSettings::min_cutoff_over_ks,
                     "first cutoff, in units of the largest Re k_S [-] > 1")
      .def_readwrite("max_cutoff_over_ks", &GreensSettings::max_cutoff_over_ks,
                     "the cutoff is never raised beyond this [-] >= min_cutoff_over_ks")
      .def_readwrite("max_bisections", &GreensSettings::max_bisections, "bisection depth limit per panel [-] >= 0")
      .def_readwrite("max_panels", &GreensSettings::max_panels, "adaptive panels per frequency [-] >= 1")
      .def_readwrite("static_freq_hz", &GreensSettings::static_freq,
                     "a layered soil's f = 0 is taken at this frequency [Hz] in (0, 1]")
      .def("to_dict", &SettingsDict<GreensSettings>)
      .def("__repr__", [](const GreensSettings& s) {
        return "railvib.GreensSettings(" + std::string(py::str(SettingsDict(s))) + ")";
      });

  using soil::GroundTransferSettings;
  auto g = py::class_<GroundTransferSettings>(
      m, "GroundTransferSettings",
      "Numerical controls of the ground transfer's remainder sum (soil/ground_transfer.hpp).");
  KwargsInit<GroundTransferSettings>(g, "Defaults, then the given fields (keyword arguments).");
  g.def_readwrite("remainder_reach_m", &GroundTransferSettings::remainder_reach,
                  "R_0, smallest reach of the remainder G_h [m] > 0")
      .def_readwrite("remainder_reach_wavelengths", &GroundTransferSettings::remainder_reach_wavelengths,
                     "reach of G_h in shear wavelengths [-] >= 0")
      .def_readwrite("taper_fraction", &GroundTransferSettings::taper_fraction,
                     "cosine taper over this outer fraction of the reach [-] in [0, 1)")
      .def_readwrite("points_per_wavelength", &GroundTransferSettings::points_per_wavelength,
                     "G_h table samples per Rayleigh wavelength [-] >= 4")
      .def_readwrite("ring_cut_exponent", &GroundTransferSettings::ring_cut_exponent,
                     "closed-form terms dropped below e^-ring_cut_exponent of their value [-] > 0")
      .def_readwrite("greens", &GroundTransferSettings::greens, "the wavenumber quadrature (railvib.GreensSettings)")
      .def("to_dict", &SettingsDict<GroundTransferSettings>)
      .def("__repr__", [](const GroundTransferSettings& s) {
        return "railvib.GroundTransferSettings(" + std::string(py::str(SettingsDict(s))) + ")";
      });

  auto s = py::class_<ScreeningSettings>(
      m, "ScreeningSettings",
      "Numerical settings of the screening (screening/screening.hpp; the defaults suit 1-100 Hz studies and are "
      "those of `railvib screen`).");
  KwargsInit<ScreeningSettings>(s, "Defaults, then the given fields (keyword arguments).");
  s.def_readwrite("max_freq_hz", &ScreeningSettings::max_freq, "highest frequency of the ground response [Hz]")
      .def_readwrite("sample_rate_hz", &ScreeningSettings::sample_rate,
                     "sampling rate of the time histories [Hz] (> 2 max_freq_hz)")
      .def_readwrite("record_lead_m", &ScreeningSettings::record_lead,
                     "the record starts when the nose is this far before x = 0, or record_lead_per_distance times "
                     "the farthest receiver's distance if larger, and ends as long after the tail has passed [m]")
      .def_readwrite("record_lead_per_distance", &ScreeningSettings::record_lead_per_distance, "[-]")
      .def_readwrite("kernel_tolerance", &ScreeningSettings::kernel_tolerance,
                     "|Psi| below this fraction of its maximum is dropped [-]")
      .def_readwrite("parametric_excitation", &ScreeningSettings::parametric_excitation,
                     "include the sleeper-passage excitation (smooth, full)")
      .def_readwrite("ground", &ScreeningSettings::ground, "railvib.GroundTransferSettings")
      .def_readwrite("num_threads", &ScreeningSettings::num_threads, "threads of a run; 0: hardware concurrency")
      .def("to_dict", &SettingsDict<ScreeningSettings>)
      .def("__repr__", [](const ScreeningSettings& v) {
        return "railvib.ScreeningSettings(" + std::string(py::str(SettingsDict(v))) + ")";
      });
}

py::dict Passage(const screening::PassageFrequencies& p) {
  py::dict d;
  d["axle"] = p.axle;
  d["bogie"] = p.bogie;
  d["carriage"] = p.carriage;
  d["sleeper"] = p.sleeper;
  return d;
}

template <class F>
py::array_t<double> PerReceiver(const ScreenResult& s, F f) {
  std::vector<double> v;
  for (std::size_t r = 0; r < s.num_receivers(); ++r) v.push_back(f(r));
  return Array(v);
}

py::object FitDict(const std::optional<optimisation::AttenuationFitResult>& f) {
  if (!f) return py::none();
  return FitResultDict(*f);
}

}  // namespace

ScreeningSettings SettingsOf(py::handle settings, py::handle preset, py::handle overrides) {
  const bool from_preset = !preset.is_none() || !overrides.is_none();
  if (!settings.is_none()) {
    if (from_preset)
      throw ConfigError("settings (a railvib.ScreeningSettings) and screening / screening_overrides (a settings "
                        "preset) both given: give one of them");
    return settings.cast<ScreeningSettings>();
  }
  if (!from_preset) return ScreeningSettings{};
  const std::string name =
      preset.is_none() ? std::string("default") : py::str(py::module_::import("os").attr("fspath")(preset)).cast<std::string>();
  return io::LoadScreeningSettings(name, OverrideAssignments(overrides));
}

ScreeningRef::ScreeningRef(py::handle arg, py::handle preset, py::handle overrides) {
  if (py::isinstance<PyScreening>(arg)) {
    if (!preset.is_none() || !overrides.is_none())
      throw ConfigError("site is a railvib.Screening, which keeps its own settings: screening / screening_overrides "
                        "apply to a new one (give a railvib.Site or a preset name, or build the Screening with them)");
    keep_ = py::reinterpret_borrow<py::object>(arg);
    const PyScreening& s = arg.cast<const PyScreening&>();
    screen_ = s.screen.get();
    site_ = s.site;
    return;
  }
  ScreeningSettings settings = SettingsOf(py::none(), preset, overrides);
  if (!settings.tables) settings.tables = ModuleTables();
  site_ = SiteObject(arg);
  site_->Validate();
  site_ = std::static_pointer_cast<SitePreset>(site_->Clone());
  own_ = std::make_unique<screening::Screening>(site_->params, settings);
  screen_ = own_.get();
}

using ScreenResultClass = py::class_<ScreenResult, std::shared_ptr<ScreenResult>>;

// ScreenResult: the case: vehicle, site, speed, excitation, seed, grid.
void BindResultCase(ScreenResultClass& r) {
  r.def_property_readonly("vehicle", [](const ScreenResult& s) { return s.outcome.vehicle.name; }, "vehicle name")
      .def_property_readonly("site", [](const ScreenResult& s) { return s.outcome.site.name; }, "site name")
      .def_property_readonly(
          "vehicle_preset",
          [](const ScreenResult& s) { return std::make_shared<VehiclePreset>(s.outcome.vehicle, s.outcome.spec.vehicle); },
          "a copy of the railvib.Vehicle that was screened")
      .def_property_readonly(
          "site_preset", [](const ScreenResult& s) { return std::make_shared<SitePreset>(s.outcome.site, s.outcome.spec.site); },
          "a copy of the railvib.Site")
      .def_property_readonly("speed_m_per_s", [](const ScreenResult& s) { return s.outcome.spec.speed; }, "v [m/s]")
      .def_property_readonly("excitation", [](const ScreenResult& s) { return s.report.excitation; },
                             "'axle-loads', 'smooth' or 'full'")
      .def_property_readonly("seed", [](const ScreenResult& s) { return s.report.seed; }, "unevenness realisation")
      .def_property_readonly("realisations", [](const ScreenResult& s) { return s.report.realisations; })
      .def_property_readonly("dt_s", [](const ScreenResult& s) { return s.outcome.result.dt; }, "time step [s]")
      .def_property_readonly("t0_s", [](const ScreenResult& s) { return s.outcome.result.t0; },
                             "time of the first sample [s] (the nose passes x = 0 at t = 0)")
      .def_property_readonly("df_hz", [](const ScreenResult& s) { return s.outcome.result.df; },
                             "frequency step [Hz]")
      .def_property_readonly("axle_load_N", [](const ScreenResult& s) { return s.outcome.result.axle_load; },
                             "N, the largest static axle load of the train [N]")
      .def_property_readonly(
          "time_s",
          [](const ScreenResult& s) {
            const auto& res = s.outcome.result;
            const std::size_t n = res.receivers.empty() ? 0 : static_cast<std::size_t>(res.receivers[0].velocity.size());
            std::vector<double> t(n);
            for (std::size_t i = 0; i < n; ++i) t[i] = res.time(i);
            return Array(t);
          },
          "t_i = t0 + i dt [s], the samples of velocity_m_per_s")
      .def_property_readonly("freq_hz", [](const ScreenResult& s) { return Array(s.outcome.result.freq); },
                             "f_k = k df [Hz], k = 0 .. K (K: highest bin <= max_freq_hz)")
      .def_property_readonly(
          "distances_m", [](const ScreenResult& s) { return PerReceiver(s, [&](std::size_t i) { return s.outcome.result.receivers[i].distance; }); },
          "d [m] from the track centre line, one per receiver");
}

// ScreenResult: the records, the spectra and the one-third octave bands.
void BindResultRecords(ScreenResultClass& r) {
  r
      .def_property_readonly(
          "velocity_m_per_s",
          [](const ScreenResult& s) {
            std::vector<const Vec*> rows;
            for (const auto& rr : s.outcome.result.receivers) rows.push_back(&rr.velocity);
            return Stack(rows);
          },
          "v_z(t_i) [m/s], shape (receivers, samples); vertical, positive downward")
      .def_property_readonly(
          "spectrum_m_per_s_per_hz",
          [](const ScreenResult& s) {
            std::vector<const CVec*> rows;
            for (const auto& rr : s.outcome.result.receivers) rows.push_back(&rr.spectrum);
            return Stack(rows);
          },
          "V(f_k) [m/s/Hz] (continuous Fourier transform, exp(-i 2 pi f t)), complex, shape (receivers, bins)")
      .def_property_readonly(
          "band_rms_m_per_s",
          [](const ScreenResult& s) {
            std::vector<const Vec*> rows;
            for (const auto& rr : s.outcome.result.receivers) rows.push_back(&rr.band_rms);
            return Stack(rows);
          },
          "one-third octave band rms [m/s], shape (receivers, bands); bands as band_nominal_hz")
      .def_property_readonly(
          "band_nominal_hz",
          [](const ScreenResult& s) {
            std::vector<double> v;
            for (const auto& b : s.outcome.result.bands) v.push_back(b.nominal);
            return Array(v);
          },
          "nominal one-third octave band centres [Hz] (IEC 61260-1 labels)")
      .def_property_readonly(
          "band_center_hz",
          [](const ScreenResult& s) {
            std::vector<double> v;
            for (const auto& b : s.outcome.result.bands) v.push_back(b.center);
            return Array(v);
          },
          "exact mid-band frequencies f_m = 1000 10^(x/10) [Hz]")
      .def_property_readonly(
          "band_lower_hz",
          [](const ScreenResult& s) {
            std::vector<double> v;
            for (const auto& b : s.outcome.result.bands) v.push_back(b.lower);
            return Array(v);
          },
          "lower band edges [Hz]")
      .def_property_readonly(
          "band_upper_hz",
          [](const ScreenResult& s) {
            std::vector<double> v;
            for (const auto& b : s.outcome.result.bands) v.push_back(b.upper);
            return Array(v);
          },
          "upper band edges [Hz]")
      .def_property_readonly(
          "band_labels",
          [](const ScreenResult& s) {
            std::vector<std::string> v;
            for (const auto& b : s.outcome.result.bands) v.push_back(b.label);
            return v;
          },
          "nominal labels, e.g. '6.3', '31.5'")
      .def_property_readonly(
          "band_range_hz",
          [](const ScreenResult& s) { return py::make_tuple(s.report.band_range.lowest, s.report.band_range.highest); },
          "(lowest, highest) nominal one-third octave centres [Hz] of the band-max values (run's `bands`)");
}

// ScreenResult: the band levels and the dynamic share (receiver_levels.hpp).
void BindResultLevels(ScreenResultClass& r) {
  r
      .def_property_readonly(
          "band_pass_by_rms_m_per_s",
          [](const ScreenResult& s) {
            const auto& lv = Levels(s, false);
            std::vector<const Vec*> rows;
            for (const auto& l : lv) rows.push_back(&l.band_pass_by_rms);
            return Stack(rows);
          },
          "pass-by band rms sqrt(E_b / T_p) [m/s], shape (receivers, bands): the levels band-max takes its "
          "maximum of (screening/receiver_levels.hpp; computed on first read)")
      .def_property_readonly(
          "band_max_pass_by_rms_m_per_s",
          [](const ScreenResult& s) {
            const auto& lv = Levels(s, false);
            return PerReceiver(s, [&](std::size_t i) { return lv[i].band_max; });
          },
          "band-max: the largest one-third octave pass-by band rms in band_range_hz [m/s] per receiver (summary.csv's "
          "band_max_pass_by_rms_m_per_s)")
      .def_property_readonly(
          "band_max_level_db",
          [](const ScreenResult& s) {
            const auto& lv = Levels(s, false);
            return PerReceiver(s, [&](std::size_t i) { return lv[i].band_max_level; });
          },
          "band-max as a level [dB re 1e-9 m/s] per receiver; NaN where it is below the screening's resolution "
          "(1e-6 of the receiver's PPV)")
      .def_property_readonly(
          "band_max_centre_hz",
          [](const ScreenResult& s) {
            const auto& lv = Levels(s, false);
            return PerReceiver(s, [&](std::size_t i) { return lv[i].band_max_frequency; });
          },
          "nominal centre of the band of the maximum [Hz] per receiver")
      .def_property_readonly(
          "dynamic_share_fraction",
          [](const ScreenResult& s) {
            const auto& lv = Levels(s);
            return PerReceiver(s, [&](std::size_t i) { return lv[i].dynamic_fraction; });
          },
          "E_dyn / (E_dyn + E_qs) [-] per receiver: the energy share of the response to the dynamic wheel loads "
          "against the moving axle loads, all bands (0 for excitation 'axle-loads'; one more run on first read)")
      .def_property_readonly(
          "dynamic_to_axle_load_rms_ratio",
          [](const ScreenResult& s) {
            const auto& lv = Levels(s);
            return PerReceiver(s, [&](std::size_t i) { return lv[i].dynamic_rms_ratio; });
          },
          "sqrt(E_dyn / E_qs) [-] per receiver");
}

// ScreenResult: the indicators per receiver and their statistics over the realisations.
void BindResultIndicators(ScreenResultClass& r) {
  r
      .def_property_readonly(
          "ppv_m_per_s", [](const ScreenResult& s) { return PerReceiver(s, [&](std::size_t i) { return s.outcome.result.receivers[i].indicators.ppv; }); },
          "PPV = max |v(t)| [m/s] per receiver ([Kouroussis2015] Eq. 10)")
      .def_property_readonly(
          "ppv_per_axle_load_m_per_s_per_N",
          [](const ScreenResult& s) { return PerReceiver(s, [&](std::size_t i) { return s.outcome.result.receivers[i].ppv_per_axle_load; }); },
          "PPV / N [m/s/N] per receiver")
      .def_property_readonly(
          "rms_m_per_s", [](const ScreenResult& s) { return PerReceiver(s, [&](std::size_t i) { return s.outcome.result.receivers[i].indicators.rms; }); },
          "overall rms over the record [m/s]")
      .def_property_readonly(
          "max_running_rms_m_per_s",
          [](const ScreenResult& s) { return PerReceiver(s, [&](std::size_t i) { return s.outcome.result.receivers[i].indicators.max_running_rms; }); },
          "maximum 1-s running rms [m/s]")
      .def_property_readonly(
          "vdb", [](const ScreenResult& s) { return PerReceiver(s, [&](std::size_t i) { return s.outcome.result.receivers[i].indicators.vdb; }); },
          "L_v [VdB] (FTA, re 2.54e-8 m/s) of the maximum 1-s running rms")
      .def_property_readonly(
          "db_iso1683", [](const ScreenResult& s) { return PerReceiver(s, [&](std::size_t i) { return s.outcome.result.receivers[i].indicators.db_iso1683; }); },
          "level of the maximum 1-s running rms [dB re 1e-9 m/s] (ISO 1683)")
      .def_property_readonly(
          "kb_fmax_m_per_s",
          [](const ScreenResult& s) { return PerReceiver(s, [&](std::size_t i) { return s.outcome.result.receivers[i].indicators.kb_fmax; }); },
          "KB_Fmax [m/s] (DIN 4150-2)")
      .def_property_readonly(
          "ppv_mean_m_per_s", [](const ScreenResult& s) { return PerReceiver(s, [&](std::size_t i) { return s.outcome.ppv_stats[i].mean; }); },
          "PPV mean over the realisations [m/s] (the PPV itself for one realisation)")
      .def_property_readonly(
          "ppv_std_m_per_s", [](const ScreenResult& s) { return PerReceiver(s, [&](std::size_t i) { return s.outcome.ppv_stats[i].std_dev; }); },
          "PPV sample standard deviation over the realisations [m/s] (0 for one)")
      .def_property_readonly(
          "ppv_p95_m_per_s", [](const ScreenResult& s) { return PerReceiver(s, [&](std::size_t i) { return s.outcome.ppv_stats[i].p95; }); },
          "PPV 95th percentile over the realisations [m/s] (linear interpolation)")
      .def_property_readonly(
          "ppv_samples_m_per_s",
          [](const ScreenResult& s) {
            std::vector<Vec> rows;
            for (const auto& x : s.outcome.ppv_samples) rows.push_back(Eigen::Map<const Vec>(x.data(), static_cast<Eigen::Index>(x.size())));
            std::vector<const Vec*> p;
            for (const auto& x : rows) p.push_back(&x);
            return Stack(p);
          },
          "PPV of every realisation [m/s], shape (receivers, realisations); seeds seed, seed + 1, ...");
}

// ScreenResult: the passage, the track and contact lines, the fit, the warnings, the assessment and the estimate.
void BindResultTrack(ScreenResultClass& r) {
  r
      .def_property_readonly("passage_frequencies_hz", [](const ScreenResult& s) { return Passage(s.outcome.result.passage); },
                             "f_a, f_b, f_c, f_s [Hz] ([Kouroussis2015] Eqs. 6-9) as {axle, bogie, carriage, sleeper}")
      .def_property_readonly("passage_spectrum_N_s", [](const ScreenResult& s) { return Array(s.outcome.result.passage_spectrum); },
                             "sum_k N_k exp(-i 2 pi f a_k / v) [N/Hz = N s], complex, on freq_hz (paper Fig. 8)")
      .def_property_readonly("rail_deflection_m_s", [](const ScreenResult& s) { return Array(s.outcome.result.rail_deflection); },
                             "rail deflection at x = 0 (above a sleeper) [m/Hz = m s], complex, on freq_hz (empty if "
                             "track_spectra=False)")
      .def_property_readonly("ballast_force_N_s", [](const ScreenResult& s) { return Array(s.outcome.result.ballast_force); },
                             "ballast force at the sleeper at x = 0, one rail seat [N/Hz = N s], complex, on freq_hz")
      .def_property_readonly("contact_line_freq_hz", [](const ScreenResult& s) { return Array(s.outcome.result.contact_line_freq); },
                             "frequencies of the dynamic contact-force lines of the first wheel [Hz]")
      .def_property_readonly("contact_line_amplitude_N",
                             [](const ScreenResult& s) { return Array(s.outcome.result.contact_line_amplitude); },
                             "amplitudes of those lines [N]")
      .def_property_readonly("attenuation_fit", [](const ScreenResult& s) { return FitDict(s.outcome.attenuation_fit); },
                             "with fit=True: PPV(d) = A (d / 10 m)^-n fitted in log space (as railvib.fit_attenuation)")
      .def_property_readonly("warnings", [](const ScreenResult& s) { return s.outcome.result.warnings; },
                             "the run's warnings (also issued as RuntimeWarning)")
      .def_property_readonly(
          "assessment",
          [](const ScreenResult& s) -> py::object {
            if (s.plan == nullptr) return py::none();
            io::JsonWriter j;  // the CLI's own writer of `screen --assess --json`'s "assessment" array
            j.BeginArray();
            for (const auto& a : s.outcome.assessment) study::AssessmentJson(j, a);
            j.EndArray();
            return py::module_::import("json").attr("loads")(j.str());
          },
          "with assess=[...]: one dict per receiver and criterion, as `railvib screen --assess --json` writes them "
          "(path, distance_m, criterion, standard, metric, value_m_per_s and limit_m_per_s or value_vdb and "
          "limit_vdb, pass, reason, criteria_source, and per standard: NS 8176 vibration_class, realisations, "
          "v_w_mean/v_w_std/v_w95_m_per_s; DIN 4150-2 kb_fmax_m_per_s, kb_ftr_m_per_s, a_u/a_o/a_r_m_per_s, "
          "passages; DIN 4150-3 ppv_m_per_s, dominant_frequency_hz; FTA vdb); None without assess")
      .def_property_readonly(
          "estimate",
          [](const ScreenResult& s) {
            py::dict d;
            d["memory_bytes_upper_bound"] = s.report.estimated_memory;
            d["cpu_seconds"] = s.report.estimated_cpu_time;
            return d;
          },
          "the cost estimated before the run: the caches' memory (an upper bound) [B] and CPU time [s] of a first run");
}

// ScreenResult: the CLI's tables and JSON, and the repr.
void BindResultTables(ScreenResultClass& r) {
  r
      .def(
          "to_records", [](const ScreenResult& s, const std::string& table) { return TableOf(s, table).Records(); },
          py::arg("table") = "summary",
          "The rows of one of the CLI's `railvib screen --out` files as a list of dicts, same columns and units: "
          "'summary' (summary.csv, one row per receiver), 'bands' (bands.csv, per receiver and one-third octave "
          "band), 'time_histories', 'ground_spectra', 'track_spectra', 'contact_forces', 'attenuation_fit' (fit=True); "
          "every row starts with the case key (case_index, vehicle, site, overrides, excitation, seed, profile, "
          "speed_m_per_s, speed_kmh; docs/output-formats.md), an empty cell is NaN.")
      .def(
          "to_dataframe", [](const ScreenResult& s, const std::string& table) { return TableOf(s, table).DataFrame(); },
          py::arg("table") = "summary", "to_records(table) as a pandas.DataFrame (needs pandas).")
      .def(
          "to_columns", [](const ScreenResult& s, const std::string& table) { return TableOf(s, table).Columns(); },
          py::arg("table") = "summary", "to_records(table) as {column: numpy array or list of str}.")
      .def(
          "to_json",
          [](const ScreenResult& s) {
            study::ReportSettings rs;
            const auto outcomes = Outcomes({&s}, rs);
            return study::ScreenJson(outcomes, rs);
          },
          "The CLI's `railvib screen --json` for this case (its estimate: this case's caches).")
      .def("__repr__", [](const ScreenResult& s) {
        std::string d;
        for (const auto& rr : s.outcome.result.receivers) d += (d.empty() ? "" : ", ") + GeneralNumber(rr.distance);
        return "<railvib.ScreenResult " + s.outcome.vehicle.name + " at " + GeneralNumber(s.outcome.spec.speed) + " m/s on " +
               s.outcome.site.name + ", " + s.report.excitation + ", seed " + std::to_string(s.report.seed) +
               ", receivers at " + d + " m>";
      });
}

using ScreeningClass = py::class_<PyScreening>;

// railvib.Screening: its construction from a site and settings, and its copies of them.
void BindScreeningInit(ScreeningClass& c) {
  c
      .def(py::init([](py::object site, py::object settings, py::object preset, py::object overrides,
                       py::object progress, py::kwargs kw) {
             ScreeningSettings st = SettingsOf(settings, preset, overrides);
             if (kw.size() > 0) {
               py::object obj = py::cast(st);
               for (auto item : kw) {
                 const std::string name = py::str(item.first);
                 if (!py::hasattr(py::type::of(obj), name.c_str()))
                   throw py::type_error("Screening: no setting '" + name + "' (see railvib.ScreeningSettings)");
                 obj.attr(name.c_str()) = item.second;
               }
               st = obj.cast<ScreeningSettings>();
             }
             if (!st.tables) st.tables = ModuleTables();
             WarnIfCacheLimitBad();
             auto s = std::make_unique<PyScreening>();
             // Never a copied settings object's callback: only this Screening's own.
             st.progress = {};
             if (!progress.is_none()) {
               if (!PyCallable_Check(progress.ptr()))
                 throw py::type_error("Screening: progress must be a callable(stage, fraction) or None");
               s->progress = std::make_shared<ScreeningProgress>();
               s->progress->callable = progress;
               st.progress = [p = s->progress](const std::string& stage, double f) { (*p)(stage, f); };
             }
             s->site = SiteObject(site);
             s->site->Validate();
             s->site = std::static_pointer_cast<SitePreset>(s->site->Clone());
             s->screen = std::make_unique<screening::Screening>(s->site->params, st);
             return s;
           }),
           py::arg("site") = "mevergnies", py::arg("settings") = py::none(), py::kw_only(),
           py::arg("screening") = py::none(), py::arg("screening_overrides") = py::none(),
           py::arg("progress") = py::none(),
           "site: a railvib.Site or a preset name or path. settings: railvib.ScreeningSettings, or its fields as "
           "keyword arguments (Screening('mevergnies', max_freq_hz=80)). Or the settings as data, as the CLI's "
           "--screening and --set-screening: screening, a settings preset (a built-in name such as 'default', or a "
           "path to a .toml file of kind = \"screening\"; `railvib preset dump default` lists its keys), and "
           "screening_overrides, a dict {key: value} or a list of 'key=value' (keys under [screening], e.g. "
           "'record_lead_m=300' or 'ground.remainder_reach_m=300'); keyword fields apply on top. settings and "
           "screening/screening_overrides exclude each other (railvib.ConfigError). progress: an optional "
           "callable(stage, fraction) called during run()'s first runs on a speed (the CLI's progress bars: "
           "\"Green's table\", \"receiver at 10 m\", fraction in [0, 1]), on the calling thread; an exception "
           "it raises is re-raised when run() returns.")
      .def_property_readonly(
          "site", [](const PyScreening& s) { return std::static_pointer_cast<SitePreset>(s.site->Clone()); },
          "a copy of the site it screens")
      .def_property_readonly("settings", [](const PyScreening& s) { return s.screen->settings(); },
                             "a copy of its railvib.ScreeningSettings");
}

// railvib.Screening: run, estimate_cost, cache_stats and its repr.
void BindScreeningRuns(ScreeningClass& c) {
  c
      .def("run", &Run, py::arg("vehicle"), py::kw_only(), py::arg("speed_m_per_s"),
           py::arg("distances_m") = std::vector<double>{5.0, 10.0, 20.0, 40.0}, py::arg("excitation") = "full",
           py::arg("seed") = 1, py::arg("realisations") = 1, py::arg("fit") = false, py::arg("track_spectra") = true,
           py::arg("max_memory_gb") = kDefaultMaxMemoryGb, py::arg("bands") = py::none(),
           py::arg("assess") = py::none(), py::arg("criteria") = py::none(), py::arg("passages") = py::none(),
           "Screens a vehicle (a railvib.Vehicle, or a preset name or path) at one speed: `railvib screen` for one "
           "case.\n\n"
           "speed_m_per_s: v [m/s] in [5, 150] (18-540 km/h; the site's Rayleigh speed may refuse or warn).\n"
           "distances_m: receiver distances from the track centre line [m], in [gauge/2 + 1 m, 300 m].\n"
           "excitation: 'axle-loads' (moving constant loads), 'smooth' (multibody vehicle on a perfect rail), "
           "'full' (with the site's unevenness).\n"
           "seed: the unevenness realisation, a whole number in [0, 2^63 - 1].\n"
           "realisations: PPV mean, standard deviation and 95th percentile over seeds seed .. seed + N - 1 "
           "(excitation 'full').\n"
           "fit: also fit PPV(d) = A (d / 10 m)^-n (needs 3 distances).\n"
           "track_spectra: also compute the rail deflection and ballast force spectra.\n"
           "max_memory_gb: refuse a case whose caches are estimated beyond this [GB] (the CLI's --max-memory-gb).\n"
           "bands: 'LOWEST:HIGHEST' or (lowest, highest) nominal one-third octave centres [Hz] of the band-max "
           "columns (the CLI's --bands; None: 8:80, checked when the band-max is read). The band-max and dynamic-share values (and summary.csv's columns of them) "
           "are computed when first read; the dynamic share needs one more run, of the axle loads.\n"
           "assess: criteria as the CLI's --assess, a list or comma-separated: 'ns8176:CLASS' (v_w,95 over the "
           "realisations, class A-D), 'din4150-2:CATEGORY:day|night' (KB_Fmax, KB_FTr; needs passages), "
           "'din4150-3:BUILDING' (PPV at the dominant frequency), 'fta:CATEGORY:frequent|occasional|infrequent' "
           "(L_v); criteria: criteria TOML files replacing the built-in table of their standard (--criteria); "
           "passages: the train's passages in the DIN 4150-2 assessment time (--passages). The result's "
           "assessment, to_records('assessment') and to_json() then hold them.\n\n"
           "The vehicle is validated first (railvib.PresetError). Releases the GIL; there is no cancel hook in the "
           "screening, so Ctrl-C takes effect when the run returns. Returns a railvib.ScreenResult.")
      .def(
          "estimate_cost",
          [](const PyScreening& s, py::handle vehicle, py::handle speed, py::handle distances,
             const std::string& excitation) {
            const auto v = VehicleArg(vehicle);
            return CostDict(s.screen->EstimateCost(v, CaseOf(s, speed, distances, excitation)));
          },
          py::arg("vehicle"), py::kw_only(), py::arg("speed_m_per_s"),
          py::arg("distances_m") = std::vector<double>{5.0, 10.0, 20.0, 40.0}, py::arg("excitation") = "full",
          "What a first run of the case costs, without computing it: num_samples, num_bins, num_lines, "
          "num_receivers, cache_bytes (an upper bound [B]) and seconds (rough CPU time [s]).")
      .def(
          "cache_stats",
          [](const PyScreening& s) {
            const auto c = s.screen->cache_stats();
            py::dict d;
            d["speed_transfers"] = c.num_speed_transfers;
            d["receiver_transfers"] = c.num_receiver_transfers;
            d["ground_transfers"] = c.num_ground_transfers;
            d["contact_tables"] = c.num_contact_tables;
            return d;
          },
          "How many parts the caches have built: speed_transfers (one per speed and record length), "
          "receiver_transfers (per speed and distance), ground_transfers, contact_tables (per wheelbase). A "
          "what-if that reuses the caches builds none.")
      .def("__repr__", [](const PyScreening& s) {
        return "<railvib.Screening of site '" + s.site->name() + "' (" + s.site->source + ")>";
      });
}

// railvib.Screening: a site's screening with its caches, run per vehicle and case.
void BindScreeningClass(py::module_& m) {
  auto c = ScreeningClass(
      m, "Screening",
      "The screening path ([Kouroussis2015] in the frequency domain; `railvib screen`) on one site, keeping its "
      "caches between calls: everything that depends only on the site, the speed and the distances (Floquet "
      "tables, sleeper sums, the track receptance, the Green's tables) is built on the first run of a speed and "
      "reused, so a what-if with other vehicle parameters re-evaluates only the vehicle part (milliseconds).\n\n"
      "The Screening holds a copy of the site: after changing a Site, build a new Screening. Runs release the "
      "GIL; the object serialises its own use, so threads may share it.");
  BindScreeningInit(c);
  BindScreeningRuns(c);
}

// write_screen and screen_json: the CLI's files and JSON for a list of results.
void BindScreenFiles(py::module_& m) {
  m.def("write_screen", &WriteScreen, py::arg("results"), py::arg("out"), py::arg("plot") = false,
        py::arg("force") = false,
        "Writes the files of `railvib screen --out DIR` for a list of railvib.ScreenResult (the CLI's own report "
        "code): summary.csv, bands.csv, time_histories.csv, ground_spectra.csv, track_spectra.csv, contact_forces.csv, "
        "attenuation_fit.csv (fit=True), the resolved presets, the screening settings (screening_settings.toml, "
        "for --screening), and with plot=True the PNG figures (needs gnuplot). The results must share excitation, seed, "
        "realisations and fit. An existing non-empty directory needs force=True.");
  m.def(
      "screen_json",
      [](const std::vector<std::shared_ptr<ScreenResult>>& results) {
        study::ReportSettings rs;
        const auto outcomes = Outcomes(Pointers(results), rs);
        return study::ScreenJson(outcomes, rs);
      },
      py::arg("results"), "The CLI's `railvib screen --json` for a list of railvib.ScreenResult.");
}

void RegisterScreening(py::module_& m) {
  BindSettings(m);

  auto r = ScreenResultClass(
      m, "ScreenResult",
      "One screening case: the CLI's `railvib screen` output for one vehicle, speed and receiver set. Arrays are "
      "numpy copies in SI units; receivers are the rows of 2-D arrays, in the order of distances_m. to_records() "
      "and to_dataframe() give the long tables of `railvib screen --out` (summary.csv, bands.csv, ...), to_json() "
      "the CLI's --json.");
  BindResultCase(r);
  BindResultRecords(r);
  BindResultLevels(r);
  BindResultIndicators(r);
  BindResultTrack(r);
  BindResultTables(r);

  BindScreeningClass(m);
  BindScreenFiles(m);
}

}  // namespace railvib::python
