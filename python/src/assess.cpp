// railvib.assess: `railvib assess` (issue 19, uncertainty) from Python. The study is the
// CLI's own code (study/assess_study.hpp RunStudy, ComputeReport, StudyJson), so the
// numbers are the CLI's: to_json() is the document of `assess --json`, and the tables
// (summary, exceedance, ranking, samples, elasticities) are the CLI's CSV files read back
// (doubles in shortest round-trip form: exact) as numpy columns or records.
//
//   res = railvib.assess("thalys", "mevergnies", uncertainty="vehicle_unevenness", samples=200,
//                        distances_m=[10, 20], assess=["ns8176:C"], threads=2)
//   res.summary["mean_in_unit"], res.exceedance["probability"], res.samples["ppv_m_per_s"]
#include <chrono>
#include <cmath>

#include <pybind11/stl.h>

#include "railvib/study/assess_study.hpp"
#include "bindings.hpp"
#include "common.hpp"
#include "presets.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "screening_access.hpp"

namespace railvib::python {

namespace {

struct AssessRun {
  study::StudyRun run;
  study::StudyReport report;
};

// A preset argument: a name or a path (its text, so its [uncertainty] section counts), or
// a railvib.Vehicle / railvib.Site (its resolved TOML: the parameters only).
io::PresetSource PresetArg(io::PresetKind kind, py::handle v) {
  if (PyUnicode_Check(v.ptr()) || py::isinstance(v, py::module_::import("os").attr("PathLike")))
    return io::ResolvePreset(kind, py::str(py::module_::import("os").attr("fspath")(v)));
  if (kind == io::PresetKind::kVehicle) {
    const auto obj = VehicleObject(v);
    obj->Validate();
    return {obj->ToToml(""), "railvib.Vehicle '" + obj->name() + "'"};
  }
  const auto obj = SiteObject(v);
  obj->Validate();
  return {obj->ToToml(""), "railvib.Site '" + obj->name() + "'"};
}

std::string OptionalText(const char* what, py::handle v) {
  if (v.is_none()) return {};
  if (PyUnicode_Check(v.ptr()) || py::isinstance(v, py::module_::import("os").attr("PathLike")))
    return py::str(py::module_::import("os").attr("fspath")(v));
  throw py::type_error(std::string(what) + ": a string (a built-in name or a path) or None");
}

// The library's messages name the CLI's flags: name this function's keywords instead.
std::string Keywords(std::string m) {
  for (const auto& [flag, keyword] : std::initializer_list<std::pair<std::string, std::string>>{
           {"--uncertainty NAME|FILE", "uncertainty=NAME|PATH"},
           {"a --site or --vehicle preset", "a site or vehicle preset"},
           {", or --combine DIR,...", ""},
           {"--no-preset-uncertainty", "preset_uncertainty=False"},
           {"--no-elasticities", "elasticities=False"},
           {"--excitation full", "excitation='full'"},
           {"--seed", "seed"}})
    for (auto at = m.find(flag); at != std::string::npos; at = m.find(flag, at + keyword.size()))
      m.replace(at, flag.size(), keyword);
  return m;
}

std::shared_ptr<AssessRun> Assess(py::handle vehicle, py::handle site, py::handle uncertainty, long long samples,
                                  const std::string& method, py::handle sample_seed, py::handle speed_m_per_s,
                                  py::handle distances, py::handle assess, py::handle criteria,
                                  py::handle passages, const std::string& excitation, py::handle seed,
                                  py::handle set_vehicle, py::handle set_site, py::handle screening_preset,
                                  py::handle screening_overrides, int threads, bool elasticities,
                                  bool preset_uncertainty, bool cache_every_site, bool soil_similarity) {
  if (samples < 1) throw ConfigError("samples " + std::to_string(samples) + ": give at least 1 sample");
  if (threads < 0) throw ConfigError("threads " + std::to_string(threads) + ": give 0 (the hardware's) or more");
  study::StudyRequest q;
  q.method = assessment::ParseSamplingMethod(method);
  q.sample_seed = SeedArg("sample_seed", sample_seed);
  q.excitation_name = excitation;
  (void)screening::ParseExcitation(excitation);
  q.distances = NumbersArg("distances_m", distances);
  CheckPositive("distances_m", q.distances);
  // SI, as every command of the module (the CLI's --speed is in km/h; its default 150 km/h).
  q.speed = speed_m_per_s.is_none() ? units::KmhToMps(150.0) : speed_m_per_s.cast<double>();
  CheckPositive("speed_m_per_s", {q.speed});
  q.plan = PlanOf(AssessOptionsOf(assess, criteria, passages));
  q.base.vehicle = PresetArg(io::PresetKind::kVehicle, vehicle);
  q.base.site = PresetArg(io::PresetKind::kSite, site);
  q.base.set_vehicle = OverrideAssignments(set_vehicle);
  q.base.set_site = OverrideAssignments(set_site);
  q.base.seed = SeedArg("seed", seed);
  try {
    q.spec = study::StudyInputs(q.base, OptionalText("uncertainty", uncertainty), preset_uncertainty);
  } catch (const io::OverrideError&) {
    throw;
  } catch (const ConfigError& e) {
    throw ConfigError(Keywords(e.what()));
  }
  q.settings = SettingsOf(py::none(), screening_preset, screening_overrides);
  q.screening_text = screening_preset.is_none() ? std::string("default") : OptionalText("screening", screening_preset);
  for (const auto& s : OverrideAssignments(screening_overrides)) q.screening_text += ";" + s;
  q.samples = static_cast<std::size_t>(samples);
  q.threads = threads;
  q.cache_every_site = cache_every_site;
  q.soil_similarity = soil_similarity;
  q.elasticities = elasticities;

  auto out = std::make_shared<AssessRun>();
  Interrupt interrupt;
  q.cancel = [&interrupt] { return interrupt.Poll(); };  // before every sample
  try {
    py::gil_scoped_release release;
    out->run = study::RunStudy(q);
    out->report = study::ComputeReport(out->run.info, out->run.rows, out->run.elasticities);
  } catch (const optimisation::Cancelled&) {
    interrupt.Rethrow();
    throw;
  } catch (const io::OverrideError&) {
    throw;
  } catch (const ConfigError& e) {
    throw ConfigError(Keywords(e.what()));
  }
  if (!out->run.warnings.empty()) {
    std::string w;
    for (const auto& s : out->run.warnings) w += (w.empty() ? "" : "\n") + ("some samples: " + s);
    PyErr_WarnEx(PyExc_RuntimeWarning, w.c_str(), 1);
  }
  return out;
}

// The CLI's files, read back as tables.
Table SummaryTable(const AssessRun& a) {
  return Table::FromCsv(study::SummaryCsv(a.run.info, a.report), {"metric", "unit", "method"}, {"samples"});
}
Table ExceedanceTable(const AssessRun& a) {
  return Table::FromCsv(study::ExceedanceCsv(a.run.info, a.report),
                        {"criterion", "standard", "metric", "unit", "std_error_method"},
                        {"samples", "exceeded", "v_w95_over_samples_exceeds"});
}
Table RankingTable(const AssessRun& a) {
  return Table::FromCsv(study::RankingCsv(a.report), {"metric", "input", "note", "first_order_note"},
                        {"rank", "valid", "first_order_rank"});
}
Table SamplesTable(const AssessRun& a) {
  std::vector<std::string> integers{"sample_index"};
  for (const auto& c : a.run.info.criteria) integers.push_back(c + ":exceeded");
  return Table::FromCsv(study::SamplesCsv(a.run.info, a.run.rows), {}, integers);
}
Table ElasticitiesTable(const AssessRun& a) {
  return Table::FromCsv(study::ElasticitiesCsv(a.run.elasticities), {"metric", "unit", "input", "note"}, {});
}
Table TableNamed(const AssessRun& a, const std::string& name) {
  if (name == "summary") return SummaryTable(a);
  if (name == "exceedance") return ExceedanceTable(a);
  if (name == "ranking") return RankingTable(a);
  if (name == "samples") return SamplesTable(a);
  if (name == "elasticities") {
    if (!a.run.elasticities.present) throw ConfigError("table 'elasticities': the study ran with elasticities=False");
    return ElasticitiesTable(a);
  }
  throw ConfigError("table '" + name +
                    "' is not one of the accepted values: summary, exceedance, ranking, samples, elasticities");
}

}  // namespace

void RegisterAssess(py::module_& m) {
  py::class_<AssessRun, std::shared_ptr<AssessRun>>(
      m, "AssessResult",
      "What `railvib assess` reports: per metric and distance the mean, sd and percentiles over the samples (and "
      "the first-order estimate from the elasticities at the inputs' means), per criterion the probability of "
      "exceedance with its sampling error, the inputs ranked by share of the variance (SRC² and first-order "
      "shares), and every sample's inputs and metrics. The tables are the CLI's CSV files (docs/output-formats.md) "
      "as {column: numpy array or list of str}.")
      .def_property_readonly(
          "summary", [](const AssessRun& a) { return SummaryTable(a).Columns(); },
          "summary.csv: one row per distance and metric (distance_m, metric, unit, samples, mean_in_unit, "
          "std_in_unit, p05/p50/p95_in_unit, min/max_in_unit, mean_plus_1_8_std_in_unit, at_input_means_in_unit, "
          "first_order_std_in_unit)")
      .def_property_readonly(
          "exceedance", [](const AssessRun& a) { return ExceedanceTable(a).Columns(); },
          "exceedance.csv: one row per distance and criterion (probability, std_error, exceeded, samples, limits)")
      .def_property_readonly(
          "ranking", [](const AssessRun& a) { return RankingTable(a).Columns(); },
          "ranking.csv: one row per distance, metric and input (src, share_of_variance, r_squared, "
          "elasticity_at_mean_dlny_dlnx, input_cov_sd_per_mean, first_order_share_of_variance, first_order_rank)")
      .def_property_readonly(
          "samples", [](const AssessRun& a) { return SamplesTable(a).Columns(); },
          "samples.csv: one row per sample and distance (sample_index, distance_m, each input by its key, "
          "soil_scale, ppv_m_per_s, ppv_per_axle_load_m_per_s_per_n, v_w_max_m_per_s, kb_fmax_m_per_s, l_v_vdb, "
          "per criterion <criterion>:value_*, :limit_*, :exceeded)")
      .def_property_readonly(
          "elasticities",
          [](const AssessRun& a) -> py::object {
            if (!a.run.elasticities.present) return py::none();
            return ElasticitiesTable(a).Columns();
          },
          "elasticities.csv (None with elasticities=False): the elasticity of each metric to each input at the "
          "inputs' means")
      .def(
          "to_json",
          [](const AssessRun& a) {
            return py::module_::import("json").attr("loads")(study::StudyJson(a.run.info, a.report, &a.run));
          },
          "the dict of `railvib assess --json`")
      .def(
          "to_records", [](const AssessRun& a, const std::string& table) { return TableNamed(a, table).Records(); },
          py::arg("table") = "summary",
          "a table's rows as dicts: summary, exceedance, ranking, samples or elasticities")
      .def(
          "to_dataframe", [](const AssessRun& a, const std::string& table) { return TableNamed(a, table).DataFrame(); },
          py::arg("table") = "summary", "to_records(table) as a pandas.DataFrame")
      .def_property_readonly("inputs", [](const AssessRun& a) { return a.run.info.inputs; }, "the input keys, in order")
      .def_property_readonly("seconds", [](const AssessRun& a) { return a.run.seconds; }, "wall time of the runs [s]")
      .def_property_readonly("distinct_sites", [](const AssessRun& a) { return a.run.stats.num_sites; })
      .def("__repr__", [](const AssessRun& a) {
        return "<railvib.AssessResult " + a.run.info.vehicle + " on " + a.run.info.site + ": " +
               std::to_string(a.run.info.samples_total) + " samples (" + a.run.info.method + "), " +
               std::to_string(a.run.info.inputs.size()) + " inputs>";
      });

  m.def("assess", &Assess, py::arg("vehicle") = "thalys", py::arg("site") = "mevergnies", py::kw_only(),
        py::arg("uncertainty") = py::none(), py::arg("samples") = 100, py::arg("method") = "lhs",
        py::arg("sample_seed") = 1, py::arg("speed_m_per_s") = py::none(),
        py::arg("distances_m") = std::vector<double>{10.0, 20.0}, py::arg("assess") = py::none(),
        py::arg("criteria") = py::none(), py::arg("passages") = py::none(), py::arg("excitation") = "full",
        py::arg("seed") = 1, py::arg("set_vehicle") = py::none(), py::arg("set_site") = py::none(),
        py::arg("screening") = py::none(), py::arg("screening_overrides") = py::none(), py::arg("threads") = 0,
        py::arg("elasticities") = true, py::arg("preset_uncertainty") = true, py::arg("cache_every_site") = false,
        py::arg("soil_similarity") = true,
        "`railvib assess`: a Monte Carlo ('mc') or Latin-hypercube ('lhs') study of the screening over uncertain "
        "inputs, with the CLI's code and numbers (study/assess_study.hpp).\n\n"
        "vehicle, site: preset names or paths (their [uncertainty] sections are inputs unless "
        "preset_uncertainty=False), or a railvib.Vehicle / railvib.Site (parameters only).\n"
        "uncertainty: a built-in uncertainty preset name or a .toml path (the CLI's --uncertainty), added to the "
        "presets' sections; a key in both is a railvib.ConfigError.\n"
        "samples: N; method: 'mc' | 'lhs'; sample_seed: the design's seed; seed: the unevenness seed when no "
        "input varies it.\n"
        "speed_m_per_s [m/s] (default 150 km/h, the CLI's), distances_m [m].\n"
        "assess: criteria specs (a list or comma-separated, as --assess); criteria: criteria files; passages: "
        "DIN 4150-2's.\n"
        "set_vehicle, set_site: overrides (a dict or 'key=value' strings); screening, screening_overrides: the "
        "numerical settings (--screening, --set-screening).\n"
        "threads: workers (0: the hardware's); elasticities: run the first-order probes (1 + 2k runs); "
        "cache_every_site: as --cache-every-site; soil_similarity=False: as --no-soil-similarity.\n"
        "Releases the GIL; Ctrl-C is polled before every sample. Returns a railvib.AssessResult.");
}

}  // namespace railvib::python
