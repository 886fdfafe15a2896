// railvib validate: the validation suite (issue 7; STYLE.md section 7).
//
//   railvib validate                         # every case (same as `all`)
//   railvib validate kouroussis2015_tab2_modes
//   railvib validate all --quick --out build/validation-report
//
// For each validation/<case_id>/ it reads case.toml and expected.toml, runs the
// case through the library (validate_*.cpp), compares every metric with its
// check and writes <out>/<case_id>/{report.md, metrics.csv, *.csv, *.png,
// presets/} and <out>/index.md. Check kinds (expected.toml):
//   bound       physical or paper-stated correctness criterion (min/max);
//   regression  the project's own value pinned, with a tolerance (detects change);
//   target      an agreement target of the issue (e.g. verification), reported as is;
//   oracle      agreement with a closed-form solution.
// A check with gating = false is reported (PASS/FAIL) but does not fail the
// case: the paper's qualitative observations that our model need not share.
// Exit status 1 if any gating check fails or a case errors.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"
#include "railvib/io/atomic_file.hpp"
#include "validate_case.hpp"

namespace railvib::cli {
namespace fs = std::filesystem;
using validate::CaseContext;

namespace validate {

CaseContext::CaseContext(std::string id, fs::path case_dir, fs::path out_dir, io::TomlTable config, bool quick)
    : id_(std::move(id)), case_dir_(std::move(case_dir)), out_dir_(std::move(out_dir)), config_(std::move(config)),
      quick_(quick) {}

double CaseContext::Number(const std::string& key, double d) const {
  if (quick_ && config_.Has("quick_overrides") && config_.Table("quick_overrides").Has(key)) return config_.Table("quick_overrides").Number(key);
  return config_.Number(key, d);
}
std::vector<double> CaseContext::Numbers(const std::string& key, const std::vector<double>& d) const {
  if (quick_ && config_.Has("quick_overrides") && config_.Table("quick_overrides").Has(key)) return config_.Table("quick_overrides").Numbers(key);
  return config_.Numbers(key, d);
}
std::vector<std::string> CaseContext::Strings(const std::string& key, const std::vector<std::string>& d) const {
  if (quick_ && config_.Has("quick_overrides") && config_.Table("quick_overrides").Has(key)) return config_.Table("quick_overrides").Strings(key);
  return config_.Strings(key, d);
}
std::string CaseContext::String(const std::string& key, const std::string& d) const {
  if (quick_ && config_.Has("quick_overrides") && config_.Table("quick_overrides").Has(key)) return config_.Table("quick_overrides").String(key);
  return config_.String(key, d);
}

void CaseContext::AddMetric(const std::string& name, double value, const std::string& unit,
                            const std::string& meaning) {
  metrics_.push_back({name, value, unit, meaning});
}
void CaseContext::Note(const std::string& text) { notes_.push_back(text); }

void CaseContext::Plot(const io::Figure& figure, const std::string& file, const std::string& caption) {
  try {
    io::RenderFigure(figure, out_dir_ / file);
    figures_.emplace_back(file, caption);
  } catch (const std::exception& e) {
    notes_.push_back("Figure `" + file + "` was not drawn: " + std::string(e.what()));
  }
}
void CaseContext::Csv(const io::CsvTable& table, const std::string& file, const std::string& caption) {
  table.Write(out_dir_ / file);
  csvs_.emplace_back(file, caption);
}
io::VehicleParams CaseContext::Vehicle(const std::string& name) {
  auto v = io::LoadVehicle(name);
  const std::string file = "presets/vehicle_" + v.name + ".toml";
  bool seen = false;
  for (const auto& p : presets_) seen = seen || p.first == file;
  if (!seen) {
    fs::create_directories(out_dir_ / "presets");
    io::WriteFileAtomic(out_dir_ / file, io::ToToml(v, "# resolved by railvib validate " + id_ + "\n"));
    presets_.emplace_back(file, io::ResolvePreset(io::PresetKind::kVehicle, name).display);
  }
  return v;
}
io::SiteParams CaseContext::Site(const std::string& name) {
  auto s = io::LoadSite(name);
  const std::string file = "presets/site_" + s.name + ".toml";
  bool seen = false;
  for (const auto& p : presets_) seen = seen || p.first == file;
  if (!seen) {
    fs::create_directories(out_dir_ / "presets");
    io::WriteFileAtomic(out_dir_ / file, io::ToToml(s, "# resolved by railvib validate " + id_ + "\n"));
    presets_.emplace_back(file, io::ResolvePreset(io::PresetKind::kSite, name).display);
  }
  return s;
}

Runner FindRunner(const std::string& name) {
  static const std::map<std::string, Runner> runners{
      {"modes", RunModes},           {"receptance", RunReceptance},       {"deflection", RunDeflection},
      {"ground", RunGround},         {"ppv_distance", RunPpvDistance},    {"ppv_speed", RunPpvSpeed},
      {"verification", RunVerification}, {"oracles", RunOracles}};
  const auto it = runners.find(name);
  if (it != runners.end()) return it->second;
  std::string names;
  for (const auto& [n, r] : runners) names += (names.empty() ? "" : ", ") + n;
  throw ConfigError("unknown validation runner '" + name + "' (known: " + names + ")");
}

}  // namespace validate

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

struct CheckResult {
  std::string metric, kind, criterion, reason, unit;
  double value = std::nan("");
  bool found = false, pass = false, gating = true;
};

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

std::string Num(double v) {
  if (!std::isfinite(v)) return "n/a";
  return FormatNumber("%.5g", v);
}

std::vector<CheckResult> Compare(const io::TomlTable& expected, const std::vector<validate::Metric>& metrics) {
  std::map<std::string, const validate::Metric*> by_name;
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

struct CaseSummary {
  std::string id, title, status;
  int pass = 0, fail = 0, info_fail = 0;
  double seconds = 0.0;
};

CaseSummary RunCase(const fs::path& case_dir, const fs::path& out_root, bool quick, const std::string& git) {
  CaseSummary sum;
  sum.id = case_dir.filename().string();
  const auto config = io::TomlTable::FromFile(case_dir / "case.toml");
  const auto expected = io::TomlTable::FromFile(case_dir / "expected.toml");
  sum.title = config.String("title", sum.id);
  const fs::path out = out_root / sum.id;
  fs::create_directories(out);
  std::ostringstream md;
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

  if (quick && !config.Bool("quick", true)) {
    sum.status = "SKIP";
    md << "**SKIP**: this case is on-demand only (case.toml: quick = false; "
       << config.String("skip_reason", "too long for the quick subset") << "). Run `railvib validate " << sum.id
       << "` without --quick.\n";
    io::WriteFileAtomic(out / "report.md", md.str());
    std::cout << "validate " << sum.id << ": SKIP (not in the quick subset)\n";
    return sum;
  }

  CaseContext ctx(sum.id, case_dir, out, config, quick);
  const auto t0 = std::chrono::steady_clock::now();
  std::string error;
  try {
    validate::FindRunner(config.String("runner"))(ctx);
  } catch (const std::exception& e) {
    error = e.what();
  }
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto checks = Compare(expected, ctx.metrics());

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
  sum.status = !error.empty() ? "ERROR" : sum.fail > 0 ? "FAIL" : "PASS";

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

  // Metrics without a check: listed, so that the pinned values can be reviewed.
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
  io::WriteFileAtomic(out / "report.md", md.str());

  std::cout << "validate " << sum.id << ": " << sum.status << " (" << sum.pass << " pass, " << sum.fail
            << " fail, " << sum.info_fail << " informational fail; " << FormatNumber("%.1f", sum.seconds) << " s)\n";
  for (const auto& r : checks)
    if (!r.pass)
      std::cout << "  " << (r.gating ? "FAIL " : "info ") << r.metric << " = " << (r.found ? Num(r.value) : "not computed")
                << " " << r.unit << ", expected " << r.criterion << "\n";
  if (!error.empty()) std::cout << "  ERROR " << error << "\n";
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

// The validation cases: --cases DIR; else those installed beside the binary
// (<prefix>/share/railvib/validation by `cmake --install`, found from the binary's own
// path, so that the installed binary runs the cases of its own version); else the
// validation/ directory of a source tree at or above the working directory.
fs::path FindValidationDir(const std::string& given) {
  if (!given.empty()) {
    if (!HoldsCases(given))
      throw ConfigError("--cases '" + given + "': no validation case (a <case_id>/case.toml) in that directory");
    return given;
  }
  std::vector<std::string> looked;
#ifdef RAILVIB_VALIDATION_FROM_BINDIR
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = (exe.parent_path() / RAILVIB_VALIDATION_FROM_BINDIR).lexically_normal();
    if (HoldsCases(installed)) return installed;
    looked.push_back(installed.string());
  }
#endif
  for (fs::path p = fs::current_path();; p = p.parent_path()) {
    if (fs::is_directory(p / "validation") && fs::exists(p / "validation" / "CMakeLists.txt")) return p / "validation";
    if (p == p.root_path() || p.empty()) break;
  }
  looked.push_back("validation/ in " + fs::current_path().string() + " and its parents");
  std::string where;
  for (const auto& l : looked) where += "\n  " + l;
  throw ConfigError("cannot find the validation cases; looked in:" + where +
                    "\ninstall them with `cmake --install`, run from the source tree, or give --cases DIR");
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

}  // namespace

void RegisterValidate(CLI::App& app) {
  struct Options {
    std::string which = "all";
    std::string out = "validation/report";
    std::string cases_dir;
    bool quick = false;
    bool force = false;
  };
  static Options o;
  auto* cmd = app.add_subcommand(
      "validate",
      "the validation suite: reproduces the study of Kouroussis et al. (2015) (Table 2, Figs. 5-13),\n"
      "the verification of the screening against the time domain and the closed-form oracles;\n"
      "compares every metric with validation/<case>/expected.toml and writes report.md, CSVs and\n"
      "figures per case plus index.md");
  cmd->add_option("case", o.which, "a case id (a directory under validation/), or 'all'")->capture_default_str();
  cmd->add_option("--out,-o", o.out, "report directory (new or empty, or with --force an earlier report)")
      ->capture_default_str();
  cmd->add_flag("--force", o.force,
                "replace the reports of the cases run in an existing --out report directory (the index keeps the "
                "others)");
  cmd->add_option("--cases", o.cases_dir,
                  "the validation directory (default: the cases installed with the binary, "
                  "<prefix>/share/railvib/validation, else validation/ of the source tree at or above the working "
                  "directory)");
  cmd->add_flag("--quick", o.quick, "the quick (CI) subset: coarser grids; on-demand cases are skipped");
  cmd->callback([] {
    WarnIfCacheUnwritable();
    const fs::path vdir = FindValidationDir(o.cases_dir);
    std::vector<fs::path> cases;
    if (o.which == "all") {
      for (const auto& e : fs::directory_iterator(vdir))
        if (e.is_directory() && fs::exists(e.path() / "case.toml")) cases.push_back(e.path());
      std::sort(cases.begin(), cases.end());
    } else {
      const fs::path p = vdir / o.which;
      if (!fs::exists(p / "case.toml")) {
        std::string known;
        for (const auto& e : fs::directory_iterator(vdir))
          if (e.is_directory() && fs::exists(e.path() / "case.toml")) known += " " + e.path().filename().string();
        throw ConfigError("no validation case '" + o.which + "' in " + vdir.string() + " (known:" + known + ")");
      }
      cases.push_back(p);
    }
    // The git hash of a source tree's cases; installed cases (no CMakeLists.txt) are those
    // of this binary's version, whatever repository the prefix happens to lie in.
    const std::string git = fs::exists(vdir / "CMakeLists.txt")
                                ? GitHash(vdir.parent_path())
                                : std::string("none (installed cases of railvib " RAILVIB_VERSION ")");
    const fs::path out_root(o.out);
    PrepareReportDir(out_root, o.force, cases);
    std::vector<CaseSummary> sums;
    for (const auto& c : cases) sums.push_back(RunCase(c, out_root, o.quick, git));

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
                   " | " + FormatNumber("%.1f", s.seconds) + " | " + (o.quick ? "quick" : "full") + " |";
    std::ostringstream md;
    md << "# railvib validation report\n\n"
       << "Kouroussis et al. (2015), \"Modelling the environmental effects of railway vibrations from different "
          "types of rolling stock\", reproduced by railvib " RAILVIB_VERSION ".\n\n"
       << "- git: `" << git << "`\n- cases: `" << vdir.string() << "`\n\n"
       << "| case | title | status | pass | gating fail | informational fail | time [s] | mode |\n"
       << "|---|---|---|---|---|---|---|---|\n";
    for (const auto& [id, row] : rows) md << row << "\n";
    io::WriteFileAtomic(index, md.str());
    std::cout << "wrote " << index.string() << "\n";
    bool bad = false;
    for (const auto& s : sums) bad = bad || s.status == "FAIL" || s.status == "ERROR";
    if (bad) throw std::runtime_error("validation failed (see " + index.string() + ")");
    bool all_skipped = !sums.empty();
    for (const auto& s : sums) all_skipped = all_skipped && s.status == "SKIP";
    if (all_skipped) std::exit(77);  // CTest SKIP_RETURN_CODE: nothing was run
  });
}

}  // namespace railvib::cli
