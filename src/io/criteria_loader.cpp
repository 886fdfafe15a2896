// Criteria files (include/railvib/io/criteria_loader.hpp).
#include "railvib/io/criteria_loader.hpp"

#include <algorithm>
#include <filesystem>
#include <set>

#include "railvib/core/error.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/builtin_presets.hpp"
#include "railvib/io/toml_table.hpp"

namespace railvib::io {
namespace {

using namespace railvib::assessment;

// "file: key" of a key of table t.
std::string Where(const TomlTable& t, const std::string& key) {
  return t.source() + ": " + (t.path().empty() ? key : t.path() + "." + key);
}

// Unknown keys are errors naming the key and listing the accepted ones.
void CheckKeys(const TomlTable& t, const std::vector<std::string>& allowed) {
  for (const auto& k : t.Keys())
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw ConfigError(Where(t, k) + ": unknown key (accepted keys: " + list + ")");
    }
}

void ParseNs8176(const TomlTable& root, Ns8176Criteria& c) {
  CheckKeys(root, {"kind", "standard", "source", "class"});
  for (const auto& k : root.TableArray("class")) {
    CheckKeys(k, {"name", "max_v_w95_m_per_s"});
    c.classes.push_back({k.String("name"), k.Number("max_v_w95_m_per_s")});
  }
  Validate(c, root.source());
}

void ParseDin41502(const TomlTable& root, Din41502Criteria& c) {
  CheckKeys(root, {"kind", "standard", "source", "cycle_s", "cycle_maximum_floor_m_per_s", "day_assessment_time_s",
                   "night_assessment_time_s", "category"});
  c.cycle_time = root.Number("cycle_s");
  c.cycle_maximum_floor = root.Number("cycle_maximum_floor_m_per_s");
  c.day_assessment_time = root.Number("day_assessment_time_s");
  c.night_assessment_time = root.Number("night_assessment_time_s");
  for (const auto& k : root.TableArray("category")) {
    CheckKeys(k, {"name", "description", "day_lower_m_per_s", "day_upper_m_per_s", "day_mean_m_per_s",
                  "night_lower_m_per_s", "night_upper_m_per_s", "night_mean_m_per_s"});
    Din41502Category cat;
    cat.name = k.String("name");
    cat.description = k.String("description", "");
    cat.day = {k.Number("day_lower_m_per_s"), k.Number("day_upper_m_per_s"), k.Number("day_mean_m_per_s")};
    cat.night = {k.Number("night_lower_m_per_s"), k.Number("night_upper_m_per_s"), k.Number("night_mean_m_per_s")};
    c.categories.push_back(cat);
  }
  Validate(c, root.source());
}

void ParseDin41503(const TomlTable& root, Din41503Criteria& c) {
  CheckKeys(root, {"kind", "standard", "source", "interpolation", "building"});
  try {
    c.interpolation = ParseGuidelineInterpolation(root.String("interpolation"));
  } catch (const ConfigError& e) {
    if (!root.Has("interpolation")) throw;
    throw ConfigError(Where(root, "interpolation") + ": " + e.what());
  }
  for (const auto& k : root.TableArray("building")) {
    CheckKeys(k, {"name", "description", "freq_hz", "guideline_m_per_s"});
    Din41503BuildingType b;
    b.name = k.String("name");
    b.description = k.String("description", "");
    const auto f = k.Numbers("freq_hz"), v = k.Numbers("guideline_m_per_s");
    if (f.size() != v.size())
      throw ConfigError(Where(k, "guideline_m_per_s") + ": " + std::to_string(v.size()) + " values for " +
                        std::to_string(f.size()) + " frequencies in freq_hz");
    for (std::size_t i = 0; i < f.size(); ++i) b.line.push_back({f[i], v[i]});
    c.building_types.push_back(b);
  }
  Validate(c, root.source());
}

void ParseFta(const TomlTable& root, FtaCriteria& c) {
  CheckKeys(root, {"kind", "standard", "source", "category"});
  for (const auto& k : root.TableArray("category")) {
    CheckKeys(k, {"name", "description", "frequent_vdb", "occasional_vdb", "infrequent_vdb"});
    c.categories.push_back({k.String("name"), k.String("description", ""), k.Number("frequent_vdb"),
                            k.Number("occasional_vdb"), k.Number("infrequent_vdb")});
  }
  Validate(c, root.source());
}

}  // namespace

Standard ParseCriteriaInto(const std::string& text, const std::string& display, CriteriaSet& set) {
  const TomlTable root = TomlTable::FromText(text, display);
  const std::string kind = root.String("kind");
  if (kind != "criteria")
    throw ConfigError(Where(root, "kind") + " = \"" + kind + "\": a criteria file has kind = \"criteria\"");
  Standard standard{};
  try {
    standard = ParseStandard(root.String("standard"));
  } catch (const ConfigError& e) {
    if (!root.Has("standard")) throw;
    throw ConfigError(Where(root, "standard") + ": " + e.what());
  }
  const std::string source = root.String("source");
  if (source.empty()) throw ConfigError(Where(root, "source") + ": empty: cite the standard, edition and table");
  switch (standard) {
    case Standard::kNs8176:
      set.ns8176 = {source, {}};
      ParseNs8176(root, set.ns8176);
      break;
    case Standard::kDin41502:
      set.din4150_2 = {};
      set.din4150_2.source = source;
      ParseDin41502(root, set.din4150_2);
      break;
    case Standard::kDin41503:
      set.din4150_3 = {};
      set.din4150_3.source = source;
      ParseDin41503(root, set.din4150_3);
      break;
    case Standard::kFta:
      set.fta = {source, {}};
      ParseFta(root, set.fta);
      break;
  }
  return standard;
}

bool IsCriteriaFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) return false;
  return TomlTable::FromFile(path).String("kind", "") == "criteria";
}

CriteriaSet LoadCriteria(const std::vector<std::string>& files) {
  CriteriaSet set;
  std::set<Standard> builtin;
  for (const auto& b : BuiltinPresets())
    if (std::string(b.kind) == "criteria")
      builtin.insert(ParseCriteriaInto(b.text, std::string("built-in criteria '") + b.name + "' (" + b.path + ")", set));
  RAILVIB_DEMAND(builtin.size() == 4, "the built-in criteria must hold the four standards' tables");
  std::set<Standard> given;
  for (const auto& f : files) {
    if (!std::filesystem::exists(f)) throw ConfigError("criteria file '" + f + "' does not exist");
    const Standard s = ParseCriteriaInto(ReadTextFile(f), f, set);
    if (!given.insert(s).second)
      throw ConfigError("criteria file '" + f + "': a second file for standard " + StandardName(s) +
                        ": give one file per standard");
  }
  return set;
}

}  // namespace railvib::io
