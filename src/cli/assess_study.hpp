// The samples and statistics of `railvib assess` (issue 19, uncertainty): what one study
// (or the shards of one study) produced, as the tables samples.csv, summary.csv,
// exceedance.csv and ranking.csv and the study description study.csv
// (docs/output-formats.md). The statistics are computed from the sample table only, so
// a study combined from its shards' samples.csv (numbers in shortest round-trip form:
// exact) gives the same statistics, bit for bit, as the unsharded run.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "railvib/assessment/uncertainty_sampling.hpp"
#include "railvib/assessment/uncertainty_statistics.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"

namespace railvib::cli {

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
};

struct StudyReport {
  std::vector<SummaryRow> summary;
  std::vector<ExceedanceRow> exceedance;
  std::vector<RankingRow> ranking;
  std::string ranking_method;        ///< what ranking.csv holds
};

/// The statistics of `rows` (all samples of the study). @throws ConfigError if a distance
/// of the study has no rows.
StudyReport ComputeReport(const StudyInfo& info, const std::vector<SampleRow>& rows);

/// The rows of one receiver distance in sample order (ComputeReport's input).
std::vector<const SampleRow*> RowsAt(const std::vector<SampleRow>& rows, double distance);

// ---- files
std::string StudyCsv(const StudyInfo& info);
std::string SamplesCsv(const StudyInfo& info, const std::vector<SampleRow>& rows);
std::string SummaryCsv(const StudyInfo& info, const StudyReport& r);
std::string ExceedanceCsv(const StudyInfo& info, const StudyReport& r);
std::string RankingCsv(const StudyReport& r);
void ReportJson(io::JsonWriter& j, const StudyInfo& info, const StudyReport& r);

/// Reads a directory that `railvib assess --out` (a shard or a whole study) wrote.
/// @throws ConfigError naming the file for anything malformed.
StudyInfo ReadStudyCsv(const std::filesystem::path& file);
std::vector<SampleRow> ReadSamplesCsv(const std::filesystem::path& file, const StudyInfo& info);

/// Joins shards: the same study in each (every field but `shard`), every sample index
/// 0..N-1 exactly once. @throws ConfigError naming the directories.
void CombineShards(const std::vector<std::filesystem::path>& dirs, StudyInfo& info, std::vector<SampleRow>& rows);

}  // namespace railvib::cli
