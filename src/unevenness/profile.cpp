#include "railvib/unevenness/profile.hpp"

#include <cmath>
#include <random>

#include "railvib/core/units.hpp"
#include "railvib/unevenness/rail_psd.hpp"

namespace railvib::unevenness {

double UniformFromRaw64(std::uint64_t raw) {
  return static_cast<double>(raw >> 11) * 0x1.0p-53;
}

RandomProfile::RandomProfile(const UnevennessParams& params, std::uint64_t seed) : seed_(seed) {
  Validate(params);
  if (params.psd_model == "none") return;
  wavenumber_step_ = WavenumberStep(params);
  const auto [k_min, k_max] = BandLineIndices(params.profile_period, params.min_wavelength, params.max_wavelength);
  first_index_ = k_min;
  std::mt19937_64 rng(seed);
  for (std::int64_t k = first_index_; k <= k_max; ++k) {
    SpectralLine line;
    line.wavenumber = static_cast<double>(k) * wavenumber_step_;
    line.amplitude = std::sqrt(2.0 * wavenumber_step_ * RailPsd(params, line.wavenumber));
    line.phase = units::kTwoPi * UniformFromRaw64(rng());
    lines_.push_back(line);
  }
}

PeriodicProfile RunProfile(const UnevennessParams& params, std::uint64_t seed,
                           const std::optional<PeriodicProfile>& given) {
  if (given) return *given;
  return RandomProfile(params, seed);
}

}  // namespace railvib::unevenness
