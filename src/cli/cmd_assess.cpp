// railvib assess: how sure is a prediction? A Monte Carlo or Latin-hypercube study of
// the screening over uncertain inputs (issue 19, uncertainty): per metric and distance the
// mean, sd and percentiles; per criterion the probability that it is exceeded with its
// sampling error; the inputs ranked by their share of the variance (SRC² from the
// samples, and first-order shares from the elasticities at the inputs' means).
//
//   railvib assess --uncertainty soil_track_vehicle --samples 200 --distances 10,20
//   railvib assess --uncertainty vehicle_unevenness --samples 1000 --assess ns8176:C,fta:residential:frequent
//   railvib assess --uncertainty my.toml --method mc --samples 400 --shard 0/4 --out part0
//   railvib assess --combine part0,part1,part2,part3 --out study --plot
//   railvib assess --site my_site.toml --vehicle my_train.toml   # their [uncertainty] sections
//
// Method: the inputs (io/uncertainty_loader.hpp) are drawn by assessment/
// uncertainty_sampling.hpp (reproducible per sample), each sample's case runs on the
// screening (optimisation/uncertainty_evaluation.hpp: one Screening per distinct site,
// the level factor and soil scale exact shortcuts), and the statistics come from the
// sample table alone and the probes' elasticities.csv (assess_study.hpp, which runs the
// study for this command and for the Python module alike), so shards combine exactly.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>

#include "railvib/study/assess_study.hpp"
#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/assessment/ns8176.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/plot.hpp"
#include "railvib/io/uncertainty_loader.hpp"

namespace railvib::cli {
namespace {

namespace fs = std::filesystem;

struct AssessCliOptions {
  CaseOptions c;
  ScreeningOptions screening;
  AssessSettings assess;
  std::string uncertainty;
  std::string method{"lhs"};
  long long samples{100};
  std::string sample_seed{"1"};
  double speed_kmh{150.0};
  std::string distances{"10,20"};
  std::string excitation{"full"};
  std::string seed{"1"};
  std::string shard;
  std::string combine;
  int threads{0};
  bool cache_every_site{false};
  bool no_soil_similarity{false};
  bool no_elasticities{false};
  bool no_preset_uncertainty{false};
  std::string out;
  bool force{false};
  bool json{false};
  bool plot{false};
  bool quiet{false};
};

// What the run reports about itself (not part of the statistics).
struct RunInfo {
  double seconds{};
  optimisation::UncertaintyRunStats stats{};
  bool ran{false};
};

std::string Printed(double v, const std::string& unit) {
  char buf[64];
  if (unit == "m/s") std::snprintf(buf, sizeof buf, "%.4g", units::MpsToMmps(v));
  else if (unit == "m/s/N") std::snprintf(buf, sizeof buf, "%.4g", PpvPerNPrinted(v));
  else std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}
std::string PrintedUnit(const std::string& unit) {
  return unit == "m/s" ? "mm/s" : unit == "m/s/N" ? "um/s/kN" : unit;
}

// The study: its samples, vehicle, site and speed, its inputs and (after a run) its sites and time.
void PrintStudyHeader(const StudyInfo& info, const RunInfo& run, std::ostream& out) {
  char line[512];
  std::snprintf(line, sizeof line, "uncertainty study %s: %zu samples (%s, seed %llu), %s on %s at %.0f km/h\n",
                info.uncertainty.c_str(), info.samples_total, info.method == "mc" ? "Monte Carlo" : "Latin hypercube",
                static_cast<unsigned long long>(info.sample_seed), info.vehicle.c_str(), info.site.c_str(),
                units::MpsToKmh(info.speed));
  out << line << "inputs:";
  for (const auto& in : info.inputs) out << " " << in;
  out << "\n";
  if (run.ran) {
    std::snprintf(line, sizeof line,
                  "%.1f s: %zu distinct sites (%zu Screening objects), %zu samples on a soil scaled exactly "
                  "(E, rho x s), %zu on the base soil's Green's table (similar soils)\n",
                  run.seconds, run.stats.num_sites, run.stats.num_screenings, run.stats.num_soil_scaled,
                  run.stats.num_similar_soil);
    out << line;
  }
}

// The summaries per metric and distance, and the first-order estimate where there is one.
void PrintSummaries(const StudyReport& rep, std::ostream& out) {
  char line[512];
  std::snprintf(line, sizeof line, "\n%-44s %6s %10s %10s %10s %10s %10s %10s  %s\n", "metric", "d [m]", "mean", "sd",
                "p5", "p50", "p95", "mean+1.8sd", "unit");
  out << line;
  for (const auto& s : rep.summary) {
    std::snprintf(line, sizeof line, "%-44s %6.1f %10s %10s %10s %10s %10s %10s  %s\n", s.metric.c_str(), s.distance,
                  Printed(s.s.mean, s.unit).c_str(), Printed(s.s.std_dev, s.unit).c_str(),
                  Printed(s.s.p05, s.unit).c_str(), Printed(s.s.p50, s.unit).c_str(), Printed(s.s.p95, s.unit).c_str(),
                  Printed(s.s.statistical_maximum, s.unit).c_str(), PrintedUnit(s.unit).c_str());
    out << line;
  }
  out << "(v_w_max: NS 8176 v_w,max of each sample; its mean+1.8sd is v_w,95 over the samples)\n";
  if (std::any_of(rep.summary.begin(), rep.summary.end(), [](const SummaryRow& s) { return s.has_first_order; })) {
    std::snprintf(line, sizeof line, "\nfirst-order estimate (elasticities at the inputs' means):\n%-44s %6s %10s %10s %10s %10s  %s\n",
                  "metric", "d [m]", "at means", "mean", "1st-ord sd", "sd", "unit");
    out << line;
    for (const auto& s : rep.summary) {
      if (!s.has_first_order) continue;
      std::snprintf(line, sizeof line, "%-44s %6.1f %10s %10s %10s %10s  %s\n", s.metric.c_str(), s.distance,
                    Printed(s.value_at_mean, s.unit).c_str(), Printed(s.s.mean, s.unit).c_str(),
                    Printed(s.first_order_std, s.unit).c_str(), Printed(s.s.std_dev, s.unit).c_str(),
                    PrintedUnit(s.unit).c_str());
      out << line;
    }
    out << "(1st-ord sd = value at means x sqrt(sum (e c)^2), e the elasticity, c = sd/mean of each input; it leaves\n"
           " out the seeds, discrete inputs and second-order terms, so it is below the sampled sd by their part)\n";
  }
}

// The probability of exceedance per criterion and distance.
void PrintExceedance(const StudyInfo& info, const StudyReport& rep, std::ostream& out) {
  char line[512];
  if (!rep.exceedance.empty()) {
    std::snprintf(line, sizeof line, "\n%-34s %6s %12s %12s %10s  %s\n", "criterion", "d [m]", "P(exceed)", "std err",
                  "limit", "note");
    out << line;
    for (const auto& e : rep.exceedance) {
      const std::string unit = info.criteria_in_vdb[e.criterion] ? "VdB" : "m/s";
      std::string note;
      if (e.has_statistical_maximum)
        note = "v_w,95 over the samples " + Printed(e.statistical_maximum, "m/s") + " mm/s: " +
               (e.statistical_maximum_exceeds ? "exceeds" : "within") + " the class limit";
      if (e.limit_min != e.limit_max) note = "limit varies with the dominant frequency: " + Printed(e.limit_min, unit) +
                                            "-" + Printed(e.limit_max, unit) + " " + PrintedUnit(unit);
      std::snprintf(line, sizeof line, "%-34s %6.1f %12.4f %12.4f %10s  %s\n", info.criteria[e.criterion].c_str(),
                    e.distance, e.e.probability, e.e.std_error,
                    (Printed(e.limit_max, unit) + " " + PrintedUnit(unit)).c_str(), note.c_str());
      out << line;
    }
    out << (info.method == "mc" ? "(std err: binomial sqrt(p(1-p)/n))\n"
                                : "(std err: binomial x sqrt(n/(n-1)), an upper bound for a Latin hypercube)\n");
  }
}

// The inputs ranked by share of the variance of ln(PPV) per distance (SRC^2, and first-order).
void PrintRankings(const StudyInfo& info, const StudyReport& rep, std::ostream& out) {
  char line[512];
  out << "\nranking of the inputs by share of the variance of ln(PPV) (standardised regression coefficients on ln "
         "inputs; seeds not regressed)\n";
  for (double d : info.distances) {
    double r2 = 0.0;
    std::string note;
    std::snprintf(line, sizeof line, "  %g m:", d);
    out << line;
    for (const auto& k : rep.ranking) {
      if (k.distance != d || k.metric != "ppv") continue;
      r2 = k.r_squared;
      note = k.note;
      if (!k.valid) continue;
      std::snprintf(line, sizeof line, "  %d. %s %.0f%% (SRC %+.2f)", k.rank, k.input.c_str(), 100.0 * k.share,
                    k.coefficient);
      out << line;
    }
    if (std::none_of(rep.ranking.begin(), rep.ranking.end(), [&](const RankingRow& k) { return k.distance == d; }))
      out << "  (no input to rank: seeds are not regressed on)";
    else if (!note.empty()) out << "  " << note;
    else {
      std::snprintf(line, sizeof line, "  [R^2 %.2f]", r2);
      out << line;
    }
    out << "\n";
  }
  if (!rep.first_order_method.empty()) {
    out << "ranking by first-order share (e c)^2 / sum (e c)^2 of ln(PPV) (e: elasticity at the inputs' means, c: CoV "
           "of the input)\n";
    for (double d : info.distances) {
      std::snprintf(line, sizeof line, "  %g m:", d);
      out << line;
      std::vector<const RankingRow*> fo;
      std::string without;
      for (const auto& k : rep.ranking) {
        if (k.distance != d || k.metric != "ppv") continue;
        if (k.first_order_rank > 0) fo.push_back(&k);
        else without += (without.empty() ? "" : ", ") + k.input;
      }
      std::sort(fo.begin(), fo.end(),
                [](const RankingRow* a, const RankingRow* b) { return a->first_order_rank < b->first_order_rank; });
      for (const RankingRow* k : fo) {
        std::snprintf(line, sizeof line, "  %d. %s %.0f%% (e %+.3f, CoV %.1f%%)", k->first_order_rank, k->input.c_str(),
                      100.0 * k->first_order_share, k->elasticity, 100.0 * k->input_cov);
        out << line;
      }
      if (!without.empty()) out << "  (no elasticity: " << without << ")";
      out << "\n";
    }
  }
}

void PrintReport(const StudyInfo& info, const StudyReport& rep, const RunInfo& run, std::ostream& out) {
  PrintStudyHeader(info, run, out);
  PrintSummaries(rep, out);
  PrintExceedance(info, rep, out);
  PrintRankings(info, rep, out);
}

// Exceedance curves P(value > x) per distance, one panel per criterion (or PPV without
// criteria), the limit drawn as a vertical line.
void PlotExceedance(const StudyInfo& info, const std::vector<SampleRow>& rows, const fs::path& path) {
  io::Figure fig;
  fig.title = "exceedance: " + info.uncertainty + ", " + info.vehicle + " on " + info.site;
  auto panel_for = [&](const std::string& title, const std::string& unit,
                       const std::function<double(const SampleRow&)>& value, const std::vector<double>& limits) {
    io::PlotPanel p;
    p.title = title;
    const bool vdb = unit == "VdB";
    p.x_axis = {vdb ? "value [VdB]" : "value [mm/s]", !vdb, {}, {}};
    p.y_axis = {"P(value > x) [-]", false, 0.0, 1.0};
    for (double d : info.distances) {
      std::vector<double> v;
      for (const SampleRow* r : RowsAt(rows, d)) v.push_back(vdb ? value(*r) : units::MpsToMmps(value(*r)));
      std::sort(v.begin(), v.end());
      io::PlotSeries s;
      s.title = io::CsvNumber(d) + " m";
      const double n = static_cast<double>(v.size());
      for (std::size_t k = 0; k < v.size(); ++k) {  // a step: 1 - k/n just below, 1 - (k+1)/n at x_(k)
        s.x.insert(s.x.end(), {v[k], v[k]});
        s.y.insert(s.y.end(), {1.0 - static_cast<double>(k) / n, 1.0 - static_cast<double>(k + 1) / n});
      }
      p.series.push_back(std::move(s));
    }
    for (double l : limits) p.markers.push_back({vdb ? l : units::MpsToMmps(l), "limit"});
    fig.panels.push_back(std::move(p));
  };
  if (info.criteria.empty()) {
    panel_for("PPV", "m/s", [](const SampleRow& r) { return r.metrics[0]; }, {});
  }
  for (std::size_t c = 0; c < info.criteria.size(); ++c) {
    std::set<double> limits;
    for (const auto& r : rows) limits.insert(r.crit_limit[c]);
    std::vector<double> drawn(limits.begin(), limits.end());
    if (drawn.size() > 2) drawn = {drawn.front(), drawn.back()};
    const bool din2 = info.criteria_standard[c] == "din4150-2";
    panel_for(info.criteria[c] + " (" + info.criteria_metric[c] +
                  (din2 ? "; the verdict is the whole rule: KB_Fmax against A_u, A_o, then KB_FTr against A_r)" : ")"),
              info.criteria_in_vdb[c] ? "VdB" : "m/s", [c](const SampleRow& r) { return r.crit_value[c]; }, drawn);
  }
  io::RenderFigure(fig, path);
}

// The percentile band (5, 50, 95 %) and the mean against distance, one panel per metric
// and per criterion, each criterion's limit drawn as a line.
void PlotBands(const StudyInfo& info, const StudyReport& rep, const fs::path& path) {
  io::Figure fig;
  fig.title = "distribution against distance: " + info.uncertainty + ", " + info.vehicle + " on " + info.site;
  std::vector<std::string> metrics;
  for (const auto& s : rep.summary)
    if (std::find(metrics.begin(), metrics.end(), s.metric) == metrics.end()) metrics.push_back(s.metric);
  for (const auto& m : metrics) {
    io::PlotPanel p;
    p.title = m + " (p5, p50, p95 and mean over the samples)";
    std::string unit;
    io::PlotSeries p5{"p5", {}, {}, io::PlotStyle::kLinesPoints, 1.0}, p50{"p50", {}, {}, io::PlotStyle::kLinesPoints, 2.0},
        p95{"p95", {}, {}, io::PlotStyle::kLinesPoints, 1.0}, mean{"mean", {}, {}, io::PlotStyle::kLines, 1.0};
    for (const auto& s : rep.summary) {
      if (s.metric != m) continue;
      unit = s.unit;
      const double f = unit == "VdB" ? 1.0 : unit == "m/s/N" ? PpvPerNPrinted(1.0) : units::MpsToMmps(1.0);
      for (auto [series, v] : {std::pair{&p5, s.s.p05}, {&p50, s.s.p50}, {&p95, s.s.p95}, {&mean, s.s.mean}}) {
        series->x.push_back(s.distance);
        series->y.push_back(v * f);
      }
    }
    p.x_axis = {"distance [m]", true, {}, {}};
    p.y_axis = {m + " [" + PrintedUnit(unit) + "]", unit != "VdB", {}, {}};
    p.series = {p5, p50, p95, mean};
    for (const auto& e : rep.exceedance) {
      if (m != info.criteria[e.criterion] + " " + info.criteria_metric[e.criterion]) continue;
      const double f = unit == "VdB" ? 1.0 : units::MpsToMmps(1.0);
      if (p.series.size() == 4) p.series.push_back({"limit", {}, {}, io::PlotStyle::kLinesPoints, 2.5});
      p.series.back().x.push_back(e.distance);
      p.series.back().y.push_back(e.limit_max * f);
    }
    fig.panels.push_back(std::move(p));
  }
  fig.panel_height_px = 320;
  io::RenderFigure(fig, path);
}

void WriteStudy(const AssessCliOptions& o, const StudyInfo& info, const std::vector<SampleRow>& rows,
                const StudyElasticities& el, const StudyReport* rep, const std::string& command) {
  OutputDir dir(o.out, o.force, command);
  if (dir.empty()) return;
  dir.Create();
  const fs::path p(o.out);
  io::WriteFileAtomic(p / "study.csv", StudyCsv(info));
  io::WriteFileAtomic(p / "samples.csv", SamplesCsv(info, rows));
  if (el.present) io::WriteFileAtomic(p / "elasticities.csv", ElasticitiesCsv(el));
  if (rep) {
    io::WriteFileAtomic(p / "summary.csv", SummaryCsv(info, *rep));
    io::WriteFileAtomic(p / "exceedance.csv", ExceedanceCsv(info, *rep));
    io::WriteFileAtomic(p / "ranking.csv", RankingCsv(*rep));
    if (o.plot) {
      PlotExceedance(info, rows, p / "exceedance.png");
      PlotBands(info, *rep, p / "distribution.png");
    }
  }
  dir.Commit();
}

void Report(const AssessCliOptions& o, const StudyInfo& info, const std::vector<SampleRow>& rows,
            const StudyElasticities& el, const StudyRun* run, const std::string& command) {
  const StudyReport rep = ComputeReport(info, rows, el);
  WriteStudy(o, info, rows, el, &rep, command);
  if (o.json) {
    std::cout << StudyJson(info, rep, run);
    return;
  }
  RunInfo ri;
  if (run) {
    ri.ran = true;
    ri.seconds = run->seconds;
    ri.stats = run->stats;
  }
  PrintReport(info, rep, ri, std::cout);
  if (!o.out.empty())
    std::printf("wrote %s/ (study.csv, samples.csv, summary.csv, exceedance.csv, ranking.csv%s%s)\n", o.out.c_str(),
                el.present ? ", elasticities.csv" : "", o.plot ? ", exceedance.png, distribution.png" : "");
}

void RunCombine(const AssessCliOptions& o) {
  for (const char* opt : {"--uncertainty", "--shard"})
    if ((std::string(opt) == "--uncertainty" && !o.uncertainty.empty()) ||
        (std::string(opt) == "--shard" && !o.shard.empty()))
      throw ConfigError(std::string("--combine recomputes the statistics of finished shards: ") + opt +
                        " does not apply");
  if (o.plot && o.out.empty()) throw ConfigError("--plot writes into --out DIR: give --out");
  if (!o.out.empty()) PrepareOutputDir(o.out, o.force);
  std::vector<fs::path> dirs;
  for (const auto& d : SplitNonEmpty(o.combine, ',')) dirs.emplace_back(d);
  for (const auto& d : dirs)
    if (!o.out.empty() && fs::absolute(d) == fs::absolute(o.out)) throw ConfigError("--out " + o.out + " is one of the --combine shards");
  StudyInfo info;
  std::vector<SampleRow> rows;
  StudyElasticities el;
  CombineShards(dirs, info, rows, el);
  Report(o, info, rows, el, nullptr, "assess --combine");
}

void RunAssess(const AssessCliOptions& o) {
  if (!o.combine.empty()) return RunCombine(o);
  if (o.samples < 1) throw ConfigError("--samples " + std::to_string(o.samples) + ": give at least 1 sample");
  StudyRequest q;
  q.method = assessment::ParseSamplingMethod(o.method);
  q.sample_seed = ParseSeed("--sample-seed", o.sample_seed);
  q.excitation_name = o.excitation;
  q.distances = ParsePositiveList("--distances", o.distances);
  if (!o.shard.empty()) {
    q.shard = ParseShard(o.shard);
    q.shard_text = o.shard;
    if (o.out.empty()) throw ConfigError("--shard " + o.shard + " writes its part into --out DIR: give --out");
  }
  if (o.plot && o.out.empty()) throw ConfigError("--plot writes into --out DIR: give --out");
  if (!o.out.empty()) PrepareOutputDir(o.out, o.force);
  q.plan = PlanAssessment(o.assess);
  q.base.vehicle = io::ResolvePreset(io::PresetKind::kVehicle, o.c.vehicle);
  q.base.site = io::ResolvePreset(io::PresetKind::kSite, o.c.site);
  q.base.set_vehicle = o.c.set_vehicle;
  q.base.set_site = o.c.set_site;
  q.base.seed = ParseSeed("--seed", o.seed);
  q.spec = StudyInputs(q.base, o.uncertainty, !o.no_preset_uncertainty);
  q.settings = LoadScreeningOptions(o.screening);
  q.screening_text = o.screening.preset;
  for (const auto& s : o.screening.set) q.screening_text += ";" + s;
  q.speed = units::KmhToMps(o.speed_kmh);
  q.samples = static_cast<std::size_t>(o.samples);
  q.threads = o.threads;
  q.cache_every_site = o.cache_every_site;
  q.soil_similarity = !o.no_soil_similarity;
  q.elasticities = !o.no_elasticities;
  ProgressBar bar("assess: " + std::to_string(q.samples) + " samples" + (o.shard.empty() ? "" : " (shard " + o.shard + ")"),
                  !o.quiet);
  q.progress = [&bar](double f) { bar(f); };
  WarnIfCacheUnwritable();
  const StudyRun run = RunStudy(q);
  for (const auto& w : run.warnings) std::cerr << "warning (some samples): " << w << "\n";
  if (!o.shard.empty()) {
    WriteStudy(o, run.info, run.rows, run.elasticities, nullptr, "assess --shard");
    if (!o.quiet)
      std::printf("shard %s: %zu of %zu samples in %.1f s (%zu distinct sites); wrote %s/ (study.csv, samples.csv%s): "
                  "combine the shards with railvib assess --combine DIR,...\n",
                  o.shard.c_str(), run.rows.size() / q.distances.size(), q.samples, run.seconds, run.stats.num_sites,
                  o.out.c_str(), run.elasticities.present ? ", elasticities.csv" : "");
    return;
  }
  Report(o, run.info, run.rows, run.elasticities, &run, "assess");
}

}  // namespace

void RegisterAssess(CLI::App& app) {
  static AssessCliOptions o;
  auto* cmd = app.add_subcommand(
      "assess",
      "uncertainty study: Monte Carlo or Latin-hypercube samples of uncertain site, vehicle and unevenness inputs\n"
      "(--uncertainty), each screened; per metric and distance mean, sd and percentiles, per criterion (--assess)\n"
      "the probability of exceedance with its sampling error, and the inputs ranked by share of the variance");
  AddVehicleOption(cmd, o.c);
  AddSiteOption(cmd, o.c);
  AddScreeningOptions(cmd, o.screening);
  cmd->add_option("--uncertainty,-u", o.uncertainty,
                  "the uncertain inputs: a built-in name (soil_track_vehicle, vehicle_unevenness) or a .toml file of "
                  "kind = \"uncertainty\" (docs/output-formats.md, io/uncertainty_loader.hpp); added to the inputs "
                  "of the site and vehicle presets' [uncertainty] sections (a key in both is an error)");
  cmd->add_flag("--no-preset-uncertainty", o.no_preset_uncertainty,
                "ignore the [uncertainty] sections of the site and vehicle presets (only --uncertainty)");
  cmd->add_option("--method", o.method, "mc (Monte Carlo) or lhs (Latin hypercube)")
      ->check(CLI::IsMember({"mc", "lhs"}))
      ->capture_default_str();
  cmd->add_option("--samples,-n", o.samples, "number of samples N (>= 1)")->capture_default_str();
  cmd->add_option("--sample-seed", o.sample_seed, "seed of the sampling design (not the unevenness)")
      ->capture_default_str();
  cmd->add_option("--speed", o.speed_kmh, "train speed [km/h] in " + SpeedRangeHelp())->capture_default_str();
  cmd->add_option("--distances", o.distances, "receiver distances [m], comma-separated, in " + DistanceRangeHelp())
      ->capture_default_str();
  cmd->add_option("--excitation", o.excitation, "full | smooth | axle-loads")
      ->check(CLI::IsMember({"axle-loads", "smooth", "full"}))
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "the unevenness seed when no input varies it")->capture_default_str();
  AddAssessOptions(cmd, o.assess);
  cmd->add_option("--shard", o.shard, "run only samples with index % N == i, given as i/N (needs --out)");
  cmd->add_option("--combine", o.combine,
                  "recompute the statistics from the shards' directories DIR1,DIR2,... (their samples.csv)");
  cmd->add_option("--threads", o.threads, "worker threads (0: the hardware's)")->capture_default_str();
  cmd->add_flag("--cache-every-site", o.cache_every_site,
                "also keep the disk cache for sites that only one sample uses (tens of MB each; off: they "
                "are built without reading or writing it)");
  cmd->add_flag("--no-soil-similarity", o.no_soil_similarity,
                "build every sample soil's own Green's table (slower). By default, when a study varies soil keys "
                "of a homogeneous site, the sample soils within a factor 2 of its shear speed share one table of "
                "the site's soil, scaled exactly (G(r) = mu0/(mu s) G0(r/s)); results move by the table's "
                "interpolation error, about 1e-5");
  cmd->add_flag("--no-elasticities", o.no_elasticities,
                "skip the first-order probes (1 + 2 k extra runs for k continuous inputs, each a new Screening for "
                "a site input): no first-order estimate or ranking");
  cmd->add_option("--out,-o", o.out,
                  "output directory: study.csv, samples.csv, summary.csv, exceedance.csv, ranking.csv, "
                  "elasticities.csv");
  cmd->add_flag("--force", o.force, "allow --out to replace a directory railvib wrote");
  cmd->add_flag("--json", o.json, "print JSON instead of the table");
  cmd->add_flag("--plot", o.plot, "with --out: exceedance.png and distribution.png");
  cmd->add_flag("--quiet,-q", o.quiet, "no progress bar");
  cmd->callback([] { RunAssess(o); });
}

}  // namespace railvib::cli
