// railvib screen: the main job. Frequency-domain screening of one or more
// vehicles at one or more speeds: PPV, PPV/N, one-third octave spectra and the
// other indicators at the receivers (DESIGN.md "The screening path").
//
//   railvib screen                                   # Thalys at Mevergnies, 150 km/h, 5-40 m
//   railvib screen --vehicle thalys,eurostar,ice,freight --speed 100,150 --out study --plot
//   railvib screen --excitation axle-loads --distances 10 --json
//   railvib screen --realisations 20 --seed 7        # PPV statistics over unevenness realisations
//   railvib screen --cases sweep.csv --shard 3/16 --out shard3   # one task of a job array
//   railvib screen --profile measured.csv --distances 10,20     # a measured rail profile
//   railvib screen --seed 3 --profile-out seed3.csv              # the realised profile, to replay
//   railvib screen --assess ns8176:C,din4150-2:residential:night,din4150-3:dwellings --passages 40
//   railvib screen --assess fta:residential:frequent --realisations 15 --criteria my_fta.toml
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <tuple>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "profile_options.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/unevenness/profile.hpp"
#include "railvib/study/screen_realisations.hpp"
#include "railvib/study/screen_report.hpp"
#include "tuning_cli.hpp"

namespace railvib::cli {
namespace {

// The memory a screen run may take by default [GB] (--max-memory-gb raises it): a
// workstation's share for one run.
constexpr double kDefaultMaxMemoryGb = 4.0;

struct ScreenOptions {
  std::vector<std::string> vehicles{"thalys"};
  std::string site{"mevergnies"};
  std::vector<std::string> set_vehicle, set_site;
  ScreeningOptions screening_settings;
  std::string speeds_kmh{"150"};
  std::string distances{"5,10,20,40"};
  std::string excitation{"full"};
  std::string seed{"1"};  // text, so that a sign or an out-of-range value is an error (ParseSeed)
  int realisations = 1;
  double max_memory_gb = kDefaultMaxMemoryGb;
  std::string out;
  bool force = false;
  bool json = false;
  bool plot = false;
  bool fit = false;
  std::string cases;
  std::string shard;
  ProfileOptions profile;
  // The options that a case list replaces: given together with --cases, an error.
  std::vector<const CLI::Option*> case_options;
  std::string bands{"8:80"};
  AssessSettings assess;
};

// Above these, the estimate is printed on stderr before the run starts.
constexpr double kNoteMemoryBytes = 1e9;
constexpr double kNoteSeconds = 10.0;
// Memory of the output tables per record row (its text, with the case key) [B], and
// the bytes per row of the CSV files (the same text).
constexpr double kTableBytesPerRow = RunTables::kBytesPerRecordRow;
constexpr double kFileBytesPerRow = RunTables::kBytesPerRecordRow;
// The process without the screening's caches: code, presets, FFT plans [B].
constexpr double kProcessBytes = 64e6;

// Cases from the command line (vehicles x speeds) or from --cases FILE.csv.
std::vector<CaseSpec> BuildCases(const ScreenOptions& o) {
  if (!o.cases.empty()) {
    for (const CLI::Option* opt : o.case_options)
      if (opt->count() > 0)
        throw ConfigError(opt->get_name() + " cannot be combined with --cases " + o.cases +
                          ": the case list gives every case's vehicle, site, speed and overrides");
    return ReadCaseList(o.cases);
  }
  if (!o.shard.empty())
    throw ConfigError("--shard " + o.shard + " selects cases of a case list: give --cases FILE.csv");
  std::vector<double> speeds_mps;
  for (double kmh : ParsePositiveList("--speed", o.speeds_kmh)) speeds_mps.push_back(units::KmhToMps(kmh));
  return CrossCases(o.vehicles, o.site, speeds_mps, o.set_vehicle, o.set_site);
}

std::string Join(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += "|" + i;
  return s;
}

// Every preset, override, speed and distance of the cases, resolved and checked
// before anything is computed (a bad last case must not fail after the first ones
// ran): the vehicles and the screenings (one per site and site overrides) the run uses.
struct ResolvedCases {
  std::map<std::string, io::VehicleParams> vehicles;                    // by name + overrides
  std::map<std::string, std::unique_ptr<screening::Screening>> screens;  // by site + overrides
  static std::string VehicleKey(const CaseSpec& c) { return c.vehicle + Join(c.set_vehicle); }
  static std::string SiteKey(const CaseSpec& c) { return c.site + Join(c.set_site); }
};

ResolvedCases ResolveCases(const ScreenOptions& o, const std::vector<CaseSpec>& cases,
                           const std::vector<double>& distances, screening::Excitation excitation) {
  ResolvedCases rc;
  // One set of numerical settings for every site, read once.
  const screening::ScreeningSettings settings = LoadScreeningOptions(o.screening_settings);
  for (const CaseSpec& c : cases) {
    // Where a case comes from, for messages: the case list row, or the command line.
    const std::string where =
        o.cases.empty() ? std::string() : o.cases + ": data row " + std::to_string(c.index + 1) + ": ";
    try {
      const std::string vk = ResolvedCases::VehicleKey(c);
      if (!rc.vehicles.count(vk)) rc.vehicles.emplace(vk, io::LoadVehicle(c.vehicle, c.set_vehicle));
      auto& screen = rc.screens[ResolvedCases::SiteKey(c)];
      if (!screen) {
        // The first run on a site and speed builds the transfers (seconds, minutes on a
        // layered soil): a bar per stage on a terminal, one progress state per site;
        // warm runs never show one.
        screening::ScreeningSettings site_settings = settings;
        site_settings.progress = StageProgress("first run on this site and speed: ", true);
        screen = std::make_unique<screening::Screening>(io::LoadSite(c.site, c.set_site), std::move(site_settings));
      }
      screening::ScreeningCase sc;
      sc.speed = c.speed;
      sc.distances = distances;
      sc.excitation = excitation;
      screening::CheckCase(screen->site(), screen->settings(), sc);
    } catch (const io::OverrideError& e) {
      if (o.cases.empty()) throw;
      throw ConfigError(where + "override '" + io::KindWord(e.kind) + ":" + e.assignment + "' (" + e.preset +
                        "): " + e.reason);
    } catch (const ConfigError& e) {
      if (o.cases.empty()) throw;
      throw ConfigError(where + e.what());
    }
  }
  return rc;
}

std::string Gb(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f GB", bytes / 1e9);
  return buf;
}

// The memory and time of the whole run, estimated before it starts: the screening
// caches of every distinct (site, speed, record length) stay until the end, plus the
// output tables. Refused beyond --max-memory-gb.
struct RunEstimate {
  double memory_bytes = 0.0;
  double seconds = 0.0;
  double file_bytes = 0.0;  // --out: the CSV files
  std::string detail;       // "N cases, R receivers, up to B bins x L lines"
};

RunEstimate EstimateRun(const ScreenOptions& o, const ResolvedCases& rc, const std::vector<CaseSpec>& cases,
                        const std::vector<double>& distances, screening::Excitation excitation) {
  RunEstimate e;
  e.memory_bytes = kProcessBytes;
  std::set<std::tuple<std::string, double, int>> cached;
  int max_bins = 0, lines = 0;
  for (const CaseSpec& c : cases) {
    screening::ScreeningCase sc;
    sc.speed = c.speed;
    sc.distances = distances;
    sc.excitation = excitation;
    const auto& screen = *rc.screens.at(ResolvedCases::SiteKey(c));
    const auto ce = screen.EstimateCost(rc.vehicles.at(ResolvedCases::VehicleKey(c)), sc);
    if (cached.emplace(ResolvedCases::SiteKey(c), c.speed, ce.num_samples).second) {
      e.memory_bytes += ce.cache_memory;
      e.seconds += ce.seconds;
    }
    max_bins = std::max(max_bins, ce.num_bins);
    lines = std::max(lines, ce.num_lines);
    // Output tables: time histories and spectra of every receiver (rows).
    const double cells = static_cast<double>(distances.size()) * (ce.num_samples + 2.0 * ce.num_bins);
    if (!o.out.empty()) {
      e.memory_bytes += kTableBytesPerRow * cells;
      e.file_bytes += kFileBytesPerRow * cells;
    }
  }
  e.detail = std::to_string(cases.size()) + " case" + (cases.size() == 1 ? "" : "s") + ", " +
             std::to_string(distances.size()) + " receiver" + (distances.size() == 1 ? "" : "s") + ", up to " +
             std::to_string(max_bins) + " frequency bins x " + std::to_string(lines) + " wavenumber lines";
  return e;
}

void CheckResources(const ScreenOptions& o, const RunEstimate& e) {
  if (!(o.max_memory_gb > 0.0) || !std::isfinite(o.max_memory_gb))
    throw ConfigError("--max-memory-gb " + GeneralNumber(o.max_memory_gb) + " is outside the allowed range (0, inf) GB");
  char line[256];
  std::snprintf(line, sizeof line, "estimate: %s: up to %s of memory, about %.0f s of CPU time%s", e.detail.c_str(),
                Gb(e.memory_bytes).c_str(), e.seconds,
                o.out.empty() ? "" : (", " + Gb(e.file_bytes) + " of CSV files").c_str());
  if (e.memory_bytes > o.max_memory_gb * 1e9)
    throw ConfigError(std::string(line) + ", beyond the limit of " + Gb(o.max_memory_gb * 1e9) +
                      " (--max-memory-gb): use fewer receivers, cases or speeds, or raise --max-memory-gb");
  if (e.memory_bytes > kNoteMemoryBytes || e.seconds > kNoteSeconds) std::cerr << "note: " << line << "\n";
}

// The options of a run, checked and parsed (every option before any preset or case).
struct ScreenInputs {
  std::uint64_t seed = 0;
  screening::Excitation excitation{};
  std::vector<double> distances;
  screening::BandRange band_range{};
  AssessmentPlan assessment_plan;
};

ScreenInputs CheckOptions(const ScreenOptions& o) {
  if (o.realisations < 1 || o.realisations > 10000)
    throw ConfigError("--realisations " + std::to_string(o.realisations) + ": must be in [1, 10000]");
  if (o.plot && o.out.empty()) throw ConfigError("--plot writes its figures into --out DIR: give --out");
  ScreenInputs in;
  in.seed = ParseSeed("--seed", o.seed);
  if (in.seed > kMaxSeed - static_cast<std::uint64_t>(o.realisations - 1))
    throw ConfigError("--seed " + o.seed + " with --realisations " + std::to_string(o.realisations) +
                      ": the seeds seed .. seed + realisations - 1 must stay in [0, " + std::to_string(kMaxSeed) + "]");
  in.excitation = screening::ParseExcitation(o.excitation);
  o.profile.Check(o.excitation);
  if (o.profile.given() && o.realisations > 1)
    throw ConfigError("--realisations " + std::to_string(o.realisations) +
                      " with --profile: a measured profile is one deterministic excitation, with no realisations to "
                      "average over; give --realisations 1 or leave out --profile");
  in.distances = ParsePositiveList("--distances", o.distances);
  if (o.fit && in.distances.size() < 3)
    throw ConfigError("--fit needs at least 3 --distances (2 parameters and 1 degree of freedom), got " +
                      std::to_string(in.distances.size()));
  in.band_range = ParseBandRange("--bands", o.bands);
  // Nominal centres in order, as tune and sensitivity require (a range beyond max_freq is
  // allowed here: its upper bands are empty, and the default 8:80 stays valid at 50 Hz).
  try {
    screening::Validate(in.band_range, std::numeric_limits<double>::infinity());
  } catch (const ConfigError& e) {
    throw ConfigError("--bands '" + o.bands + "': " + e.what());
  }
  in.assessment_plan = PlanAssessment(o.assess);
  return in;
}

// The rail profile of each site: --profile conditioned onto the site's period over the
// stretch the receivers feel, or the site's realisation of the seed (for --profile-out).
struct SiteProfiles {
  std::map<std::string, unevenness::PeriodicProfile> profiles;  // by site key
  std::map<std::string, double> min_wavelength;
};

SiteProfiles ResolveProfiles(const ScreenOptions& o, const ScreenInputs& in, const ResolvedCases& resolved) {
  SiteProfiles sp;
  if (in.excitation == screening::Excitation::kFull && (o.profile.given() || !o.profile.out.empty()))
    for (const auto& [key, screen] : resolved.screens) {
      if (o.profile.given()) {
        screening::ScreeningCase sc;
        sc.distances = in.distances;
        const auto conditioned =
            LoadRunProfile(o.profile, screen->site(), screening::ProfileSpan(screen->settings(), sc));
        sp.profiles[key] = conditioned.profile;
        sp.min_wavelength[key] = conditioned.min_wavelength;
      } else {
        sp.profiles[key] = unevenness::RandomProfile(screen->site().unevenness, in.seed);
        sp.min_wavelength[key] = screen->site().unevenness.min_wavelength;
      }
    }
  if (!o.profile.out.empty() && sp.profiles.size() > 1) {
    const auto& first = sp.profiles.begin()->second.lines();
    for (const auto& [key, p] : sp.profiles) {
      bool same = p.lines().size() == first.size();
      for (std::size_t i = 0; same && i < first.size(); ++i)
        same = p.lines()[i].amplitude == first[i].amplitude && p.lines()[i].phase == first[i].phase;
      if (!same)
        throw ConfigError("--profile-out writes one profile, but the cases' sites have different rail profiles (" +
                          sp.profiles.begin()->first + " and " + key + "): screen one site at a time");
    }
  }
  return sp;
}

// The cases' runs, each with its realisations and assessment.
std::vector<CaseOutcome> RunCases(const ScreenOptions& o, const ScreenInputs& in, const ResolvedCases& resolved,
                                  const std::vector<CaseSpec>& cases, const SiteProfiles& sp) {
  std::vector<CaseOutcome> outcomes;
  std::set<std::string> warned;  // a warning shared by several cases (e.g. one speed's) is printed once
  for (const CaseSpec& c : cases) {
    CaseOutcome out;
    out.spec = c;
    out.vehicle = resolved.vehicles.at(ResolvedCases::VehicleKey(c));
    const auto& screen = resolved.screens.at(ResolvedCases::SiteKey(c));
    out.site = screen->site();
    screening::ScreeningCase sc;
    sc.speed = c.speed;
    sc.distances = in.distances;
    sc.excitation = in.excitation;
    sc.seed = in.seed;
    if (o.profile.given() && in.excitation == screening::Excitation::kFull)
      sc.profile = sp.profiles.at(ResolvedCases::SiteKey(c));
    out.key.case_index = c.index;
    out.key.vehicle = out.vehicle.name;
    out.key.site = out.site.name;
    out.key.overrides = OverridesText(c.set_vehicle, c.set_site);
    out.key.excitation = o.excitation;
    if (in.excitation == screening::Excitation::kFull && !o.profile.given()) out.key.seed = in.seed;
    if (o.profile.given()) out.key.profile = o.profile.file;
    out.key.speed = c.speed;
    out.result = screen->Run(out.vehicle, sc);
    out.levels = screening::ComputeReceiverLevels(*screen, out.vehicle, sc, out.result, in.band_range);
    for (const auto& w : out.result.warnings)
      if (warned.insert(w).second) std::cerr << "warning: " << w << "\n";
    CompleteRealisations(*screen, sc, o.realisations, &in.assessment_plan, out);
    outcomes.push_back(std::move(out));
  }
  return outcomes;
}

// --fit: PPV(d) = A (d/10 m)^-n per case, in log space (optimisation/attenuation_fit.hpp).
void FitAttenuations(const std::vector<double>& distances, std::vector<CaseOutcome>& outcomes) {
  optimisation::AttenuationFitSettings fo;
  fo.reference_distance = 10.0;
  for (auto& out : outcomes) {
    std::vector<double> ppv;
    for (const auto& s : out.ppv_stats) ppv.push_back(s.mean);
    out.attenuation_fit = optimisation::FitAttenuation(distances, ppv, fo);
  }
}

// The files, the profile and the table or JSON of a run.
void Report(const ScreenOptions& o, const ScreenInputs& in, const ResolvedCases& resolved, const SiteProfiles& sp,
            const RunEstimate& estimate, std::vector<CaseOutcome>& outcomes, OutputDir& out_dir) {
  LabelCases(outcomes);
  ReportSettings rs;
  rs.fit = o.fit;
  rs.excitation = o.excitation;
  rs.seed = in.seed;
  rs.profile = o.profile.file;
  rs.realisations = o.realisations;
  rs.estimated_memory = estimate.memory_bytes;
  rs.estimated_cpu_time = estimate.seconds;
  const std::string profile_what =
      o.profile.given() ? "--profile " + o.profile.file + " as conditioned by railvib screen"
                        : "the site's random profile, seed " + std::to_string(in.seed) + " (railvib screen)";
  auto write_profile = [&] {
    if (o.profile.out.empty() || sp.profiles.empty()) return;
    WriteRunProfile(o.profile, sp.profiles.begin()->second, sp.min_wavelength.begin()->second,
                    profile_what + ", site " + resolved.screens.begin()->second->site().name);
  };
  rs.band_range = in.band_range;
  if (!in.assessment_plan.empty()) rs.assessment = &in.assessment_plan;
  if (!resolved.screens.empty()) rs.screening_settings = &resolved.screens.begin()->second->settings();
  if (!out_dir.empty()) {
    out_dir.Create();
    WriteScreenFiles(outcomes, rs, o.out, o.plot);
    write_profile();
    out_dir.Commit();
  } else {
    write_profile();
  }
  if (o.json) {
    std::cout << ScreenJson(outcomes, rs);
    return;
  }
  PrintScreenTable(outcomes, rs, std::cout);
  if (!o.out.empty())
    std::cout << "\nwrote " << o.out << "/ (summary.csv, bands.csv, time_histories.csv, ground_spectra.csv, "
              << "track_spectra.csv, contact_forces.csv, the resolved presets, screening_settings.toml" << (o.fit ? ", attenuation_fit.csv" : "")
              << (o.assess.given() ? ", assessment.csv" : "") << (o.plot ? ", *.png" : "") << ", manifest.json)\n";
  if (!o.profile.out.empty()) std::cout << "wrote " << o.profile.out << " (the rail profile of the run)\n";
}

// A --bands range other than the default must lie within the screening's max_freq, as
// tune and sensitivity require: bands above it hold no response, and the summary would
// speak of a band range that was not computed. (The default 8:80 stays valid at a lower
// max_freq: its upper bands are then empty, as the footnote's range says.)
void CheckBandsWithin(const ScreenOptions& o, const ScreenInputs& in, const ResolvedCases& resolved) {
  if (o.bands == ScreenOptions{}.bands || resolved.screens.empty()) return;
  const double max_freq = resolved.screens.begin()->second->settings().max_freq;
  try {
    screening::Validate(in.band_range, max_freq);
  } catch (const ConfigError& e) {
    throw ConfigError("--bands '" + o.bands + "': " + e.what() +
                      "; lower --bands, or raise the screening's band limit with --set-screening max_freq_Hz=...");
  }
}

void RunScreen(const ScreenOptions& o) {
  // Every option, preset and case is checked here, before any computation.
  const ScreenInputs in = CheckOptions(o);
  std::vector<CaseSpec> cases = BuildCases(o);
  // Every case of a list, not only this shard's: a bad row fails every task at once
  // rather than one task hours later.
  ResolvedCases resolved = ResolveCases(o, cases, in.distances, in.excitation);
  CheckBandsWithin(o, in, resolved);
  if (!o.shard.empty()) {
    const auto [i, n] = ParseShard(o.shard);
    cases = ShardCases(cases, i, n);
  }
  const RunEstimate estimate = EstimateRun(o, resolved, cases, in.distances, in.excitation);
  CheckResources(o, estimate);
  const SiteProfiles sp = ResolveProfiles(o, in, resolved);
  OutputDir out_dir(o.out, o.force, "screen");
  if (o.force && out_dir.Contains(o.profile.file))
    throw ConfigError("--profile '" + o.profile.file + "' lies in --out '" + o.out +
                      "', whose contents --force replaces: move it out first");
  WarnIfCacheUnwritable();

  std::vector<CaseOutcome> outcomes = RunCases(o, in, resolved, cases, sp);
  if (o.fit) FitAttenuations(in.distances, outcomes);
  Report(o, in, resolved, sp, estimate, outcomes, out_dir);
}

}  // namespace

void RegisterScreen(CLI::App& app) {
  static ScreenOptions o;
  auto* cmd = app.add_subcommand(
      "screen",
      "screening (the main job): linearised frequency-domain vehicle/track/soil model; PPV, PPV/N,\n"
      "one-third octave spectra, rms, VdB and KB_F at the receivers, in milliseconds per case");
  o.case_options.push_back(
      cmd->add_option("--vehicle,-v", o.vehicles,
                      "vehicle presets (built-in names thalys, eurostar, ice, freight, or .toml paths), comma-separated")
          ->delimiter(',')
          ->capture_default_str());
  o.case_options.push_back(
      cmd->add_option("--site,-s", o.site, "site preset (built-in name or .toml path)")->capture_default_str());
  o.case_options.push_back(cmd->add_option(
      "--set-vehicle", o.set_vehicle, "override a vehicle key, e.g. bogie_types[0].primary_stiffness_N_per_m=1.5e6"));
  o.case_options.push_back(
      cmd->add_option("--set-site", o.set_site, "override a site key, e.g. track.support.railpad_stiffness_N_per_m=200e6"));
  o.case_options.push_back(
      cmd->add_option("--speed", o.speeds_kmh, "train speeds [km/h] in " + SpeedRangeHelp() + ", comma-separated")
          ->capture_default_str());
  cmd->add_option("--distances", o.distances,
                  "receiver distances from the track centre line [m] in " + DistanceRangeHelp() + ", comma-separated")
      ->capture_default_str();
  AddScreeningOptions(cmd, o.screening_settings);
  cmd->add_option("--excitation", o.excitation,
                  "axle-loads (moving constant loads), smooth (multibody on a perfect rail), full (with unevenness)")
      ->check(CLI::IsMember({"axle-loads", "smooth", "full"}))
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "unevenness realisation seed, in [0, " + std::to_string(kMaxSeed) + "]")
      ->capture_default_str();
  cmd->add_option("--realisations", o.realisations,
                  "PPV statistics over this many realisations (seeds seed, seed+1, ...), in [1, 10000]")
      ->capture_default_str();
  cmd->add_option("--max-memory-gb", o.max_memory_gb,
                  "refuse a run whose estimated memory (printed on stderr when large) exceeds this [GB]")
      ->capture_default_str();
  cmd->add_option("--out,-o", o.out, "output directory for CSV files (and plots)");
  cmd->add_flag("--force", o.force,
                "replace the contents of an existing --out directory that railvib wrote (it holds manifest.json)");
  cmd->add_flag("--json", o.json, "print a JSON summary on stdout instead of the table");
  cmd->add_flag("--plot", o.plot, "write PNG plots (time histories, one-third octaves, PPV vs distance) into --out");
  AddProfileOptions(cmd, o.profile);
  cmd->add_flag("--fit", o.fit,
                "fit PPV(d) = A (d/10 m)^-n per case (log space, Ceres); adds n and its 95% CI to the table "
                "and JSON, and writes attenuation_fit.csv");
  cmd->add_option("--cases", o.cases,
                  "case list CSV with columns vehicle,site, speed_m_per_s or speed_kmh, and optionally overrides "
                  "('vehicle:key=value;site:key=value'); replaces --vehicle, --site, --speed and --set-*");
  cmd->add_option("--shard", o.shard, "with --cases: run only cases with index % N == i, given as i/N (job arrays)");
  cmd->add_option("--bands", o.bands,
                  "band range of the band-max column (largest one-third octave band level), LOWEST:HIGHEST "
                  "nominal centres [Hz]")
      ->capture_default_str();
  AddAssessOptions(cmd, o.assess);
  cmd->callback([] { RunScreen(o); });
}

}  // namespace railvib::cli
