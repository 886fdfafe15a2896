// The screening runs of an uncertainty study (`railvib assess`, issue 19): one
// ScreeningResult per sample, each exact for that sample's site, vehicle, unevenness
// level and seed, computed with as few new Screening objects as the physics allows.
//
// What a sample costs:
//  - vehicle keys, the unevenness seed and the level factor: a re-run on a Screening
//    whose site caches are warm (screening.hpp "Caching"): milliseconds;
//  - a site key (track, soil, unevenness PSD): a new Screening (seconds: the track's
//    Floquet tables, the receivers' transfers, the Green's table if not on disk).
// Samples are grouped by their site (exact: the canonical text of every field,
// core/archive.hpp CanonicalText), and each group runs on one Screening per worker.
//
// Exact shortcuts used:
//  - Unevenness level factor a: the sample's profile is the site's realisation of its
//    seed with every line amplitude a_k multiplied by a, so its PSD is a² times the
//    site's (Eq. 3 scaled by a²) and h(x) is a times the site's. This enters the case as
//    ScreeningCase::profile: no new Screening. The response is NOT a times the site's:
//    the moving axle loads and the sleeper-passage excitation do not scale with a.
//  - Soil scale: scaling E and rho of every layer and the half-space by the same s at
//    fixed nu and damping leaves every wave speed unchanged and divides every Green's
//    function (dynamic and static, soil/greens_function.hpp, static_moving_load.hpp) by
//    s. The track model does not depend on the soil (the decoupled model, screening.hpp:
//    the foundation has its own parameters), so the ballast forces are unchanged and
//    the receiver velocity, linear in the ground transfer, is exactly 1/s times that of
//    the soil with E/s and rho/s. Each sample's soil is normalised to the reference
//    density (s = rho_half-space / reference_density) before grouping; samples whose E
//    and rho moved together share the normalised site, and their velocities (records,
//    spectra, band rms) are divided by s and their indicators recomputed from the
//    scaled record. s = 1 exactly when the half-space density is the reference's: then
//    nothing is scaled.
// Similar soils (exact but for the Green's table's interpolation; set by `assess` when
// its inputs vary soil keys): on a homogeneous site, every sample soil whose shear speed is within a factor 2 of the reference's (the
// base site's soil) takes its Green's remainder table as a view of one table of the
// reference (soil/greens_table.hpp GreensSimilarity: G(r) = mu0/(mu s) G0(r/s) at the same
// frequency, s = c_S/c_S0). Each sample's ground transfer is otherwise its own (the
// closed-form split, the moving loads' wavenumber integrals, the sums over its
// sleepers). The view samples the reference's rows, as densely per wavelength as the
// soil's own table, at other points: results move by the table's interpolation error
// (measured in test_uncertainty_evaluation.cpp), not by round-off only. Deterministic:
// the reference is the base site's, whatever the samples, the shard or the disk cache.
// Not used (not exact): interpolation between sites; a study that varies E, rho or the
// pad stiffness continuously builds one Screening per sample.
//
// Disk cache. A site that only one sample uses runs without the disk cache (unless
// cache_single_sample_sites): nothing is read or written for it, so its Green's table is
// built even when the soil is the base site's (a track-only study pays that, about 3 s a
// sample). Results are the same either way (screening.hpp).
//
// Determinism. Every Screening runs on one thread (num_threads = 1) and a worker builds
// its own for its share of a group, so a sample's result does not depend on the number
// of workers, on the order of the samples or on sharding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "railvib/core/progress.hpp"
#include "railvib/optimisation/suspension_tuning.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/site/site_params.hpp"
#include "railvib/vehicle/vehicle_params.hpp"

namespace railvib::optimisation {

/// One sample's case.
struct UncertainSample {
  site::SiteParams site{};        ///< validated
  vehicle::VehicleParams vehicle{};  ///< validated
  double level_factor{1.0};       ///< a: profile amplitudes times a, PSD times a² [-]
  std::uint64_t seed{1};          ///< the unevenness realisation
  std::size_t index{};            ///< the study's sample index, for messages
};

struct UncertaintyRunSetup {
  screening::ScreeningSettings settings{};  ///< num_threads is set to 1 per Screening
  double speed{};                           ///< [m/s]
  std::vector<double> distances{};          ///< [m]
  screening::Excitation excitation{screening::Excitation::kFull};
  int num_workers{0};                       ///< 0: the hardware's threads
  /// The density the soil is normalised to (file comment) [kg/m^3]: the base site's
  /// half-space density, a constant of the study (not of the samples drawn).
  double reference_density{};
  bool soil_scaling{true};                  ///< use the soil-scale shortcut
  /// The similar-soils shortcut's reference (file comment): the base site's soil,
  /// normalised to reference_density; nullopt (or a layered soil): every sample soil
  /// gets its own Green's table.
  std::optional<soil::SoilParams> similarity_reference{};
  /// Keep the disk cache (settings.use_disk_cache) for sites that only one sample uses
  /// too. Off by default: such a site's Green's table and transfers (tens of MB) would be
  /// written once and never read, and a study of 1000 soils would leave tens of GB.
  bool cache_single_sample_sites{false};
  ProgressFn progress{};                    ///< fraction of the samples done
  /// Polled before every sample, from any worker; when it returns true the run stops and
  /// EvaluateSamples throws Cancelled (suspension_tuning.hpp). Empty: never polled. (The
  /// Python binding polls Ctrl-C with it.)
  std::function<bool()> cancel{};
};

struct UncertaintyRunStats {
  std::size_t num_samples{};
  std::size_t num_sites{};         ///< distinct (normalised) sites
  std::size_t num_screenings{};    ///< Screening objects built (a site on several workers counts each)
  std::size_t num_soil_scaled{};   ///< samples whose response was scaled by 1/s, s != 1
  std::size_t num_similar_soil{};  ///< samples on a view of the reference soil's Green's table
};

/// The similar-soils shortcut's range of c_S / c_S0 (file comment): beyond it a sample
/// soil gets its own table (the reference's grid grows with the range: a factor 2 each
/// way costs about twice a table of the reference alone, once per study).
inline constexpr double kSimilarSoilMinScale = 0.5;
inline constexpr double kSimilarSoilMaxScale = 2.0;

/// Divides every E and rho of `site`'s soil by s = half-space density / reference and
/// returns s (file comment). @pre reference > 0.
double NormaliseSoil(site::SiteParams& site, double reference_density);

/// The result of the normalised soil turned into that of the soil scaled by s: records,
/// spectra and band rms times 1/s, indicators and PPV/N recomputed (file comment).
void ScaleReceiverResponse(screening::ScreeningResult& r, double s);

/// The sample's rail profile: the site's realisation of the seed with its line
/// amplitudes times level_factor (file comment).
unevenness::PeriodicProfile ScaledProfile(const site::SiteParams& site, std::uint64_t seed, double level_factor);

/// Runs every sample (file comment) and calls on_result(i, result) once per sample i,
/// from any worker thread (one call at a time per sample; calls for different samples
/// may overlap). @throws ConfigError / NumericalError from the screening (the first),
/// Cancelled when setup.cancel says stop.
UncertaintyRunStats EvaluateSamples(
    const std::vector<UncertainSample>& samples, const UncertaintyRunSetup& setup,
    const std::function<void(std::size_t, const screening::ScreeningResult&)>& on_result);

}  // namespace railvib::optimisation
