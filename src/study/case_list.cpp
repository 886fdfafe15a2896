#include "railvib/study/case_list.hpp"

#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/csv.hpp"

namespace railvib::study {

std::vector<CaseSpec> CrossCases(const std::vector<std::string>& vehicles, const std::string& site,
                                 const std::vector<double>& speeds, const std::vector<std::string>& set_vehicle,
                                 const std::vector<std::string>& set_site) {
  std::vector<CaseSpec> cases;
  int index = 0;
  for (const auto& v : vehicles)
    for (double speed : speeds) {
      CaseSpec c;
      c.index = index++;
      c.vehicle = v;
      c.site = site;
      c.speed = speed;
      c.set_vehicle = set_vehicle;
      c.set_site = set_site;
      cases.push_back(c);
    }
  return cases;
}

std::vector<CaseSpec> ReadCaseList(const std::string& path) {
  const io::CsvData csv = io::ReadCsv(path);
  for (const auto& col : csv.columns)
    if (col != "vehicle" && col != "site" && col != "speed_m_per_s" && col != "speed_kmh" && col != "overrides")
      throw ConfigError(path + ": column '" + col + "' is not one of vehicle, site, speed_m_per_s or speed_kmh, overrides");
  const bool mps = csv.HasColumn("speed_m_per_s"), kmh = csv.HasColumn("speed_kmh");
  if (mps == kmh)
    throw ConfigError(path + ": give the speed in exactly one column, speed_m_per_s or speed_kmh (" +
                      std::string(mps ? "both are there" : "neither is there") + ")");
  const std::size_t cv = csv.Column("vehicle"), cs = csv.Column("site");
  const std::size_t cp = csv.Column(mps ? "speed_m_per_s" : "speed_kmh");
  const bool has_set = csv.HasColumn("overrides");
  std::vector<CaseSpec> cases;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const std::string row = path + ": data row " + std::to_string(r + 1) + ": ";
    CaseSpec c;
    c.index = static_cast<int>(r);
    c.vehicle = csv.rows[r][cv];
    c.site = csv.rows[r][cs];
    if (c.vehicle.empty()) throw ConfigError(row + "column 'vehicle' is empty");
    if (c.site.empty()) throw ConfigError(row + "column 'site' is empty");
    c.speed = mps ? csv.Number(r, cp) : units::KmhToMps(csv.Number(r, cp));
    if (has_set)
      for (const auto& item : SplitNonEmpty(csv.rows[r][csv.Column("overrides")], ';')) {
        if (item.rfind("vehicle:", 0) == 0) c.set_vehicle.push_back(item.substr(8));
        else if (item.rfind("site:", 0) == 0) c.set_site.push_back(item.substr(5));
        else throw ConfigError(row + "override '" + item + "' must start with vehicle: or site:");
      }
    cases.push_back(c);
  }
  if (cases.empty()) throw ConfigError(path + ": no cases");
  return cases;
}

std::vector<CaseSpec> ShardCases(const std::vector<CaseSpec>& cases, int shard, int num_shards) {
  std::vector<CaseSpec> mine;
  for (const auto& c : cases)
    if (c.index % num_shards == shard) mine.push_back(c);
  return mine;
}

}  // namespace railvib::study
