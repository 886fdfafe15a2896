// Options and helpers shared by the subcommands.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "railvib/core/format.hpp"  // SplitNonEmpty
#include "railvib/io/preset_loader.hpp"
#include "railvib/study/screen_assessment.hpp"

namespace railvib::cli {

// The commands parse options and print; what they run and the files they write are the
// study layer's (include/railvib/study/), whose names they use unqualified.
using namespace railvib::study;

/// The exit codes of every command: the one place they are defined (README "Exit
/// codes"; main.cpp maps exceptions onto them, STYLE.md section 8).
enum ExitCode : int {
  kExitOk = 0,          ///< done as asked
  kExitRunFailure = 1,  ///< a run-time failure: a computation that failed or did not converge
                        ///< (NumericalError), a file that could not be written, an internal error
  kExitUsage = 2,       ///< a usage or input error: an option, value, preset, case or file that is
                        ///< wrong (ConfigError, io::OverrideError, command-line parse errors)
};

/// The command-line parser's failure message: the error on one line and, on the
/// next, a hint to run `--help` of the command that failed (instead of the whole help).
std::string FailureMessage(const CLI::App* app, const CLI::Error& e);

/// The message of an override error, naming the option that carried it
/// (--set-vehicle, --set-site, --set-screening or --set-verification), the preset and the reason.
std::string OverrideMessage(const io::OverrideError& e);

/// The allowed ranges that --help states (the screening's; screening.hpp).
std::string SpeedRangeHelp();     ///< "[18, 540] km/h"
std::string DistanceRangeHelp();  ///< "[gauge/2 + 1 m, 120 m] (1.72-120 m on standard gauge)"

/// --vehicle, --site and their --set overrides.
struct CaseOptions {
  std::string vehicle{"thalys"};
  std::string site{"mevergnies"};
  std::vector<std::string> set_vehicle;
  std::vector<std::string> set_site;
};

/// A settings preset's options, --<kind> NAME|FILE and --set-<kind> KEY=VALUE (keys
/// under [<kind>], the prefix "<kind>." optional): the screening's and the verification's.
struct SettingsOptions {
  std::string preset{"default"};
  std::vector<std::string> set;
};
using ScreeningOptions = SettingsOptions;
/// --screening and --set-screening.
void AddScreeningOptions(CLI::App* cmd, ScreeningOptions& o);
/// @throws ConfigError / io::OverrideError naming the file, key, value and range.
screening::ScreeningSettings LoadScreeningOptions(const ScreeningOptions& o);
/// --verification and --set-verification (railvib verify).
void AddVerificationOptions(CLI::App* cmd, SettingsOptions& o,
                            const std::string& what = "the time-domain run's numerical settings (the flags below override them)");
/// @throws ConfigError / io::OverrideError naming the file, key, value and range.
comparison::VerificationSettings LoadVerificationOptions(const SettingsOptions& o);
/// The options as typed that gave the verification settings, "--verification NAME
/// [--set-verification KEY=VALUE ...]": the prefix of errors the whole run's checks find in them.
std::string VerificationSource(const SettingsOptions& o);

void AddVehicleOption(CLI::App* cmd, CaseOptions& o);
void AddSiteOption(CLI::App* cmd, CaseOptions& o);

/// A uniform frequency grid from "min:max:step" [Hz].
struct FrequencyGrid {
  double min_hz{}, max_hz{}, step_hz{};
  std::vector<double> Values() const;
};
/// @throws ConfigError naming the option and the expected form.
FrequencyGrid ParseFrequencyGrid(const std::string& option, const std::string& text);

/// Comma-separated positive numbers, e.g. "5,10,20". @throws ConfigError.
std::vector<double> ParsePositiveList(const std::string& option, const std::string& text);

/// The largest seed accepted (2^63 - 1: seeds go into JSON as signed 64-bit integers).
inline constexpr std::uint64_t kMaxSeed = 9223372036854775807ULL;

/// An unevenness seed: a decimal integer in [0, kMaxSeed]; a sign, a fraction or a
/// value out of range is an error, not wrapped or clamped. @throws ConfigError naming
/// the option, the value and the range.
std::uint64_t ParseSeed(const std::string& option, const std::string& text);


/// Writes `content` to `path` atomically, or to stdout if path is "-".
void WriteOutput(const std::string& path, const std::string& content);

/// Checks an output file option (--out FILE, --plot FILE) before any computation:
/// "-" (stdout, if `allow_stdout`) or a path that is not a directory and whose
/// directory exists and can be written, or can be created. @throws ConfigError naming
/// the option.
void CheckOutputFile(const std::string& option, const std::string& path, bool allow_stdout = true);

/// --plot of the commands whose --out is a file (receptance, fit): a flag that writes a
/// PNG figure next to --out FILE, FILE with the extension .png; the old spelling
/// `--plot FIGURE.png|svg`, which names the figure itself, still works (deprecated).
struct PlotOption {
  std::string value;                 ///< the old form's file name, or empty
  const CLI::Option* opt = nullptr;
  /// The figure to write, or empty if --plot is not given; checked like an output
  /// file. @throws ConfigError (--plot without --out FILE, a directory, ...).
  std::string FigurePath(const std::string& out) const;
};
void AddPlotOption(CLI::App* cmd, PlotOption& p, const std::string& what);

/// Checks --out DIR before any computation: not a file, not a non-empty directory
/// unless `force`, and creatable (its nearest existing ancestor is a writable
/// directory). Does not create it: the first file written does (io::WriteFileAtomic),
/// so a run that fails before writing leaves nothing behind. @throws ConfigError.
void PrepareOutputDir(const std::string& dir, bool force);

/// --out DIR of a command that computes first and writes last: checked at
/// construction (PrepareOutputDir), created by Create() just before the first file is
/// written, and removed again, with whatever was written into it, if the command
/// fails before Commit() and this object created it. An empty `dir` (no --out) makes
/// every call a no-op.
///
/// Commit() writes manifest.json (schema version, command, railvib version, the files)
/// into the directory. With `force` a non-empty directory is replaced, not added to:
/// it must hold a manifest.json (a directory railvib wrote: railvib deletes no file it
/// did not write), Create() moves its entries aside, Commit() deletes them, and a run
/// that fails before Commit() puts them back.
class OutputDir {
 public:
  OutputDir(std::string dir, bool force, std::string command = {});
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  void Create();
  void Commit();
  bool empty() const { return dir_.empty(); }
  const std::string& path() const { return dir_; }
  /// Whether `file` lies in the directory (which --force replaces).
  bool Contains(const std::string& file) const;

 private:
  std::string dir_;
  std::string command_;
  std::string created_;  ///< the topmost directory Create() made (to remove on failure), or empty
  std::string stash_;    ///< where Create() moved the replaced entries, or empty
  bool replace_ = false;
  bool committed_ = false;
};

/// The manifest OutputDir writes into every output directory.
inline constexpr const char* kManifestFile = "manifest.json";

/// Warns once per process on stderr if the Green's function cache directory
/// (soil/greens_cache.hpp) cannot be written: every run then rebuilds its tables
/// (seconds instead of milliseconds). Names the directory and RAILVIB_CACHE_DIR.
/// @throws ConfigError for a bad RAILVIB_CACHE_MAX_GB (io/directory_store.hpp CacheSizeLimit).
void WarnIfCacheUnwritable();

/// Parses "i/N" (0 <= i < N). @throws ConfigError.
std::pair<int, int> ParseShard(const std::string& text);

/// A progress bar on stderr for long runs: drawn only when enabled (not --quiet),
/// stderr is a terminal, and the run has taken more than a second; the line ends
/// when the fraction reaches 1 (a run that never drew draws nothing).
class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled);
  void operator()(double fraction);

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  int last_percent_ = -1;
  std::chrono::steady_clock::time_point start_;
};

/// A ProgressBar per named stage, for callbacks that report (stage, fraction), e.g.
/// ScreeningSettings::progress: a new stage ends the previous bar and starts its own.
/// Copies share one state.
std::function<void(const std::string&, double)> StageProgress(std::string prefix, bool enabled);

/// One line naming the resolved vehicle and site, for the head of a report.
std::string CaseHeader(const io::VehicleParams& v, const io::SiteParams& s);

/// --assess, --criteria and --passages of `screen` and `verify` (screen_assessment.hpp).
void AddAssessOptions(CLI::App* cmd, AssessSettings& o);

}  // namespace railvib::cli
