// railvib.sensitivity: `railvib sensitivity` (optimisation/sensitivity.hpp) on a cached
// Screening, with the CLI's options as keyword arguments, its --json as a dict and its
// elasticities.csv as records.
#include <chrono>
#include <cmath>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "common.hpp"
#include "presets.hpp"
#include "railvib/core/error.hpp"
#include "railvib/optimisation/sensitivity.hpp"
#include "railvib/optimisation/suspension_tuning.hpp"
#include "screening_access.hpp"

namespace railvib::python {

namespace {

namespace opt = optimisation;

double DbPerDoubling(double elasticity) { return 20.0 * std::log10(2.0) * elasticity; }  // src/cli/tuning_cli.cpp

struct SensitivityRun {
  opt::SensitivityResult result;
  opt::SensitivitySetup setup;
  std::string vehicle, site;
  double seconds = 0.0;
};

// A list argument given as a list of names or as the CLI's comma-separated text.
std::vector<std::string> NamesArg(py::handle v) {
  std::vector<std::string> out;
  auto split = [&out](const std::string& text) {
    std::size_t start = 0;
    while (start <= text.size()) {
      const auto comma = text.find(',', start);
      const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (!item.empty()) out.push_back(item);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  };
  if (v.is_none()) return out;
  if (py::isinstance<py::str>(v)) split(v.cast<std::string>());
  else
    for (py::handle item : py::iter(v)) out.push_back(py::str(item));
  return out;
}

std::shared_ptr<SensitivityRun> Sensitivity(py::handle vehicle_arg, py::handle site_arg, py::handle speeds,
                                            py::handle distances, py::handle seeds_arg, py::handle params_arg,
                                            py::handle types_arg, py::handle track_params_arg,
                                            py::handle indicators_arg, py::handle bands, const std::string& excitation,
                                            double step, bool absolute, py::handle screening_preset,
                                            py::handle screening_overrides) {
  auto out = std::make_shared<SensitivityRun>();
  const auto vehicle_obj = VehicleObject(vehicle_arg);
  vehicle_obj->Validate();
  const vehicle::VehicleParams vehicle = vehicle_obj->params;
  ScreeningRef screen = ScreeningOf(site_arg, screening_preset, screening_overrides);
  out->vehicle = vehicle.name;
  out->site = screen->site().name;

  // The options of `railvib sensitivity` (src/cli/cmd_sensitivity.cpp RunSensitivity).
  opt::SensitivitySetup& s = out->setup;
  s.speeds = NumbersArg("speeds_m_per_s", speeds);
  CheckPositive("speeds_m_per_s", s.speeds);
  s.distances = NumbersArg("distances_m", distances);
  CheckPositive("distances_m", s.distances);
  s.seeds.clear();
  for (py::handle k : py::iter(seeds_arg)) s.seeds.push_back(SeedArg("seeds", k));
  if (s.seeds.empty()) throw ConfigError("seeds: give at least one seed");
  s.excitation = screening::ParseExcitation(excitation);
  s.band_range = BandRangeArg("bands", bands);
  s.log_step = step;
  s.per_axle_load = !absolute;
  const auto indicators = NamesArg(indicators_arg);
  if (!(indicators.size() == 1 && indicators.front() == "all"))
    for (const auto& name : indicators) s.indicators.push_back(screening::ParseIndicator(name));
  const auto param_names = NamesArg(params_arg);
  std::vector<opt::SuspensionParameter> params;
  if (param_names.size() == 1 && param_names.front() == "all") params = opt::AllSuspensionParameters();
  else if (!(param_names.size() == 1 && param_names.front() == "none"))
    for (const auto& name : param_names) params.push_back(opt::ParseSuspensionParameter(name));
  const auto type_names = NamesArg(types_arg);
  std::vector<int> types;
  if (type_names.size() == 1 && type_names.front() == "all") {
    for (int t = 0; t < static_cast<int>(vehicle.bogie_types.size()); ++t) types.push_back(t);
  } else {
    for (const auto& name : type_names) {
      int found = -1;
      for (int t = 0; t < static_cast<int>(vehicle.bogie_types.size()); ++t)
        if (vehicle.bogie_types[static_cast<std::size_t>(t)].name == name) found = t;
      if (found < 0) {
        std::string names;
        for (const auto& bt : vehicle.bogie_types) names += (names.empty() ? "" : ", ") + bt.name;
        throw ConfigError("types: vehicle '" + vehicle.name + "' has no bogie type '" + name + "' (it has " + names +
                          ")");
      }
      types.push_back(found);
    }
  }
  for (int t : types)
    for (auto q : params) s.vehicle_parameters.push_back({t, q});
  s.all_vehicle_parameters = false;
  for (const auto& name : NamesArg(track_params_arg)) s.track_parameters.push_back(opt::ParseTrackParameter(name));
  if (s.vehicle_parameters.empty() && s.track_parameters.empty())
    throw ConfigError("params 'none' and no track_params: nothing to differentiate");

  Interrupt interrupt;
  s.cancel = [&interrupt] { return interrupt.Poll(); };  // before every screening run
  try {
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    out->result = opt::ComputeSensitivities(*screen, vehicle, s);
    out->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } catch (const opt::Cancelled&) {
    interrupt.Rethrow();
    throw;
  }
  s.cancel = nullptr;
  return out;
}

// `railvib sensitivity --json` (src/cli/cmd_sensitivity.cpp), key by key.
py::dict JsonDict(const SensitivityRun& run) {
  const auto& r = run.result;
  const auto& s = run.setup;
  py::dict j;
  j["vehicle"] = run.vehicle;
  j["site"] = run.site;
  j["excitation"] = screening::ExcitationName(s.excitation);
  j["step_ln_p"] = s.log_step;
  j["per_axle_load"] = r.per_axle_load;
  j["band_lowest_hz"] = s.band_range.lowest;
  j["band_highest_hz"] = s.band_range.highest;
  py::list seeds;
  for (auto k : r.seeds) seeds.append(static_cast<long long>(k));
  j["seeds"] = seeds;
  j["screening_runs"] = r.num_screening_runs;
  j["site_rebuilds"] = r.num_site_rebuilds;
  j["seconds"] = run.seconds;
  py::list inds;
  for (auto ind : r.indicators) {
    py::dict d;
    d["indicator"] = screening::IndicatorName(ind);
    d["ranking"] = opt::RankParameters(r, ind);
    py::list es;
    for (const auto& e : r.entries) {
      if (e.indicator != ind) continue;
      py::dict x;
      x["parameter"] = e.parameter;
      x["bogie_type"] = e.track ? std::string("track") : e.bogie_type;
      x["unit"] = e.unit;
      x["value"] = e.value;
      x["speed_m_per_s"] = e.speed;
      x["distance_m"] = e.distance;
      x["level_mean"] = e.level_mean;
      x["level_std"] = e.level_std;
      x["elasticity_mean"] = e.mean;
      x["elasticity_std"] = e.std_dev;
      x["elasticity_std_error"] = e.std_error;
      x["elasticity_per_seed"] = e.per_seed;
      x["level_change_per_doubling_db"] = DbPerDoubling(e.mean);
      x["no_effect"] = e.no_effect;
      es.append(x);
    }
    d["elasticities"] = es;
    inds.append(d);
  }
  j["indicators"] = inds;
  return j;
}

// elasticities.csv of `railvib sensitivity --out` (src/cli/cmd_sensitivity.cpp WriteCsv).
Table CsvTable(const SensitivityRun& run) {
  const auto& r = run.result;
  const auto& s = run.setup;
  Table t;
  const auto vehicle = t.AddText("vehicle"), site = t.AddText("site"), excitation = t.AddText("excitation"),
             indicator = t.AddText("indicator");
  const auto per_n_col = t.AddNumbers("indicator_per_axle_load", true);
  const auto bogie_type = t.AddText("bogie_type"), parameter = t.AddText("parameter"),
             unit = t.AddText("parameter_si_unit");
  const auto value = t.AddNumbers("parameter_value_si"), speed = t.AddNumbers("speed_m_per_s"),
             distance = t.AddNumbers("distance_m");
  const auto level_unit = t.AddText("level_si_unit");
  const auto level_mean = t.AddNumbers("level_mean_si"), level_std = t.AddNumbers("level_std_si"),
             mean = t.AddNumbers("elasticity_mean"), sd = t.AddNumbers("elasticity_std"),
             se = t.AddNumbers("elasticity_std_error"), db = t.AddNumbers("level_change_per_doubling_db"),
             no_effect = t.AddNumbers("no_effect", true), step = t.AddNumbers("step_ln_p");
  std::vector<std::size_t> per_seed;
  for (auto k : r.seeds) per_seed.push_back(t.AddNumbers("elasticity_seed_" + std::to_string(k)));
  for (const auto& e : r.entries) {
    const bool per_n = r.per_axle_load && screening::IndicatorPerAxleLoad(e.indicator);
    t.Texts(vehicle).push_back(run.vehicle);
    t.Texts(site).push_back(run.site);
    t.Texts(excitation).push_back(screening::ExcitationName(s.excitation));
    t.Texts(indicator).push_back(screening::IndicatorName(e.indicator));
    t.Numbers(per_n_col).push_back(per_n ? 1.0 : 0.0);
    t.Texts(bogie_type).push_back(e.track ? std::string("track") : e.bogie_type);
    t.Texts(parameter).push_back(e.parameter);
    t.Texts(unit).push_back(e.unit);
    t.Numbers(value).push_back(e.value);
    t.Numbers(speed).push_back(e.speed);
    t.Numbers(distance).push_back(e.distance);
    t.Texts(level_unit).push_back(per_n ? std::string("m/s/N") : std::string(screening::IndicatorUnit(e.indicator)));
    t.Numbers(level_mean).push_back(e.level_mean);
    t.Numbers(level_std).push_back(e.level_std);
    t.Numbers(mean).push_back(e.mean);
    t.Numbers(sd).push_back(e.std_dev);
    t.Numbers(se).push_back(e.std_error);
    t.Numbers(db).push_back(DbPerDoubling(e.mean));
    t.Numbers(no_effect).push_back(e.no_effect ? 1.0 : 0.0);
    t.Numbers(step).push_back(s.log_step);
    for (std::size_t k = 0; k < per_seed.size(); ++k)
      t.Numbers(per_seed[k]).push_back(k < e.per_seed.size() ? e.per_seed[k] : std::nan(""));
  }
  return t;
}

}  // namespace

void RegisterSensitivity(py::module_& m) {
  py::class_<SensitivityRun, std::shared_ptr<SensitivityRun>>(
      m, "SensitivityResult",
      "What `railvib sensitivity` reports: elasticities e = d ln L / d ln p of the screening's indicators, per "
      "parameter, indicator, speed and distance, with their spread over the seeds.")
      .def_property_readonly("summary", &JsonDict, "the dict of `railvib sensitivity --json`")
      .def(
          "ranking",
          [](const SensitivityRun& r, const std::string& indicator) {
            return opt::RankParameters(r.result, screening::ParseIndicator(indicator));
          },
          py::arg("indicator") = "band-max",
          "parameter labels ('k1 (standard)', 'k_p (track)') ranked by their largest |elasticity| for `indicator`")
      .def_property_readonly(
          "indicators",
          [](const SensitivityRun& r) {
            std::vector<std::string> v;
            for (auto i : r.result.indicators) v.push_back(screening::IndicatorName(i));
            return v;
          })
      .def_property_readonly("screening_runs", [](const SensitivityRun& r) { return r.result.num_screening_runs; })
      .def_property_readonly("site_rebuilds", [](const SensitivityRun& r) { return r.result.num_site_rebuilds; })
      .def_property_readonly("seconds", [](const SensitivityRun& r) { return r.seconds; }, "wall time [s]")
      .def(
          "to_records", [](const SensitivityRun& r) { return CsvTable(r).Records(); },
          "the rows of the CLI's elasticities.csv (one per parameter, indicator, speed and distance; SI units: "
          "speed_m_per_s, distance_m, parameter_value_si, level_mean_si; elasticity_seed_<k> per seed)")
      .def(
          "to_dataframe", [](const SensitivityRun& r) { return CsvTable(r).DataFrame(); },
          "to_records() as a pandas.DataFrame")
      .def("__repr__", [](const SensitivityRun& r) {
        return "<railvib.SensitivityResult " + r.vehicle + ": " + std::to_string(r.result.entries.size()) +
               " elasticities, " + std::to_string(r.result.num_screening_runs) + " screening runs>";
      });

  m.def("sensitivity", &Sensitivity, py::arg("vehicle") = "thalys", py::arg("site") = "mevergnies", py::kw_only(),
        py::arg("speeds_m_per_s") = std::vector<double>{100.0 / 3.6, 150.0 / 3.6},
        py::arg("distances_m") = std::vector<double>{10.0, 20.0}, py::arg("seeds") = std::vector<int>{1, 2, 3},
        py::arg("params") = "all", py::arg("types") = "all", py::arg("track_params") = py::none(),
        py::arg("indicators") = "all", py::arg("bands") = "8:80", py::arg("excitation") = "full",
        py::arg("step") = opt::kDefaultSensitivityStep, py::arg("absolute") = false,
        py::arg("screening") = py::none(), py::arg("screening_overrides") = py::none(),
        "`railvib sensitivity`: elasticities e = d ln L / d ln p of the screening's indicators L by central "
        "differences p e^{+-step} with the same seeds at both ends (optimisation/sensitivity.hpp); a doubling of p "
        "changes the level by 6.02 e dB.\n\n"
        "site: a railvib.Screening (its caches are reused and kept), a railvib.Site, or a preset name or path.\n"
        "screening, screening_overrides: the numerical settings of a new Screening of the site, as "
        "railvib.Screening takes them (the CLI's --screening and --set-screening).\n"
        "speeds_m_per_s [m/s], distances_m [m], seeds: unevenness seeds.\n"
        "params: 'all', 'none', or names of m_c, m_b, I_b, m_w, k1, d1, k2, d2, R_w (a list or comma-separated); "
        "types: 'all' or bogie type names whose parameters vary; track_params: k_p, d_p, m_s, k_b, d_b (each "
        "rebuilds the site's tables: seconds per speed).\n"
        "indicators: 'all' or names (band-max, dynamic-share, kbf, vdb, running-rms, ppv, pnorm); bands: "
        "'LOWEST:HIGHEST' or (lowest, highest) nominal centres [Hz] of band-max. step: h in (0, 0.2]. absolute: "
        "elasticities of L itself, not of L per axle load N.\n"
                "Releases the GIL; Ctrl-C is polled before every screening run (milliseconds apart on a warm Screening). "
        "Returns a railvib.SensitivityResult.");
}

}  // namespace railvib::python
