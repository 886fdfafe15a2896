// The validation case's context (case_context.hpp): its inputs from case.toml, the
// metrics, figures, tables and presets a runner records, and the runners by name.
#include "case_context.hpp"

#include <map>

#include "railvib/core/error.hpp"
#include "railvib/io/atomic_file.hpp"

namespace railvib::validation {
namespace fs = std::filesystem;

CaseContext::CaseContext(std::string id, fs::path case_dir, fs::path out_dir, io::TomlTable config, bool quick)
    : id_(std::move(id)), case_dir_(std::move(case_dir)), out_dir_(std::move(out_dir)), config_(std::move(config)),
      quick_(quick) {}

double CaseContext::Number(const std::string& key, double d) const {
  if (quick_ && config_.Has("quick_overrides") && config_.Table("quick_overrides").Has(key)) return config_.Table("quick_overrides").Number(key);
  return config_.Number(key, d);
}
std::vector<double> CaseContext::Numbers(const std::string& key, const std::vector<double>& d) const {
  if (quick_ && config_.Has("quick_overrides") && config_.Table("quick_overrides").Has(key)) return config_.Table("quick_overrides").Numbers(key);
  return config_.Numbers(key, d);
}
std::vector<std::string> CaseContext::Strings(const std::string& key, const std::vector<std::string>& d) const {
  if (quick_ && config_.Has("quick_overrides") && config_.Table("quick_overrides").Has(key)) return config_.Table("quick_overrides").Strings(key);
  return config_.Strings(key, d);
}
std::string CaseContext::String(const std::string& key, const std::string& d) const {
  if (quick_ && config_.Has("quick_overrides") && config_.Table("quick_overrides").Has(key)) return config_.Table("quick_overrides").String(key);
  return config_.String(key, d);
}

void CaseContext::AddMetric(const std::string& name, double value, const std::string& unit,
                            const std::string& meaning) {
  metrics_.push_back({name, value, unit, meaning});
}
void CaseContext::Note(const std::string& text) { notes_.push_back(text); }

void CaseContext::Plot(const io::Figure& figure, const std::string& file, const std::string& caption) {
  try {
    io::RenderFigure(figure, out_dir_ / file);
    figures_.emplace_back(file, caption);
  } catch (const std::exception& e) {
    notes_.push_back("Figure `" + file + "` was not drawn: " + std::string(e.what()));
  }
}
void CaseContext::Csv(const io::CsvTable& table, const std::string& file, const std::string& caption) {
  table.Write(out_dir_ / file);
  csvs_.emplace_back(file, caption);
}
namespace {
// Writes a loaded preset's resolved TOML to <out>/presets/<kind>_<name>.toml once per
// case, and records it with the preset it came from.
template <class Params>
void RecordPreset(const fs::path& out_dir, const std::string& id, io::PresetKind kind, const std::string& name,
                  const Params& p, std::vector<std::pair<std::string, std::string>>& presets) {
  const std::string file = "presets/" + std::string(io::KindWord(kind)) + "_" + p.name + ".toml";
  for (const auto& q : presets)
    if (q.first == file) return;
  fs::create_directories(out_dir / "presets");
  io::WriteFileAtomic(out_dir / file, io::ToToml(p, "# resolved by railvib validate " + id + "\n"));
  presets.emplace_back(file, io::ResolvePreset(kind, name).display);
}
}  // namespace

io::VehicleParams CaseContext::Vehicle(const std::string& name) {
  auto v = io::LoadVehicle(name);
  RecordPreset(out_dir_, id_, io::PresetKind::kVehicle, name, v, presets_);
  return v;
}
io::SiteParams CaseContext::Site(const std::string& name) {
  auto s = io::LoadSite(name);
  RecordPreset(out_dir_, id_, io::PresetKind::kSite, name, s, presets_);
  return s;
}

Runner FindRunner(const std::string& name) {
  static const std::map<std::string, Runner> runners{
      {"modes", RunModes},           {"receptance", RunReceptance},       {"deflection", RunDeflection},
      {"ground", RunGround},         {"ppv_distance", RunPpvDistance},    {"ppv_speed", RunPpvSpeed},
      {"verification", RunVerification}, {"oracles", RunOracles}};
  const auto it = runners.find(name);
  if (it != runners.end()) return it->second;
  std::string names;
  for (const auto& [n, r] : runners) names += (names.empty() ? "" : ", ") + n;
  throw ConfigError("unknown validation runner '" + name + "' (known: " + names + ")");
}

}  // namespace railvib::validation
