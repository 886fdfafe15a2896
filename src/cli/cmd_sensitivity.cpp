// railvib sensitivity: which vehicle parameter moves which vibration indicator, and
// by how much (issue 13; optimisation/sensitivity.hpp for the method, the step and
// the round-off floor; screening/receiver_levels.hpp for the indicators).
//
//   railvib sensitivity                                    # Thalys, every parameter, 100/150 km/h, 10/20 m
//   railvib sensitivity --vehicle freight --indicators band-max,kbf --out sens_freight
//   railvib sensitivity --params k1,d1,m_w --track-params k_p --speeds 150 --json
//   railvib sensitivity --excitation axle-loads --indicators ppv     # masses only act through N
//
// Prints, per indicator, the parameters ranked by their largest |elasticity| over
// the speeds and distances (the first thing to read), each elasticity as mean +- sd
// over the seeds, and the level change of a doubling in dB. --out writes
// elasticities.csv (one row per parameter, indicator, speed and distance, with the
// per-seed values), and tornado_<indicator>.png (the ranked bars with their seed
// spread, one panel per speed and distance).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <utility>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/io/plot.hpp"
#include "railvib/io/toml_archive.hpp"
#include "railvib/optimisation/sensitivity.hpp"
#include "tuning_cli.hpp"

namespace railvib::cli {
namespace {

namespace opt = optimisation;

struct SensitivityOptions {
  CaseOptions c;
  ScreeningOptions screening_settings;
  std::string speeds_kmh{"100,150"};
  std::string distances{"10,20"};
  std::string seeds{"1,2,3"};
  std::string params{"all"};
  std::string types{"all"};
  std::string track_params;
  std::string indicators{"all"};
  std::string bands{"8:80"};
  std::string excitation{"full"};
  double step = opt::kDefaultSensitivityStep;
  bool absolute = false;
  std::string out;
  bool force = false;
  bool json = false;
};

std::string IndicatorLabel(screening::Indicator i, bool per_n, const screening::BandRange& r) {
  std::string s = screening::IndicatorName(i);
  if (per_n && screening::IndicatorPerAxleLoad(i)) s += "/N";
  if (i == screening::Indicator::kBandMax) {
    char buf[96];
    std::snprintf(buf, sizeof buf, " (largest one-third octave band %g-%g Hz)", r.lowest, r.highest);
    s += buf;
  }
  if (i == screening::Indicator::kDynamicShare) s += " (rms ratio of dynamic to axle-load response, all bands)";
  return s;
}

std::string Value(double v, const std::string& unit) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g %s", v, unit.c_str());
  return buf;
}

std::string CaseLabel(double speed, double distance) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.0f km/h %g m", units::MpsToKmh(speed), distance);
  return buf;
}

// Entries of one indicator, by parameter label and then (speed, distance) in order.
std::map<std::string, std::vector<const opt::Elasticity*>> ByParameter(const opt::SensitivityResult& r,
                                                                       screening::Indicator i) {
  std::map<std::string, std::vector<const opt::Elasticity*>> m;
  for (const auto& e : r.entries)
    if (e.indicator == i) m[opt::ParameterLabel(e)].push_back(&e);
  return m;
}

void PrintTable(const opt::SensitivityResult& r, const opt::SensitivitySetup& s, std::ostream& out) {
  for (auto ind : r.indicators) {
    const auto by = ByParameter(r, ind);
    const auto ranking = opt::RankParameters(r, ind);
    out << "\n" << IndicatorLabel(ind, r.per_axle_load, s.band_range) << "\n";
    char line[512];
    std::snprintf(line, sizeof line, "%4s  %-22s %-20s", "rank", "parameter", "value");
    out << line;
    for (double v : s.speeds)
      for (double d : s.distances) {
        std::snprintf(line, sizeof line, " %17s", CaseLabel(v, d).c_str());
        out << line;
      }
    out << "   dB per doubling (largest)\n";
    int rank = 0;
    for (const auto& label : ranking) {
      const auto& es = by.at(label);
      std::snprintf(line, sizeof line, "%4d  %-22s %-20s", ++rank, label.c_str(),
                    Value(es.front()->value, es.front()->unit).c_str());
      out << line;
      double largest = 0.0;
      for (const auto* e : es) {
        if (e->no_effect) std::snprintf(line, sizeof line, " %17s", "0 (no effect)");
        else std::snprintf(line, sizeof line, " %+8.3f +- %6.3f", e->mean, e->std_dev);
        out << line;
        if (std::abs(e->mean) > std::abs(largest)) largest = e->mean;
      }
      std::snprintf(line, sizeof line, "   %+.2f dB\n", DbPerDoubling(largest));
      out << line;
    }
  }
}

void WriteCsv(const opt::SensitivityResult& r, const opt::SensitivitySetup& s, const std::string& vehicle,
              const std::string& site, const std::filesystem::path& path) {
  std::vector<std::string> columns{"vehicle", "site", "excitation", "indicator", "indicator_per_axle_load",
                                   "bogie_type", "parameter", "parameter_si_unit", "parameter_value_si",
                                   "speed_m_per_s", "distance_m", "level_si_unit", "level_mean_si", "level_std_si",
                                   "elasticity_mean", "elasticity_std", "elasticity_std_error",
                                   "level_change_per_doubling_db", "no_effect", "step_ln_p"};
  for (auto seed : r.seeds) columns.push_back("elasticity_seed_" + std::to_string(seed));
  io::CsvTable t(columns);
  for (const auto& e : r.entries) {
    const bool per_n = r.per_axle_load && screening::IndicatorPerAxleLoad(e.indicator);
    std::vector<io::CsvTable::Cell> row{vehicle,
                                        site,
                                        screening::ExcitationName(s.excitation),
                                        screening::IndicatorName(e.indicator),
                                        per_n ? 1.0 : 0.0,
                                        e.track ? std::string("track") : e.bogie_type,
                                        e.parameter,
                                        e.unit,
                                        e.value,
                                        e.speed,
                                        e.distance,
                                        per_n ? std::string("m/s/N") : std::string(screening::IndicatorUnit(e.indicator)),
                                        e.level_mean,
                                        e.level_std,
                                        e.mean,
                                        e.std_dev,
                                        e.std_error,
                                        DbPerDoubling(e.mean),
                                        e.no_effect ? 1.0 : 0.0,
                                        s.log_step};
    for (double x : e.per_seed) row.push_back(x);
    t.AddRow(std::move(row));
  }
  t.Write(path);
}

// Tornado plot: one panel per (speed, distance), the parameters ranked for this
// indicator from the top, a bar from 0 to the mean elasticity and a thin line over
// mean +- sd (the seed spread).
void PlotTornado(const opt::SensitivityResult& r, const opt::SensitivitySetup& s, screening::Indicator ind,
                 const std::string& vehicle, const std::filesystem::path& path) {
  const auto by = ByParameter(r, ind);
  const auto ranking = opt::RankParameters(r, ind);
  const double n = static_cast<double>(ranking.size());
  io::Figure fig;
  fig.title = "sensitivity of " + IndicatorLabel(ind, r.per_axle_load, s.band_range) + ": " + vehicle;
  std::size_t col = 0;
  for (double v : s.speeds)
    for (double d : s.distances) {
      io::PlotPanel p;
      p.title = CaseLabel(v, d) + " (bars: mean over seeds; lines: +- sd)";
      p.x_axis = {"elasticity d ln L / d ln p [-] (a doubling: 6.02 x this in dB)", false, {}, {}};
      p.y_axis = {"", false, 0.3, n + 0.7};
      p.legend = false;
      io::PlotSeries bars{"mean", {}, {}, io::PlotStyle::kHorizontalBars, 1.0};
      io::PlotSeries spread{"sd", {}, {}, io::PlotStyle::kLines, 2.0};
      for (std::size_t k = 0; k < ranking.size(); ++k) {
        const auto* e = by.at(ranking[k])[col];
        const double y = n - static_cast<double>(k);  // the largest at the top
        p.y_axis.ticks.push_back({y, ranking[k]});
        bars.x.push_back(e->mean);
        bars.y.push_back(y);
        spread.x.insert(spread.x.end(), {e->mean - e->std_dev, e->mean + e->std_dev, std::nan("")});
        spread.y.insert(spread.y.end(), {y, y, std::nan("")});
      }
      p.series = {bars, spread};
      p.markers = {{0.0, ""}};
      fig.panels.push_back(p);
      ++col;
    }
  fig.panel_height_px = 60 + 28 * static_cast<int>(ranking.size());
  io::RenderFigure(fig, path);
}

// The bogie types named by --types (indices into the vehicle's bogie_types), or all.
std::vector<int> BogieTypesOf(const std::string& names_arg, const io::VehicleParams& vehicle) {
  std::vector<int> types;
  if (names_arg == "all") {
    for (int t = 0; t < static_cast<int>(vehicle.bogie_types.size()); ++t) types.push_back(t);
  } else {
    for (const auto& name : SplitNonEmpty(names_arg, ',')) {
      int found = -1;
      for (int t = 0; t < static_cast<int>(vehicle.bogie_types.size()); ++t)
        if (vehicle.bogie_types[static_cast<std::size_t>(t)].name == name) found = t;
      if (found < 0) {
        std::string names;
        for (const auto& bt : vehicle.bogie_types) names += (names.empty() ? "" : ", ") + bt.name;
        throw ConfigError("--types: vehicle '" + vehicle.name + "' has no bogie type '" + name + "' (it has " +
                          names + ")");
      }
      types.push_back(found);
    }
  }
  return types;
}

// The sensitivity setup of the options: speeds, distances, seeds, indicators, and the
// parameters to differentiate (every bogie type's or those of --types, and the track's).
opt::SensitivitySetup SetupOf(const SensitivityOptions& o, const io::VehicleParams& vehicle) {
  opt::SensitivitySetup s;
  for (double v : ParsePositiveList("--speeds", o.speeds_kmh)) s.speeds.push_back(units::KmhToMps(v));
  s.distances = ParsePositiveList("--distances", o.distances);
  s.seeds = ParseSeeds("--seeds", o.seeds);
  s.excitation = screening::ParseExcitation(o.excitation);
  s.band_range = ParseBandRange("--bands", o.bands);
  s.log_step = o.step;
  s.per_axle_load = !o.absolute;
  if (o.indicators != "all")
    for (const auto& name : SplitNonEmpty(o.indicators, ',')) s.indicators.push_back(screening::ParseIndicator(name));
  std::vector<opt::SuspensionParameter> params;
  if (o.params == "all") params = opt::AllSuspensionParameters();
  else if (o.params != "none")
    for (const auto& name : SplitNonEmpty(o.params, ',')) params.push_back(opt::ParseSuspensionParameter(name));
  const std::vector<int> types = BogieTypesOf(o.types, vehicle);
  for (int t : types)
    for (auto q : params) s.vehicle_parameters.push_back({t, q});
  s.all_vehicle_parameters = false;
  for (const auto& name : SplitNonEmpty(o.track_params, ',')) s.track_parameters.push_back(opt::ParseTrackParameter(name));
  if (s.vehicle_parameters.empty() && s.track_parameters.empty())
    throw ConfigError("--params none and no --track-params: nothing to differentiate");
  return s;
}

// --json: the elasticities per indicator, with their ranking, on stdout.
void PrintSensitivityJson(const opt::SensitivityResult& r, const opt::SensitivitySetup& s,
                          const std::string& vehicle, const std::string& site, double seconds) {
  io::JsonWriter j;
  j.BeginObject().Field("vehicle", vehicle).Field("site", site);
  j.Field("excitation", screening::ExcitationName(s.excitation)).Field("step_ln_p", s.log_step);
  j.FieldBool("per_axle_load", r.per_axle_load);
  j.Field("band_lowest_hz", s.band_range.lowest).Field("band_highest_hz", s.band_range.highest);
  j.Key("seeds").BeginArray();
  for (auto k : r.seeds) j.Integer(static_cast<long long>(k));
  j.EndArray();
  j.Key("screening_runs").Integer(r.num_screening_runs).Key("site_rebuilds").Integer(r.num_site_rebuilds);
  j.Field("seconds", seconds);
  j.Key("indicators").BeginArray();
  for (auto ind : r.indicators) {
    j.BeginObject().Field("indicator", screening::IndicatorName(ind));
    j.Key("ranking").BeginArray();
    for (const auto& label : opt::RankParameters(r, ind)) j.String(label);
    j.EndArray();
    j.Key("elasticities").BeginArray();
    for (const auto& e : r.entries) {
      if (e.indicator != ind) continue;
      j.BeginObject()
          .Field("parameter", e.parameter)
          .Field("bogie_type", e.track ? std::string("track") : e.bogie_type)
          .Field("unit", e.unit)
          .Field("value", e.value)
          .Field("speed_m_per_s", e.speed)
          .Field("distance_m", e.distance)
          .Field("level_mean", e.level_mean)
          .Field("level_std", e.level_std)
          .Field("elasticity_mean", e.mean)
          .Field("elasticity_std", e.std_dev)
          .Field("elasticity_std_error", e.std_error)
          .Field("elasticity_per_seed", e.per_seed)
          .Field("level_change_per_doubling_db", DbPerDoubling(e.mean))
          .FieldBool("no_effect", e.no_effect)
          .EndObject();
    }
    j.EndArray().EndObject();
  }
  j.EndArray().EndObject();
  std::cout << j.str();
}

// The ranked table, the run counts and the files written.
void PrintSensitivityTable(const SensitivityOptions& o, const opt::SensitivityResult& r,
                           const opt::SensitivitySetup& s, const io::VehicleParams& vehicle,
                           const io::SiteParams& site, double seconds) {
  std::cout << CaseHeader(vehicle, site) << "\n";
  std::printf("elasticities e = d ln L / d ln p by central differences of the screening (p e^{+-%g}, about +-%.0f%%), "
              "excitation %s; mean +- sd over seeds",
              s.log_step, 100.0 * s.log_step, screening::ExcitationName(s.excitation));
  for (auto k : r.seeds) std::printf(" %llu", static_cast<unsigned long long>(k));
  std::printf("\nL/N: the m/s indicators per static axle load N (m_c, m_b, m_w also change N; --absolute for L "
              "itself); a doubling of p changes the level by 6.02 e dB\n");
  PrintTable(r, s, std::cout);
  std::printf("\n%d screening runs%s, %.2f s\n", r.num_screening_runs,
              r.num_site_rebuilds ? (", " + std::to_string(r.num_site_rebuilds) +
                                     " site rebuilds for the track parameters (each a new Screening: slow)")
                                        .c_str()
                                  : "",
              seconds);
  if (!o.out.empty())
    std::printf("wrote %s/ (elasticities.csv, tornado_<indicator>.png)\n", o.out.c_str());
}

void RunSensitivity(const SensitivityOptions& o) {
  if (!o.out.empty()) PrepareOutputDir(o.out, o.force);
  const auto vehicle = io::LoadVehicle(o.c.vehicle, o.c.set_vehicle);
  const auto site = io::LoadSite(o.c.site, o.c.set_site);
  screening::ScreeningSettings screening_settings = LoadScreeningOptions(o.screening_settings);
  const opt::SensitivitySetup s = SetupOf(o, vehicle);

  const auto t0 = std::chrono::steady_clock::now();
  const screening::Screening screen(site, std::move(screening_settings));
  const auto r = opt::ComputeSensitivities(screen, vehicle, s);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (!o.out.empty()) {
    namespace fs = std::filesystem;
    WriteCsv(r, s, vehicle.name, site.name, fs::path(o.out) / "elasticities.csv");
    for (auto ind : r.indicators)
      PlotTornado(r, s, ind, vehicle.name, fs::path(o.out) / ("tornado_" + std::string(screening::IndicatorName(ind)) + ".png"));
  }
  if (o.json) {
    PrintSensitivityJson(r, s, vehicle.name, site.name, seconds);
    return;
  }
  PrintSensitivityTable(o, r, s, vehicle, site, seconds);
}

}  // namespace

void RegisterSensitivity(CLI::App& app) {
  static SensitivityOptions o;
  auto* cmd = app.add_subcommand(
      "sensitivity",
      "elasticities d ln(indicator) / d ln(parameter) of the screening for every vehicle parameter of every bogie\n"
      "type (m_c, m_b, I_b, m_w, k1, d1, k2, d2, R_w; optionally track parameters), per speed, distance and\n"
      "indicator, with the spread over unevenness seeds; ranked table, JSON, CSV and tornado plots");
  AddVehicleOption(cmd, o.c);
  AddSiteOption(cmd, o.c);
  AddScreeningOptions(cmd, o.screening_settings);
  cmd->add_option("--speeds", o.speeds_kmh, "train speeds [km/h], comma-separated")->capture_default_str();
  cmd->add_option("--distances", o.distances, "receiver distances [m], comma-separated")->capture_default_str();
  cmd->add_option("--seeds", o.seeds, "unevenness seeds (the same at p e^h and p e^-h)")->capture_default_str();
  cmd->add_option("--params", o.params, "vehicle parameters: all, none, or a list of m_c,m_b,I_b,m_w,k1,d1,k2,d2,R_w")
      ->capture_default_str();
  cmd->add_option("--types", o.types, "bogie types (by name, comma-separated) whose parameters vary, or all")
      ->capture_default_str();
  cmd->add_option("--track-params", o.track_params,
                  "track parameters too: k_p,d_p,m_s,k_b,d_b (each needs two new site caches: seconds each)");
  cmd->add_option("--indicators", o.indicators,
                  "all, or a list of ppv,pnorm,running-rms,vdb,kbf,band-max,dynamic-share")
      ->capture_default_str();
  cmd->add_option("--bands", o.bands, "band range of band-max, LOWEST:HIGHEST nominal centres [Hz]")
      ->capture_default_str();
  cmd->add_option("--excitation", o.excitation, "full | smooth | axle-loads")
      ->check(CLI::IsMember({"axle-loads", "smooth", "full"}))
      ->capture_default_str();
  cmd->add_option("--step", o.step, "relative step h: p e^{+-h} (in (0, 0.2])")->capture_default_str();
  cmd->add_flag("--absolute", o.absolute, "elasticities of the levels themselves, not per axle load N");
  cmd->add_option("--out,-o", o.out, "output directory: elasticities.csv and tornado_<indicator>.png");
  cmd->add_flag("--force", o.force, "allow --out to overwrite an existing, non-empty directory");
  cmd->add_flag("--json", o.json, "print JSON instead of the table");
  cmd->callback([] { RunSensitivity(o); });
}

}  // namespace railvib::cli
