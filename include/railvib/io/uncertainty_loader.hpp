// The input of an uncertainty study (`railvib assess --uncertainty NAME|FILE`, issue 19):
// a TOML file of kind = "uncertainty" that lists the uncertain inputs, one [[input]]
// table each:
//
//   kind = "uncertainty"
//   name = "my_study"
//   description = "soil stiffness and wheel mass"
//   [[input]]
//   key = "site:soil.half_space.young_modulus_Pa"   # what it varies (below)
//   distribution = "lognormal"                      # normal | lognormal | uniform | discrete | uniform_integer
//   mean = 129e6                                     # normal, lognormal: mean and sd of the value
//   sd = 19e6
//   bounds = [60e6, 260e6]                           # optional truncation [lower, upper]
//   # uniform, uniform_integer: low, high; discrete: values = [...], weights = [...] (optional)
//
// Keys (values in the unit the preset key names):
//   site:<preset key>       any key of the site preset (`railvib preset dump <site>`), e.g.
//                           soil.half_space.density_kg_per_m3, soil.layers[0].thickness_m,
//                           track.support.railpad_stiffness_N_per_m, track.foundation.mass_kg
//   vehicle:<preset key>    any key of the vehicle preset, e.g. bogie_types[0].wheelset_mass_kg
//   unevenness:level_factor the amplitude factor a on the site's unevenness: every profile
//                           line's amplitude times a, so the PSD times a² (a >= 0)
//   unevenness:seed         the unevenness realisation (discrete or uniform_integer, integers
//                           in [0, 2^53])
// A sample's value of a site or vehicle key is applied as the override "key=value" of
// --set-site / --set-vehicle (io/preset_loader.hpp), after the command's own overrides:
// every preset key works, and a value outside the key's range is refused with the file,
// the input, the sample, the value and the range.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "railvib/assessment/uncertainty_sampling.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/optimisation/uncertainty_evaluation.hpp"

namespace railvib::io {

enum class InputTarget { kSite, kVehicle, kLevelFactor, kSeed };

struct UncertainInput {
  std::string key;          ///< as written, e.g. "vehicle:bogie_types[0].wheelset_mass_kg"
  InputTarget target{};
  std::string preset_key;   ///< the key within the preset (site and vehicle inputs)
  assessment::Distribution distribution{};
  std::string where;        ///< "<file>: input[j] (<key>)", for messages
};

struct UncertaintySpec {
  std::string display;      ///< the file, or "built-in uncertainty preset '<name>' (presets/...)"
  std::string name, description;
  std::vector<UncertainInput> inputs;
};

/// @throws ConfigError naming the file, the input, the field, the value and the range
/// (unknown fields, keys without a known prefix, a repeated key, bad distributions).
UncertaintySpec ParseUncertainty(const std::string& text, const std::string& display);
/// The [uncertainty] section of a site or vehicle preset (its text): the same [[input]]
/// tables as an uncertainty file, written [[uncertainty.input]], with an optional
/// `description`. A key without a prefix is the preset's own (a site preset's
/// "soil.half_space.young_modulus_Pa" is "site:soil.half_space.young_modulus_Pa"); the
/// preset's own prefix and unevenness:level_factor / unevenness:seed may be written too;
/// the other kind's prefix is refused. The strict preset loaders (ParseSite,
/// ParseVehicle) skip the section; `railvib assess` with that preset uses it.
/// @returns no inputs if the preset has no section.
/// @throws ConfigError naming the file, "[uncertainty] input[j]", the key, the field, the
/// value and the range.
UncertaintySpec ParsePresetUncertainty(const std::string& text, const std::string& display, PresetKind kind);

/// The inputs of several specs in order (those without inputs left out): the study of
/// `assess` is the site preset's section, then the vehicle preset's, then the
/// --uncertainty file's. @throws ConfigError naming both places when a key is given twice.
UncertaintySpec MergeUncertainty(const std::vector<UncertaintySpec>& parts);

/// A built-in name (presets/uncertainty/<name>.toml) or a path.
/// @throws ConfigError listing the built-in names.
UncertaintySpec LoadUncertainty(const std::string& name_or_path);
std::vector<std::string> BuiltinUncertaintyNames();
/// Whether `name_or_path` is a built-in uncertainty preset or a file that declares
/// kind = "uncertainty" (for `railvib preset check`); false for anything unreadable.
bool IsUncertaintyFile(const std::string& name_or_path);

/// The study's base case: the presets and the command's own overrides.
struct StudyBase {
  PresetSource vehicle, site;
  std::vector<std::string> set_vehicle, set_site;
  std::uint64_t seed{1};  ///< the unevenness seed when no input varies it
};

/// Checks before sampling that every site and vehicle input applies to the base presets
/// (its key exists and takes a number; the distribution's median as the value), and that
/// the level factor's and the seed's distributions stay in their ranges.
/// @throws ConfigError naming the file, input, key, value and range.
void CheckInputs(const UncertaintySpec& spec, const StudyBase& base);

/// The case of one sample: the inputs' `values` (one per input) applied to the base.
/// `base_site`/`base_vehicle`: the base presets parsed once (used when no input varies them).
/// @throws ConfigError naming the file, input, sample, value and the key's allowed range.
optimisation::UncertainSample SampleCase(const UncertaintySpec& spec, const StudyBase& base,
                                         const SiteParams& base_site, const VehicleParams& base_vehicle,
                                         const std::vector<double>& values, std::size_t sample_index);

}  // namespace railvib::io
