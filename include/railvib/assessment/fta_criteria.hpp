// FTA (US Federal Transit Administration, Transit Noise and Vibration Impact Assessment
// Manual) ground-borne vibration impact criteria: the limit of L_v [VdB re 1 µin/s] by
// land-use category and event frequency (frequent, occasional, infrequent), from a
// criteria file (presets/criteria/fta.toml). L_v is core/indicators.hpp
// (VelocityLevelVdB of the 1-s running rms). The criteria are indoor levels; railvib's
// is the free-field vertical surface velocity (no building coupling loss), so the
// comparison is the conservative one that the manual's general assessment also makes
// when it sets the building adjustments to 0 [M].
#pragma once

#include <string>
#include <vector>

namespace railvib::assessment {

/// Event frequency classes of the manual, by events (train passages) per day [M]:
/// frequent > 70, occasional 30-70, infrequent < 30.
enum class EventFrequency { kFrequent, kOccasional, kInfrequent };
/// "frequent" | "occasional" | "infrequent". @throws ConfigError listing them.
EventFrequency ParseEventFrequency(const std::string& name);
const char* EventFrequencyName(EventFrequency e);

struct FtaCategory {
  std::string name;
  std::string description;
  double frequent_vdb{};    ///< limit for frequent events [VdB]
  double occasional_vdb{};  ///< [VdB]
  double infrequent_vdb{};  ///< [VdB]
};

struct FtaCriteria {
  std::string source;
  std::vector<FtaCategory> categories;
};
/// @throws ConfigError naming `where` and category[i].<key> if a limit is outside
/// [0, 200] VdB, a name is empty or repeated, or there is no category.
void Validate(const FtaCriteria& c, const std::string& where);
/// @throws ConfigError listing the categories.
const FtaCategory& FindCategory(const FtaCriteria& c, const std::string& name);
/// The limit [VdB].
double FtaLimit(const FtaCategory& c, EventFrequency e);

}  // namespace railvib::assessment
