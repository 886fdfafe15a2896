// The validation runner of `railvib validate` (issue 7; STYLE.md section 7): one case of
// validation/<case_id>/ run through its runner (case_context.hpp), every metric compared
// with its check in expected.toml, and the case's report written: report.md,
// metrics.csv, computed.csv (and the runner's figures, tables and presets) under
// <out>/<case_id>/, and the report directory's index.md. Check kinds (expected.toml):
//   bound       physical or paper-stated correctness criterion (min/max);
//   regression  the project's own value pinned, with a tolerance (detects change);
//   target      an agreement target of the issue (e.g. verification), reported as is;
//   oracle      agreement with a closed-form solution.
// A check with gating = false is reported (PASS/FAIL) but does not fail the case: the
// paper's qualitative observations that our model need not share.
#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace railvib::validation {

/// One check of expected.toml against the metric the runner computed.
struct CheckResult {
  std::string metric, kind, criterion, reason, unit;
  double value = std::numeric_limits<double>::quiet_NaN();  ///< the metric, if found
  bool found = false, pass = false, gating = true;
};

/// What a case came to.
struct CaseSummary {
  std::string id, title;
  std::string status;  ///< PASS, FAIL (a gating check failed), ERROR (the runner threw) or SKIP
  int pass = 0, fail = 0, info_fail = 0;
  double seconds = 0.0;
  std::vector<CheckResult> checks;  ///< every check, in expected.toml's order
  std::string error;                ///< the runner's exception, or empty
};

/// Runs the case in `case_dir` (case.toml, expected.toml) into `out_root`/<case_id>/ and
/// writes its report; `quick` the CI subset (a case with quick = false is skipped), `git`
/// the source tree's revision for the report. @throws ConfigError for a bad case or
/// check file (a runner's own failure is the summary's ERROR, not an exception).
CaseSummary RunCase(const std::filesystem::path& case_dir, const std::filesystem::path& out_root, bool quick,
                    const std::string& git);

/// A metric's value as the reports print it: %.5g, "n/a" if not finite.
std::string MetricText(double v);

/// Whether `dir` holds validation cases (at least one <case_id>/case.toml).
bool HoldsCases(const std::filesystem::path& dir);

/// The cases of `dir` to run: every case (`which` "all", sorted) or the one named.
/// @throws ConfigError naming the known cases.
std::vector<std::filesystem::path> SelectCases(const std::filesystem::path& dir, const std::string& which);

/// `git rev-parse HEAD` of a source tree (noting uncommitted changes), or "unknown".
std::string GitHash(const std::filesystem::path& repo);

/// A report directory for the cases about to run: a new or empty directory, or with
/// `force` one railvib validate wrote, whose reports of these cases are removed first (the
/// other cases' reports and index rows stay, so that cases run concurrently by ctest -j
/// share one directory). @throws ConfigError for a file, foreign files, or an earlier
/// report without `force`.
void PrepareReportDir(const std::filesystem::path& out_root, bool force,
                      const std::vector<std::filesystem::path>& cases);

/// Merges the cases' rows into out_root/index.md (under a lock: concurrent runs keep
/// each other's rows) and returns its path. `cases_dir` and `git` head the index.
std::filesystem::path UpdateIndex(const std::filesystem::path& out_root, const std::vector<CaseSummary>& cases,
                                  const std::string& git, const std::filesystem::path& cases_dir, bool quick);

}  // namespace railvib::validation
