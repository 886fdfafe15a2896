#include "railvib/io/preset_loader.hpp"

#include "toml_document_impl.hpp"

#include <cctype>
#include <filesystem>
#include <string_view>

#include "railvib/core/error.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/builtin_presets.hpp"
#include "railvib/io/toml_archive.hpp"

namespace railvib::io {
namespace {

// The word and the folder under presets/ of each kind: the one place they are spelled.
struct KindNames {
  const char* word;
  const char* folder;
};
KindNames NamesOf(PresetKind k) {
  switch (k) {
    case PresetKind::kVehicle: return {"vehicle", "vehicles"};
    case PresetKind::kSite: return {"site", "sites"};
    case PresetKind::kScreening: return {"screening", "screening"};
  }
  throw InternalError("preset kind " + std::to_string(static_cast<int>(k)) + " has no names");
}
const char* KindFolder(PresetKind k) { return NamesOf(k).folder; }

// A screening-settings preset: its one table [screening].
struct ScreeningPreset {
  screening::ScreeningSettings screening{};
};
template <class Archive>
void Serialize(Archive& a, ScreeningPreset& p) {
  a.Table("screening", p.screening, "the screening's numerical settings (screening/screening.hpp)");
}
void Validate(const ScreeningPreset& p) { screening::Validate(p.screening); }

bool LooksLikePath(const std::string& s) {
  return s.find('/') != std::string::npos || s.ends_with(".toml") || std::filesystem::exists(s);
}

// Checks and removes the top-level `kind` key, so the struct's reader sees the rest.
void TakeKind(TomlDocument& doc, PresetKind expected) {
  toml::table& root = doc.impl().root;
  const toml::node* k = root.get("kind");
  const std::string want = KindWord(expected);
  if (!k || !k->is_string())
    throw ConfigError(doc.source() + ": missing key 'kind' (expected kind = \"" + want + "\" on the first line)");
  const std::string got = k->as_string()->get();
  if (got != want)
    throw ConfigError(doc.source() + ": key 'kind' = \"" + got + "\" but a " + want +
                      " preset was asked for (kind = \"" + want + "\")");
  root.erase("kind");
}

// The key path of an override "key = value", trimmed.
std::string OverrideKey(const std::string& assignment) {
  std::string key = assignment.substr(0, assignment.find('='));
  while (!key.empty() && key.back() == ' ') key.pop_back();
  while (!key.empty() && key.front() == ' ') key.erase(0, 1);
  return key;
}

// The override whose key the message names as 'key' (a read or validation error
// caused by an override's value), or nullptr.
const std::string* OverrideNamedIn(const std::string& message, const std::vector<std::string>& overrides) {
  for (const auto& o : overrides)
    if (message.find("'" + OverrideKey(o) + "'") != std::string::npos) return &o;
  return nullptr;
}

template <class T>
T ParseAs(PresetKind kind, const std::string& text, const std::string& display,
          const std::vector<std::string>& overrides) {
  TomlDocument doc(text, display);
  TakeKind(doc, kind);
  // A site or vehicle preset may carry the uncertain inputs of `railvib assess` in a
  // section [uncertainty] (io/uncertainty_loader.hpp ParsePresetUncertainty, which
  // validates it): not a parameter, so the parameters' reader does not see it.
  if (kind != PresetKind::kScreening) doc.impl().root.erase("uncertainty");
  for (const auto& o : overrides) {
    try {
      doc.Set(o);
    } catch (const ConfigError& e) {
      throw OverrideError(kind, display, o, e.what());
    }
  }
  T p{};
  try {
    TomlReader reader(doc);
    Serialize(reader, p);
    reader.Finish();
    Validate(p);
  } catch (const OverrideError&) {
    throw;
  } catch (const ConfigError& e) {
    // A value an override put in: name the override. The reader's messages start
    // with the source already; Validate's do not.
    const std::string what = e.what();
    if (what.rfind(display + ":", 0) == 0) {
      if (const std::string* o = OverrideNamedIn(what, overrides)) {
        // "<display>[:<line>]: <reason>": an overridden value has no line of its own.
        std::size_t at = display.size() + 1;
        while (at < what.size() && std::isdigit(static_cast<unsigned char>(what[at]))) ++at;
        if (at < what.size() && what[at] == ':') ++at;
        while (at < what.size() && what[at] == ' ') ++at;
        throw OverrideError(kind, display, *o, what.substr(at));
      }
      throw;
    }
    if (const std::string* o = OverrideNamedIn(what, overrides)) throw OverrideError(kind, display, *o, what);
    throw ConfigError(display + ": " + what);
  }
  return p;
}

}  // namespace

const char* KindWord(PresetKind kind) { return NamesOf(kind).word; }

OverrideError::OverrideError(PresetKind k, std::string p, std::string a, std::string r)
    : ConfigError(p + ": override '" + a + "': " + r),
      kind(k),
      preset(std::move(p)),
      assignment(std::move(a)),
      reason(std::move(r)) {}

std::vector<std::string> BuiltinNames(PresetKind kind) {
  std::vector<std::string> out;
  for (const auto& b : BuiltinPresets())
    if (std::string(b.kind) == KindFolder(kind)) out.emplace_back(b.name);
  return out;
}

PresetSource ResolvePreset(PresetKind kind, const std::string& name_or_path) {
  if (LooksLikePath(name_or_path)) {
    if (!std::filesystem::exists(name_or_path))
      throw ConfigError(std::string(KindWord(kind)) + " preset file '" + name_or_path + "' does not exist");
    return {ReadTextFile(name_or_path), name_or_path};
  }
  for (const auto& b : BuiltinPresets())
    if (std::string(b.kind) == KindFolder(kind) && name_or_path == b.name)
      return {b.text, "built-in preset '" + name_or_path + "' (" + b.path + ")"};
  std::string list;
  for (const auto& n : BuiltinNames(kind)) list += (list.empty() ? "" : ", ") + n;
  throw ConfigError("unknown " + std::string(KindWord(kind)) + " preset '" + name_or_path +
                    "': give a built-in name (" + list + ") or a path to a .toml file");
}

VehicleParams ParseVehicle(const std::string& text, const std::string& display,
                           const std::vector<std::string>& overrides) {
  return ParseAs<VehicleParams>(PresetKind::kVehicle, text, display, overrides);
}
SiteParams ParseSite(const std::string& text, const std::string& display,
                     const std::vector<std::string>& overrides) {
  return ParseAs<SiteParams>(PresetKind::kSite, text, display, overrides);
}

VehicleParams LoadVehicle(const std::string& name_or_path, const std::vector<std::string>& overrides) {
  const PresetSource src = ResolvePreset(PresetKind::kVehicle, name_or_path);
  return ParseVehicle(src.text, src.display, overrides);
}
SiteParams LoadSite(const std::string& name_or_path, const std::vector<std::string>& overrides) {
  const PresetSource src = ResolvePreset(PresetKind::kSite, name_or_path);
  return ParseSite(src.text, src.display, overrides);
}

screening::ScreeningSettings ParseScreeningSettings(const std::string& text, const std::string& display,
                                                    const std::vector<std::string>& overrides) {
  // Every key lies under [screening]: the prefix "screening." may be left out.
  constexpr std::string_view kPrefix = "screening.";
  std::vector<std::string> prefixed;
  for (const auto& o : overrides) {
    const auto start = o.find_first_not_of(' ');
    const bool has = start != std::string::npos && o.compare(start, kPrefix.size(), kPrefix) == 0;
    prefixed.push_back(has ? o : std::string(kPrefix) + o.substr(start == std::string::npos ? 0 : start));
  }
  try {
    return ParseAs<ScreeningPreset>(PresetKind::kScreening, text, display, prefixed).screening;
  } catch (const OverrideError& e) {
    // Name the override as it was given.
    for (std::size_t i = 0; i < prefixed.size(); ++i)
      if (prefixed[i] == e.assignment) throw OverrideError(e.kind, e.preset, overrides[i], e.reason);
    throw;
  }
}
screening::ScreeningSettings LoadScreeningSettings(const std::string& name_or_path,
                                                   const std::vector<std::string>& overrides) {
  const PresetSource src = ResolvePreset(PresetKind::kScreening, name_or_path);
  return ParseScreeningSettings(src.text, src.display, overrides);
}

PresetKind DeclaredKind(const std::string& text, const std::string& display) {
  TomlDocument doc(text, display);
  const toml::node* k = doc.impl().root.get("kind");
  if (!k || !k->is_string())
    throw ConfigError(display + ": missing key 'kind' (kind = \"vehicle\", \"site\" or \"screening\")");
  const std::string got = k->as_string()->get();
  if (got == "vehicle") return PresetKind::kVehicle;
  if (got == "site") return PresetKind::kSite;
  if (got == "screening") return PresetKind::kScreening;
  throw ConfigError(display + ": key 'kind' = \"" + got +
                    "\" is not one of the accepted values: \"vehicle\", \"site\", \"screening\"");
}

std::string ToToml(const VehicleParams& p, const std::string& header) {
  TomlWriter w;
  std::string kind = "vehicle";
  w.Text("kind", kind, "preset kind");
  Serialize(w, const_cast<VehicleParams&>(p));
  return w.str(header);
}
std::string ToToml(const SiteParams& p, const std::string& header) {
  TomlWriter w;
  std::string kind = "site";
  w.Text("kind", kind, "preset kind");
  Serialize(w, const_cast<SiteParams&>(p));
  return w.str(header);
}

std::string ToToml(const screening::ScreeningSettings& p, const std::string& header) {
  TomlWriter w;
  std::string kind = "screening";
  w.Text("kind", kind, "preset kind");
  ScreeningPreset preset{p};
  Serialize(w, preset);
  return w.str(header);
}

std::vector<KeyInfo> DumpScreeningSettings(const screening::ScreeningSettings& p) {
  DumpArchive a;
  ScreeningPreset preset{p};
  Serialize(a, preset);
  return a.rows();
}

}  // namespace railvib::io
