#include "railvib/io/uncertainty_loader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "railvib/core/error.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/builtin_presets.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/toml_table.hpp"

namespace railvib::io {
namespace {

constexpr const char* kFolder = "uncertainty";
// The section of a site or vehicle preset that lists its uncertain inputs.
constexpr const char* kPresetSection = "uncertainty";
// The largest seed an input may give: doubles hold integers exactly up to 2^53.
constexpr double kMaxInputSeed = 9007199254740992.0;
// Unit variates at the ends of the support, for the range checks of CheckInputs.
constexpr double kSupportEndU = 0x1.0p-53;

const std::set<std::string>& FieldsOf(assessment::DistributionKind k) {
  using K = assessment::DistributionKind;
  static const std::set<std::string> normal{"key", "distribution", "mean", "sd", "bounds", "note"};
  static const std::set<std::string> uniform{"key", "distribution", "low", "high", "bounds", "note"};
  static const std::set<std::string> discrete{"key", "distribution", "values", "weights", "bounds", "note"};
  return k == K::kNormal || k == K::kLognormal ? normal : k == K::kDiscrete ? discrete : uniform;
}

// `section`: the [uncertainty] section of a preset of kind `section_kind` (keys without a
// prefix are that preset's), or nullptr for an uncertainty file.
UncertainInput ParseInput(const TomlTable& t, std::size_t j, const std::string& display,
                          const PresetKind* section_kind = nullptr) {
  UncertainInput in;
  in.key = t.String("key");
  if (section_kind) {
    const std::string own = KindWord(*section_kind);
    const std::string given = in.key;
    const auto c = in.key.find(':');
    if (c == std::string::npos) in.key = own + ":" + in.key;
    in.where = display + ": [uncertainty] input[" + std::to_string(j) + "] (" + in.key + ")";
    const std::string prefix = in.key.substr(0, in.key.find(':'));
    if (prefix != own && prefix != "unevenness")
      throw ConfigError(in.where + ": key '" + given + "': the [uncertainty] section of a " + own +
                        " preset varies that preset's keys (written as in `railvib preset dump`, or as " + own +
                        ":<key>) and unevenness:level_factor, unevenness:seed; give '" + given +
                        "' in the other preset's section or in an --uncertainty file");
  } else {
    in.where = display + ": input[" + std::to_string(j) + "] (" + in.key + ")";
  }
  const auto colon = in.key.find(':');
  const std::string prefix = colon == std::string::npos ? std::string() : in.key.substr(0, colon);
  const std::string rest = colon == std::string::npos ? in.key : in.key.substr(colon + 1);
  if (prefix == "site" && !rest.empty()) in.target = InputTarget::kSite;
  else if (prefix == "vehicle" && !rest.empty()) in.target = InputTarget::kVehicle;
  else if (in.key == "unevenness:level_factor") in.target = InputTarget::kLevelFactor;
  else if (in.key == "unevenness:seed") in.target = InputTarget::kSeed;
  else
    throw ConfigError(in.where + ": key '" + in.key +
                      "' is not one of the accepted forms: site:<site preset key>, vehicle:<vehicle preset key>, "
                      "unevenness:level_factor, unevenness:seed");
  if (in.target == InputTarget::kSite || in.target == InputTarget::kVehicle) in.preset_key = rest;

  auto& d = in.distribution;
  try {
    d.kind = assessment::ParseDistributionKind(t.String("distribution"));
  } catch (const ConfigError& e) {
    throw ConfigError(in.where + ": " + e.what());
  }
  for (const auto& k : t.Keys())
    if (!FieldsOf(d.kind).count(k)) {
      std::string list;
      for (const auto& f : FieldsOf(d.kind)) list += (list.empty() ? "" : ", ") + f;
      throw ConfigError(in.where + ": unknown field '" + k + "' for distribution '" +
                        assessment::DistributionKindName(d.kind) + "' (accepted: " + list + ")");
    }
  using K = assessment::DistributionKind;
  if (d.kind == K::kNormal || d.kind == K::kLognormal) {
    d.mean = t.Number("mean");
    d.sd = t.Number("sd");
  } else if (d.kind == K::kDiscrete) {
    d.values = t.Numbers("values");
    d.weights = t.Numbers("weights", {});
  } else {
    d.low = t.Number("low");
    d.high = t.Number("high");
  }
  if (t.Has("bounds")) {
    const auto b = t.Numbers("bounds");
    if (b.size() != 2)
      throw ConfigError(in.where + ": 'bounds' has " + std::to_string(b.size()) +
                        " entries: give [lower, upper] (use -inf or inf for an open end)");
    d.lower_bound = b[0];
    d.upper_bound = b[1];
  }
  assessment::Validate(d, in.where);
  if (in.target == InputTarget::kSeed && d.kind != K::kDiscrete && d.kind != K::kUniformInteger)
    throw ConfigError(in.where + ": distribution '" + assessment::DistributionKindName(d.kind) +
                      "' for a seed: give discrete (values) or uniform_integer (low, high)");
  return in;
}

// The override "key=value" in shortest round-trip form (exact).
std::string Assignment(const UncertainInput& in, double value) { return in.preset_key + "=" + CsvNumber(value); }

std::string SampleWhere(const UncertainInput& in, std::size_t sample, double value) {
  return in.where + ", sample " + std::to_string(sample) + ", value " + CsvNumber(value);
}

void CheckRange(const UncertainInput& in, double value, std::size_t sample) {
  if (in.target == InputTarget::kLevelFactor && !(value >= 0.0 && std::isfinite(value)))
    throw ConfigError(SampleWhere(in, sample, value) +
                      ": a level factor outside the allowed range [0, inf) (truncate the distribution: bounds = [0, ...])");
  if (in.target == InputTarget::kSeed && !(value >= 0.0 && value <= kMaxInputSeed && value == std::floor(value)))
    throw ConfigError(SampleWhere(in, sample, value) + ": a seed must be an integer in [0, 2^53]");
}

}  // namespace

UncertaintySpec ParseUncertainty(const std::string& text, const std::string& display) {
  const TomlTable root = TomlTable::FromText(text, display);
  const std::string kind = root.String("kind", "");
  if (kind != "uncertainty")
    throw ConfigError(display + ": key 'kind' = \"" + kind + "\": an uncertainty file needs kind = \"uncertainty\"");
  for (const auto& k : root.Keys())
    if (k != "kind" && k != "name" && k != "description" && k != "input")
      throw ConfigError(display + ": unknown key '" + k + "' (accepted: kind, name, description, [[input]])");
  UncertaintySpec spec;
  spec.display = display;
  spec.name = root.String("name", std::filesystem::path(display).stem().string());
  spec.description = root.String("description", "");
  const auto inputs = root.TableArray("input");
  if (inputs.empty()) throw ConfigError(display + ": no [[input]] table: list at least one uncertain input");
  std::set<std::string> seen;
  for (std::size_t j = 0; j < inputs.size(); ++j) {
    spec.inputs.push_back(ParseInput(inputs[j], j, display));
    if (!seen.insert(spec.inputs.back().key).second)
      throw ConfigError(spec.inputs.back().where + ": key '" + spec.inputs.back().key +
                        "' is given twice: one distribution per key");
  }
  return spec;
}

UncertaintySpec ParsePresetUncertainty(const std::string& text, const std::string& display, PresetKind kind) {
  UncertaintySpec spec;
  spec.display = display;
  const TomlTable root = TomlTable::FromText(text, display);
  if (!root.Has(kPresetSection)) return spec;
  spec.display = display + " [uncertainty]";
  const TomlTable section = root.Table(kPresetSection);
  for (const auto& k : section.Keys())
    if (k != "description" && k != "input")
      throw ConfigError(display + ": [uncertainty]: unknown key '" + k + "' (accepted: description, [[uncertainty.input]])");
  spec.name = root.String("name", std::filesystem::path(display).stem().string());
  spec.description = section.String("description", "");
  const auto inputs = section.TableArray("input");
  if (inputs.empty())
    throw ConfigError(display + ": [uncertainty] has no [[uncertainty.input]] table: list at least one uncertain input "
                                "or remove the section");
  for (std::size_t j = 0; j < inputs.size(); ++j) {
    UncertainInput in = ParseInput(inputs[j], j, display, &kind);
    for (const auto& prev : spec.inputs)
      if (prev.key == in.key)
        throw ConfigError(in.where + ": key '" + in.key + "' is given twice (also " + prev.where +
                          "): one distribution per key");
    spec.inputs.push_back(std::move(in));
  }
  return spec;
}

UncertaintySpec MergeUncertainty(const std::vector<UncertaintySpec>& parts) {
  UncertaintySpec out;
  for (const auto& p : parts) {
    if (p.inputs.empty()) continue;
    out.display += (out.display.empty() ? "" : " + ") + p.display;
    out.name += (out.name.empty() ? "" : "+") + p.name;
    if (out.description.empty()) out.description = p.description;
    for (const auto& in : p.inputs) {
      for (const auto& prev : out.inputs)
        if (prev.key == in.key)
          throw ConfigError(in.where + ": key '" + in.key + "' is also given by " + prev.where +
                            ": one distribution per key (assess --no-preset-uncertainty ignores the presets' "
                            "[uncertainty] sections)");
      out.inputs.push_back(in);
    }
  }
  return out;
}

std::vector<std::string> BuiltinUncertaintyNames() {
  std::vector<std::string> out;
  for (const auto& b : BuiltinPresets())
    if (std::string(b.kind) == kFolder) out.emplace_back(b.name);
  return out;
}

bool IsUncertaintyFile(const std::string& name_or_path) {
  const auto names = BuiltinUncertaintyNames();
  if (std::find(names.begin(), names.end(), name_or_path) != names.end()) return true;
  if (!std::filesystem::is_regular_file(name_or_path)) return false;
  try {
    return TomlTable::FromText(ReadTextFile(name_or_path), name_or_path).String("kind", "") == "uncertainty";
  } catch (const ConfigError&) {
    return false;
  }
}

UncertaintySpec LoadUncertainty(const std::string& name_or_path) {
  if (name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".toml") ||
      std::filesystem::exists(name_or_path)) {
    if (!std::filesystem::exists(name_or_path))
      throw ConfigError("uncertainty file '" + name_or_path + "' does not exist");
    return ParseUncertainty(ReadTextFile(name_or_path), name_or_path);
  }
  for (const auto& b : BuiltinPresets())
    if (std::string(b.kind) == kFolder && name_or_path == b.name)
      return ParseUncertainty(b.text, "built-in uncertainty preset '" + name_or_path + "' (" + b.path + ")");
  std::string list;
  for (const auto& n : BuiltinUncertaintyNames()) list += (list.empty() ? "" : ", ") + n;
  throw ConfigError("unknown uncertainty preset '" + name_or_path + "': give a built-in name (" + list +
                    ") or a path to a .toml file");
}

void CheckInputs(const UncertaintySpec& spec, const StudyBase& base) {
  for (const auto& in : spec.inputs) {
    const double median = assessment::Quantile(in.distribution, 0.5);
    if (in.target == InputTarget::kLevelFactor || in.target == InputTarget::kSeed) {
      for (double u : {kSupportEndU, 0.5, 1.0 - kSupportEndU}) {
        const double x = assessment::Quantile(in.distribution, u);
        if (in.target == InputTarget::kLevelFactor && !(x >= 0.0))
          throw ConfigError(in.where + ": the distribution reaches " + CsvNumber(x) +
                            ", outside the level factor's allowed range [0, inf): truncate it (bounds = [0, ...])");
        CheckRange(in, x, 0);
      }
      continue;
    }
    try {
      if (in.target == InputTarget::kSite) {
        auto o = base.set_site;
        o.push_back(Assignment(in, median));
        (void)ParseSite(base.site.text, base.site.display, o);
      } else {
        auto o = base.set_vehicle;
        o.push_back(Assignment(in, median));
        (void)ParseVehicle(base.vehicle.text, base.vehicle.display, o);
      }
    } catch (const OverrideError& e) {
      throw ConfigError(in.where + ": at the distribution's median " + CsvNumber(median) + ": " + e.reason);
    }
  }
}

optimisation::UncertainSample SampleCase(const UncertaintySpec& spec, const StudyBase& base,
                                         const SiteParams& base_site, const VehicleParams& base_vehicle,
                                         const std::vector<double>& values, std::size_t sample_index) {
  if (values.size() != spec.inputs.size()) throw InternalError("SampleCase: one value per input");
  optimisation::UncertainSample s;
  s.seed = base.seed;
  s.index = sample_index;
  std::vector<std::string> set_site = base.set_site, set_vehicle = base.set_vehicle;
  std::vector<std::size_t> site_inputs, vehicle_inputs;
  for (std::size_t j = 0; j < values.size(); ++j) {
    const auto& in = spec.inputs[j];
    CheckRange(in, values[j], sample_index);
    switch (in.target) {
      case InputTarget::kSite:
        set_site.push_back(Assignment(in, values[j]));
        site_inputs.push_back(j);
        break;
      case InputTarget::kVehicle:
        set_vehicle.push_back(Assignment(in, values[j]));
        vehicle_inputs.push_back(j);
        break;
      case InputTarget::kLevelFactor: s.level_factor = values[j]; break;
      case InputTarget::kSeed: s.seed = static_cast<std::uint64_t>(values[j]); break;
    }
  }
  // An override error names the override: map it back onto the input and the sample.
  auto rethrow = [&](const OverrideError& e, const std::vector<std::size_t>& inputs) -> void {
    for (std::size_t j : inputs)
      if (Assignment(spec.inputs[j], values[j]) == e.assignment)
        throw ConfigError(SampleWhere(spec.inputs[j], sample_index, values[j]) + ": " + e.reason);
    throw ConfigError(e.what());
  };
  // A cross-field rule the sample breaks (e.g. a layer thinner than allowed by another key)
  // names no override: name the sample.
  auto sample_error = [&](const ConfigError& e) -> void {
    throw ConfigError(spec.display + ", sample " + std::to_string(sample_index) + ": " + e.what());
  };
  try {
    s.site = site_inputs.empty() ? base_site : ParseSite(base.site.text, base.site.display, set_site);
  } catch (const OverrideError& e) {
    rethrow(e, site_inputs);
  } catch (const ConfigError& e) {
    sample_error(e);
  }
  try {
    s.vehicle = vehicle_inputs.empty() ? base_vehicle : ParseVehicle(base.vehicle.text, base.vehicle.display, set_vehicle);
  } catch (const OverrideError& e) {
    rethrow(e, vehicle_inputs);
  } catch (const ConfigError& e) {
    sample_error(e);
  }
  return s;
}

}  // namespace railvib::io
