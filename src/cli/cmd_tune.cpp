// railvib tune: suspension tuning for low ground vibration (DESIGN.md
// "Optimisation (Ceres)"; the objective, constraints, significance and decisions are
// documented in optimisation/vehicle_tuning.hpp and optimisation/suspension_tuning.hpp,
// the indicators in screening/receiver_levels.hpp).
//
//   railvib tune                                   # Thalys, k1,d1,k2,d2 against the 8-80 Hz band maximum
//   railvib tune --vehicle freight --params k1,d1,m_w --distances 10,20 --verify --out tuned_freight
//   railvib tune --params k1,d1,k2,d2 --bounds k1=0.5e6:5e6,k2=0.3e6:2e6 --seeds 1,2,3 --out tuned
//   railvib tune --vehicle freight --params k1,d1 --scope first --indicator kbf
//
// Minimises sum_sd w_sd (q_sd / q_sd,start)^2 + penalties, q the mean over the seeds
// of the level indicator / N (default: band-max, the largest one-third octave band
// 8-80 Hz, by its smooth surrogate), over the chosen bogie parameters
// (log-parameters, bounds, Levenberg-Marquardt, central differences), on one cached
// Screening object, so each evaluation re-runs only the vehicle part. Prints the
// before/after table, the objective's elasticities at the start, the change with its
// 95 % interval over the seeds (paired), whether the ride constraints hold and
// whether Ceres converged. With --out writes the tuned preset (loads with `railvib
// preset check`), the table as CSV, the full Ceres report and before/after
// one-third octave spectra plots. With --verify the initial and the tuned vehicle
// also go through the time-domain verification (comparison/verification.hpp) at
// every speed and SEED, and the same interval is reported for the time domain.
//
// Exit status: 0 when the optimisation converged and the ride constraints hold at
// the optimum (within kRideConstraintTolerance); 1 otherwise (the report and files
// show what was reached; stderr says why); 2 for a usage or input error.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/study/run_output.hpp"
#include "railvib/study/tune_report.hpp"
#include "railvib/study/tuning_confirmation.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/parallel.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/io/plot.hpp"
#include "railvib/io/toml_archive.hpp"
#include "railvib/optimisation/vehicle_tuning.hpp"
#include "railvib/comparison/verification.hpp"
#include "tuning_cli.hpp"

namespace railvib::cli {
namespace {

namespace opt = optimisation;
using study::TuneFailures;
using study::TuneRow;

struct TuneOptions {
  CaseOptions c;
  ScreeningOptions screening_settings;
  SettingsOptions verification_settings;  // --verification, --set-verification (with --verify)
  std::string speeds_kmh{"100,150"};
  std::string distances{"10,20"};
  std::string params{"k1,d1,k2,d2"};
  std::string bounds;
  std::string weights;
  std::string seeds{"1,2,3"};
  std::string scope{"all"};
  std::string vehicle_class{"auto"};
  std::string car_body_hz;  // "lo:hi"
  double bogie_max_hz = std::nan("");
  double max_secondary_deflection = std::nan("");
  double penalty_weight = std::nan("");
  std::string indicator{"band-max"};
  std::string bands{"8:80"};
  std::string excitation{"full"};
  int max_iterations = opt::LogLeastSquaresSettings{}.max_iterations;
  double step = opt::kDefaultLogStep;
  std::string out;
  bool force = false;
  bool json = false;
  bool verbose = false;
  bool verify = false;
  bool quiet = false;
};

double ParseNumber(const std::string& option, const std::string& text) {
  const std::optional<double> v = io::ParseFiniteDouble(text);
  if (!v) throw ConfigError(option + ": '" + text + "' is not a number");
  return *v;
}

std::pair<double, double> ParseRange(const std::string& option, const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw ConfigError(option + " '" + text + "': expected LOWER:UPPER");
  const double lo = ParseNumber(option, text.substr(0, colon)), hi = ParseNumber(option, text.substr(colon + 1));
  if (!(lo > 0.0 && hi >= lo)) throw ConfigError(option + " '" + text + "': need 0 < LOWER <= UPPER");
  return {lo, hi};
}

std::string Change(double before, double after, bool db) {
  char buf[32];
  if (db) std::snprintf(buf, sizeof buf, "%+.2f dB", after - before);
  else if (before != 0.0) std::snprintf(buf, sizeof buf, "%+.1f%%", 100.0 * (after - before) / before);
  else buf[0] = '\0';
  return buf;
}

// One run per speed at the first seed, for the before/after spectra plots.
std::vector<screening::ScreeningResult> RunsForPlots(const screening::Screening& screen,
                                                     const vehicle::VehicleParams& v, const opt::TuningSetup& s) {
  std::vector<screening::ScreeningResult> out;
  for (double speed : s.speeds) {
    screening::ScreeningCase c;
    c.speed = speed;
    c.distances = s.distances;
    c.excitation = s.excitation;
    c.seed = s.seeds.front();
    c.track_spectra = false;
    out.push_back(screen.Run(v, c));
  }
  return out;
}

// Before/after pass-by band levels (the levels band-max takes its maximum of), one
// panel per distance, with the band range marked.
void PlotSpectra(const std::vector<screening::ScreeningResult>& before,
                 const std::vector<screening::ScreeningResult>& after, const vehicle::VehicleParams& v_before,
                 const vehicle::VehicleParams& v_after, const opt::TuningSetup& s, const std::string& dir) {
  io::Figure fig;
  fig.title = "one-third octave pass-by band levels before/after tuning (seed " + std::to_string(s.seeds.front()) +
              ", " + v_before.name + ")";
  for (std::size_t d = 0; d < s.distances.size(); ++d) {
    io::PlotPanel p;
    p.title = "d = " + io::FormatDouble(s.distances[d]) + " m";
    p.x_axis = {"one-third octave band centre [Hz]", true, {}, {}};
    p.y_axis = {"pass-by band level [dB re 1e-9 m/s]", false, {}, {}};
    p.markers = {{s.band_range.lowest, "band range"}, {s.band_range.highest, ""}};
    for (std::size_t k = 0; k < s.speeds.size(); ++k)
      for (int which = 0; which < 2; ++which) {
        const auto& res = which == 0 ? before[k] : after[k];
        const double tp = screening::PassageTime(which == 0 ? v_before : v_after, s.speeds[k]);
        const auto levels = screening::ComputeReceiverLevels(res, nullptr, tp, s.band_range);
        char title[96];
        std::snprintf(title, sizeof title, "%s %.0f km/h", which == 0 ? "before" : "after",
                      units::MpsToKmh(s.speeds[k]));
        io::PlotSeries series{title, {}, {}, which == 0 ? io::PlotStyle::kLinesPoints : io::PlotStyle::kLines, 1.5};
        for (std::size_t b = 0; b < res.bands.size(); ++b) {
          const double rms = levels[d].band_pass_by_rms(static_cast<Eigen::Index>(b));
          // An unresolved band (round-off, screening::BandResolved) is a gap in the line.
          const bool resolved = screening::BandResolved(rms, levels[d].ppv);
          series.x.push_back(res.bands[b].nominal);
          series.y.push_back(resolved ? units::Decibel(rms, units::kVelocityRefIso1683)
                                      : std::numeric_limits<double>::quiet_NaN());
        }
        p.series.push_back(series);
      }
    fig.panels.push_back(p);
  }
  fig.panel_height_px = 340;
  io::RenderFigure(fig, std::filesystem::path(dir) / "spectra_before_after.png");
}

void WritePaired(io::JsonWriter& j, const char* key, const opt::PairedChange& p) {
  j.Key(key)
      .BeginObject()
      .Key("num_seeds")
      .Integer(p.num_seeds)
      .Field("confidence", p.confidence)
      .Field("change_db", p.mean)
      .Field("std_error_db", p.std_error)
      .Field("ci_lower_db", p.ci_lower)
      .Field("ci_upper_db", p.ci_upper)
      .Field("seed_spread_db", p.seed_spread)
      .FieldBool("significant", p.significant)
      .FieldBool("exceeds_seed_spread", p.exceeds_seed_spread)
      .Field("verdict", p.verdict)
      .EndObject();
}

// Objective elasticities below this at the start: a doubling of every parameter
// moves the objective by less than 0.12 dB (6.02 x 0.02), which the seed-to-seed
// spread of a few seeds usually exceeds [-].
constexpr double kFlatObjectiveElasticity = 0.02;

// The tuning problem of the options: the setup (parameters, cases, indicator, ride
// constraints), the vehicle class, the bounds and the optimiser's options; checked
// before anything is computed.
struct TunePlan {
  opt::TuningSetup setup;
  opt::VehicleClass vclass{};
  std::vector<std::pair<double, double>> bounds;
  opt::LogLeastSquaresSettings lo;
};

TunePlan PlanTune(const TuneOptions& o, const io::VehicleParams& vehicle) {
  TunePlan p;
  opt::TuningSetup& setup = p.setup;
  for (const auto& name : SplitNonEmpty(o.params, ',')) setup.parameters.push_back(opt::ParseSuspensionParameter(name));
  if (o.scope != "all" && o.scope != "first")
    throw ConfigError("--scope '" + o.scope + "': accepted values are all, first");
  setup.scope = o.scope == "all" ? opt::BogieScope::kAll : opt::BogieScope::kFirst;
  for (double v : ParsePositiveList("--speed", o.speeds_kmh)) setup.speeds.push_back(units::KmhToMps(v));
  setup.distances = ParsePositiveList("--distances", o.distances);
  if (!o.weights.empty())
    for (const auto& w : SplitNonEmpty(o.weights, ',')) setup.weights.push_back(ParseNumber("--weights", w));
  setup.seeds = ParseSeeds("--seeds", o.seeds);
  setup.excitation = screening::ParseExcitation(o.excitation);
  setup.indicator = screening::ParseIndicator(o.indicator);
  // What the library refuses by its field (TuningSetup::parameters, ::excitation), here by
  // the flag (the speeds, distances and seeds parsers refuse an empty list themselves).
  if (setup.parameters.empty())
    throw ConfigError("--params '" + o.params + "': give at least one parameter to tune (k1,d1,k2,d2,m_w,m_b,I_b,m_c,R_w)");
  if (setup.indicator == screening::Indicator::kDynamicShare && setup.excitation == screening::Excitation::kAxleLoads)
    throw ConfigError("--indicator dynamic-share needs dynamic loads: --excitation full or smooth, not axle-loads");
  setup.band_range = ParseBandRange("--bands", o.bands);
  if (o.verify && setup.indicator == screening::Indicator::kDynamicShare)
    throw ConfigError("--verify: the dynamic-share indicator has no time-domain counterpart (the nonlinear run "
                      "has no separate axle-load part); verify another --indicator");
  opt::VehicleClass& vclass = p.vclass;
  vclass = opt::GuessVehicleClass(vehicle);
  if (o.vehicle_class == "passenger") vclass = opt::VehicleClass::kPassenger;
  else if (o.vehicle_class == "freight") vclass = opt::VehicleClass::kFreight;
  else if (o.vehicle_class != "auto")
    throw ConfigError("--class '" + o.vehicle_class + "': accepted values are auto, passenger, freight");
  setup.constraints = opt::DefaultRideConstraints(vclass);
  if (!o.car_body_hz.empty())
    std::tie(setup.constraints.car_body_min_freq, setup.constraints.car_body_max_freq) =
        ParseRange("--car-body-hz", o.car_body_hz);
  if (!std::isnan(o.bogie_max_hz)) setup.constraints.bogie_max_freq = o.bogie_max_hz;
  if (!std::isnan(o.max_secondary_deflection)) setup.constraints.max_secondary_deflection = o.max_secondary_deflection;
  if (!std::isnan(o.penalty_weight)) {
    if (!(o.penalty_weight >= 0.0)) throw ConfigError("--penalty-weight must be >= 0");
    setup.constraints.penalty_weight = o.penalty_weight;
  }
  if (o.max_iterations < 1) throw ConfigError("--max-iterations must be >= 1");

  std::vector<std::pair<double, double>>& bounds = p.bounds;
  bounds.assign(setup.parameters.size(), {0.0, 0.0});
  for (const auto& item : SplitNonEmpty(o.bounds, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw ConfigError("--bounds '" + item + "': expected NAME=LOWER:UPPER");
    const auto q = opt::ParseSuspensionParameter(item.substr(0, eq));
    std::size_t j = 0;
    while (j < setup.parameters.size() && setup.parameters[j] != q) ++j;
    if (j == setup.parameters.size())
      throw ConfigError("--bounds '" + item + "': " + item.substr(0, eq) + " is not in --params " + o.params);
    bounds[j] = ParseRange("--bounds " + item.substr(0, eq), item.substr(eq + 1));
  }

  opt::LogLeastSquaresSettings& lo = p.lo;
  lo.max_iterations = o.max_iterations;
  lo.log_step = o.step;
  lo.verbose = o.verbose;
  return p;
}

// A finished tuning run and what its report needs.
struct TuneRun {
  const TuneOptions& o;
  const io::VehicleParams& vehicle;
  const io::SiteParams& site;
  const opt::TuningSetup& setup;  ///< with the weights filled in
  opt::VehicleClass vclass;
  const opt::TuningResult& res;
  double seconds;          ///< wall time of the tuning [s]
  std::string ind, per;    ///< the indicator's name; "/N" for a per-axle-load indicator
  bool per_n;
  const char* level_unit;  ///< of the objective's levels: "m/s/N" or "-"
};

// --out: the tuned preset, before_after.csv, the Ceres report and the spectra plot.
void WriteTuneFiles(const TuneRun& t, const screening::Screening& screen, const std::vector<TuneRow>& rows) {
  const auto& [o, vehicle, site, setup, vclass, res, seconds, ind, per, per_n, level_unit] = t;
  const auto& r = res.optimiser;
  namespace fs = std::filesystem;
  auto tuned = res.tuned_vehicle;
  tuned.description += " (suspension tuned by railvib tune)";
  const fs::path preset = fs::path(o.out) / ("tuned_" + vehicle.name + ".toml");
  io::WriteFileAtomic(preset, io::ToToml(tuned, "tuned vehicle preset written by railvib tune (" +
                                                    std::to_string(res.num_objective_evaluations) + " evaluations)"));
  io::CsvTable table({"section", "quantity", "unit", "before", "after", "before_std_error", "after_std_error",
                      "change_percent", "change_db"});
  for (const auto& row : rows)
    table.AddRow({row.section, row.quantity, row.unit, row.before, row.after, row.before_se, row.after_se,
                  !row.db && !row.no_change && row.before != 0.0 ? 100.0 * (row.after - row.before) / row.before
                                                                 : 0.0,
                  row.db ? row.after - row.before : 0.0});
  table.Write(fs::path(o.out) / "before_after.csv");
  io::WriteFileAtomic(fs::path(o.out) / "ceres_report.txt", r.full_report);
  PlotSpectra(RunsForPlots(screen, res.initial_vehicle, setup), RunsForPlots(screen, res.tuned_vehicle, setup),
              res.initial_vehicle, res.tuned_vehicle, setup, o.out);
}

// --json.
void PrintTuneJson(const TuneRun& t, const std::optional<Confirmation>& conf, const std::vector<TuneRow>& rows,
                   const std::vector<std::string>& failures) {
  const auto& [o, vehicle, site, setup, vclass, res, seconds, ind, per, per_n, level_unit] = t;
  const auto& r = res.optimiser;
  io::JsonWriter j;
  j.BeginObject().Field("vehicle", vehicle.name).Field("site", site.name);
  j.Field("class", opt::VehicleClassName(vclass)).Field("scope", o.scope).Field("indicator", ind);
  j.Field("band_lowest_hz", setup.band_range.lowest).Field("band_highest_hz", setup.band_range.highest);
  j.Key("evaluations").Integer(res.num_objective_evaluations).Key("iterations").Integer(r.num_iterations);
  j.FieldBool("converged", res.converged).FieldBool("constraints_met", res.constraints_met);
  j.Field("max_constraint_violation", res.after.max_constraint_violation())
      .Field("constraint_tolerance", opt::kRideConstraintTolerance)
      .Key("penalty_rounds")
      .Integer(res.penalty_rounds)
      .Field("final_penalty_weight", res.final_penalty_weight);
  j.Field("seconds", seconds).Field("ceres", r.brief_report);
  j.Key("start_elasticities").BeginObject();
  for (std::size_t p = 0; p < res.parameters.size(); ++p)
    j.Field(opt::SuspensionParameterName(res.parameters[p]), res.start_elasticities[p]);
  j.EndObject();
  WritePaired(j, "significance", res.significance);
  if (conf) {
    j.Key("verification").BeginObject();
    WritePaired(j, "time_domain", conf->td);
    WritePaired(j, "screening_same_runs", conf->scr);
    j.FieldBool("confirmed", conf->confirmed()).Field("seconds", conf->seconds);
    j.EndObject();
  }
  j.Key("failures").BeginArray();
  for (const auto& f : failures) j.String(f);
  j.EndArray();
  j.Key("rows").BeginArray();
  for (const auto& row : rows)
    j.BeginObject()
        .Field("section", row.section)
        .Field("quantity", row.quantity)
        .Field("unit", row.unit)
        .Field("before", row.before)
        .Field("after", row.after)
        .Field("before_std_error", row.before_se)
        .Field("after_std_error", row.after_se)
        .EndObject();
  j.EndArray().EndObject();
  std::cout << j.str();
}

// The report's header: the case, the tuned parameters, the objective and seeds, the constraints.
void PrintTuneHeader(const TuneRun& t) {
  const auto& [o, vehicle, site, setup, vclass, res, seconds, ind, per, per_n, level_unit] = t;
  std::cout << CaseHeader(vehicle, site) << "\n";
  std::printf("tuning %s of %s (%s class); objective %s%s (%s), mean over seeds", o.params.c_str(),
              setup.scope == opt::BogieScope::kAll ? "all bogie types (scaled together)" : "the first bogie type",
              opt::VehicleClassName(vclass), ind.c_str(), per.c_str(),
              setup.indicator == screening::Indicator::kBandMax
                  ? ("largest one-third octave band " + io::FormatDouble(setup.band_range.lowest) + "-" +
                     io::FormatDouble(setup.band_range.highest) + " Hz")
                        .c_str()
                  : screening::IndicatorReportUnit(setup.indicator));
  for (auto s : setup.seeds) std::printf(" %llu", static_cast<unsigned long long>(s));
  std::printf("\nconstraints: car body %.2f-%.2f Hz, bogie modes <= %s, m_c g/k2 <= %s (tolerance %g%%)\n\n",
              setup.constraints.car_body_min_freq, setup.constraints.car_body_max_freq,
              setup.constraints.bogie_max_freq > 0 ? (io::FormatDouble(setup.constraints.bogie_max_freq) + " Hz").c_str()
                                                 : "(none)",
              setup.constraints.max_secondary_deflection > 0
                  ? (io::FormatDouble(setup.constraints.max_secondary_deflection) + " m").c_str()
                  : "(none)",
              100.0 * opt::kRideConstraintTolerance);
}

// The before/after table.
void PrintTuneRows(const std::vector<TuneRow>& rows) {
  std::printf("%-50s %-14s %12s %12s %10s  %s\n", "quantity", "unit", "before", "after", "change",
              "(+- std error over seeds)");
  std::string section;
  for (const auto& row : rows) {
    if (row.section != section && !section.empty()) std::printf("\n");
    section = row.section;
    // PPV/N is printed in um/s/kN, as screen and verify print it (files and JSON: m/s/N).
    const bool per_n_row = row.unit == "m/s/N";
    const double scale = per_n_row ? PpvPerNPrinted(1.0) : 1.0;
    std::printf("%-50s %-14s %12.5g %12.5g %10s", row.quantity.c_str(), per_n_row ? "um/s/kN" : row.unit.c_str(),
                scale * row.before, scale * row.after,
                row.no_change ? "" : Change(row.before, row.after, row.db).c_str());
    if (row.before_se > 0.0 || row.after_se > 0.0)
      std::printf("  (+- %.2g, +- %.2g)", scale * row.before_se, scale * row.after_se);
    std::printf("\n");
  }
}

// Notes on the tuned modes (not converged, not oscillatory) and the parameters at a bound.
void PrintTuneNotes(const opt::TuningResult& res) {
  const auto& r = res.optimiser;
  for (const auto& m : res.after.ride)
    for (const auto& md : m.modes) {
      if (!md.converged)
        std::printf("note: the %s mode (%s) did not converge; its frequency is an estimate\n",
                    screening::ModeLabelName(md.label), m.type.c_str());
      if (md.kind != screening::ModeKind::kOscillatory)
        std::printf("note: the %s mode (%s) is %s after tuning\n", screening::ModeLabelName(md.label),
                    m.type.c_str(), screening::ModeKindName(md.kind));
    }
  for (std::size_t j = 0; j < r.names.size(); ++j)
    if (r.at_bound[j]) std::printf("note: %s ended at a bound [%g, %g]\n", r.names[j].c_str(), r.lower[j], r.upper[j]);
}

// The elasticities at the start, the change of the objective, the confirmation in the time
// domain, the constraints, the convergence and the counts.
void PrintTuneOutcome(const TuneRun& t, const std::optional<Confirmation>& conf) {
  const auto& [o, vehicle, site, setup, vclass, res, seconds, ind, per, per_n, level_unit] = t;
  const auto& r = res.optimiser;
  const std::size_t num_terms = res.before.reported.size();
  std::printf("\nelasticities of the objective at the start, d ln(%s%s) / d ln p:", ind.c_str(), per.c_str());
  double largest = 0.0;
  for (std::size_t p = 0; p < res.parameters.size(); ++p) {
    std::printf(" %s %+.3f", opt::SuspensionParameterName(res.parameters[p]), res.start_elasticities[p]);
    largest = std::max(largest, std::abs(res.start_elasticities[p]));
  }
  std::printf("\n");
  if (largest < kFlatObjectiveElasticity)
    std::printf("note: %s barely responds to these parameters (a doubling moves it by %.2f dB at most): see "
                "`railvib sensitivity` for the parameters and indicators that matter\n",
                ind.c_str(), DbPerDoubling(largest));
  std::printf("change of the objective (screening, %s%s combined over %zu speed x distance terms): %s\n",
              ind.c_str(), per.c_str(), num_terms, res.significance.verdict.c_str());
  if (conf) {
    std::printf("time domain (%zu runs, same seeds, %.1f s): %s\n", 2 * setup.speeds.size() * setup.seeds.size(),
                conf->seconds, conf->td.verdict.c_str());
    std::printf("  (the screening of the same runs: %s)\n", conf->scr.verdict.c_str());
    std::printf("the improvement is %s in the time domain\n",
                conf->confirmed() ? "confirmed" : "NOT confirmed");
  }
  std::printf("ride constraints: %s\n",
              res.constraints_met ? ("met within " + io::FormatDouble(100.0 * opt::kRideConstraintTolerance) +
                                     "% (" + std::to_string(res.penalty_rounds) + " penalty round" +
                                     (res.penalty_rounds > 1 ? "s" : "") + ")")
                                        .c_str()
                                  : "NOT met (see the error below)");
  std::printf("\n%s: %d Levenberg-Marquardt iterations in %zu active-set pass%s (last: %s)\n",
              res.converged ? "converged" : "NOT converged", r.num_iterations, r.termination.size(),
              r.termination.size() == 1 ? "" : "es", r.brief_report.c_str());
  std::printf("%d objective evaluations (each: %zu speed%s x %zu seed%s screening re-evaluations and the modes), "
              "%.1f s\n",
              res.num_objective_evaluations, setup.speeds.size(), setup.speeds.size() == 1 ? "" : "s",
              setup.seeds.size(), setup.seeds.size() == 1 ? "" : "s", seconds);
  if (!o.out.empty())
    std::printf("wrote %s/ (tuned_%s.toml, before_after.csv, ceres_report.txt, spectra_before_after.png)\n",
                o.out.c_str(), vehicle.name.c_str());
}

// The printed report.
void PrintTuneTable(const TuneRun& t, const std::optional<Confirmation>& conf, const std::vector<TuneRow>& rows) {
  PrintTuneHeader(t);
  PrintTuneRows(rows);
  PrintTuneNotes(t.res);
  PrintTuneOutcome(t, conf);
}

// --verification and --set-verification: the settings of --verify's time-domain runs,
// checked before the tuning starts (what the runs take from the screening, and each speed's
// run with the initial vehicle); refused without --verify.
comparison::VerificationSettings VerificationSettingsOf(const TuneOptions& o, const io::VehicleParams& vehicle,
                                                        const opt::TuningSetup& setup,
                                                        const screening::ScreeningSettings& screening) {
  const SettingsOptions& vo = o.verification_settings;
  if (!o.verify) {
    if (vo.preset != SettingsOptions{}.preset || !vo.set.empty())
      throw ConfigError("--verification and --set-verification set the time-domain runs of --verify: add --verify, "
                        "or leave them out");
    return {};
  }
  const comparison::VerificationSettings vs = LoadVerificationOptions(vo);
  try {
    comparison::CheckTakenFromScreening(vs, screening, true);
    const auto as_run = comparison::AsRunWith(vs, screening);
    for (double speed : setup.speeds)
      timedomain::CheckTrainTrackSettings(vehicle, speed, setup.excitation, as_run.train_track);
  } catch (const ConfigError& e) {
    throw ConfigError(VerificationSource(vo) + ": " + e.what());
  }
  return vs;
}

void RunTune(const TuneOptions& o) {
  if (!o.out.empty()) PrepareOutputDir(o.out, o.force);
  const auto vehicle = io::LoadVehicle(o.c.vehicle, o.c.set_vehicle);
  const auto site = io::LoadSite(o.c.site, o.c.set_site);
  screening::ScreeningSettings screening_settings = LoadScreeningOptions(o.screening_settings);

  TunePlan plan = PlanTune(o, vehicle);
  opt::TuningSetup& setup = plan.setup;
  const comparison::VerificationSettings verification = VerificationSettingsOf(o, vehicle, setup, screening_settings);

  const auto t0 = std::chrono::steady_clock::now();
  WarnIfCacheUnwritable();
  const screening::Screening screen(site, std::move(screening_settings));
  const screening::TrackReceptance track(site.track);
  const auto res = opt::TuneSuspension(screen, track, vehicle, setup, plan.bounds, plan.lo);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (setup.weights.empty()) setup.weights.assign(setup.speeds.size() * setup.distances.size(), 1.0);
  const bool per_n = screening::IndicatorPerAxleLoad(setup.indicator);
  const TuneRun t{o, vehicle, site, setup, plan.vclass, res, seconds, screening::IndicatorName(setup.indicator),
                  per_n ? "/N" : "", per_n, per_n ? "m/s/N" : "-"};
  std::optional<Confirmation> conf;
  if (o.verify) {
    // One bar per (speed, seed) pair, labelled by the study.
    std::unique_ptr<ProgressBar> bar;
    std::string bar_label;
    conf = ConfirmInTimeDomain(screen, res, setup, res.before.reported,
                               o.quiet ? ConfirmationProgress{}
                                       : [&](std::size_t, std::size_t, const std::string& label, double f) {
                                           if (!bar || label != bar_label) {
                                             bar = std::make_unique<ProgressBar>(label, true);
                                             bar_label = label;
                                           }
                                           (*bar)(f);
                                         },
                               verification);
    for (const auto& w : conf->warnings) std::cerr << "warning: " << w << "\n";
  }
  const std::vector<TuneRow> rows = study::TuneRows(setup, res, conf ? &*conf : nullptr);

  const std::vector<std::string> failures = TuneFailures(res);
  if (!o.out.empty()) WriteTuneFiles(t, screen, rows);
  if (o.json) PrintTuneJson(t, conf, rows, failures);
  else PrintTuneTable(t, conf, rows);
  std::cout.flush();
  if (!failures.empty()) {
    std::string m = "tune: ";
    for (std::size_t k = 0; k < failures.size(); ++k) m += (k ? "; " : "") + failures[k];
    m += " (the report above shows what was reached)";
    throw NumericalError(m);
  }
}

}  // namespace

void RegisterTune(CLI::App& app) {
  static TuneOptions o;
  auto* cmd = app.add_subcommand(
      "tune",
      "suspension tuning: minimise sum w (L/N)^2 over speeds and distances (L the level indicator, default the\n"
      "largest one-third octave band 8-80 Hz; mean over fixed seeds) with respect to k1, d1, k2, d2 (and m_w, m_b,\n"
      "I_b, m_c, R_w) within bounds, with ride constraints (Ceres, log-parameters, central differences, one cached\n"
      "screening per site). Exit 1 if it does not converge or a constraint is violated at the optimum");
  AddVehicleOption(cmd, o.c);
  AddSiteOption(cmd, o.c);
  AddScreeningOptions(cmd, o.screening_settings);
  AddVerificationOptions(cmd, o.verification_settings, "with --verify: the time-domain runs' numerical settings");
  cmd->add_option("--speed", o.speeds_kmh, "train speeds [km/h] in " + SpeedRangeHelp() + ", comma-separated")
      ->capture_default_str();
  cmd->add_option("--speeds", o.speeds_kmh, "old spelling of --speed")->group("");  // hidden alias
  cmd->add_option("--distances", o.distances, "receiver distances [m], comma-separated")->capture_default_str();
  cmd->add_option("--params", o.params, "parameters to tune: k1,d1,k2,d2,m_w,m_b,I_b,m_c,R_w (comma-separated)")
      ->capture_default_str();
  cmd->add_option("--bounds", o.bounds,
                  "bounds as NAME=LOWER:UPPER of the first bogie type's value, comma-separated, e.g. "
                  "k1=0.5e6:5e6,d2=5e3:8e4 (default: start value x [1/4, 4]; R_w within [0.2, 0.7] m)");
  cmd->add_option("--weights", o.weights,
                  "weight per (speed, distance), speed-major, comma-separated (default: all 1)");
  cmd->add_option("--seeds", o.seeds, "unevenness seeds averaged at every evaluation (common random numbers)")
      ->capture_default_str();
  cmd->add_option("--scope", o.scope, "all: scale every bogie type together; first: only the first type")
      ->capture_default_str();
  cmd->add_option("--class", o.vehicle_class,
                  "auto | passenger | freight: default ride constraints (auto: 'freight' in the name/description)")
      ->capture_default_str();
  cmd->add_option("--car-body-hz", o.car_body_hz, "car body bounce window LOWER:UPPER [Hz] (passenger 0.8:1.6)");
  cmd->add_option("--bogie-max-hz", o.bogie_max_hz, "bogie bounce and pitch limit [Hz], 0 for none (passenger 15)");
  cmd->add_option("--max-secondary-deflection", o.max_secondary_deflection,
                  "limit of m_c g / k2 [m], 0 for none (passenger 0.2, freight 0.1)");
  cmd->add_option("--penalty-weight", o.penalty_weight,
                  "first weight of the constraint penalties (default 1000; raised x100 while violated)");
  cmd->add_option("--indicator", o.indicator,
                  "objective level: band-max | dynamic-share | kbf | vdb | running-rms | ppv | pnorm "
                  "(screening/receiver_levels.hpp)")
      ->capture_default_str();
  cmd->add_option("--bands", o.bands, "band range of band-max, LOWEST:HIGHEST nominal centres [Hz]")
      ->capture_default_str();
  cmd->add_option("--excitation", o.excitation, "full | smooth | axle-loads")
      ->check(CLI::IsMember({"axle-loads", "smooth", "full"}))
      ->capture_default_str();
  cmd->add_option("--max-iterations", o.max_iterations, "Levenberg-Marquardt iterations per solve")
      ->capture_default_str();
  cmd->add_option("--step", o.step, "central-difference step in ln(parameter)")->capture_default_str();
  cmd->add_option("--out,-o", o.out, "output directory: tuned preset, before_after.csv, Ceres report, spectra plot");
  cmd->add_flag("--force", o.force, "allow --out to overwrite an existing, non-empty directory");
  cmd->add_flag("--json", o.json, "print JSON instead of the table");
  cmd->add_flag("--verbose", o.verbose, "Ceres progress per iteration");
  cmd->add_flag("--verify", o.verify,
                "confirm in the time domain: run the initial and the tuned vehicle through `railvib verify` (full\n"
                "nonlinear run, default settings) at every speed and seed, and report the same interval\n"
                "(before and after of a run in parallel: about a minute per speed and seed for a whole train)");
  cmd->add_flag("--quiet,-q", o.quiet, "no progress bar for --verify");
  cmd->callback([] { RunTune(o); });
}

}  // namespace railvib::cli
