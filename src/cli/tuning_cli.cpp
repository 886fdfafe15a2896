#include "tuning_cli.hpp"

#include <cmath>
#include <optional>

#include "cli_common.hpp"
#include "railvib/core/error.hpp"
#include "railvib/io/toml_archive.hpp"

namespace railvib::cli {

screening::BandRange ParseBandRange(const std::string& option, const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos)
    throw ConfigError(option + " '" + text + "': expected LOWEST:HIGHEST band centres in Hz, e.g. 8:80");
  const std::optional<double> lo = io::ParseFiniteDouble(text.substr(0, colon));
  const std::optional<double> hi = io::ParseFiniteDouble(text.substr(colon + 1));
  if (!lo || !hi) throw ConfigError(option + " '" + text + "': expected two numbers LOWEST:HIGHEST, e.g. 8:80");
  return {*lo, *hi};
}

std::vector<std::uint64_t> ParseSeeds(const std::string& option, const std::string& text) {
  std::vector<std::uint64_t> seeds;
  for (const auto& s : SplitNonEmpty(text, ',')) {
    const std::optional<double> v = io::ParseFiniteDouble(s);
    constexpr double kMaxSeed = 9.0e15;  // exactly representable integers
    if (!v || !(*v >= 0.0) || *v != std::floor(*v) || *v > kMaxSeed)
      throw ConfigError(option + ": '" + s + "' is not a non-negative integer");
    seeds.push_back(static_cast<std::uint64_t>(*v));
  }
  if (seeds.empty()) throw ConfigError(option + ": give at least one seed");
  return seeds;
}

double DbPerDoubling(double elasticity) { return 20.0 * std::log10(2.0) * elasticity; }

}  // namespace railvib::cli
