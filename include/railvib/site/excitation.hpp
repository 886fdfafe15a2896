// The case description both solution paths share (docs/architecture.md): the
// excitation mode of a passage. It sits below the screening (screening/screening.hpp)
// and the time domain (timedomain/train_track_run.hpp), which both take it, so that
// neither path includes the other.
#pragma once

#include <string>

namespace railvib::site {

/// The three excitation modes of [Kouroussis2015] section 5.
enum class Excitation {
  kAxleLoads,  ///< moving constant axle loads, no vehicle dynamics
  kSmooth,     ///< multibody vehicle on a perfect rail (sleeper-passage excitation only)
  kFull        ///< multibody vehicle with the site's unevenness
};
const char* ExcitationName(Excitation e);  ///< "axle-loads" | "smooth" | "full"
/// @throws ConfigError listing the accepted values.
Excitation ParseExcitation(const std::string& name);

}  // namespace railvib::site
