#include "cli_common.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "railvib/core/error.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/toml_archive.hpp"

namespace railvib::cli {

namespace {
std::string BuiltinList(io::PresetKind k) {
  std::string s;
  for (const auto& n : io::BuiltinNames(k)) s += (s.empty() ? "" : ", ") + n;
  return s;
}
}  // namespace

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

std::vector<std::string> SplitNonEmpty(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

void WriteOutput(const std::string& path, const std::string& content) {
  if (path == "-") {
    std::cout << content;
    return;
  }
  io::WriteFileAtomic(path, content);
}

void PrepareOutputDir(const std::string& dir, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw ConfigError("--out '" + dir + "' exists and is not a directory");
    if (!fs::is_empty(dir, ec) && !force)
      throw ConfigError("--out '" + dir + "' already holds files; add --force to overwrite them");
  }
  fs::create_directories(dir, ec);
  if (ec) throw ConfigError("--out '" + dir + "': cannot create the directory: " + ec.message());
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
  if (elapsed < 1.0 && fraction < 1.0) return;
  constexpr int kWidth = 40;
  const int filled = static_cast<int>(fraction * kWidth);
  const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  std::fprintf(stderr, "\r%s [%-*s] %3.0f%%  %5.1f s elapsed, ~%4.0f s left ", label_.c_str(), kWidth,
               std::string(static_cast<std::size_t>(filled), '#').c_str(), 100.0 * fraction, elapsed, eta);
  if (fraction >= 1.0) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace railvib::cli
