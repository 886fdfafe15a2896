// The `railvib greens` command as a user runs it: CSV columns with units, time
// responses, and bad options rejected with a message naming the option and value.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <string>

#include "support/cli_runner.hpp"

namespace fs = std::filesystem;
using namespace railvib::test;  // TempDir, Run, ReadFile

TEST_CASE("greens writes G with units in the column names", "[soil][cli]") {
  const TempDir tmp;
  const fs::path csv = tmp.path() / "g.csv";
  const Run run = tmp.RunCli("greens --site mevergnies --r 5,10 --f 1:3:1 --out " + csv.string());
  REQUIRE(run.exit_code == 0);
  const std::string text = ReadFile(csv);
  CHECK(text.rfind("distance_m,freq_hz,re_m_per_N,im_m_per_N,abs_m_per_N,phase_rad\n", 0) == 0);
  // 2 distances x 3 frequencies + header.
  CHECK(std::count(text.begin(), text.end(), '\n') == 7);
}

TEST_CASE("greens --step --impulse writes the time responses", "[soil][cli]") {
  const TempDir tmp;
  const fs::path csv = tmp.path() / "h.csv";
  const Run run = tmp.RunCli("greens --r 10 --f 1:2:1 --step --impulse --time-df 1 --time-fmax 50 --time-out " + csv.string());
  REQUIRE(run.exit_code == 0);
  const std::string text = ReadFile(csv);
  CHECK(text.rfind("time_s,distance_m,impulse_m_per_N_s,step_m_per_N\n", 0) == 0);
  // n = 2 * 50 samples at one distance.
  CHECK(std::count(text.begin(), text.end(), '\n') == 101);
}

TEST_CASE("greens rejects bad options naming option and value", "[soil][cli]") {
  const TempDir tmp;
  Run run = tmp.RunCli("greens --r 0,5 --f 1:3:1");
  CHECK(run.exit_code == 2);
  CHECK(run.output().find("--r '0,5'") != std::string::npos);
  run = tmp.RunCli("greens --r 5 --f 1:3");
  CHECK(run.exit_code == 2);
  CHECK(run.output().find("--f '1:3'") != std::string::npos);
  run = tmp.RunCli("greens --r 5 --f 1:3:1 --step --taper 2");
  CHECK(run.exit_code == 2);
  CHECK(run.output().find("--taper = 2 is outside the allowed range [0, 1]") != std::string::npos);
}
