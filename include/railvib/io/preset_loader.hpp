// Loading presets: a vehicle or a site is named by a built-in preset name
// ("thalys", "mevergnies") or by a path to a TOML file. Every preset starts with
// `kind = "vehicle"` or `kind = "site"`. Reading is strict (io/toml_archive.hpp)
// and is followed by Validate(); errors name the file, key, value and range.
#pragma once

#include <string>
#include <vector>

#include "railvib/core/error.hpp"

#include "railvib/comparison/verification.hpp"
#include "railvib/io/toml_archive.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/site/site_params.hpp"
#include "railvib/vehicle/vehicle_params.hpp"

namespace railvib::io {

using site::SiteParams;
using vehicle::VehicleParams;

/// What a preset describes: a vehicle, a site, or the numerical settings of the screening
/// or of the verification's time-domain run.
enum class PresetKind { kVehicle, kSite, kScreening, kVerification };
/// Every kind, in the order a built-in name is looked up (`railvib preset`).
inline constexpr PresetKind kPresetKinds[] = {PresetKind::kVehicle, PresetKind::kSite, PresetKind::kScreening,
                                              PresetKind::kVerification};

/// The kind as its presets' `kind` key spells it: "vehicle", "site", "screening" or
/// "verification" (the word messages and the CLI's --<kind> and --set-<kind> options use).
const char* KindWord(PresetKind kind);
/// Whether the kind is a command's numerical settings (screening, verification), not a case.
bool IsSettingsKind(PresetKind kind);

/// The text and a display name for a preset name or path.
struct PresetSource {
  std::string text;
  std::string display;  ///< path, or "built-in preset 'thalys' (presets/vehicles/thalys.toml)"
};

/// An override ("key=value") that does not apply to a preset: an unknown key, a value
/// of the wrong type, or a value outside the key's allowed range. The message is
/// "<preset>: override '<assignment>': <reason>"; the fields let a caller name its own
/// option for it (the CLI's --set-vehicle and --set-site).
class OverrideError : public ConfigError {
 public:
  OverrideError(PresetKind kind, std::string preset, std::string assignment, std::string reason);
  PresetKind kind;
  std::string preset;      ///< display name of the preset (PresetSource::display)
  std::string assignment;  ///< the override as given, "key=value"
  std::string reason;      ///< what is wrong: names the key, the value and the allowed range
};

/// Resolves a name or a path. @throws ConfigError listing the built-in names.
PresetSource ResolvePreset(PresetKind kind, const std::string& name_or_path);

/// @param overrides "key=value" assignments applied before reading.
/// @throws OverrideError for an override that does not apply (see above), ConfigError
/// for anything else wrong with the preset.
VehicleParams LoadVehicle(const std::string& name_or_path, const std::vector<std::string>& overrides = {});
SiteParams LoadSite(const std::string& name_or_path, const std::vector<std::string>& overrides = {});

/// Parses preset text of either kind (for `preset check` and tests).
VehicleParams ParseVehicle(const std::string& text, const std::string& display,
                           const std::vector<std::string>& overrides = {});
SiteParams ParseSite(const std::string& text, const std::string& display,
                     const std::vector<std::string>& overrides = {});

/// The kind a preset file declares. @throws ConfigError if missing or unknown.
PresetKind DeclaredKind(const std::string& text, const std::string& display);

/// Names of the built-in presets of a kind.
std::vector<std::string> BuiltinNames(PresetKind kind);

/// Resolved parameters as TOML text (with doc comments).
std::string ToToml(const VehicleParams& p, const std::string& header = {});
std::string ToToml(const SiteParams& p, const std::string& header = {});

/// The screening's numerical settings from a preset of kind = "screening" (one table
/// [screening], keys as screening::Serialize; presets/screening/default.toml holds the
/// defaults). Overrides "key=value" name keys under [screening], with or without the
/// prefix "screening.": "record_lead_m=300" or "screening.record_lead_m=300".
/// @throws ConfigError / OverrideError naming the key (the override as given).
screening::ScreeningSettings ParseScreeningSettings(const std::string& text, const std::string& display,
                                                    const std::vector<std::string>& overrides = {});
screening::ScreeningSettings LoadScreeningSettings(const std::string& name_or_path,
                                                   const std::vector<std::string>& overrides = {});
std::string ToToml(const screening::ScreeningSettings& p, const std::string& header = {});
/// Every key of the [screening] table with unit, range, value and doc (`preset dump`).
std::vector<KeyInfo> DumpScreeningSettings(const screening::ScreeningSettings& p);

/// The verification's own numerical settings from a preset of kind = "verification"
/// (the table [verification] with the run's keys, timedomain::Serialize(TrainTrackSettings),
/// and [verification.ground] with the ground response's; presets/verification/default.toml
/// holds the defaults). Overrides as for the screening, under [verification], the prefix
/// "verification." optional: "dt_s=5e-4" or "verification.ground.window_taper_m=30".
/// @throws ConfigError / OverrideError naming the key (the override as given).
comparison::VerificationSettings ParseVerificationSettings(const std::string& text, const std::string& display,
                                                           const std::vector<std::string>& overrides = {});
comparison::VerificationSettings LoadVerificationSettings(const std::string& name_or_path,
                                                          const std::vector<std::string>& overrides = {});
std::string ToToml(const comparison::VerificationSettings& p, const std::string& header = {});
/// Every key of the [verification] table with unit, range, value and doc (`preset dump`).
std::vector<KeyInfo> DumpVerificationSettings(const comparison::VerificationSettings& p);

}  // namespace railvib::io
