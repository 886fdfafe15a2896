// railvib screen: the main job. Frequency-domain screening of one or more
// vehicles at one or more speeds: PPV, PPV/N, one-third octave spectra and the
// other indicators at the receivers (DESIGN.md "The screening path").
//
//   railvib screen                                   # Thalys at Mevergnies, 150 km/h, 5-40 m
//   railvib screen --vehicle thalys,eurostar,ice,freight --speed 100,150 --out study --plot
//   railvib screen --excitation axle-loads --distances 10 --json
//   railvib screen --realisations 20 --seed 7        # PPV statistics over unevenness realisations
//   railvib screen --cases sweep.csv --shard 3/16 --out shard3   # one task of a job array
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/screening/screening.hpp"
#include "screen_report.hpp"
#include "tuning_cli.hpp"

namespace railvib::cli {
namespace {

struct ScreenOptions {
  std::vector<std::string> vehicles{"thalys"};
  std::string site{"mevergnies"};
  std::vector<std::string> set_vehicle, set_site;
  std::string speeds_kmh{"150"};
  std::string distances{"5,10,20,40"};
  std::string excitation{"full"};
  std::int64_t seed = 1;  // signed, so that CLI11 rejects negative values instead of wrapping
  int realisations = 1;
  std::string out;
  bool force = false;
  bool json = false;
  bool plot = false;
  bool fit = false;
  std::string cases;
  std::string shard;
  std::string bands{"8:80"};
};


// Cases from the command line (vehicles x speeds) or from --cases FILE.csv.
std::vector<CaseSpec> BuildCases(const ScreenOptions& o) {
  std::vector<CaseSpec> cases;
  if (!o.cases.empty()) {
    const io::CsvData csv = io::ReadCsv(o.cases);
    const std::size_t cv = csv.Column("vehicle"), cs = csv.Column("site"), cp = csv.Column("speed_m_per_s");
    const bool has_set = csv.HasColumn("overrides");
    for (std::size_t r = 0; r < csv.rows.size(); ++r) {
      CaseSpec c;
      c.index = static_cast<int>(r);
      c.vehicle = csv.rows[r][cv];
      c.site = csv.rows[r][cs];
      c.speed = csv.Number(r, cp);
      if (has_set) {
        // "vehicle:key=value;site:key=value"
        for (const auto& item : SplitNonEmpty(csv.rows[r][csv.Column("overrides")], ';')) {
          if (item.rfind("vehicle:", 0) == 0) c.set_vehicle.push_back(item.substr(8));
          else if (item.rfind("site:", 0) == 0) c.set_site.push_back(item.substr(5));
          else
            throw ConfigError(o.cases + ": data row " + std::to_string(r + 1) + ": override '" + item +
                              "' must start with vehicle: or site:");
        }
      }
      cases.push_back(c);
    }
    if (cases.empty()) throw ConfigError(o.cases + ": no cases");
    return cases;
  }
  const std::vector<double> speeds = ParsePositiveList("--speed", o.speeds_kmh);
  int index = 0;
  for (const auto& v : o.vehicles)
    for (double s : speeds) {
      CaseSpec c;
      c.index = index++;
      c.vehicle = v;
      c.site = o.site;
      c.speed = units::KmhToMps(s);
      c.set_vehicle = o.set_vehicle;
      c.set_site = o.set_site;
      cases.push_back(c);
    }
  return cases;
}

double Percentile(std::vector<double> x, double q) {
  std::sort(x.begin(), x.end());
  const double pos = q * (static_cast<double>(x.size()) - 1.0);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const double t = pos - static_cast<double>(i);
  return i + 1 < x.size() ? (1 - t) * x[i] + t * x[i + 1] : x.back();
}

void RunScreen(const ScreenOptions& o) {
  if (o.realisations < 1 || o.realisations > 10000)
    throw ConfigError("--realisations " + std::to_string(o.realisations) + ": must be in [1, 10000]");
  if (o.plot && o.out.empty()) throw ConfigError("--plot writes its figures into --out DIR: give --out");
  const screening::Excitation excitation = screening::ParseExcitation(o.excitation);
  const std::vector<double> distances = ParsePositiveList("--distances", o.distances);
  const screening::BandRange band_range = ParseBandRange("--bands", o.bands);
  std::vector<CaseSpec> cases = BuildCases(o);
  if (!o.shard.empty()) {
    const auto [i, n] = ParseShard(o.shard);
    std::vector<CaseSpec> mine;
    for (const auto& c : cases)
      if (c.index % n == i) mine.push_back(c);
    cases = std::move(mine);
  }
  if (!o.out.empty()) PrepareOutputDir(o.out, o.force);

  std::map<std::string, std::unique_ptr<screening::Screening>> screens;  // by site + overrides
  std::vector<CaseOutcome> outcomes;
  for (const CaseSpec& c : cases) {
    CaseOutcome out;
    out.spec = c;
    out.vehicle = io::LoadVehicle(c.vehicle, c.set_vehicle);
    std::string key = c.site;
    for (const auto& s : c.set_site) key += "|" + s;
    auto& screen = screens[key];
    if (!screen) screen = std::make_unique<screening::Screening>(io::LoadSite(c.site, c.set_site));
    out.site = screen->site();
    screening::ScreeningCase sc;
    sc.speed = c.speed;
    sc.distances = distances;
    sc.excitation = excitation;
    sc.seed = static_cast<std::uint64_t>(o.seed);
    out.result = screen->Run(out.vehicle, sc);
    out.levels = screening::ComputeReceiverLevels(*screen, out.vehicle, sc, out.result, band_range);
    for (const auto& w : out.result.warnings) std::cerr << "warning: " << w << "\n";
    // PPV statistics over realisations (seed, seed+1, ...).
    out.ppv_samples.assign(distances.size(), {});
    for (std::size_t r = 0; r < distances.size(); ++r)
      out.ppv_samples[r].push_back(out.result.receivers[r].indicators.ppv);
    if (o.realisations > 1 && excitation == screening::Excitation::kFull) {
      sc.track_spectra = false;
      for (int k = 1; k < o.realisations; ++k) {
        sc.seed = static_cast<std::uint64_t>(o.seed) + static_cast<std::uint64_t>(k);
        const auto more = screen->Run(out.vehicle, sc);
        for (std::size_t r = 0; r < distances.size(); ++r)
          out.ppv_samples[r].push_back(more.receivers[r].indicators.ppv);
      }
    }
    for (auto& samples : out.ppv_samples) {
      double mean = 0.0;
      for (double x : samples) mean += x;
      mean /= static_cast<double>(samples.size());
      double var = 0.0;
      for (double x : samples) var += (x - mean) * (x - mean);
      const double sd = samples.size() > 1 ? std::sqrt(var / static_cast<double>(samples.size() - 1)) : 0.0;
      out.ppv_stats.push_back({mean, sd, Percentile(samples, 0.95)});
    }
    outcomes.push_back(std::move(out));
  }

  // --fit: PPV(d) = A (d/10 m)^-n per case, in log space (optimisation/attenuation_fit.hpp).
  if (o.fit) {
    if (distances.size() < 3)
      throw ConfigError("--fit needs at least 3 --distances (2 parameters and 1 degree of freedom), got " +
                        std::to_string(distances.size()));
    optimisation::AttenuationFitOptions fo;
    fo.reference_distance = 10.0;
    for (auto& out : outcomes) {
      std::vector<double> ppv;
      for (const auto& s : out.ppv_stats) ppv.push_back(s.mean);
      out.attenuation_fit = optimisation::FitAttenuation(distances, ppv, fo);
    }
  }

  ReportSettings rs;
  rs.fit = o.fit;
  rs.excitation = o.excitation;
  rs.seed = static_cast<std::uint64_t>(o.seed);
  rs.realisations = o.realisations;
  rs.band_range = band_range;
  if (!o.out.empty()) WriteScreenFiles(outcomes, rs, o.out, o.plot);
  if (o.json) {
    std::cout << ScreenJson(outcomes, rs);
    return;
  }
  PrintScreenTable(outcomes, rs, std::cout);
  if (!o.out.empty()) std::cout << "\nwrote " << o.out << "/ (summary.csv, bands.csv, time_histories.csv, "
                                << "spectra.csv, contact_forces.csv" << (o.plot ? ", *.png" : "") << ")\n";
}

}  // namespace

void RegisterScreen(CLI::App& app) {
  static ScreenOptions o;
  auto* cmd = app.add_subcommand(
      "screen",
      "screening (the main job): linearised frequency-domain vehicle/track/soil model; PPV, PPV/N,\n"
      "one-third octave spectra, rms, VdB and KB_F at the receivers, in milliseconds per case");
  cmd->add_option("--vehicle,-v", o.vehicles,
                  "vehicle presets (built-in names thalys, eurostar, ice, freight, or .toml paths), comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--site,-s", o.site, "site preset (built-in name or .toml path)")->capture_default_str();
  cmd->add_option("--set-vehicle", o.set_vehicle, "override a vehicle key, e.g. bogie_types[0].primary_stiffness_N_per_m=1.5e6");
  cmd->add_option("--set-site", o.set_site, "override a site key, e.g. track.support.railpad_stiffness_N_per_m=200e6");
  cmd->add_option("--speed", o.speeds_kmh, "train speeds [km/h], comma-separated")->capture_default_str();
  cmd->add_option("--distances", o.distances, "receiver distances from the track centre line [m], comma-separated")
      ->capture_default_str();
  cmd->add_option("--excitation", o.excitation,
                  "axle-loads (moving constant loads), smooth (multibody on a perfect rail), full (with unevenness)")
      ->check(CLI::IsMember({"axle-loads", "smooth", "full"}))
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "unevenness realisation seed, in [0, 2^63)")
      ->check(CLI::Range(std::int64_t{0}, std::numeric_limits<std::int64_t>::max()))
      ->capture_default_str();
  cmd->add_option("--realisations", o.realisations,
                  "PPV statistics over this many realisations (seeds seed, seed+1, ...)")
      ->capture_default_str();
  cmd->add_option("--out,-o", o.out, "output directory for CSV files (and plots)");
  cmd->add_flag("--force", o.force, "allow --out to overwrite an existing, non-empty directory");
  cmd->add_flag("--json", o.json, "print a JSON summary on stdout instead of the table");
  cmd->add_flag("--plot", o.plot, "write PNG plots (time histories, one-third octaves, PPV vs distance) into --out");
  cmd->add_flag("--fit", o.fit,
                "fit PPV(d) = A (d/10 m)^-n per vehicle and speed (log space, Ceres); adds n and its 95% CI "
                "to the table, JSON and summary.csv");
  cmd->add_option("--cases", o.cases,
                  "case list CSV with columns vehicle,site,speed_m_per_s[,overrides] (overrides: "
                  "'vehicle:key=value;site:key=value')");
  cmd->add_option("--shard", o.shard, "run only cases with index % N == i, given as i/N (job arrays)");
  cmd->add_option("--bands", o.bands,
                  "band range of the band-max column (largest one-third octave band level), LOWEST:HIGHEST "
                  "nominal centres [Hz]")
      ->capture_default_str();
  cmd->callback([] { RunScreen(o); });
}

}  // namespace railvib::cli
