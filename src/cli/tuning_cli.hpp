// Option parsing shared by `railvib tune`, `railvib sensitivity` and the indicator
// columns of `railvib screen` (issue 13).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "railvib/screening/receiver_levels.hpp"

namespace railvib::cli {

/// "LO:HI" nominal one-third octave centres, e.g. "8:80" [Hz]. @throws ConfigError
/// naming `option` (the nominal check is screening::Validate's, at run time).
screening::BandRange ParseBandRange(const std::string& option, const std::string& text);

/// Comma-separated non-negative integer seeds, e.g. "1,2,3". @throws ConfigError.
std::vector<std::uint64_t> ParseSeeds(const std::string& option, const std::string& text);

/// The elasticity of a level in dB per doubling of the parameter: 20 log10(2) e.
double DbPerDoubling(double elasticity);

}  // namespace railvib::cli
