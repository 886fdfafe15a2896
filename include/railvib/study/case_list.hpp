// The cases of a `railvib screen` run: the command line's vehicles x speeds on one site,
// or a case list (a CSV file, one case per row: `--cases sweep.csv`), and the share of
// them that one task of a job array runs (`--shard i/N`: the cases with index % N == i).
//
// Case list columns, by name (any other column is an error, so that a typo cannot leave
// a setting out silently): vehicle, site (preset names or .toml paths), the speed as
// speed_kmh or speed_m_per_s (exactly one of them), and optionally overrides,
// "vehicle:key=value;site:key=value" (keys as in `railvib preset dump`).
#pragma once

#include <string>
#include <vector>

namespace railvib::study {

struct CaseSpec {
  int index = 0;       ///< position in the case list (for --shard), the rows' case_index
  std::string vehicle, site;
  double speed = 0.0;  ///< [m/s]
  std::vector<std::string> set_vehicle, set_site;
};

/// Every vehicle at every speed, on `site` with the same overrides; index in that order.
std::vector<CaseSpec> CrossCases(const std::vector<std::string>& vehicles, const std::string& site,
                                 const std::vector<double>& speeds, const std::vector<std::string>& set_vehicle,
                                 const std::vector<std::string>& set_site);

/// The case list `path` (file comment), index = data row - 1. @throws ConfigError naming
/// the file, the row and the column for a missing, empty or unknown column, a bad number
/// or override, or a file without cases.
std::vector<CaseSpec> ReadCaseList(const std::string& path);

/// The cases with index % num_shards == shard. @pre 0 <= shard < num_shards.
std::vector<CaseSpec> ShardCases(const std::vector<CaseSpec>& cases, int shard, int num_shards);

}  // namespace railvib::study
