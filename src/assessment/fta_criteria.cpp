#include "railvib/assessment/fta_criteria.hpp"

#include <cmath>

#include "railvib/assessment/named_entries.hpp"
#include "railvib/core/error.hpp"

namespace railvib::assessment {

EventFrequency ParseEventFrequency(const std::string& name) {
  if (name == "frequent") return EventFrequency::kFrequent;
  if (name == "occasional") return EventFrequency::kOccasional;
  if (name == "infrequent") return EventFrequency::kInfrequent;
  throw ConfigError("event frequency '" + name + "': accepted values are frequent, occasional, infrequent");
}

const char* EventFrequencyName(EventFrequency e) {
  switch (e) {
    case EventFrequency::kFrequent: return "frequent";
    case EventFrequency::kOccasional: return "occasional";
    case EventFrequency::kInfrequent: return "infrequent";
  }
  return "?";
}

void Validate(const FtaCriteria& c, const std::string& where) {
  // Plausible range of a vibration level [VdB]: 0 VdB is 2.54e-8 m/s, 200 VdB 254 m/s.
  constexpr double kMaxVdb = 200.0;
  ValidateEntries(c.categories, where, "category", [&](const FtaCategory& k, const std::string& key, std::size_t) {
    for (const auto& [field, value] : {std::pair{"frequent_vdb", k.frequent_vdb}, std::pair{"occasional_vdb", k.occasional_vdb},
                                       std::pair{"infrequent_vdb", k.infrequent_vdb}})
      if (!(value >= 0.0 && value <= kMaxVdb))
        throw ConfigError(key + "." + field + " = " + std::to_string(value) + ": outside the allowed range [0, " +
                          std::to_string(static_cast<int>(kMaxVdb)) + "] VdB");
  });
}

const FtaCategory& FindCategory(const FtaCriteria& c, const std::string& name) {
  return FindEntry(c.categories, name, "FTA: unknown land-use category", "categories");
}

double FtaLimit(const FtaCategory& c, EventFrequency e) {
  switch (e) {
    case EventFrequency::kFrequent: return c.frequent_vdb;
    case EventFrequency::kOccasional: return c.occasional_vdb;
    case EventFrequency::kInfrequent: return c.infrequent_vdb;
  }
  return c.frequent_vdb;
}

}  // namespace railvib::assessment
