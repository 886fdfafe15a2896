// A screening settings file with a lower band limit, for the CLI tests of --screening
// and --set-screening (issue 17): the default's text (`railvib preset show default`) with
// max_freq_Hz = 50 and sample_rate_Hz = 128, and the same two settings as flags.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include <catch2/catch.hpp>

#include "support/cli_runner.hpp"

namespace railvib::test {

/// The --set-screening flags of the coarse settings (with and without the prefix).
inline const std::string kCoarseScreeningFlags =
    " --set-screening max_freq_Hz=50 --set-screening screening.sample_rate_Hz=128";

/// Writes the coarse settings file into `tmp` and returns its path.
inline std::filesystem::path WriteCoarseScreening(const TempDir& tmp) {
  std::string text = tmp.RunCli("preset show default").out;
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"max_freq_Hz = 100.0", "max_freq_Hz = 50.0"},
                                 {"sample_rate_Hz = 256.0", "sample_rate_Hz = 128.0"}}) {
    REQUIRE(text.find(from) != std::string::npos);
    text.replace(text.find(from), from.size(), to);
  }
  const std::filesystem::path file = tmp.path() / "coarse.toml";
  std::ofstream(file) << text;
  return file;
}

}  // namespace railvib::test
