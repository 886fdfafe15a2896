// `railvib screen --assess` (issue 19, metrics): the standards' metrics at each receiver
// and their criteria (assessment/criterion.hpp), as the screen command reports them:
// a section of the printed table, an "assessment" array per JSON case and
// assessment.csv (docs/output-formats.md).
//
//   railvib screen --assess ns8176:C,din4150-3:dwellings --distances 10,20
//   railvib screen --assess din4150-2:residential:night --passages 40 --realisations 15
//   railvib screen --assess fta:residential:frequent --criteria my_fta.toml
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "railvib/assessment/criterion.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/study/run_output.hpp"

namespace railvib::study {

/// The options of --assess, --criteria and --passages (cli_common.hpp adds them).
struct AssessSettings {
  std::vector<std::string> criteria_specs;  ///< --assess, e.g. "din4150-2:residential:night"
  std::vector<std::string> criteria_files;  ///< --criteria FILE...
  double passages = -1.0;                   ///< --passages (DIN 4150-2), < 0: not given
  bool given() const { return !criteria_specs.empty(); }
};

/// The criteria tables and the parsed specs, checked before a run starts.
struct AssessmentPlan {
  assessment::CriteriaSet criteria;
  std::vector<assessment::CriterionSpec> specs;
  double passages = 0.0;  ///< DIN 4150-2 passages in its assessment time
  bool empty() const { return specs.empty(); }
};
/// @throws ConfigError for a bad spec or file, --criteria or --passages without
/// --assess, or a din4150-2 criterion without --passages.
AssessmentPlan PlanAssessment(const AssessSettings& o);

/// The metrics and criteria of one receiver.
struct ReceiverAssessment {
  std::string path;       ///< screening, screening_section or time_domain (run_output.hpp)
  double distance = 0.0;  ///< [m]
  assessment::ReceiverMetrics metrics;
  std::vector<assessment::CriterionResult> results;  ///< one per spec, in order
};
/// @param v, dt the first realisation's record; @param v_w_max_per_passage v_w,max of
/// every realisation (NS 8176 v_w,95).
ReceiverAssessment AssessReceiver(const AssessmentPlan& plan, const std::string& path, double distance, const Vec& v,
                                  double dt,
                                  const indicators::VibrationIndicators& ind,
                                  const std::vector<double>& v_w_max_per_passage);

/// Column names of assessment.csv after the case key.
std::vector<std::string> AssessmentColumns();
/// Adds the rows of one receiver (one per criterion) to `csv` (AssessmentColumns after
/// the case key). @throws NumericalError on a non-finite value.
void AddAssessmentRows(io::CsvTable& csv, const CaseKey& key, const ReceiverAssessment& a);
/// The receivers of one run (of one case) as the CSV text of assessment.csv.
std::string AssessmentCsv(const CaseKey& key, const std::vector<ReceiverAssessment>& receivers);
/// The receiver's criteria as JSON objects into the array being written.
void AssessmentJson(io::JsonWriter& j, const ReceiverAssessment& a);
/// {"ns8176": "<source>", ...}: the source of every table used.
void CriteriaSourcesJson(io::JsonWriter& j, const AssessmentPlan& plan);
/// The printed section: header, one row per case, receiver and criterion, and the sources.
void PrintAssessmentHeader(const std::string& first_column, std::ostream& out);
void PrintAssessmentRows(const std::string& label, const ReceiverAssessment& a, std::ostream& out);
/// The whole printed section of one run's receivers, labelled by their path (verify).
void PrintAssessment(const AssessmentPlan& plan, const std::vector<ReceiverAssessment>& receivers, std::ostream& out);
void PrintAssessmentNotes(const AssessmentPlan& plan, std::ostream& out);

}  // namespace railvib::study
