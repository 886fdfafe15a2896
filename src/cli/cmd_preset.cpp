// railvib preset {list, check, dump, show}: the built-in presets and preset files.
//
//   railvib preset list
//   railvib preset check my_train.toml        # exit 0 if valid, else the error and exit 2
//   railvib preset dump thalys                # every key with unit, range, value, meaning
//   railvib preset show mevergnies > site.toml  # the preset's text, to copy and edit
//   railvib preset dump verification/default  # KIND/NAME: a built-in name two kinds share
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli_common.hpp"
#include "railvib/io/uncertainty_loader.hpp"
#include "commands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/builtin_presets.hpp"
#include "railvib/io/criteria_loader.hpp"
#include "railvib/io/toml_archive.hpp"

namespace railvib::cli {
namespace {

struct Resolved {
  io::PresetKind kind;
  io::PresetSource source;
};

// A built-in name (the first kind that has it: "default" is the screening's), a built-in
// KIND/NAME ("verification/default"), or a file.
Resolved ResolveAnyKind(const std::string& name_or_path) {
  for (const auto kind : io::kPresetKinds) {
    for (const auto& n : io::BuiltinNames(kind))
      if (n == name_or_path) return {kind, io::ResolvePreset(kind, name_or_path)};
  }
  if (!std::filesystem::exists(name_or_path))
    for (const auto kind : io::kPresetKinds)
      for (const auto& n : io::BuiltinNames(kind))
        if (std::string(io::KindWord(kind)) + "/" + n == name_or_path) return {kind, io::ResolvePreset(kind, n)};
  // A file: its `kind` key says what it is.
  io::PresetSource src = io::ResolvePreset(io::PresetKind::kVehicle, name_or_path);
  return {io::DeclaredKind(src.text, src.display), src};
}

template <class T>
std::vector<io::KeyInfo> Dump(const T& p) {
  io::DumpArchive a;
  Serialize(a, const_cast<T&>(p));
  return a.rows();
}

// A site or vehicle preset's [uncertainty] section (io/uncertainty_loader.hpp), checked
// against the preset itself: "" without one, else ", [uncertainty]: N inputs".
std::string CheckUncertaintySection(const Resolved& r) {
  const auto spec = io::ParsePresetUncertainty(r.source.text, r.source.display, r.kind);
  if (spec.inputs.empty()) return "";
  io::StudyBase base;
  (r.kind == io::PresetKind::kSite ? base.site : base.vehicle) = r.source;
  io::CheckInputs(spec, base);
  return ", [uncertainty]: " + std::to_string(spec.inputs.size()) + " uncertain inputs for railvib assess";
}

// The section's inputs after the key table of `preset dump`.
void PrintUncertaintySection(const Resolved& r) {
  const auto spec = io::ParsePresetUncertainty(r.source.text, r.source.display, r.kind);
  if (spec.inputs.empty()) return;
  std::cout << "\n# [uncertainty]: the uncertain inputs `railvib assess` takes from this preset\n";
  for (const auto& in : spec.inputs) {
    const auto m = assessment::Moments(in.distribution);
    std::cout << in.key << "  " << assessment::DistributionKindName(in.distribution.kind) << "  mean " << m.mean
              << "  sd " << m.std_dev;
    if (std::isfinite(in.distribution.lower_bound) || std::isfinite(in.distribution.upper_bound))
      std::cout << "  bounds [" << in.distribution.lower_bound << ", " << in.distribution.upper_bound << "]";
    std::cout << "  (after truncation)\n";
  }
}

void PrintDump(const std::vector<io::KeyInfo>& rows) {
  std::size_t wk = 3, wu = 4, wr = 5, wv = 5;
  for (const auto& r : rows) {
    wk = std::max(wk, r.key.size());
    wu = std::max(wu, r.unit.size());
    wr = std::max(wr, r.range.size());
    wv = std::max(wv, std::min<std::size_t>(r.value.size(), 24));
  }
  std::cout << std::left << std::setw(static_cast<int>(wk)) << "key" << "  " << std::setw(static_cast<int>(wu))
            << "unit" << "  " << std::setw(static_cast<int>(wr)) << "range" << "  "
            << std::setw(static_cast<int>(wv)) << "value" << "  meaning\n";
  for (const auto& r : rows)
    std::cout << std::left << std::setw(static_cast<int>(wk)) << r.key << "  " << std::setw(static_cast<int>(wu))
              << r.unit << "  " << std::setw(static_cast<int>(wr)) << r.range << "  "
              << std::setw(static_cast<int>(wv)) << r.value << "  " << r.doc << "\n";
}

}  // namespace

void RegisterPreset(CLI::App& app) {
  auto* cmd = app.add_subcommand("preset", "list, check, dump or show presets (vehicles, sites, screening and verification settings)");
  cmd->require_subcommand(1);

  auto* list = cmd->add_subcommand("list", "list the built-in presets");
  list->callback([] {
    for (const auto& b : io::BuiltinPresets())
      std::cout << std::left << std::setw(12) << b.kind << " " << std::setw(12) << b.name << " " << b.path << "\n";
  });

  static std::string check_file;
  auto* check = cmd->add_subcommand(
      "check", "validate a preset file (its `kind` key says vehicle, site, screening, verification or criteria)");
  check->add_option("file", check_file, "preset name, KIND/NAME (verification/default) or .toml path")->required();
  check->callback([] {
    if (io::IsCriteriaFile(check_file)) {  // presets/criteria/*.toml and users' criteria files
      assessment::CriteriaSet set;
      const auto standard = io::ParseCriteriaInto(io::ReadTextFile(check_file), check_file, set);
      std::cout << check_file << ": valid criteria file for standard " << assessment::StandardName(standard) << "\n";
      return;
    }
    if (io::IsUncertaintyFile(check_file)) {  // presets/uncertainty/*.toml, `railvib assess --uncertainty`
      const auto u = io::LoadUncertainty(check_file);
      std::cout << u.display << ": valid uncertainty file '" << u.name << "' (" << u.inputs.size() << " inputs; their keys are checked against the presets by railvib assess)\n";
      return;
    }
    const Resolved r = ResolveAnyKind(check_file);
    if (r.kind == io::PresetKind::kVehicle) {
      const auto v = io::ParseVehicle(r.source.text, r.source.display);
      const std::string u = CheckUncertaintySection(r);
      std::cout << r.source.display << ": valid vehicle preset '" << v.name << "' (" << v.bogies.size()
                << " bogies, " << 2 * v.bogies.size() << " axles" << u << ")\n";
    } else if (r.kind == io::PresetKind::kSite) {
      const auto s = io::ParseSite(r.source.text, r.source.display);
      const std::string u = CheckUncertaintySection(r);
      std::cout << r.source.display << ": valid site preset '" << s.name << "'" << (u.empty() ? "" : " (" + u.substr(2) + ")")
                << "\n";
    } else if (r.kind == io::PresetKind::kScreening) {
      io::ParseScreeningSettings(r.source.text, r.source.display);
      std::cout << r.source.display << ": valid screening settings\n";
    } else {
      io::ParseVerificationSettings(r.source.text, r.source.display);
      std::cout << r.source.display << ": valid verification settings\n";
    }
  });

  static std::string dump_name;
  auto* dump = cmd->add_subcommand("dump", "print every key of a preset with its unit, allowed range, value and meaning");
  dump->add_option("preset", dump_name, "preset name, KIND/NAME (verification/default) or .toml path")->required();
  dump->callback([] {
    const Resolved r = ResolveAnyKind(dump_name);
    std::cout << "# " << r.source.display << "\n";
    if (r.kind == io::PresetKind::kVehicle) {
      PrintDump(Dump(io::ParseVehicle(r.source.text, r.source.display)));
      PrintUncertaintySection(r);
    } else if (r.kind == io::PresetKind::kSite) {
      PrintDump(Dump(io::ParseSite(r.source.text, r.source.display)));
      PrintUncertaintySection(r);
    } else if (r.kind == io::PresetKind::kScreening)
      PrintDump(io::DumpScreeningSettings(io::ParseScreeningSettings(r.source.text, r.source.display)));
    else
      PrintDump(io::DumpVerificationSettings(io::ParseVerificationSettings(r.source.text, r.source.display)));
  });

  static std::string show_name;
  auto* show = cmd->add_subcommand("show", "print a preset's TOML text (to copy and edit)");
  show->add_option("preset", show_name, "preset name, KIND/NAME (verification/default) or .toml path")->required();
  show->callback([] { std::cout << ResolveAnyKind(show_name).source.text; });
}

}  // namespace railvib::cli
