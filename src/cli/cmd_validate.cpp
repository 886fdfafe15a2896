// railvib validate: the validation suite (issue 7; STYLE.md section 7).
//
//   railvib validate                         # every case (same as `all`)
//   railvib validate kouroussis2015_tab2_modes
//   railvib validate all --quick --out build/validation-report
//
// For each validation/<case_id>/ the validation runner (src/validation/report.hpp)
// reads case.toml and expected.toml, runs the case, compares every metric with its
// check and writes <out>/<case_id>/{report.md, metrics.csv, *.csv, *.png, presets/}
// and <out>/index.md; this file finds the cases, parses the options and prints a line
// per case. Exit status 1 if any gating check fails or a case errors.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"
#include "validation/report.hpp"

namespace railvib::cli {
namespace fs = std::filesystem;

namespace {

// The validation cases: --cases DIR; else those installed beside the binary
// (<prefix>/share/railvib/validation by `cmake --install`, found from the binary's own
// path, so that the installed binary runs the cases of its own version); else the
// validation/ directory of a source tree at or above the working directory.
fs::path FindValidationDir(const std::string& given) {
  if (!given.empty()) {
    if (!validation::HoldsCases(given))
      throw ConfigError("--cases '" + given + "': no validation case (a <case_id>/case.toml) in that directory");
    return given;
  }
  std::vector<std::string> looked;
#ifdef RAILVIB_VALIDATION_FROM_BINDIR
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = (exe.parent_path() / RAILVIB_VALIDATION_FROM_BINDIR).lexically_normal();
    if (validation::HoldsCases(installed)) return installed;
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

// The line of a case on stdout, and one per check that did not pass.
void PrintCase(const validation::CaseSummary& sum) {
  if (sum.status == "SKIP") {
    std::cout << "validate " << sum.id << ": SKIP (not in the quick subset)\n";
    return;
  }
  std::cout << "validate " << sum.id << ": " << sum.status << " (" << sum.pass << " pass, " << sum.fail
            << " fail, " << sum.info_fail << " informational fail; " << FormatNumber("%.1f", sum.seconds) << " s)\n";
  for (const auto& r : sum.checks)
    if (!r.pass)
      std::cout << "  " << (r.gating ? "FAIL " : "info ") << r.metric << " = "
                << (r.found ? validation::MetricText(r.value) : "not computed") << " " << r.unit << ", expected "
                << r.criterion << "\n";
  if (!sum.error.empty()) std::cout << "  ERROR " << sum.error << "\n";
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
    const std::vector<fs::path> cases = validation::SelectCases(vdir, o.which);
    // The git hash of a source tree's cases; installed cases (no CMakeLists.txt) are those
    // of this binary's version, whatever repository the prefix happens to lie in.
    const std::string git = fs::exists(vdir / "CMakeLists.txt")
                                ? validation::GitHash(vdir.parent_path())
                                : std::string("none (installed cases of railvib " RAILVIB_VERSION ")");
    const fs::path out_root(o.out);
    validation::PrepareReportDir(out_root, o.force, cases);
    std::vector<validation::CaseSummary> sums;
    for (const auto& c : cases) {
      sums.push_back(validation::RunCase(c, out_root, o.quick, git));
      PrintCase(sums.back());
    }

    const fs::path index = validation::UpdateIndex(out_root, sums, git, vdir, o.quick);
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
