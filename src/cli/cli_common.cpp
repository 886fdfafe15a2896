#include "cli_common.hpp"
#include "railvib/study/run_output.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "railvib/core/error.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/directory_store.hpp"
#include "railvib/io/json.hpp"
#include "railvib/io/toml_archive.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/core/format.hpp"
#include "railvib/core/units.hpp"

namespace railvib::cli {

namespace {
std::string BuiltinList(io::PresetKind k) {
  std::string s;
  for (const auto& n : io::BuiltinNames(k)) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

std::string FailureMessage(const CLI::App* app, const CLI::Error& e) {
  // The command that failed: the deepest subcommand the parser had selected.
  // (The top-level name is argv[0]: print the program's name, not the path it ran from.)
  std::string command = app->get_name().empty() ? "railvib" : std::filesystem::path(app->get_name()).filename().string();
  for (const CLI::App* a = app;;) {
    const auto subs = a->get_subcommands();
    if (subs.empty()) break;
    a = subs.front();
    command += " " + a->get_name();
  }
  return "error: " + std::string(e.what()) + "\nrun '" + command + " --help' for the options and their ranges\n";
}

std::string OverrideMessage(const io::OverrideError& e) {
  // "--set-site 'key=value' (site <preset>): ...", "(screening settings <preset>)".
  const std::string word = io::KindWord(e.kind);
  const std::string what = io::IsSettingsKind(e.kind) ? word + " settings" : word;
  return "--set-" + word + " '" + e.assignment + "' (" + what + " " + e.preset + "): " + e.reason;
}

namespace {
// --<kind> and --set-<kind> of a settings kind: `what` names the settings, `dump` the
// preset name that `railvib preset dump` lists them under, `examples` two overrides.
void AddSettingsOptions(CLI::App* cmd, io::PresetKind kind, SettingsOptions& o, const std::string& what,
                        const std::string& dump, const std::string& examples) {
  const std::string word = io::KindWord(kind);
  cmd->add_option("--" + word, o.preset,
                  what + ": a built-in name (" + BuiltinList(kind) + ") or a .toml file of kind = \"" + word +
                      "\" (keys: `railvib preset dump " + dump + "`)")
      ->capture_default_str();
  cmd->add_option("--set-" + word, o.set, "override " + examples + " (repeatable)");
}
}  // namespace

void AddScreeningOptions(CLI::App* cmd, ScreeningOptions& o) {
  AddSettingsOptions(cmd, io::PresetKind::kScreening, o, "the screening's numerical settings", "default",
                     "a screening setting, e.g. record_lead_per_distance=12 or ground.remainder_reach_m=300");
}

screening::ScreeningSettings LoadScreeningOptions(const ScreeningOptions& o) {
  return io::LoadScreeningSettings(o.preset, o.set);
}

void AddVerificationOptions(CLI::App* cmd, SettingsOptions& o, const std::string& what) {
  AddSettingsOptions(cmd, io::PresetKind::kVerification, o, what, "verification/default",
                     "a verification setting, e.g. max_duration_s=1 or ground.window_taper_m=30");
}

comparison::VerificationSettings LoadVerificationOptions(const SettingsOptions& o) {
  return io::LoadVerificationSettings(o.preset, o.set);
}

std::string VerificationSource(const SettingsOptions& o) {
  std::string source = "--verification " + o.preset;
  for (const auto& a : o.set) source += " --set-verification " + a;
  return source;
}

std::string SpeedRangeHelp() {
  return "[" + GeneralNumber(units::MpsToKmh(screening::kMinSpeed)) + ", " + GeneralNumber(units::MpsToKmh(screening::kMaxSpeed)) +
         "] km/h";
}

std::string DistanceRangeHelp() {
  track::TrackParams standard;
  standard.track_gauge = 1.435;
  char buf[160];
  std::snprintf(buf, sizeof buf, "[gauge/2 + 1 m, %g m] (%.2f-%g m on standard gauge)",
                screening::MaxReceiverDistance(screening::ScreeningSettings{}),
                screening::MinReceiverDistance(standard),
                screening::MaxReceiverDistance(screening::ScreeningSettings{}));
  return buf;
}

void AddVehicleOption(CLI::App* cmd, CaseOptions& o) {
  cmd->add_option("--vehicle,-v", o.vehicle,
                  "vehicle preset: a built-in name (" + BuiltinList(io::PresetKind::kVehicle) +
                      ") or a path to a .toml file")
      ->capture_default_str();
  cmd->add_option("--set-vehicle", o.set_vehicle,
                  "override a vehicle key, e.g. bogie_types[0].primary_stiffness_N_per_m=1.5e6 "
                  "(repeatable; keys as in `railvib preset dump`)");
}

void AddSiteOption(CLI::App* cmd, CaseOptions& o) {
  cmd->add_option("--site,-s", o.site,
                  "site preset: a built-in name (" + BuiltinList(io::PresetKind::kSite) +
                      ") or a path to a .toml file")
      ->capture_default_str();
  cmd->add_option("--set-site", o.set_site,
                  "override a site key, e.g. track.support.railpad_stiffness_N_per_m=200e6 (repeatable)");
}

std::vector<double> FrequencyGrid::Values() const {
  std::vector<double> f;
  const long n = std::lround(std::floor((max_hz - min_hz) / step_hz + 1e-9));
  for (long i = 0; i <= n; ++i) f.push_back(min_hz + static_cast<double>(i) * step_hz);
  return f;
}

FrequencyGrid ParseFrequencyGrid(const std::string& option, const std::string& text) {
  FrequencyGrid g;
  char c1 = 0, c2 = 0;
  std::istringstream in(text);
  if (!(in >> g.min_hz >> c1 >> g.max_hz >> c2 >> g.step_hz) || c1 != ':' || c2 != ':' || !in.eof())
    throw ConfigError(option + " '" + text + "': expected min:max:step in Hz, e.g. 0:100:0.2");
  if (!(g.min_hz >= 0.0) || !(g.max_hz > g.min_hz) || !(g.step_hz > 0.0))
    throw ConfigError(option + " '" + text + "': need 0 <= min < max and step > 0 (Hz)");
  if ((g.max_hz - g.min_hz) / g.step_hz > 1e6)
    throw ConfigError(option + " '" + text + "': more than 1e6 frequencies; use a larger step");
  return g;
}

std::vector<double> ParsePositiveList(const std::string& option, const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const std::optional<double> v = io::ParseFiniteDouble(item);
    if (!v) throw ConfigError(option + " '" + text + "': '" + item + "' is not a number");
    if (!(*v > 0.0)) throw ConfigError(option + " '" + text + "': values must be > 0, got " + item);
    out.push_back(*v);
  }
  if (out.empty()) throw ConfigError(option + ": expected a comma-separated list of positive numbers");
  return out;
}

std::uint64_t ParseSeed(const std::string& option, const std::string& text) {
  const std::string range = "[0, " + std::to_string(kMaxSeed) + "]";
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  // Digits only: from_chars would take neither '+' nor spaces, and a '-' must not wrap.
  const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
  const auto [ptr, err] = std::from_chars(text.data(), end, v);
  if (!digits || (err != std::errc() && err != std::errc::result_out_of_range))
    throw ConfigError(option + " '" + text + "': expected a whole number in " + range);
  if (err == std::errc::result_out_of_range || ptr != end || v > kMaxSeed)
    throw ConfigError(option + " " + text + " is outside the allowed range " + range);
  return v;
}

void WriteOutput(const std::string& path, const std::string& content) {
  if (path == "-") {
    std::cout << content;
    return;
  }
  io::WriteFileAtomic(path, content);
}

namespace {
// The nearest existing ancestor of `p` (or `p` itself), as an absolute path.
std::filesystem::path NearestExisting(std::filesystem::path p) {
  namespace fs = std::filesystem;
  std::error_code ec;
  p = fs::absolute(p, ec);
  while (!p.empty() && !fs::exists(p, ec)) {
    if (p == p.parent_path()) break;
    p = p.parent_path();
  }
  return p;
}

void CheckWritableDir(const std::string& option, const std::string& value, const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw ConfigError(option + " '" + value + "': '" + dir.string() + "' is not a directory");
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw ConfigError(option + " '" + value + "': cannot write into '" + dir.string() + "' (" +
                      std::strerror(errno) + ")");
}
}  // namespace

void CheckOutputFile(const std::string& option, const std::string& path, bool allow_stdout) {
  namespace fs = std::filesystem;
  if (path == "-") {
    if (!allow_stdout) throw ConfigError(option + " '-': this output cannot go to stdout; give a file name");
    return;
  }
  std::error_code ec;
  if (path.empty()) throw ConfigError(option + ": give a file name");
  if (fs::is_directory(path, ec))
    throw ConfigError(option + " '" + path + "' is a directory; give a file name such as '" +
                      (fs::path(path) / "out.csv").string() + "'");
  // The file's directory is created when it is written (io::WriteFileAtomic): its
  // nearest existing ancestor must be a directory we can write into.
  const fs::path parent = fs::path(path).has_parent_path() ? fs::path(path).parent_path() : fs::path(".");
  CheckWritableDir(option, path, NearestExisting(parent));
}

void AddPlotOption(CLI::App* cmd, PlotOption& p, const std::string& what) {
  p.opt = cmd->add_option("--plot", p.value,
                          "write " + what + " as a PNG next to --out FILE (FILE with the extension .png); "
                          "the old form --plot FIGURE.png|svg is deprecated")
              ->expected(0, 1);
}

std::string PlotOption::FigurePath(const std::string& out) const {
  namespace fs = std::filesystem;
  if (opt == nullptr || opt->count() == 0) return {};
  if (!value.empty()) {  // the old form: --plot FILE
    std::cerr << "note: --plot FILE is deprecated: --plot with --out FILE writes FILE's .png next to it\n";
    CheckOutputFile("--plot", value, false);
    return value;
  }
  if (out.empty() || out == "-")
    throw ConfigError("--plot writes its figure next to --out FILE (FILE with the extension .png): give --out FILE");
  const std::string png = fs::path(out).replace_extension(".png").string();
  CheckOutputFile("--plot", png, false);
  return png;
}

void PrepareOutputDir(const std::string& dir, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw ConfigError("--out '" + dir + "' exists and is not a directory");
    if (!fs::is_empty(dir, ec) && !force)
      throw ConfigError("--out '" + dir + "' already holds files; add --force to overwrite them");
    CheckWritableDir("--out", dir, dir);
    return;
  }
  CheckWritableDir("--out", dir, NearestExisting(dir));
}

OutputDir::OutputDir(std::string dir, bool force, std::string command)
    : dir_(std::move(dir)), command_(std::move(command)) {
  namespace fs = std::filesystem;
  if (dir_.empty()) return;
  PrepareOutputDir(dir_, force);
  std::error_code ec;
  if (force && fs::is_directory(dir_, ec) && !fs::is_empty(dir_, ec)) {
    if (!fs::is_regular_file(fs::path(dir_) / kManifestFile, ec))
      throw ConfigError("--out '" + dir_ + "' holds files that railvib did not write (no " + kManifestFile +
                        "): --force replaces only a directory railvib wrote; move them away or choose another --out");
    replace_ = true;
  }
}

bool OutputDir::Contains(const std::string& file) const {
  namespace fs = std::filesystem;
  if (dir_.empty() || file.empty()) return false;
  std::error_code ec;
  const fs::path d = fs::weakly_canonical(dir_, ec), f = fs::weakly_canonical(file, ec);
  const auto mismatch = std::mismatch(d.begin(), d.end(), f.begin(), f.end());
  return mismatch.first == d.end();
}

void OutputDir::Create() {
  namespace fs = std::filesystem;
  if (dir_.empty() || !created_.empty() || !stash_.empty()) return;
  std::error_code ec;
  if (replace_) {
    // The previous run's entries go aside, back if this run fails, away when it commits.
    const fs::path stash = fs::path(dir_) / (".railvib-replaced." + std::to_string(::getpid()));
    fs::create_directory(stash, ec);
    if (ec) throw std::runtime_error("--out '" + dir_ + "': cannot replace its contents: " + ec.message());
    stash_ = stash.string();
    for (const auto& e : fs::directory_iterator(dir_)) {
      if (e.path() == stash) continue;
      fs::rename(e.path(), stash / e.path().filename(), ec);
      if (ec) throw std::runtime_error("--out '" + dir_ + "': cannot move '" + e.path().string() + "' aside: " +
                                       ec.message());
    }
    return;
  }
  // The topmost directory this call creates: the child of the nearest existing ancestor.
  const fs::path target = fs::absolute(dir_, ec);
  const fs::path existing = NearestExisting(target);
  if (existing != target) {
    fs::path top = existing;
    auto it = target.begin();
    for (auto e = existing.begin(); e != existing.end() && it != target.end(); ++e) ++it;
    if (it != target.end()) top /= *it;
    fs::create_directories(target, ec);
    if (ec) throw std::runtime_error("--out '" + dir_ + "': cannot create the directory: " + ec.message());
    created_ = top.string();
  }
}

void OutputDir::Commit() {
  namespace fs = std::filesystem;
  if (dir_.empty() || committed_) return;
  Create();  // a run that wrote nothing still leaves its (empty) directory and manifest
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir_, ec)) {
    if (!stash_.empty() && (e.path() == fs::path(stash_) || e.path().parent_path() == fs::path(stash_))) continue;
    const std::string rel = fs::relative(e.path(), dir_, ec).string();
    if (e.is_regular_file() && rel != kManifestFile && rel.rfind(".railvib-replaced.", 0) != 0) files.push_back(rel);
  }
  std::sort(files.begin(), files.end());
  io::JsonWriter j;
  j.BeginObject().Key("schema_version").Integer(kSchemaVersion).Field("command", command_);
  j.Field("railvib_version", RAILVIB_VERSION).Key("files").BeginArray();
  for (const auto& f : files) j.String(f);
  j.EndArray().EndObject();
  io::WriteFileAtomic(fs::path(dir_) / kManifestFile, j.str());
  committed_ = true;
  if (!stash_.empty()) fs::remove_all(stash_, ec);
}

OutputDir::~OutputDir() {
  namespace fs = std::filesystem;
  if (committed_) return;
  std::error_code ec;
  if (!stash_.empty()) {  // a failed --force run: what it wrote goes, the previous files come back
    for (const auto& e : fs::directory_iterator(dir_, ec))
      if (e.path() != fs::path(stash_)) fs::remove_all(e.path(), ec);
    for (const auto& e : fs::directory_iterator(stash_, ec)) fs::rename(e.path(), fs::path(dir_) / e.path().filename(), ec);
    fs::remove_all(stash_, ec);
    return;
  }
  if (created_.empty()) return;
  fs::remove_all(created_, ec);  // a failed run leaves no directory behind
}

void WarnIfCacheUnwritable() {
  static bool checked = false;
  if (checked) return;
  checked = true;
  (void)io::CacheSizeLimit();  // a bad RAILVIB_CACHE_MAX_GB is an input error, before the run
  const std::string dir = io::DefaultCacheDir();
  if (dir.empty()) {
    std::cerr << "warning: no Green's function cache directory (none of RAILVIB_CACHE_DIR, XDG_CACHE_HOME, HOME is "
                 "set): every run rebuilds its tables (seconds each); set RAILVIB_CACHE_DIR to a writable directory\n";
    return;
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::string why;
  if (ec) {
    why = ec.message();
  } else {
    // A probe file, as the store writes its tables (io/directory_store.cpp): create, then remove.
    const std::string probe = (fs::path(dir) / (".write-probe." + std::to_string(::getpid()))).string();
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd < 0) {
      why = std::strerror(errno);
    } else {
      ::close(fd);
      ::unlink(probe.c_str());
    }
  }
  if (!why.empty())
    std::cerr << "warning: the Green's function cache directory '" << dir << "' cannot be written (" << why
              << "): every run rebuilds its tables (seconds each); set RAILVIB_CACHE_DIR to a writable directory\n";
}

std::pair<int, int> ParseShard(const std::string& text) {
  int i = -1, n = 0;
  char slash = 0;
  std::istringstream in(text);
  if (!(in >> i >> slash >> n) || slash != '/' || !in.eof() || n < 1 || i < 0 || i >= n)
    throw ConfigError("--shard '" + text + "': expected i/N with 0 <= i < N, e.g. 0/16 (SLURM: $SLURM_ARRAY_TASK_ID/16)");
  return {i, n};
}

std::string CaseHeader(const io::VehicleParams& v, const io::SiteParams& s) {
  return "vehicle '" + v.name + "' (" + v.description + ")\nsite '" + s.name + "' (" + s.description + ")";
}

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled && isatty(2) != 0), start_(std::chrono::steady_clock::now()) {}

void ProgressBar::operator()(double fraction) {
  if (!enabled_) return;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (elapsed < 1.0 && (fraction < 1.0 || !drawn_)) return;  // a short run draws nothing
  const int percent = static_cast<int>(100.0 * fraction);
  if (drawn_ && percent == last_percent_ && fraction < 1.0) return;  // one line per per cent
  drawn_ = true;
  last_percent_ = percent;
  constexpr int kWidth = 40;
  const int filled = static_cast<int>(fraction * kWidth);
  const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  std::fprintf(stderr, "\r%s [%-*s] %3.0f%%  %5.1f s elapsed, ~%4.0f s left ", label_.c_str(), kWidth,
               std::string(static_cast<std::size_t>(filled), '#').c_str(), 100.0 * fraction, elapsed, eta);
  if (fraction >= 1.0) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

std::function<void(const std::string&, double)> StageProgress(std::string prefix, bool enabled) {
  struct State {
    std::string prefix, stage;
    bool enabled;
    std::unique_ptr<ProgressBar> bar;
  };
  auto state = std::make_shared<State>(State{std::move(prefix), {}, enabled, nullptr});
  return [state](const std::string& stage, double fraction) {
    if (!state->bar || stage != state->stage) {
      state->stage = stage;
      state->bar = std::make_unique<ProgressBar>(state->prefix + stage, state->enabled);
    }
    (*state->bar)(fraction);
  };
}

void AddAssessOptions(CLI::App* cmd, AssessSettings& o) {
  cmd->add_option("--assess", o.criteria_specs,
                  "assess each receiver against criteria, comma-separated: ns8176:CLASS (v_w,95, class A-D), "
                  "din4150-2:CATEGORY:day|night (KB_Fmax, KB_FTr; needs --passages), din4150-3:BUILDING (PPV "
                  "at the dominant frequency), fta:CATEGORY:frequent|occasional|infrequent (L_v); categories "
                  "from the criteria files (presets/criteria/*.toml)")
      ->delimiter(',');
  cmd->add_option("--criteria", o.criteria_files,
                  "criteria TOML files (kind = \"criteria\", standard = ...) replacing the built-in table of "
                  "their standard, comma-separated")
      ->delimiter(',');
  cmd->add_option("--passages", o.passages,
                  "passages of the train in the DIN 4150-2 assessment time (day 06-22 h or night 22-06 h), "
                  "for KB_FTr");
}


}  // namespace railvib::cli
