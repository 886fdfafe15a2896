// Options and helpers shared by the subcommands.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "railvib/io/preset_loader.hpp"

namespace railvib::cli {

/// --vehicle, --site and their --set overrides.
struct CaseOptions {
  std::string vehicle{"thalys"};
  std::string site{"mevergnies"};
  std::vector<std::string> set_vehicle;
  std::vector<std::string> set_site;
};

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

/// Splits at `sep`, dropping empty items ("a,,b" -> {"a", "b"}).
std::vector<std::string> SplitNonEmpty(const std::string& s, char sep);

/// Writes `content` to `path` atomically, or to stdout if path is "-".
void WriteOutput(const std::string& path, const std::string& content);

/// Creates the output directory, refusing to reuse a non-empty one unless
/// `force`. @throws ConfigError.
void PrepareOutputDir(const std::string& dir, bool force);

/// Parses "i/N" (0 <= i < N). @throws ConfigError.
std::pair<int, int> ParseShard(const std::string& text);

/// A progress bar on stderr for long runs: drawn only when enabled (not --quiet),
/// stderr is a terminal, and the run has taken more than a second; the line ends
/// when the fraction reaches 1.
class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled);
  void operator()(double fraction);

 private:
  std::string label_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_;
};

/// One line naming the resolved vehicle and site, for the head of a report.
std::string CaseHeader(const io::VehicleParams& v, const io::SiteParams& s);

}  // namespace railvib::cli
