// CLI tests of `railvib fit`: bad inputs name the file, column and row; groups of a
// measured file are fitted separately.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/cli_runner.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using railvib::test::Run;
using railvib::test::TempDir;

namespace {
fs::path WriteCsv(const TempDir& tmp, const std::string& name, const std::string& text) {
  const fs::path p = tmp.path() / name;
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST_CASE("railvib fit: errors name file, column and row", "[optimisation][fit][cli]") {
  const TempDir tmp;
  const auto bad = WriteCsv(tmp, "bad.csv", "train,distance_m,ppv_m_per_s\nA,5,4e-4\nA,10,2e-4\nA,20,0\nA,40,5e-5\n");
  auto r = tmp.RunCli("fit --in " + bad.string() + " --group-column train");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output(), Contains(bad.string()) && Contains("data row 3") && Contains("column 'ppv_m_per_s'") &&
                           Contains("must be > 0"));

  r = tmp.RunCli("fit --in " + bad.string() + " --y-column ppv_mm_per_s");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output(), Contains("no column 'ppv_mm_per_s'") && Contains("distance_m"));

  const auto few = WriteCsv(tmp, "few.csv", "train,distance_m,ppv_m_per_s\nA,5,4e-4\nA,10,2e-4\nB,5,3e-4\nB,10,1e-4\nB,20,6e-5\n");
  r = tmp.RunCli("fit --in " + few.string() + " --group-column train");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output(), Contains("group 'A'") && Contains("need at least 3"));
}

TEST_CASE("railvib fit: one fit per group of a measured file", "[optimisation][fit][cli]") {
  const TempDir tmp;
  // Exact power laws: n = 1 for train A, n = 0.5 for train B.
  const auto csv = WriteCsv(tmp, "groups.csv",
                            "train,distance_m,ppv_m_per_s\n"
                            "A,5,2e-4\nA,10,1e-4\nA,20,5e-5\nA,40,2.5e-5\n"
                            "B,4,2e-4\nB,16,1e-4\nB,64,5e-5\n");
  const auto r = tmp.RunCli("fit --in " + csv.string() + " --group-column train --json");
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output(), Contains("\"group\": \"A\"") && Contains("\"group\": \"B\""));
  // n printed with shortest round-trip digits: exact data give exactly 1 and 0.5 up
  // to the solver's tolerance, so check the leading digits.
  CHECK_THAT(r.output(), Contains("\"value\": 0.99999") || Contains("\"value\": 1,") || Contains("\"value\": 1.0000"));
  CHECK_THAT(r.output(), Contains("\"value\": 0.49999") || Contains("\"value\": 0.5,") || Contains("\"value\": 0.5000"));
}
