// railvib tune: suspension tuning for low ground vibration (DESIGN.md
// "Optimisation (Ceres)"; the objective, constraints and decisions are documented
// in optimisation/vehicle_tuning.hpp and optimisation/suspension_tuning.hpp).
//
//   railvib tune --vehicle thalys --site mevergnies --speed 100,150 --distances 10,20
//   railvib tune --params k1,d1,k2,d2 --bounds k1=0.5e6:5e6,k2=0.3e6:2e6 --seeds 1,2,3 --out tuned
//   railvib tune --vehicle freight --params k1,d1 --scope first --indicator ppv
//
// Minimises sum_sd w_sd (q_sd / q_sd,start)^2 + penalties, q the mean over the seeds
// of the level indicator / N (default: p-norm surrogate of PPV), over the chosen
// bogie parameters (log-parameters, bounds, Levenberg-Marquardt, central
// differences), on one cached Screening object, so each evaluation re-runs only
// the vehicle part. Prints the before/after table and Ceres' BriefReport; with
// --out writes the tuned preset (loads with `railvib preset check`), the table as
// CSV, the full Ceres report and before/after one-third octave spectra plots. With
// --verify the initial and the tuned vehicle also go through the time-domain
// verification (timedomain/verification.hpp) at every speed, and the table gains
// both paths' PPV/N before and after, with a verdict on the improvement.
//
//   railvib tune --vehicle thalys --params k1,d1 --verify --out tuned
#include <chrono>
#include <cmath>
#include <optional>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/parallel.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/io/plot.hpp"
#include "railvib/io/toml_archive.hpp"
#include "railvib/optimisation/vehicle_tuning.hpp"
#include "railvib/timedomain/verification.hpp"

namespace railvib::cli {
namespace {

namespace opt = optimisation;

struct TuneOptions {
  CaseOptions c;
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
  std::string indicator{"pnorm"};
  double pnorm = opt::kDefaultPNormExponent;
  std::string excitation{"full"};
  int max_iterations = 15;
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

std::string Pct(double before, double after) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.1f%%", 100.0 * (after - before) / before);
  return buf;
}

// One run per speed at the first seed, with spectra, for the before/after plots.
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

void PlotSpectra(const std::vector<screening::ScreeningResult>& before,
                 const std::vector<screening::ScreeningResult>& after, const opt::TuningSetup& s,
                 const std::string& dir) {
  io::Figure fig;
  fig.title = "one-third octave spectra before/after tuning (seed " + std::to_string(s.seeds.front()) + ")";
  for (std::size_t d = 0; d < s.distances.size(); ++d) {
    io::PlotPanel p;
    p.title = "d = " + io::FormatDouble(s.distances[d]) + " m";
    p.x_axis = {"one-third octave band centre [Hz]", true, {}, {}};
    p.y_axis = {"velocity level [dB re 1e-9 m/s]", false, {}, {}};
    for (std::size_t k = 0; k < s.speeds.size(); ++k)
      for (int which = 0; which < 2; ++which) {
        const auto& res = which == 0 ? before[k] : after[k];
        char title[96];
        std::snprintf(title, sizeof title, "%s %.0f km/h", which == 0 ? "before" : "after",
                      units::MpsToKmh(s.speeds[k]));
        io::PlotSeries series{title, {}, {}, which == 0 ? io::PlotStyle::kLinesPoints : io::PlotStyle::kLines, 1.5};
        for (std::size_t b = 0; b < res.bands.size(); ++b) {
          const double rms = res.receivers[d].band_rms(static_cast<Eigen::Index>(b));
          if (rms <= 0.0) continue;
          series.x.push_back(res.bands[b].nominal_hz);
          series.y.push_back(units::Decibel(rms, units::kVelocityRefIso1683));
        }
        p.series.push_back(series);
      }
    fig.panels.push_back(p);
  }
  fig.panel_height_px = 340;
  io::RenderFigure(fig, std::filesystem::path(dir) / "spectra_before_after.png");
}

// --verify: the initial and the tuned vehicle through the time-domain verification
// (timedomain/verification.hpp) at every tuning speed, with the first seed; PPV/N of
// both paths per (speed, distance), speed-major like the objective's terms.
struct Confirmation {
  std::vector<double> td_before, td_after, scr_before, scr_after;  // PPV/N [m/s/N]
  int loss_of_contact_before = 0, loss_of_contact_after = 0;
  double td_change = 0.0, scr_change = 0.0;  // relative change of sum w (PPV/N)^2 [-]
  double seconds = 0.0;                      // wall time of the runs [s]
  bool confirmed() const { return td_change < 0.0; }
};

double WeightedSquares(const std::vector<double>& q, const std::vector<double>& w) {
  double sum = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) sum += (w.empty() ? 1.0 : w[i]) * q[i] * q[i];
  return sum;
}

// The before and after runs of a speed are independent and single-threaded: they
// run side by side on two threads (the Screening object serialises its own use).
Confirmation ConfirmInTimeDomain(const screening::Screening& screen, const opt::TuningResult& res,
                                 const opt::TuningSetup& setup, bool progress) {
  const auto t0 = std::chrono::steady_clock::now();
  Confirmation c;
  for (std::size_t k = 0; k < setup.speeds.size(); ++k) {
    const double speed = setup.speeds[k];
    char label[96];
    std::snprintf(label, sizeof label, "verify before and after, %.0f km/h (%zu/%zu)", units::MpsToKmh(speed), k + 1,
                  setup.speeds.size());
    ProgressBar bar(label, progress);
    std::vector<timedomain::VerificationResult> runs(2);
    ParallelFor(2, 2, [&](int which) {
      timedomain::VerificationCase vc;
      vc.speed = speed;
      vc.distances = setup.distances;
      vc.excitation = setup.excitation;
      vc.seed = setup.seeds.front();
      if (which == 0) vc.train_track.progress = [&bar](double f) { bar(f); };  // one bar for the pair
      runs[static_cast<std::size_t>(which)] =
          timedomain::RunVerification(screen, which == 0 ? res.initial_vehicle : res.tuned_vehicle, vc);
    });
    for (int which = 0; which < 2; ++which) {
      const auto& ver = runs[static_cast<std::size_t>(which)];
      for (const auto& w : ver.warnings)
        std::cerr << "warning: verify " << (which == 0 ? "before" : "after") << ", "
                  << io::FormatDouble(units::MpsToKmh(speed)) << " km/h: " << w << "\n";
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

void RunTune(const TuneOptions& o) {
  if (!o.out.empty()) PrepareOutputDir(o.out, o.force);
  const auto vehicle = io::LoadVehicle(o.c.vehicle, o.c.set_vehicle);
  const auto site = io::LoadSite(o.c.site, o.c.set_site);

  opt::TuningSetup setup;
  for (const auto& name : SplitNonEmpty(o.params, ',')) setup.parameters.push_back(opt::ParseSuspensionParameter(name));
  if (o.scope != "all" && o.scope != "first")
    throw ConfigError("--scope '" + o.scope + "': accepted values are all, first");
  setup.scope = o.scope == "all" ? opt::BogieScope::kAll : opt::BogieScope::kFirst;
  for (double v : ParsePositiveList("--speed", o.speeds_kmh)) setup.speeds.push_back(units::KmhToMps(v));
  setup.distances = ParsePositiveList("--distances", o.distances);
  if (!o.weights.empty())
    for (const auto& w : SplitNonEmpty(o.weights, ',')) setup.weights.push_back(ParseNumber("--weights", w));
  setup.seeds.clear();
  for (const auto& s : SplitNonEmpty(o.seeds, ',')) {
    const double v = ParseNumber("--seeds", s);
    if (!(v >= 0.0) || v != std::floor(v)) throw ConfigError("--seeds: '" + s + "' is not a non-negative integer");
    setup.seeds.push_back(static_cast<std::uint64_t>(v));
  }
  setup.excitation = screening::ParseExcitation(o.excitation);
  setup.indicator = opt::ParseLevelIndicator(o.indicator);
  setup.pnorm_exponent = o.pnorm;
  opt::VehicleClass vclass = opt::GuessVehicleClass(vehicle);
  if (o.vehicle_class == "passenger") vclass = opt::VehicleClass::kPassenger;
  else if (o.vehicle_class == "freight") vclass = opt::VehicleClass::kFreight;
  else if (o.vehicle_class != "auto")
    throw ConfigError("--class '" + o.vehicle_class + "': accepted values are auto, passenger, freight");
  setup.constraints = opt::DefaultRideConstraints(vclass);
  if (!o.car_body_hz.empty())
    std::tie(setup.constraints.car_body_min_hz, setup.constraints.car_body_max_hz) =
        ParseRange("--car-body-hz", o.car_body_hz);
  if (!std::isnan(o.bogie_max_hz)) setup.constraints.bogie_max_hz = o.bogie_max_hz;
  if (!std::isnan(o.max_secondary_deflection)) setup.constraints.max_secondary_deflection = o.max_secondary_deflection;
  if (!std::isnan(o.penalty_weight)) {
    if (!(o.penalty_weight >= 0.0)) throw ConfigError("--penalty-weight must be >= 0");
    setup.constraints.penalty_weight = o.penalty_weight;
  }

  std::vector<std::pair<double, double>> bounds(setup.parameters.size(), {0.0, 0.0});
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

  opt::LogLeastSquaresOptions lo;
  lo.max_iterations = o.max_iterations;
  lo.log_step = o.step;
  lo.verbose = o.verbose;

  const auto t0 = std::chrono::steady_clock::now();
  WarnIfCacheUnwritable();
  const screening::Screening screen(site);
  const screening::TrackReceptance track(site.track);
  const auto res = opt::TuneSuspension(screen, track, vehicle, setup, bounds, lo);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& r = res.optimiser;

  // Before/after table rows: (section, quantity, unit, before, after).
  struct Row {
    std::string section, quantity, unit;
    double before, after;
  };
  std::vector<Row> rows;
  for (std::size_t j = 0; j < res.parameters.size(); ++j)
    rows.push_back({"parameter", std::string(opt::SuspensionParameterName(res.parameters[j])) + " (" +
                                     vehicle.bogie_types.front().name + ")",
                    opt::SuspensionParameterUnit(res.parameters[j]),
                    opt::Field(res.initial_vehicle.bogie_types.front(), res.parameters[j]), r.optimum[j]});
  for (std::size_t t = 0; t < res.before.ride.size(); ++t) {
    const auto &b = res.before.ride[t], &a = res.after.ride[t];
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

  std::optional<Confirmation> conf;
  if (o.verify) {
    conf = ConfirmInTimeDomain(screen, res, setup, !o.quiet);
    for (std::size_t s = 0; s < setup.speeds.size(); ++s)
      for (std::size_t d = 0; d < num_d; ++d) {
        const std::size_t i = s * num_d + d;
        char q[112];
        std::snprintf(q, sizeof q, "PPV/N time domain at %.0f km/h, %g m", units::MpsToKmh(setup.speeds[s]),
                      setup.distances[d]);
        rows.push_back({"verify", q, "m/s/N", conf->td_before[i], conf->td_after[i]});
        std::snprintf(q, sizeof q, "PPV/N screening (seed %llu) at %.0f km/h, %g m",
                      static_cast<unsigned long long>(setup.seeds.front()), units::MpsToKmh(setup.speeds[s]),
                      setup.distances[d]);
        rows.push_back({"verify", q, "m/s/N", conf->scr_before[i], conf->scr_after[i]});
      }
    rows.push_back({"verify", "loss-of-contact events (time domain)", "-",
                    static_cast<double>(conf->loss_of_contact_before), static_cast<double>(conf->loss_of_contact_after)});
  }

  if (!o.out.empty()) {
    namespace fs = std::filesystem;
    auto tuned = res.tuned_vehicle;
    tuned.description += " (suspension tuned by railvib tune)";
    const fs::path preset = fs::path(o.out) / ("tuned_" + vehicle.name + ".toml");
    io::WriteFileAtomic(preset, io::ToToml(tuned, "tuned vehicle preset written by railvib tune (" +
                                                      std::to_string(res.num_objective_evaluations) + " evaluations)"));
    io::CsvTable table({"section", "quantity", "unit", "before", "after", "change_percent"});
    for (const auto& row : rows)
      table.AddRow({row.section, row.quantity, row.unit, row.before, row.after,
                    row.before != 0.0 ? 100.0 * (row.after - row.before) / row.before : 0.0});
    table.Write(fs::path(o.out) / "before_after.csv");
    io::WriteFileAtomic(fs::path(o.out) / "ceres_report.txt", r.full_report);
    PlotSpectra(RunsForPlots(screen, res.initial_vehicle, setup), RunsForPlots(screen, res.tuned_vehicle, setup),
                setup, o.out);
  }

  if (o.json) {
    io::JsonWriter j;
    j.BeginObject().Field("vehicle", vehicle.name).Field("site", site.name);
    j.Field("class", opt::VehicleClassName(vclass)).Field("scope", o.scope).Field("indicator", o.indicator);
    j.Key("evaluations").Integer(res.num_objective_evaluations).Key("iterations").Integer(r.num_iterations);
    j.FieldBool("converged", r.converged).Field("seconds", seconds).Field("ceres", r.brief_report);
    if (conf)
      j.Key("verification")
          .BeginObject()
          .Field("time_domain_change_of_sum_w_ppv_per_axle_load_squared", conf->td_change)
          .Field("screening_change_of_sum_w_ppv_per_axle_load_squared", conf->scr_change)
          .FieldBool("confirmed", conf->confirmed())
          .Field("seconds", conf->seconds)
          .EndObject();
    j.Key("rows").BeginArray();
    for (const auto& row : rows)
      j.BeginObject()
          .Field("section", row.section)
          .Field("quantity", row.quantity)
          .Field("unit", row.unit)
          .Field("before", row.before)
          .Field("after", row.after)
          .EndObject();
    j.EndArray().EndObject();
    std::cout << j.str();
    return;
  }
  std::cout << CaseHeader(vehicle, site) << "\n";
  std::printf("tuning %s of %s (%s class); objective %s/N, seeds", o.params.c_str(),
              setup.scope == opt::BogieScope::kAll ? "all bogie types (scaled together)" : "the first bogie type",
              opt::VehicleClassName(vclass), opt::LevelIndicatorName(setup.indicator));
  for (auto s : setup.seeds) std::printf(" %llu", static_cast<unsigned long long>(s));
  std::printf("\nconstraints: car body %.2f-%.2f Hz, bogie modes <= %s, m_c g/k2 <= %s (penalty weight %g)\n\n",
              setup.constraints.car_body_min_hz, setup.constraints.car_body_max_hz,
              setup.constraints.bogie_max_hz > 0 ? (io::FormatDouble(setup.constraints.bogie_max_hz) + " Hz").c_str()
                                                 : "(none)",
              setup.constraints.max_secondary_deflection > 0
                  ? (io::FormatDouble(setup.constraints.max_secondary_deflection) + " m").c_str()
                  : "(none)",
              setup.constraints.penalty_weight);
  std::printf("%-44s %-7s %13s %13s %9s\n", "quantity", "unit", "before", "after", "change");
  std::string section;
  for (const auto& row : rows) {
    if (row.section != section && !section.empty()) std::printf("\n");
    section = row.section;
    std::printf("%-44s %-7s %13.5g %13.5g %9s\n", row.quantity.c_str(), row.unit.c_str(), row.before, row.after,
                row.before != 0.0 ? Pct(row.before, row.after).c_str() : "");
  }
  for (std::size_t j = 0; j < r.names.size(); ++j)
    if (r.at_bound[j]) std::printf("note: %s ended at a bound [%g, %g]\n", r.names[j].c_str(), r.lower[j], r.upper[j]);
  std::size_t k = setup.speeds.size() * num_d;
  for (std::size_t i = k; i < r.final_residuals.size(); ++i)
    if (r.final_residuals[i] > 0.0) std::printf("note: a ride constraint is active at the optimum (residual %g)\n",
                                                r.final_residuals[i]);
  std::printf("\n%s\n%d objective evaluations (each: %zu speeds x %zu seeds screening re-evaluations), %.1f s\n",
              r.brief_report.c_str(), res.num_objective_evaluations, setup.speeds.size(), setup.seeds.size(), seconds);
  if (conf)
    std::printf("time domain (seed %llu, %zu runs, %.1f s): sum w (PPV/N)^2 changes by %+.1f%% after tuning "
                "(screening, same seed and PPV: %+.1f%%; the tuning objective: %+.1f%%): the improvement is %s\n",
                static_cast<unsigned long long>(setup.seeds.front()), 2 * setup.speeds.size(), conf->seconds,
                100.0 * conf->td_change, 100.0 * conf->scr_change, 100.0 * (r.final_cost / r.initial_cost - 1.0),
                conf->confirmed() ? "confirmed in the time domain" : "NOT confirmed in the time domain");
  if (!o.out.empty())
    std::printf("wrote %s/ (tuned_%s.toml, before_after.csv, ceres_report.txt, spectra_before_after.png)\n",
                o.out.c_str(), vehicle.name.c_str());
}

}  // namespace

void RegisterTune(CLI::App& app) {
  static TuneOptions o;
  auto* cmd = app.add_subcommand(
      "tune",
      "suspension tuning: minimise sum w (PPV/N)^2 over speeds and distances (smooth surrogate, fixed seeds)\n"
      "with respect to k1, d1, k2, d2 (optionally m_w, m_b, I_b) within bounds, with ride constraints as\n"
      "penalties (Ceres, log-parameters, central differences, one cached screening per site)");
  AddVehicleOption(cmd, o.c);
  AddSiteOption(cmd, o.c);
  cmd->add_option("--speed", o.speeds_kmh, "train speeds [km/h] in " + SpeedRangeHelp() + ", comma-separated")
      ->capture_default_str();
  cmd->add_option("--speeds", o.speeds_kmh, "old spelling of --speed")->group("");  // hidden alias
  cmd->add_option("--distances", o.distances, "receiver distances [m], comma-separated")->capture_default_str();
  cmd->add_option("--params", o.params, "parameters to tune: k1,d1,k2,d2,m_w,m_b,I_b (comma-separated)")
      ->capture_default_str();
  cmd->add_option("--bounds", o.bounds,
                  "bounds as NAME=LOWER:UPPER of the first bogie type's value, comma-separated, e.g. "
                  "k1=0.5e6:5e6,d2=5e3:8e4 (default: start value x [1/4, 4])");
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
  cmd->add_option("--penalty-weight", o.penalty_weight, "weight of the constraint penalties (default 100)");
  cmd->add_option("--indicator", o.indicator, "objective level: pnorm (smooth PPV surrogate) | ppv | running-rms")
      ->capture_default_str();
  cmd->add_option("--pnorm", o.pnorm, "p of the p-norm surrogate")->capture_default_str();
  cmd->add_option("--excitation", o.excitation, "full | smooth | axle-loads")->capture_default_str();
  cmd->add_option("--max-iterations", o.max_iterations, "Levenberg-Marquardt iterations")->capture_default_str();
  cmd->add_option("--step", o.step, "central-difference step in ln(parameter)")->capture_default_str();
  cmd->add_option("--out,-o", o.out, "output directory: tuned preset, before_after.csv, Ceres report, spectra plot");
  cmd->add_flag("--force", o.force, "allow --out to overwrite an existing, non-empty directory");
  cmd->add_flag("--json", o.json, "print JSON instead of the table");
  cmd->add_flag("--verbose", o.verbose, "Ceres progress per iteration");
  cmd->add_flag("--verify", o.verify,
                "confirm in the time domain: run the initial and the tuned vehicle through `railvib verify` (full\n"
                "nonlinear run, default settings, first seed) at every speed and report both paths' PPV/N\n"
                "(the before and after runs of a speed in parallel: about a minute per speed for a whole train)");
  cmd->add_flag("--quiet,-q", o.quiet, "no progress bar for --verify");
  cmd->callback([] { RunTune(o); });
}

}  // namespace railvib::cli
