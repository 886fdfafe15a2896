// The validation runner (report.hpp): runs a case, compares its metrics with the
// checks and writes its report and the index.
#include "report.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>

#include "case_context.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/toml_table.hpp"

namespace railvib::validation {
namespace fs = std::filesystem;

namespace {

// An exclusive advisory lock (flock) on a file, held for the object's lifetime.
// Without it (a file system that refuses locks) the index update goes on unlocked.
class IndexLock {
 public:
  explicit IndexLock(const std::filesystem::path& path) : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ >= 0) ::flock(fd_, LOCK_EX);
  }
  ~IndexLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the lock
  }
  IndexLock(const IndexLock&) = delete;
  IndexLock& operator=(const IndexLock&) = delete;

 private:
  int fd_;
};

std::string Num(double v) {
  if (!std::isfinite(v)) return "n/a";
  return FormatNumber("%.5g", v);
}

std::vector<CheckResult> Compare(const io::TomlTable& expected, const std::vector<Metric>& metrics) {
  std::map<std::string, const Metric*> by_name;
  for (const auto& m : metrics) by_name[m.name] = &m;
  std::vector<CheckResult> out;
  for (const auto& c : expected.TableArray("check")) {
    CheckResult r;
    r.metric = c.String("metric");
    r.kind = c.String("kind");
    if (r.kind != "bound" && r.kind != "regression" && r.kind != "target" && r.kind != "oracle")
      throw ConfigError(expected.source() + ": " + c.path() + ".kind = '" + r.kind +
                        "': expected bound, regression, target or oracle");
    r.reason = c.String("reason", "");
    r.gating = c.Bool("gating", true);
    const auto it = by_name.find(r.metric);
    r.found = it != by_name.end();
    if (r.found) {
      r.value = it->second->value;
      r.unit = it->second->unit;
    }
    const bool finite = r.found && std::isfinite(r.value);
    if (c.Has("value")) {
      const double ref = c.Number("value");
      const double rel = c.Number("rel_tol", 0.0), abs_tol = c.Number("abs_tol", 0.0);
      if (!(rel > 0.0 || abs_tol > 0.0))
        throw ConfigError(expected.source() + ": " + c.path() + ": a pinned value needs rel_tol or abs_tol");
      const double tol = std::max(abs_tol, rel * std::abs(ref));
      r.criterion = Num(ref) + (rel > 0.0 ? " ± " + Num(100.0 * rel) + " %" : " ± " + Num(abs_tol));
      r.pass = finite && std::abs(r.value - ref) <= tol;
    } else {
      const bool has_min = c.Has("min"), has_max = c.Has("max");
      if (!has_min && !has_max)
        throw ConfigError(expected.source() + ": " + c.path() + ": give value (+ rel_tol/abs_tol) or min and/or max");
      const double lo = c.Number("min", -INFINITY), hi = c.Number("max", INFINITY);
      r.criterion = has_min && has_max ? "[" + Num(lo) + ", " + Num(hi) + "]"
                    : has_min          ? ">= " + Num(lo)
                                       : "<= " + Num(hi);
      r.pass = finite && r.value >= lo && r.value <= hi;
    }
    out.push_back(r);
  }
  return out;
}

std::string Escape(std::string s) {
  for (auto& ch : s)
    if (ch == '|') ch = '/';
  return s;
}

}  // namespace

std::string MetricText(double v) { return Num(v); }

std::string GitHash(const fs::path& repo) {
  const std::string cmd = "git -C '" + repo.string() + "' rev-parse HEAD 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return "unknown";
  char buf[128] = {0};
  std::string out;
  if (std::fgets(buf, sizeof buf, p) != nullptr) out = buf;
  const int rc = pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  if (rc != 0 || out.size() < 7) return "unknown";
  // Uncommitted changes in the tree make the hash approximate: say so.
  const std::string dirty_cmd = "git -C '" + repo.string() + "' status --porcelain --untracked-files=no 2>/dev/null";
  FILE* q = popen(dirty_cmd.c_str(), "r");
  if (q != nullptr) {
    bool dirty = std::fgets(buf, sizeof buf, q) != nullptr;
    pclose(q);
    if (dirty) out += " (working tree has uncommitted changes)";
  }
  return out;
}

namespace {

// The report's header: the case, its source, the revision, the run's time and mode, the inputs.
void WriteReportHeader(std::ostringstream& md, const CaseSummary& sum, const io::TomlTable& config,
                       const fs::path& case_dir, bool quick, const std::string& git) {
  md << "# Validation " << sum.id << ": " << sum.title << "\n\n"
     << "- source: " << config.String("source", "") << "\n"
     << "- git: `" << git << "`\n";
  {
    const std::time_t now = std::time(nullptr);
    char buf[64];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
    md << "- run: " << buf << ", railvib " RAILVIB_VERSION << (quick ? ", --quick" : ", full") << "\n";
  }
  md << "- inputs: `" << (case_dir / "case.toml").string() << "`, checks: `" << (case_dir / "expected.toml").string()
     << "`\n\n";
}

// The checks counted into the summary and written to metrics.csv.
void WriteMetricsCsv(const std::vector<CheckResult>& checks, CaseSummary& sum, const fs::path& out) {
  io::CsvTable mcsv({"metric", "value", "unit", "kind", "criterion", "gating", "status", "reason"});
  for (const auto& r : checks) {
    const std::string st = r.pass ? "PASS" : "FAIL";
    if (r.pass) ++sum.pass;
    else if (r.gating) ++sum.fail;
    else ++sum.info_fail;
    mcsv.AddRow({r.metric, r.found ? io::CsvTable::Cell{r.value} : io::CsvTable::Cell{std::string("")}, r.unit,
                 r.kind, r.criterion, std::string(r.gating ? "yes" : "no"), st, r.reason});
  }
  mcsv.Write(out / "metrics.csv");
}

// The report's result and its table of checks.
void WriteChecks(std::ostringstream& md, const CaseSummary& sum, const std::string& error,
                 const std::vector<CheckResult>& checks) {
  md << "## Result: " << sum.status << "\n\n"
     << sum.pass << " checks pass, " << sum.fail << " gating checks fail, " << sum.info_fail
     << " informational (non-gating) checks fail; run time " << FormatNumber("%.1f", sum.seconds) << " s.\n\n";
  if (!error.empty()) md << "**ERROR** while running the case: `" << error << "`\n\n";
  md << "Kinds: *bound* = physical or paper-stated correctness criterion; *regression* = the project's own "
        "value pinned with a tolerance (detects change, not correctness); *oracle* = closed-form solution; "
        "*target* = the issue's agreement target. Non-gating checks (gating = no) report the paper's "
        "qualitative observations without failing the case.\n\n"
     << "| metric | value | unit | kind | criterion | gating | status | reason |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : checks)
    md << "| " << r.metric << " | " << (r.found ? Num(r.value) : "not computed") << " | " << r.unit << " | "
       << r.kind << " | " << r.criterion << " | " << (r.gating ? "yes" : "no") << " | **"
       << (r.pass ? "PASS" : "FAIL") << "** | " << Escape(r.reason) << " |\n";
}

// The metrics without a check, in the report (so that the pinned values can be reviewed),
// and every computed metric in computed.csv.
void WriteComputed(std::ostringstream& md, const std::vector<CheckResult>& checks, const CaseContext& ctx,
                   const fs::path& out) {
  std::map<std::string, bool> checked;
  for (const auto& r : checks) checked[r.metric] = true;
  bool header = false;
  for (const auto& m : ctx.metrics()) {
    if (checked.count(m.name)) continue;
    if (!header) {
      md << "\n### Other computed quantities (no check)\n\n| quantity | value | unit | meaning |\n|---|---|---|---|\n";
      header = true;
    }
    md << "| " << m.name << " | " << Num(m.value) << " | " << m.unit << " | " << Escape(m.meaning) << " |\n";
  }
  {
    io::CsvTable all({"metric", "value", "unit", "meaning"});
    for (const auto& m : ctx.metrics()) all.AddRow({m.name, std::isfinite(m.value) ? io::CsvTable::Cell{m.value} : io::CsvTable::Cell{std::string("")}, m.unit, m.meaning});
    all.Write(out / "computed.csv");
  }
}

// The report's figures, data files, resolved presets, notes and pointer to the case's README.
void WriteOutputsAndNotes(std::ostringstream& md, const CaseContext& ctx, const fs::path& case_dir) {
  if (!ctx.figures().empty()) {
    md << "\n## Figures\n\n";
    for (const auto& [f, cap] : ctx.figures()) md << "![" << f << "](" << f << ")\n\n*" << f << "*: " << cap << "\n\n";
  }
  md << "\n## Data files\n\n- `metrics.csv`: the checks above\n- `computed.csv`: every computed quantity\n";
  for (const auto& [f, cap] : ctx.csvs()) md << "- `" << f << "`: " << cap << "\n";
  if (!ctx.presets().empty()) {
    md << "\n## Resolved presets\n\n";
    for (const auto& [f, d] : ctx.presets()) md << "- `" << f << "` from " << d << "\n";
  }
  if (!ctx.notes().empty()) {
    md << "\n## Notes\n\n";
    for (const auto& n : ctx.notes()) md << n << "\n\n";
  }
  md << "\nSee `" << (case_dir / "README.md").string() << "` for the source, the pass criteria and the known deviations.\n";
}

}  // namespace

CaseSummary RunCase(const fs::path& case_dir, const fs::path& out_root, bool quick, const std::string& git) {
  CaseSummary sum;
  sum.id = case_dir.filename().string();
  const auto config = io::TomlTable::FromFile(case_dir / "case.toml");
  const auto expected = io::TomlTable::FromFile(case_dir / "expected.toml");
  sum.title = config.String("title", sum.id);
  const fs::path out = out_root / sum.id;
  fs::create_directories(out);
  std::ostringstream md;
  WriteReportHeader(md, sum, config, case_dir, quick, git);

  if (quick && !config.Bool("quick", true)) {
    sum.status = "SKIP";
    md << "**SKIP**: this case is on-demand only (case.toml: quick = false; "
       << config.String("skip_reason", "too long for the quick subset") << "). Run `railvib validate " << sum.id
       << "` without --quick.\n";
    io::WriteFileAtomic(out / "report.md", md.str());
    return sum;
  }

  CaseContext ctx(sum.id, case_dir, out, config, quick);
  const auto t0 = std::chrono::steady_clock::now();
  std::string error;
  try {
    FindRunner(config.String("runner"))(ctx);
  } catch (const std::exception& e) {
    error = e.what();
  }
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto checks = Compare(expected, ctx.metrics());
  WriteMetricsCsv(checks, sum, out);
  sum.status = !error.empty() ? "ERROR" : sum.fail > 0 ? "FAIL" : "PASS";
  WriteChecks(md, sum, error, checks);
  WriteComputed(md, checks, ctx, out);
  WriteOutputsAndNotes(md, ctx, case_dir);
  io::WriteFileAtomic(out / "report.md", md.str());

  sum.checks = checks;
  sum.error = error;
  return sum;
}

// A directory of validation cases: it holds at least one <case_id>/case.toml.
bool HoldsCases(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_directory() && fs::exists(e.path() / "case.toml")) return true;
  return false;
}

std::vector<fs::path> SelectCases(const fs::path& vdir, const std::string& which) {
  std::vector<fs::path> cases;
  if (which == "all") {
    for (const auto& e : fs::directory_iterator(vdir))
      if (e.is_directory() && fs::exists(e.path() / "case.toml")) cases.push_back(e.path());
    std::sort(cases.begin(), cases.end());
    return cases;
  }
  const fs::path p = vdir / which;
  if (!fs::exists(p / "case.toml")) {
    std::string known;
    for (const auto& e : fs::directory_iterator(vdir))
      if (e.is_directory() && fs::exists(e.path() / "case.toml")) known += " " + e.path().filename().string();
    throw ConfigError("no validation case '" + which + "' in " + vdir.string() + " (known:" + known + ")");
  }
  cases.push_back(p);
  return cases;
}

// A report directory that railvib validate writes holds this marker (or an index.md
// of an earlier version); --force replaces cases only in such a directory.
constexpr const char* kReportMarker = ".railvib-validation-report";

// --out: a new or empty directory, or with --force one railvib validate wrote, whose
// reports of the cases about to run are removed first (the other cases' reports and the
// index rows stay, so that cases run concurrently by ctest -j share one directory).
void PrepareReportDir(const fs::path& out_root, bool force, const std::vector<fs::path>& cases) {
  std::error_code ec;
  const bool exists = fs::exists(out_root, ec);
  if (exists && !fs::is_directory(out_root, ec))
    throw ConfigError("--out '" + out_root.string() + "' exists and is not a directory");
  const bool empty = !exists || fs::is_empty(out_root, ec);
  if (!empty) {
    const bool ours = fs::exists(out_root / kReportMarker) || fs::exists(out_root / "index.md");
    if (!ours)
      throw ConfigError("--out '" + out_root.string() +
                        "' holds files that railvib validate did not write (no index.md): choose another --out");
    if (!force)
      throw ConfigError("--out '" + out_root.string() +
                        "' holds an earlier validation report: give --force to replace the reports of the cases run "
                        "(the index keeps the other cases), or choose another --out");
    for (const auto& c : cases) fs::remove_all(out_root / c.filename());
  }
  fs::create_directories(out_root);
  std::ofstream(out_root / kReportMarker) << "railvib validate report directory (--force replaces its cases)\n";
}

fs::path UpdateIndex(const fs::path& out_root, const std::vector<CaseSummary>& sums, const std::string& git,
                     const fs::path& vdir, bool quick) {
  // index.md: the cases of this run merged with those already in the index, under an
  // exclusive lock, so that cases run concurrently (ctest -j) do not lose each
  // other's rows between the read and the atomic write.
  const IndexLock lock(out_root / ".index.lock");
  std::map<std::string, std::string> rows;
  const fs::path index = out_root / "index.md";
  if (fs::exists(index)) {
    std::ifstream in(index);
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("| [", 0) == 0) {
        const auto a = line.find('['), b = line.find(']');
        if (a != std::string::npos && b != std::string::npos) rows[line.substr(a + 1, b - a - 1)] = line;
      }
  }
  for (const auto& s : sums)
    rows[s.id] = "| [" + s.id + "](" + s.id + "/report.md) | " + s.title + " | **" + s.status + "** | " +
                 std::to_string(s.pass) + " | " + std::to_string(s.fail) + " | " + std::to_string(s.info_fail) +
                 " | " + FormatNumber("%.1f", s.seconds) + " | " + (quick ? "quick" : "full") + " |";
  std::ostringstream md;
  md << "# railvib validation report\n\n"
     << "Kouroussis et al. (2015), \"Modelling the environmental effects of railway vibrations from different "
        "types of rolling stock\", reproduced by railvib " RAILVIB_VERSION ".\n\n"
     << "- git: `" << git << "`\n- cases: `" << vdir.string() << "`\n\n"
     << "| case | title | status | pass | gating fail | informational fail | time [s] | mode |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& [id, row] : rows) md << row << "\n";
  io::WriteFileAtomic(index, md.str());
  return index;
}

}  // namespace railvib::validation
