// The samples and statistics of `railvib assess` (issue 19, uncertainty): what one study
// (or the shards of one study) produced, as the tables samples.csv, summary.csv,
// exceedance.csv and ranking.csv, the study description study.csv and the elasticities at
// the inputs' means elasticities.csv
// (docs/output-formats.md). The statistics are computed from the sample table only, so
// a study combined from its shards' samples.csv (numbers in shortest round-trip form:
// exact) gives the same statistics, bit for bit, as the unsharded run.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <set>
#include <utility>

#include "railvib/assessment/uncertainty_sampling.hpp"
#include "railvib/assessment/uncertainty_statistics.hpp"
#include "railvib/core/progress.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/io/uncertainty_loader.hpp"
#include "railvib/optimisation/uncertainty_evaluation.hpp"
#include "railvib/study/screen_assessment.hpp"

namespace railvib::study {

/// The per-receiver metrics of every sample (columns of samples.csv).
struct MetricDef {
  const char* name;    ///< e.g. "ppv"
  const char* column;  ///< e.g. "ppv_m_per_s"
  const char* unit;    ///< SI unit or "VdB"
  bool logarithmic;    ///< ranked on ln(metric) (false: a level in dB, ranked as is)
};
const std::vector<MetricDef>& StudyMetrics();

/// What identifies a study; study.csv (one key,value row each).
struct StudyInfo {
  std::string uncertainty, vehicle, site, excitation;
  std::string method;               ///< mc | lhs
  std::size_t samples_total{};
  std::uint64_t sample_seed{};
  double speed{};                   ///< [m/s]
  std::vector<double> distances;    ///< [m]
  std::vector<std::string> inputs;  ///< the input keys, in order
  std::vector<std::string> criteria;       ///< --assess specs
  std::vector<std::string> criteria_metric;  ///< each criterion's metric ("v_w95", "PPV", ...)
  std::vector<int> criteria_in_vdb;        ///< 1: value and limit in VdB
  std::vector<std::string> criteria_standard;  ///< ns8176, din4150-2, ...
  std::string shard;                ///< "i/N" or empty
  std::string overrides;            ///< the command's own --set-vehicle/--set-site
  std::string screening;            ///< the screening settings preset and overrides
};

/// One sample at one receiver.
struct SampleRow {
  std::size_t sample{};
  double distance{};                 ///< [m]
  std::vector<double> inputs;        ///< one per StudyInfo::inputs
  double soil_scale{1.0};            ///< s of the soil shortcut (uncertainty_evaluation.hpp)
  std::vector<double> metrics;       ///< one per StudyMetrics()
  std::vector<double> crit_value, crit_limit;  ///< per criterion
  std::vector<char> crit_exceeded;   ///< per criterion: 1 = fails
};

struct SummaryRow {
  double distance{};
  std::string metric, unit;
  assessment::SampleSummary s;
  /// The first-order estimate (with elasticities.csv, the fixed metrics only): the metric
  /// at the inputs' means and its first-order sd, y(μ) √Σ (e c)² (L_v: (20/ln 10) √Σ (e c)² dB).
  bool has_first_order{};
  double value_at_mean{}, first_order_std{};
};
struct ExceedanceRow {
  double distance{};
  std::size_t criterion{};           ///< index into StudyInfo::criteria
  assessment::ExceedanceEstimate e;
  double limit_min{}, limit_max{};
  /// NS 8176: v_w,95 over the samples (mean + 1.8 sd of v_w,max) against the limit.
  bool has_statistical_maximum{};
  double statistical_maximum{};
  bool statistical_maximum_exceeds{};
};
struct RankingRow {
  double distance{};
  std::string metric;
  std::string input;
  double coefficient{}, share{};
  double r_squared{};
  bool valid{};
  std::string note;
  int rank{};                        ///< 1 = largest share
  // The first-order ranking (assessment/uncertainty_statistics.hpp FirstOrderShares), with
  // elasticities.csv; NaN / 0 without one.
  double elasticity{};               ///< e = ∂ln y/∂ln x at the inputs' means [-]
  double input_cov{};                ///< sd / |mean| of the input's distribution [-]
  double first_order_share{};        ///< (e c)² / Σ (e c)² [-]
  int first_order_rank{};            ///< 1 = largest first-order share; 0: no elasticity
  std::string first_order_note;      ///< why no first-order share
};

/// The elasticities at the inputs' means (elasticities.csv): from the probe runs of
/// `assess` (cmd_assess.cpp): every input at its mean, and each input with an elasticity
/// at mean e^{±h} in turn.
struct ElasticityRow {
  double distance{};                 ///< [m]
  std::string metric;                ///< a StudyMetrics() name
  std::string input;                 ///< the input's key
  double input_mean{}, input_sd{};   ///< of its (truncated) distribution [unit of the input]
  double value_at_mean{};            ///< the metric with every input at its mean [metric's unit]
  double elasticity{};               ///< ∂ln y/∂ln x (L_v: of the rms velocity 10^(L_v/20)); NaN: none [-]
  std::string note;                  ///< why there is none
};
struct StudyElasticities {
  bool present{false};
  double step{};                     ///< central-difference step h in ln x [-]
  std::vector<ElasticityRow> rows;
};

struct StudyReport {
  std::vector<SummaryRow> summary;
  std::vector<ExceedanceRow> exceedance;
  std::vector<RankingRow> ranking;
  std::string ranking_method;        ///< what ranking.csv holds
  std::string first_order_method;    ///< how its first-order columns were made (empty: none)
};

/// A study to run: `railvib assess`'s options, parsed (cmd_assess.cpp), or the Python
/// module's railvib.assess() arguments (python/src/assess.cpp).
struct StudyRequest {
  io::StudyBase base;                        ///< the presets, their overrides, --seed
  io::UncertaintySpec spec;                  ///< the inputs (StudyInputs)
  screening::ScreeningSettings settings{};
  std::string screening_text;                ///< study.csv's `screening`: the preset and its overrides
  AssessmentPlan plan;                       ///< --assess
  assessment::SamplingMethod method{assessment::SamplingMethod::kLatinHypercube};
  std::size_t samples{100};                  ///< N of the whole study
  std::uint64_t sample_seed{1};
  double speed{};                            ///< [m/s]
  std::vector<double> distances;             ///< [m]
  std::string excitation_name{"full"};       ///< full | smooth | axle-loads
  std::pair<int, int> shard{0, 1};           ///< (i, N): samples with index % N == i
  std::string shard_text;                    ///< "i/N", empty for a whole study
  int threads{0};                            ///< 0: the hardware's
  bool cache_every_site{false};
  /// The similar-soils shortcut (optimisation/uncertainty_evaluation.hpp): one Green's
  /// table for every homogeneous sample soil within a factor 2 of the base's shear speed.
  bool soil_similarity{true};
  bool elasticities{true};                   ///< the first-order probes (shard 0 only)
  ProgressFn progress{};
  std::function<bool()> cancel{};            ///< optimisation::UncertaintyRunSetup::cancel
};
/// What a run produced.
struct StudyRun {
  StudyInfo info;
  std::vector<SampleRow> rows;
  StudyElasticities elasticities;
  double seconds{};
  optimisation::UncertaintyRunStats stats{};
  std::set<std::string> warnings;            ///< the screening's, once each
};

/// The inputs of a study: the site preset's [uncertainty] section and the vehicle
/// preset's (unless `preset_sections` is false), then the file `uncertainty` (a built-in
/// name or a path; empty: none). @throws ConfigError on a key given twice (naming both
/// places) or when there is no input at all.
io::UncertaintySpec StudyInputs(const io::StudyBase& base, const std::string& uncertainty, bool preset_sections);

/// Draws the shard's samples (all checked before any run), runs them and the first-order
/// probes (elasticities at the inputs' means; the whole study or shard 0) on the
/// screening. @throws ConfigError naming the file, input, sample, value and range.
StudyRun RunStudy(const StudyRequest& request);

/// The statistics of `rows` (all samples of the study), with the first-order ranking if
/// `elasticities` is present. @throws ConfigError if a distance of the study has no rows.
StudyReport ComputeReport(const StudyInfo& info, const std::vector<SampleRow>& rows,
                          const StudyElasticities& elasticities = {});

/// The rows of one receiver distance in sample order (ComputeReport's input).
std::vector<const SampleRow*> RowsAt(const std::vector<SampleRow>& rows, double distance);

// ---- files
std::string StudyCsv(const StudyInfo& info);
std::string SamplesCsv(const StudyInfo& info, const std::vector<SampleRow>& rows);
std::string SummaryCsv(const StudyInfo& info, const StudyReport& r);
std::string ExceedanceCsv(const StudyInfo& info, const StudyReport& r);
std::string RankingCsv(const StudyReport& r);
std::string ElasticitiesCsv(const StudyElasticities& e);
/// @throws ConfigError naming the file for anything malformed.
StudyElasticities ReadElasticitiesCsv(const std::filesystem::path& file);
void ReportJson(io::JsonWriter& j, const StudyInfo& info, const StudyReport& r);
/// The whole `assess --json` document: schema_version, command, ReportJson's fields and,
/// for a run (`run` not null), its seconds, distinct_sites, screenings and
/// soil_scaled_samples.
std::string StudyJson(const StudyInfo& info, const StudyReport& r, const StudyRun* run);

/// Reads a directory that `railvib assess --out` (a shard or a whole study) wrote.
/// @throws ConfigError naming the file for anything malformed.
StudyInfo ReadStudyCsv(const std::filesystem::path& file);
std::vector<SampleRow> ReadSamplesCsv(const std::filesystem::path& file, const StudyInfo& info);

/// Joins shards: the same study in each (every field but `shard`), every sample index
/// 0..N-1 exactly once. @throws ConfigError naming the directories.
/// elasticities: from the shards that wrote elasticities.csv (shard 0 does), which must
/// agree byte for byte; not present if none did.
void CombineShards(const std::vector<std::filesystem::path>& dirs, StudyInfo& info, std::vector<SampleRow>& rows,
                   StudyElasticities& elasticities);

}  // namespace railvib::study
