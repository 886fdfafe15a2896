// Random rail-unevenness realisations by the random-phase Fourier series of
// [Kouroussis2015] Eq. (4):
//
//   h(x) = Σ_{k = k_min}^{k_max} a_k cos(k Δφ x + φ_k),   a_k = sqrt(2 Δφ H(k Δφ)),
//
// with H the one-sided PSD of rail_psd.hpp (wavenumbers in rad/m, see the units
// decision in unevenness_params.hpp), Δφ = 2π / L_p (L_p = profile_period_m, so h
// repeats every L_p), and the lines k Δφ inside the band [2π/λ_max, 2π/λ_min]
// (k_min = ceil(2π/λ_max / Δφ), k_max = floor(2π/λ_min / Δφ), ends included up to a
// relative 1e-9). h is the rail's vertical profile [m], positive in the sense
// that the contact law of Eq. (2) takes it; the x origin is the start of the track.
//
// Variance: over one period (and in expectation over the phases at any x) the
// variance of h is exactly Σ a_k²/2 = Σ Δφ H(kΔφ) (Variance()). That sum is the
// midpoint rule for ∫ H over [(k_min - ½)Δφ, (k_max + ½)Δφ], so it exceeds the band
// integral UnevennessVariance(params) by the two half cells at the ends, about
// Δφ H(2π/λ_max) / 2: 1.4 % for the paper class at L_p = 1000 m (∝ 1/L_p).
//
// Phases: φ_k = 2π u_k with u_k = (r >> 11) · 2⁻⁵³ from successive raw 64-bit outputs
// r of std::mt19937_64(seed), one per line in increasing k. std::mt19937_64's output
// sequence is fixed by the C++ standard, and no std:: distribution (whose algorithm
// is implementation-defined) is used, so a seed gives the same profile on every
// platform (up to the last bits of std::cos).
//
// RandomProfile is a PeriodicProfile (periodic_profile.hpp), the form both solution
// paths read; a measured profile becomes one through measured_profile.hpp.
#pragma once

#include <cstdint>
#include <vector>

#include "railvib/core/types.hpp"
#include "railvib/unevenness/periodic_profile.hpp"
#include "railvib/unevenness/unevenness_params.hpp"

namespace railvib::unevenness {

/// The uniform variate on [0, 1) that railvib derives from a raw 64-bit output:
/// (r >> 11) · 2⁻⁵³ (53 random mantissa bits; platform-independent).
double UniformFromRaw64(std::uint64_t raw);

/// A realisation of Eq. (4). Immutable; cheap to copy (a few 10⁴ lines).
class RandomProfile : public PeriodicProfile {
 public:
  /// A perfect rail (no lines): h = 0.
  RandomProfile() = default;

  /// Builds the lines of Eq. (4) for `params` (validated) and phases from `seed`.
  /// psd_model "none" gives a perfect rail. @throws ConfigError if params are invalid.
  RandomProfile(const UnevennessParams& params, std::uint64_t seed);

  /// The seed the phases were drawn from.
  std::uint64_t seed() const { return seed_; }

 private:
  std::uint64_t seed_{};
};

/// The profile a run sees, the one place both solution paths choose it: `given` if set
/// (e.g. a measured profile, conditioned onto the run's period), else the site's
/// realisation RandomProfile(params, seed).
PeriodicProfile RunProfile(const UnevennessParams& params, std::uint64_t seed,
                           const std::optional<PeriodicProfile>& given);

}  // namespace railvib::unevenness
