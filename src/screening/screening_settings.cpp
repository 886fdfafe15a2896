// Validate(ScreeningSettings): its own file, so that the preset readers (and the fuzz
// targets, fuzz/CMakeLists.txt) link it without the screening itself.
#include <sstream>
#include <string>

#include "railvib/core/archive.hpp"
#include "railvib/core/error.hpp"
#include "railvib/screening/screening.hpp"

namespace railvib::screening {

void Validate(const ScreeningSettings& s) {
  ScreeningSettings copy = s;
  ValidateArchive check("screening");
  Serialize(check, copy);
  soil::Validate(s.ground.greens, "screening.ground.greens");
  if (!(s.sample_rate > 2.0 * s.max_freq)) {
    std::ostringstream m;
    m << "key 'screening.sample_rate_Hz' = " << s.sample_rate
      << ": the sample rate must exceed twice the highest frequency (screening.max_freq_Hz = " << s.max_freq
      << " Hz), i.e. be above " << 2.0 * s.max_freq << " Hz";
    throw ConfigError(m.str());
  }
  if (s.max_receivers_in_memory < 0)
    throw ConfigError("screening setting max_receivers_in_memory = " + std::to_string(s.max_receivers_in_memory) +
                      " is outside the allowed range [0, inf) (0: no limit)");
}

}  // namespace railvib::screening
