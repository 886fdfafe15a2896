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
    case PresetKind::kVerification: return {"verification", "verification"};
  }
  throw InternalError("preset kind " + std::to_string(static_cast<int>(k)) + " has no names");
}
const char* KindFolder(PresetKind k) { return NamesOf(k).folder; }

// A settings preset (screening, verification): its one table, named as its kind, holds
// the settings struct S. SettingsKind<S> gives the kind, the table's doc and the check.
template <class S>
struct SettingsKind;
template <>
struct SettingsKind<screening::ScreeningSettings> {
  static constexpr PresetKind kKind = PresetKind::kScreening;
  static constexpr const char* kDoc = "the screening's numerical settings (screening/screening.hpp)";
  static void Validate(const screening::ScreeningSettings& s) { screening::Validate(s); }
};
template <>
struct SettingsKind<comparison::VerificationSettings> {
  static constexpr PresetKind kKind = PresetKind::kVerification;
  static constexpr const char* kDoc =
      "the verification's time-domain settings (timedomain/train_track_run.hpp, ground_response.hpp)";
  static void Validate(const comparison::VerificationSettings& s) { ValidateBounds(s, "verification"); }
};

template <class S>
struct SettingsPreset {
  S settings{};
};
template <class Archive, class S>
void Serialize(Archive& a, SettingsPreset<S>& p) {
  a.Table(KindWord(SettingsKind<S>::kKind), p.settings, SettingsKind<S>::kDoc);
}
template <class S>
void Validate(const SettingsPreset<S>& p) {
  SettingsKind<S>::Validate(p.settings);
}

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
  if (!IsSettingsKind(kind)) doc.impl().root.erase("uncertainty");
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

// A settings preset's text: every key lies under the table named as the kind, so the
// overrides' prefix "<kind>." may be left out; errors name each override as given.
template <class S>
S ParseSettings(const std::string& text, const std::string& display, const std::vector<std::string>& overrides) {
  constexpr PresetKind kind = SettingsKind<S>::kKind;
  const std::string prefix = std::string(KindWord(kind)) + ".";
  std::vector<std::string> prefixed;
  for (const auto& o : overrides) {
    const auto start = o.find_first_not_of(' ');
    const bool has = start != std::string::npos && o.compare(start, prefix.size(), prefix) == 0;
    prefixed.push_back(has ? o : prefix + o.substr(start == std::string::npos ? 0 : start));
  }
  try {
    return ParseAs<SettingsPreset<S>>(kind, text, display, prefixed).settings;
  } catch (const OverrideError& e) {
    // Name the override as it was given.
    for (std::size_t i = 0; i < prefixed.size(); ++i)
      if (prefixed[i] == e.assignment) throw OverrideError(e.kind, e.preset, overrides[i], e.reason);
    throw;
  }
}

template <class S>
std::string SettingsToml(const S& p, const std::string& header) {
  TomlWriter w;
  std::string kind = KindWord(SettingsKind<S>::kKind);
  w.Text("kind", kind, "preset kind");
  SettingsPreset<S> preset{p};
  Serialize(w, preset);
  return w.str(header);
}

template <class S>
std::vector<KeyInfo> DumpSettings(const S& p) {
  DumpArchive a;
  SettingsPreset<S> preset{p};
  Serialize(a, preset);
  return a.rows();
}

}  // namespace

const char* KindWord(PresetKind kind) { return NamesOf(kind).word; }
bool IsSettingsKind(PresetKind kind) { return kind == PresetKind::kScreening || kind == PresetKind::kVerification; }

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
  return ParseSettings<screening::ScreeningSettings>(text, display, overrides);
}
screening::ScreeningSettings LoadScreeningSettings(const std::string& name_or_path,
                                                   const std::vector<std::string>& overrides) {
  const PresetSource src = ResolvePreset(PresetKind::kScreening, name_or_path);
  return ParseScreeningSettings(src.text, src.display, overrides);
}

comparison::VerificationSettings ParseVerificationSettings(const std::string& text, const std::string& display,
                                                           const std::vector<std::string>& overrides) {
  return ParseSettings<comparison::VerificationSettings>(text, display, overrides);
}
comparison::VerificationSettings LoadVerificationSettings(const std::string& name_or_path,
                                                          const std::vector<std::string>& overrides) {
  const PresetSource src = ResolvePreset(PresetKind::kVerification, name_or_path);
  return ParseVerificationSettings(src.text, src.display, overrides);
}

PresetKind DeclaredKind(const std::string& text, const std::string& display) {
  TomlDocument doc(text, display);
  const toml::node* k = doc.impl().root.get("kind");
  std::string accepted;
  for (const PresetKind kind : kPresetKinds) accepted += (accepted.empty() ? "\"" : ", \"") + std::string(KindWord(kind)) + "\"";
  if (!k || !k->is_string()) throw ConfigError(display + ": missing key 'kind' (kind = one of " + accepted + ")");
  const std::string got = k->as_string()->get();
  for (const PresetKind kind : kPresetKinds)
    if (got == KindWord(kind)) return kind;
  throw ConfigError(display + ": key 'kind' = \"" + got + "\" is not one of the accepted values: " + accepted);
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
  return SettingsToml(p, header);
}
std::vector<KeyInfo> DumpScreeningSettings(const screening::ScreeningSettings& p) { return DumpSettings(p); }

std::string ToToml(const comparison::VerificationSettings& p, const std::string& header) {
  return SettingsToml(p, header);
}
std::vector<KeyInfo> DumpVerificationSettings(const comparison::VerificationSettings& p) { return DumpSettings(p); }

}  // namespace railvib::io
