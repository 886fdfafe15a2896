// railvib verify: the verification path (DESIGN.md "The verification path").
// Runs the full nonlinear time-domain vehicle/track model (timedomain/) and the
// screening for the same vehicle, site, speed, distances, excitation and seed,
// and prints them side by side: PPV of each, the PPV ratio (time domain over
// screening), the one-third octave band level differences 2-80 Hz (10 log10 of
// the band energy ratio, which does not depend on the record lengths), the
// loss-of-contact count and the energy check (comparison/verification.hpp).
// The contact force range and the loss-of-contact events are those on the flexible
// section away from the transitions; the transitions' are reported separately
// (train_track_run.hpp "Statistics").
// With --out, in the format of `railvib screen` (run_output.hpp, docs/output-formats.md),
// every row keyed by the case and a `path` (time_domain; compared: screening on the
// infinite track and screening_section, the like-for-like one): summary.csv
// (`railvib fit` reads it), bands.csv, time_histories.csv, ground_spectra.csv; then
// comparison.csv and band_comparison.csv (the PPV ratios and band level differences),
// contact_forces.csv (every wheel, and the rail deflection at x = 0), static_state.csv
// (every wheel at the static equilibrium), the resolved presets and, with
// --ballast-forces, ballast_forces.csv (every sleeper of the flexible section: large);
// with --plot both paths' time histories and spectra on one figure each. --no-compare
// runs the time domain alone (no screening rows, no comparison files).
// A measured rail profile (--profile) replaces the seed's realisation in both paths.
// The time-domain run's numerical settings are a preset of kind "verification"
// (--verification, --set-verification; presets/verification/default.toml), which the
// flags --flexible-length, --dt, --elements-per-bay, --record-rate and
// --max-newton-iterations override.
//
//   railvib verify                                          # Thalys at Mevergnies, 150 km/h, 10 and 20 m
//   railvib verify --vehicle eurostar --speed 250 --distances 10,20,40 --out ver --plot
//   railvib verify --flexible-length 120 --elements-per-bay 2 --dt 5e-4 --quiet --json
//   railvib verify --assess din4150-3:dwellings,fta:residential:frequent   # criteria on every path
//   railvib verify --excitation axle-loads                  # moving constant loads only
//   railvib verify --speed 18 --no-compare --record-rate 400 --out slow   # time domain only
//   railvib verify --profile measured.csv --out ver_measured          # a measured rail profile
//   railvib verify --set-verification max_duration_s=1 --set-verification ground.window_taper_m=30
//   railvib verify --verification my_run.toml                # edited `railvib preset show verification/default`
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "profile_options.hpp"
#include "railvib/study/run_output.hpp"
#include "railvib/study/verify_report.hpp"
#include "railvib/assessment/ns8176.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/io/plot.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/comparison/verification.hpp"
#include "railvib/unevenness/profile.hpp"

namespace railvib::cli {
namespace {

struct VerifyOptions {
  CaseOptions c;
  ScreeningOptions screening_settings;
  SettingsOptions verification_settings;  // --verification, --set-verification
  double speed_kmh = 150.0;
  std::string distances{"10,20"};
  std::string excitation{"full"};
  std::string seed{"1"};  // text: a sign or an out-of-range value is an error (ParseSeed)
  // Numerical options: the --verification settings' unless given (then checked, never
  // ignored, and they win over the settings).
  double flexible_length = 0.0;
  double dt = 0.0;
  int elements_per_bay = 0;
  double record_rate_hz = 0.0;
  int max_newton_iterations = 0;
  const CLI::Option* flexible_length_opt = nullptr;
  const CLI::Option* dt_opt = nullptr;
  const CLI::Option* elements_per_bay_opt = nullptr;
  const CLI::Option* record_rate_opt = nullptr;
  const CLI::Option* max_newton_opt = nullptr;
  std::string out;
  bool json = false;
  bool plot = false;
  bool quiet = false;
  bool force = false;
  bool ballast_forces = false;
  bool no_ballast_forces = false;  // the old opt-out: now the default, accepted with a note
  bool no_compare = false;
  ProfileOptions profile;
  AssessSettings assess;
};

// ballast_forces.csv (--ballast-forces): the one-rail ballast force (Eq. 5) at every
// sleeper of the flexible section (not the transitions), one row per record after the
// case key, one column per sleeper named by its position x [m] along the track (x = 0:
// the receivers' foot point).
void WriteBallastForces(const timedomain::TrainTrackResult& run, const std::string& prefix,
                        const std::filesystem::path& path) {
  const double half = 0.5 * run.flexible_length * (1.0 + 1e-9);
  std::vector<std::size_t> sleepers;
  std::string out;
  for (const auto& c : KeyColumns({"path", "time_s"})) (out += out.empty() ? "" : ",") += c;
  for (std::size_t j = 0; j < run.sleeper_x.size(); ++j)
    if (std::abs(run.sleeper_x[j]) <= half) {
      sleepers.push_back(j);
      out += ",ballast_force_x" + FormatNumber("%.6g", run.sleeper_x[j]) + "m_N";
    }
  out += "\n";
  out.reserve(out.size() + run.num_records() * (prefix.size() + 14 * (sleepers.size() + 2)));
  for (std::size_t i = 0; i < run.num_records(); ++i) {
    out += prefix;
    out += kPathTimeDomain;
    out += "," + io::CsvNumber(run.record_time(i));
    for (std::size_t j : sleepers) {
      const double f = run.ballast_force(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
      if (!std::isfinite(f)) throw NumericalError("non-finite ballast force in ballast_forces.csv");
      out += "," + io::CsvNumber(f);
    }
    out += "\n";
  }
  io::WriteFileAtomic(path, out);
}

bool Given(const CLI::Option* opt) { return opt != nullptr && opt->count() > 0; }

// The numerical options, checked against their ranges (a given value is never
// replaced by a default) and mapped onto the run's settings `base` (--verification's).
timedomain::TrainTrackSettings TrainTrackSettingsOf(const VerifyOptions& o, const timedomain::TrainTrackSettings& base,
                                                    const io::VehicleParams& vehicle, screening::Excitation excitation,
                                                    double max_freq_hz) {
  timedomain::TrainTrackSettings ts = base;
  ts.max_freq = max_freq_hz;
  if (Given(o.flexible_length_opt)) {
    if (!(o.flexible_length > 0.0) || !std::isfinite(o.flexible_length))
      throw ConfigError("--flexible-length " + GeneralNumber(o.flexible_length) + " m is outside the allowed range (0, inf) m");
    ts.flexible_length = o.flexible_length;
  }
  if (Given(o.elements_per_bay_opt)) {
    if (o.elements_per_bay < 1 || o.elements_per_bay > 32)
      throw ConfigError("--elements-per-bay " + std::to_string(o.elements_per_bay) +
                        " is outside the allowed range [1, 32]");
    ts.elements_per_bay = o.elements_per_bay;
  }
  if (Given(o.dt_opt)) {
    const double dt_max = timedomain::MaxTimeStep(vehicle, max_freq_hz, excitation);
    if (!(o.dt > 0.0) || !(o.dt <= dt_max))
      throw ConfigError("--dt " + GeneralNumber(o.dt) + " s is outside the allowed range (0, " + GeneralNumber(dt_max) + "] s for " +
                        vehicle.name + ": at least ten steps per period of the " +
                        (excitation == screening::Excitation::kAxleLoads
                             ? "highest frequency, " + GeneralNumber(max_freq_hz) + " Hz"
                             : "wheel-on-contact-spring frequency, " +
                                   GeneralNumber(timedomain::WheelContactFrequency(vehicle)) + " Hz") +
                        " (the default, " + GeneralNumber(timedomain::DefaultTimeStep(vehicle, max_freq_hz)) + " s, takes twenty)");
    ts.dt = o.dt;
  }
  if (Given(o.record_rate_opt)) {
    const double dt = ts.dt > 0.0 ? ts.dt : timedomain::DefaultTimeStep(vehicle, max_freq_hz);
    const double lo = 2.5 * max_freq_hz, hi = 1.0 / dt;
    if (!(o.record_rate_hz >= lo) || !(o.record_rate_hz <= hi * (1.0 + 1e-12)))
      throw ConfigError("--record-rate " + GeneralNumber(o.record_rate_hz) + " Hz is outside the allowed range [" + GeneralNumber(lo) +
                        ", " + GeneralNumber(hi) + "] Hz (2.5 x the highest frequency " + GeneralNumber(max_freq_hz) +
                        " Hz; at most one record per time step of " + GeneralNumber(dt) + " s)");
    ts.record_rate = o.record_rate_hz;
  }
  if (Given(o.max_newton_opt)) {
    if (o.max_newton_iterations < 1 || o.max_newton_iterations > 1000)
      throw ConfigError("--max-newton-iterations " + std::to_string(o.max_newton_iterations) +
                        " is outside the allowed range [1, 1000]");
    ts.max_newton_iterations = o.max_newton_iterations;
  }
  return ts;
}

// static_state.csv: every wheel at the static equilibrium the run starts from, after the
// case key.
void WriteStaticState(const timedomain::TrainTrackResult& run, const std::string& prefix,
                      const std::filesystem::path& path) {
  std::string out;
  for (const auto& c : KeyColumns({"wheel", "offset_behind_nose_m", "position_x_m", "static_wheel_load_N",
                                   "contact_force_N", "rail_deflection_m", "hertz_compression_m"}))
    (out += out.empty() ? "" : ",") += c;
  out += "\n";
  for (std::size_t k = 0; k < run.wheel_offset.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    out += prefix + std::to_string(k + 1) + "," + io::CsvNumber(run.wheel_offset[k]) + "," +
           io::CsvNumber(run.static_wheel_position(i)) + "," + io::CsvNumber(run.static_wheel_load[k]) + "," +
           io::CsvNumber(run.static_contact_force(i)) + "," + io::CsvNumber(run.static_rail_under_wheel(i)) + "," +
           io::CsvNumber(run.static_compression(i)) + "\n";
  }
  io::WriteFileAtomic(path, out);
}

// A force range [N] as "a .. b kN", or "-" where no wheel was (NaN).
std::string KnRange(double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return "-";
  return FormatNumber("%.1f", lo / 1e3) + " .. " + FormatNumber("%.1f", hi / 1e3) + " kN";
}

std::string KeyHeader() {
  std::string h;
  for (const auto& c : KeyColumns()) (h += h.empty() ? "" : ",") += c;
  return h + ",";
}

// comparison.csv and band_comparison.csv: the paths' PPV ratios and band level
// differences, receiver by receiver.
void WriteComparisonFiles(const comparison::VerificationResult& v, const std::string& prefix,
                          const std::filesystem::path& dir) {
  const auto& cmp_bands = v.comparison_bands;
  std::string cmp = KeyHeader() + "distance_m,ppv_ratio,section_ppv_ratio,max_abs_level_difference_db,"
                                  "worst_band_nominal_hz\n";
  std::string bc = KeyHeader() + "distance_m,band_nominal_hz,band_lower_hz,band_upper_hz,"
                                 "time_domain_energy_m2_per_s,screening_section_energy_m2_per_s,"
                                 "level_difference_db\n";
  for (const auto& rc : v.receivers) {
    double worst_nominal = 0.0;
    for (const auto& b : cmp_bands)
      if (b.center == rc.worst_band_frequency) worst_nominal = b.nominal;
    cmp += prefix + io::CsvNumber(rc.distance) + "," + io::CsvNumber(rc.ppv_ratio) + "," +
           io::CsvNumber(rc.section_ppv_ratio) + "," + io::CsvNumber(rc.max_abs_level_difference) + "," +
           (worst_nominal > 0.0 ? io::CsvNumber(worst_nominal) : std::string()) + "\n";
    for (std::size_t b = 0; b < cmp_bands.size(); ++b) {
      const auto i = static_cast<Eigen::Index>(b);
      const double d = rc.level_difference(i);
      bc += prefix + io::CsvNumber(rc.distance) + "," + io::CsvNumber(cmp_bands[b].nominal) + "," +
            io::CsvNumber(cmp_bands[b].lower) + "," + io::CsvNumber(cmp_bands[b].upper) + "," +
            io::CsvNumber(rc.band_energy(i)) + "," + io::CsvNumber(rc.screening_band_energy(i)) + "," +
            (std::isfinite(d) ? io::CsvNumber(d) : std::string()) + "\n";
    }
  }
  io::WriteFileAtomic(dir / "comparison.csv", cmp);
  io::WriteFileAtomic(dir / "band_comparison.csv", bc);
}

// contact_forces.csv: the rail deflection at x = 0 and each wheel's contact force.
void WriteContactForces(const timedomain::TrainTrackResult& run, const std::string& prefix,
                        const std::filesystem::path& path) {
  std::string cf = KeyHeader() + "path,time_s,rail_deflection_x0_m";
  for (std::size_t k = 0; k < run.wheel_offset.size(); ++k)
    cf += ",contact_force_wheel" + std::to_string(k + 1) + "_N";
  cf += "\n";
  for (std::size_t i = 0; i < run.num_records(); ++i) {
    cf += prefix + kPathTimeDomain + "," + io::CsvNumber(run.record_time(i)) + "," +
          io::CsvNumber(run.rail_deflection(static_cast<Eigen::Index>(i)));
    for (std::size_t k = 0; k < run.wheel_offset.size(); ++k)
      cf += "," + io::CsvNumber(run.contact_force(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)));
    cf += "\n";
  }
  io::WriteFileAtomic(path, cf);
}

// --plot: time_histories.png and spectra.png, the time domain against the screening.
void PlotVerify(const VerifyOptions& o, const comparison::VerificationResult& v, const std::string& vehicle_name,
                const std::string& site_name, const std::vector<double>& distances, bool compare, double max_freq_hz) {
  const auto& ground = v.ground;
  const auto& scr = v.screening;
  io::Figure th;
  th.title = "verify: " + vehicle_name + " at " + FormatNumber("%g", o.speed_kmh) + " km/h, " + site_name +
             (compare ? " (time domain vs screening)" : " (time domain)");
  io::Figure spf;
  spf.title = th.title;
  for (std::size_t r = 0; r < distances.size(); ++r) {
    io::PlotPanel p;
    p.title = "d = " + FormatNumber("%g", distances[r]) + " m";
    p.x_axis.label = "time [s] (nose at x = 0 at t = 0)";
    p.y_axis.label = "vertical velocity [mm/s]";
    io::PlotSeries a{"time domain", {}, {}}, b{"screening", {}, {}};
    for (Eigen::Index i = 0; i < ground.receivers[r].velocity.size(); ++i) {
      a.x.push_back(ground.time(static_cast<std::size_t>(i)));
      a.y.push_back(units::MpsToMmps(ground.receivers[r].velocity(i)));
    }
    p.series = {a};
    if (compare) {
      for (Eigen::Index i = 0; i < scr.receivers[r].velocity.size(); ++i) {
        b.x.push_back(scr.time(static_cast<std::size_t>(i)));
        b.y.push_back(units::MpsToMmps(scr.receivers[r].velocity(i)));
      }
      p.series.push_back(b);
    }
    th.panels.push_back(p);
    io::PlotPanel q;
    q.title = p.title;
    q.x_axis.label = "frequency [Hz]";
    q.x_axis.log_scale = true;
    q.x_axis.min = 1.0;
    q.x_axis.max = max_freq_hz;
    q.y_axis.label = "|V(f)| [m/s/Hz]";
    q.y_axis.log_scale = true;
    io::PlotSeries c{"time domain", {}, {}}, d{"screening", {}, {}};
    for (std::size_t k = 1; k < ground.freq.size(); ++k) {
      c.x.push_back(ground.freq[k]);
      c.y.push_back(std::abs(ground.receivers[r].spectrum(static_cast<Eigen::Index>(k))));
    }
    q.series = {c};
    if (compare) {
      for (std::size_t k = 1; k < scr.freq.size(); ++k) {
        d.x.push_back(scr.freq[k]);
        d.y.push_back(std::abs(scr.receivers[r].spectrum(static_cast<Eigen::Index>(k))));
      }
      q.series.push_back(d);
    }
    spf.panels.push_back(q);
  }
  io::RenderFigure(th, std::filesystem::path(o.out) / "time_histories.png");
  io::RenderFigure(spf, std::filesystem::path(o.out) / "spectra.png");
}

// Every option and preset of a verify run, checked before any computation.
struct VerifyPlan {
  std::uint64_t seed = 0;
  std::vector<double> distances;
  screening::Excitation excitation{};
  AssessmentPlan assessment_plan;
  io::VehicleParams vehicle;
  io::SiteParams site;
  bool compare = true;
  screening::ScreeningSettings scr_settings;
  comparison::VerificationCase vc;
  double profile_min_wavelength = 0.0;
};

VerifyPlan PlanVerify(const VerifyOptions& o) {
  if (o.plot && o.out.empty()) throw ConfigError("--plot writes its figures into --out DIR: give --out");
  if (o.ballast_forces && o.no_ballast_forces)
    throw ConfigError("--ballast-forces and --no-ballast-forces contradict each other");
  if (o.ballast_forces && o.out.empty()) throw ConfigError("--ballast-forces writes ballast_forces.csv into --out DIR: give --out");
  VerifyPlan p;
  p.seed = ParseSeed("--seed", o.seed);
  p.distances = ParsePositiveList("--distances", o.distances);
  p.excitation = screening::ParseExcitation(o.excitation);
  o.profile.Check(o.excitation);
  p.assessment_plan = PlanAssessment(o.assess);
  p.vehicle = io::LoadVehicle(o.c.vehicle, o.c.set_vehicle);
  p.site = io::LoadSite(o.c.site, o.c.set_site);
  const double speed = units::KmhToMps(o.speed_kmh);
  p.compare = !o.no_compare;
  p.scr_settings = LoadScreeningOptions(o.screening_settings);
  const comparison::VerificationSettings vs = LoadVerificationOptions(o.verification_settings);
  comparison::VerificationCase& vc = p.vc;
  vc.speed = speed;
  vc.distances = p.distances;
  vc.excitation = p.excitation;
  vc.seed = p.seed;
  vc.compare = p.compare;
  // What the settings say, and what the checks of the whole run make of them: errors name
  // the options that gave the settings (the flags' own are checked by TrainTrackSettingsOf).
  const auto from_settings = [&o](const auto& check) {
    try {
      check();
    } catch (const ConfigError& e) {
      throw ConfigError(VerificationSource(o.verification_settings) + ": " + e.what());
    }
  };
  from_settings([&] { comparison::CheckTakenFromScreening(vs, p.scr_settings, p.compare); });
  vc.train_track = TrainTrackSettingsOf(o, vs.train_track, p.vehicle, p.excitation, p.scr_settings.max_freq);
  vc.ground = vs.ground;
  screening::ScreeningCase sc;
  sc.speed = speed;
  sc.distances = p.distances;
  screening::CheckCase(p.site, p.scr_settings, sc);
  from_settings([&] { timedomain::CheckTrainTrackSettings(p.vehicle, speed, p.excitation, vc.train_track); });
  // The rail profile: --profile conditioned over what both paths need, or the seed's.
  p.profile_min_wavelength = p.site.unevenness.min_wavelength;
  if (o.profile.given()) {
    auto needed = timedomain::ProfileSpan(p.site, vc.train_track);
    if (p.compare) needed = SpanUnion(needed, screening::ProfileSpan(p.scr_settings, sc));
    const auto conditioned = LoadRunProfile(o.profile, p.site, needed);
    vc.profile = conditioned.profile;
    p.profile_min_wavelength = conditioned.min_wavelength;
  }
  return p;
}

CaseKey KeyOf(const VerifyOptions& o, const VerifyPlan& p) {
  CaseKey key;
  key.vehicle = p.vehicle.name;
  key.site = p.site.name;
  key.overrides = OverridesText(o.c.set_vehicle, o.c.set_site);
  key.excitation = screening::ExcitationName(p.excitation);
  if (p.excitation == screening::Excitation::kFull && !o.profile.given()) key.seed = p.seed;
  key.profile = o.profile.file;
  key.speed = p.vc.speed;
  return key;
}

// The paths' receivers: the time domain, then (compared) the screening on the infinite
// track and the like-for-like screening on the run's section.
std::vector<ReceiverOutput> PathReceivers(const comparison::VerificationResult& v, bool compare) {
  std::vector<ReceiverOutput> receivers = GroundReceivers(v.ground, v.run.axle_load);
  if (compare) {
    for (auto& r : ScreeningReceivers(v.screening, kPathScreening)) receivers.push_back(std::move(r));
    for (auto& r : ScreeningReceivers(v.screening_section, kPathScreeningSection)) receivers.push_back(std::move(r));
  }
  return receivers;
}

// --out: the tables, the comparison, the contact forces, the static state, the ballast
// forces and the resolved presets.
void WriteVerifyFiles(const VerifyOptions& o, const VerifyPlan& p, const CaseKey& key,
                      const comparison::VerificationResult& v, const std::vector<ReceiverOutput>& receivers,
                      const std::vector<ReceiverAssessment>& assessment) {
  namespace fs = std::filesystem;
  const fs::path dir(o.out);
  RunTables tables;
  for (const auto& r : receivers) tables.Add(key, r);
  tables.Write(dir);
  if (!assessment.empty()) io::WriteFileAtomic(dir / "assessment.csv", AssessmentCsv(key, assessment));
  const std::string prefix = KeyPrefix(key);
  if (p.compare) WriteComparisonFiles(v, prefix, dir);
  WriteContactForces(v.run, prefix, dir / "contact_forces.csv");
  WriteStaticState(v.run, prefix, dir / "static_state.csv");
  if (o.ballast_forces) WriteBallastForces(v.run, prefix, dir / "ballast_forces.csv");
  std::set<std::string> written;
  WriteResolvedPresets(dir, "verify", key.case_index, p.vehicle, o.c.set_vehicle, p.site, o.c.set_site, written);
  // The run's settings as run: the keys RunVerification takes from the screening at the
  // screening's values (what CheckTakenFromScreening accepts when the file is read back).
  const comparison::VerificationSettings vs = comparison::AsRunWith({p.vc.train_track, p.vc.ground}, p.scr_settings);
  WriteResolvedSettings(dir, "verify", p.scr_settings, &vs);
}

// The PPV ratios and the band level differences of the two paths.
void PrintComparison(const comparison::VerificationResult& v, const std::vector<double>& distances) {
  const auto& cmp_bands = v.comparison_bands;
  std::printf("\n%10s %12s %14s\n", "d [m]", "PPV ratio", "section ratio");
  for (const auto& rc : v.receivers) std::printf("%10g %12.3f %14.3f\n", rc.distance, rc.ppv_ratio, rc.section_ppv_ratio);
  std::printf("(PPV ratio: time domain / screening_section; section ratio: screening_section / screening)\n");
  std::printf("\none-third octave band level difference, time domain - screening_section [dB]\n%10s", "band [Hz]");
  for (double d : distances) std::printf(" %9s", (FormatNumber("%g", d) + " m").c_str());
  std::printf("\n");
  for (std::size_t b = 0; b < cmp_bands.size(); ++b) {
    std::printf("%10s", cmp_bands[b].label.c_str());
    for (std::size_t r = 0; r < distances.size(); ++r) {
      const double d = v.receivers[r].level_difference(static_cast<Eigen::Index>(b));
      if (std::isfinite(d)) std::printf(" %9.2f", d);
      else std::printf(" %9s", "-");
    }
    std::printf("\n");
  }
  bool any_floor = false;
  for (const auto& rc : v.receivers) any_floor = any_floor || !rc.level_difference.allFinite();
  if (any_floor) std::printf("(-: the band is at the screening's numerical floor, no level to compare)\n");
}

// The printed report: the case, the run, the paths' indicators, the criteria, the
// comparison, the contact statistics, the energy balance and the files written.
void PrintVerifyReport(const VerifyOptions& o, const VerifyPlan& p, const CaseKey& key,
                       const comparison::VerificationResult& v, const std::vector<ReceiverOutput>& receivers,
                       const std::vector<ReceiverAssessment>& assessment) {
  const auto& run = v.run;
  std::cout << CaseHeader(p.vehicle, p.site) << "\n"
            << "verify: " << FormatNumber("%g", o.speed_kmh) << " km/h, excitation " << screening::ExcitationName(p.excitation);
  if (o.profile.given()) std::cout << ", measured profile " << o.profile.file;
  else if (p.excitation == screening::Excitation::kFull) std::cout << ", seed " << p.seed;
  if (!key.overrides.empty()) std::cout << ", overrides " << key.overrides;
  std::cout << "\n"
            << "time domain: " << run.num_steps << " steps of " << FormatNumber("%g", run.dt) << " s (records every "
            << FormatNumber("%g", run.record_dt) << " s), flexible section " << FormatNumber("%g", run.flexible_length) << " m (+2 x "
            << FormatNumber("%g", run.transition_length) << " m transitions), " << run.elements_per_bay
            << " elements per bay, Newton iterations/step " << FormatNumber("%.2f", run.mean_newton_iterations) << " (max "
            << FormatNumber("%g", run.max_newton_iterations_used) << "), " << FormatNumber("%.1f", run.wall_time) << " s (+ ground "
            << FormatNumber("%.1f", v.ground_wall_time) << " s)"
            << (p.compare ? "; screening " + FormatNumber("%.2f", v.screening_wall_time) + " s"
                          : std::string("; no screening (--no-compare)"))
            << "\n\n";
  std::cout << IndicatorHeader("path") << "\n";
  for (const auto& r : receivers) std::cout << IndicatorRow(r.path, r) << "\n";
  std::cout << "(screening: infinite track; screening_section: its dynamic loads on the run's section, the "
               "comparison's)\n";
  if (!assessment.empty()) PrintAssessment(p.assessment_plan, assessment, std::cout);
  if (p.compare) PrintComparison(v, p.distances);
  std::printf("\nflexible section |x| <= %g m (away from the transitions): contact force %s, loss of contact %d "
              "events; transitions: %s, %d events; static wheel load %.1f kN\n",
              run.statistics_half_length, KnRange(run.min_contact_force, run.max_contact_force).c_str(),
              run.flexible_loss_of_contact_events,
              KnRange(run.transition_min_contact_force, run.transition_max_contact_force).c_str(),
              run.transition_loss_of_contact_events, run.axle_load / 2e3);
  const auto& en = run.energy;
  std::printf("energy: kinetic %.4g J, strain change %.4g J, dissipated %.4g J = gravity work %.4g J + contact work "
              "%.4g J (input through the moving contacts %.4g J); relative residual %.2e\n",
              en.kinetic, en.strain_change, en.dissipated, en.gravity_work, en.contact_work, en.input_work,
              en.relative_residual);
  std::fflush(stdout);
  if (!o.out.empty())
    std::cout << "\nwrote " << o.out << "/ (summary.csv, bands.csv, time_histories.csv, ground_spectra.csv"
              << (p.compare ? ", comparison.csv, band_comparison.csv" : "")
              << ", contact_forces.csv, static_state.csv" << (o.ballast_forces ? ", ballast_forces.csv" : "")
              << (assessment.empty() ? "" : ", assessment.csv")
              << ", the resolved presets and settings" << (o.plot ? ", time_histories.png, spectra.png" : "") << ", manifest.json)\n";
  if (!o.profile.out.empty()) std::cout << "wrote " << o.profile.out << " (the rail profile of the run)\n";
}

void RunVerify(const VerifyOptions& o) {
  VerifyPlan p = PlanVerify(o);
  const screening::Screening screen(p.site, p.scr_settings);
  OutputDir out_dir(o.out, o.force, "verify");
  if (o.force && out_dir.Contains(o.profile.file))
    throw ConfigError("--profile '" + o.profile.file + "' lies in --out '" + o.out +
                      "', whose contents --force replaces: move it out first");
  WarnIfCacheUnwritable();
  ProgressBar bar("time domain", !o.quiet);
  p.vc.train_track.progress = [&bar](double f) { bar(f); };
  const auto v = comparison::RunVerification(screen, p.vehicle, p.vc);
  for (const auto& w : v.warnings) std::cerr << "warning: " << w << "\n";

  const CaseKey key = KeyOf(o, p);
  const std::vector<ReceiverOutput> receivers = PathReceivers(v, p.compare);
  // --assess: every path's receivers, each record one passage (NS 8176's v_w,95 is its v_w).
  std::vector<ReceiverAssessment> assessment;
  if (!p.assessment_plan.empty())
    for (const auto& r : receivers)
      assessment.push_back(AssessReceiver(p.assessment_plan, r.path, r.distance, *r.velocity, r.dt, r.indicators,
                                          {assessment::MaxWeightedVelocity(*r.velocity, r.dt)}));
  if (!out_dir.empty()) {
    out_dir.Create();
    WriteVerifyFiles(o, p, key, v, receivers, assessment);
  }
  if (o.plot) PlotVerify(o, v, p.vehicle.name, p.site.name, p.distances, p.compare, p.scr_settings.max_freq);
  WriteRunProfile(o.profile,
                  p.excitation == screening::Excitation::kFull
                      ? unevenness::RunProfile(p.site.unevenness, p.seed, p.vc.profile)
                      : unevenness::PeriodicProfile(),
                  p.profile_min_wavelength,
                  (o.profile.given() ? "--profile " + o.profile.file + " as conditioned by railvib verify"
                                     : "the site's random profile, seed " + std::to_string(p.seed) + " (railvib verify)") +
                      ", site " + p.site.name);
  out_dir.Commit();
  if (o.json) {
    std::cout << VerifyJson(key, v, p.compare, p.assessment_plan.empty() ? nullptr : &p.assessment_plan, &assessment);
    return;
  }
  PrintVerifyReport(o, p, key, v, receivers, assessment);
}

}  // namespace

void RegisterVerify(CLI::App& app) {
  static VerifyOptions o;
  auto* cmd = app.add_subcommand(
      "verify",
      "verification path: full nonlinear time-domain run of the whole train over a flexible FE track\n"
      "(Newmark, Hertz contact with loss of contact) and its ground vibration, compared with the\n"
      "screening for the same case: PPV ratio and one-third octave level differences");
  AddVehicleOption(cmd, o.c);
  AddSiteOption(cmd, o.c);
  AddScreeningOptions(cmd, o.screening_settings);
  AddVerificationOptions(cmd, o.verification_settings);
  cmd->add_option("--speed", o.speed_kmh, "train speed [km/h] in " + SpeedRangeHelp())->capture_default_str();
  cmd->add_option("--distances", o.distances,
                  "receiver distances from the track centre line [m] in " + DistanceRangeHelp() + ", comma-separated")
      ->capture_default_str();
  cmd->add_option("--excitation", o.excitation,
                  "axle-loads (moving constant loads), smooth (perfect rail), full (with unevenness)")
      ->check(CLI::IsMember({"axle-loads", "smooth", "full"}))
      ->capture_default_str();
  cmd->add_option("--seed", o.seed,
                  "unevenness realisation seed (the same for both paths), in [0, " + std::to_string(kMaxSeed) + "]")
      ->capture_default_str();
  o.flexible_length_opt = cmd->add_option("--flexible-length", o.flexible_length,
                                          "length of the flexible FE track section centred on the receivers' foot "
                                          "point [m] > 0 (default: --verification's flexible_length_m, 300 in the built-in: the screening's +-150 m soil sum)");
  o.dt_opt = cmd->add_option("--dt", o.dt,
                             "time step [s] in (0, 1/(10 f)], f the higher of 100 Hz and the wheel-on-contact-spring "
                             "frequency (default: 1/(20 f), rounded down)");
  o.elements_per_bay_opt =
      cmd->add_option("--elements-per-bay", o.elements_per_bay, "rail elements per sleeper bay in [1, 32] (default: the site's)");
  o.record_rate_opt = cmd->add_option("--record-rate", o.record_rate_hz,
                                      "recording rate of the contact and ballast forces [Hz] in [250, 1/dt] "
                                      "(default: --verification's record_rate_Hz, 0 in the built-in: >= 8 x the highest frequency, i.e. 800; records every floor(1/(dt rate)) steps)");
  o.max_newton_opt = cmd->add_option("--max-newton-iterations", o.max_newton_iterations,
                                     "contact Newton iterations allowed per step, in [1, 1000] (default: --verification's, 30 in the built-in); the run "
                                     "fails if the mean exceeds half of it");
  cmd->add_flag("--no-compare", o.no_compare,
                "the time domain only: skip the screening and the comparison (no screening paths in the files, no "
                "comparison.csv or band_comparison.csv)");
  cmd->add_option("--out,-o", o.out, "output directory for CSV files (and plots)");
  cmd->add_flag("--force", o.force,
                "replace the contents of an existing --out directory that railvib wrote (it holds manifest.json)");
  cmd->add_flag("--ballast-forces", o.ballast_forces,
                "also write ballast_forces.csv: the one-rail ballast force at every sleeper of the flexible\n"
                "section and every record (tens to hundreds of MB for a whole train)");
  cmd->add_flag("--no-ballast-forces", o.no_ballast_forces,
                "deprecated: ballast_forces.csv is left out unless --ballast-forces is given");
  AddProfileOptions(cmd, o.profile);
  cmd->add_flag("--json", o.json, "print a JSON summary on stdout instead of the table");
  AddAssessOptions(cmd, o.assess);
  cmd->add_flag("--plot", o.plot, "write time_histories.png and spectra.png into --out");
  cmd->add_flag("--quiet,-q", o.quiet, "no progress bar");
  cmd->callback([] {
    if (o.no_ballast_forces)
      std::cerr << "note: --no-ballast-forces is the default now (ballast_forces.csv only with --ballast-forces)\n";
    RunVerify(o);
  });
}

}  // namespace railvib::cli
