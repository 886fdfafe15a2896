#include "railvib/optimisation/uncertainty_evaluation.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "railvib/core/archive.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/indicators.hpp"
#include "railvib/unevenness/profile.hpp"

namespace railvib::optimisation {
namespace {

// A contiguous run of one site group's samples, done by one worker on its own Screening.
struct Chunk {
  std::size_t group;
  std::size_t begin, end;  // into the group's sample list
};

struct Group {
  site::SiteParams site;              // normalised
  std::vector<std::size_t> samples;   // indices, ascending
  std::vector<double> scales;         // s of each
  // The first chunk's first sample puts the site's transfers on disk; the group's other
  // chunks wait for it, so that two workers do not build the same tables side by side.
  bool warm = false;
};

}  // namespace

double NormaliseSoil(site::SiteParams& site, double reference_density) {
  if (!(reference_density > 0.0)) throw InternalError("soil normalisation: reference density <= 0");
  const double s = site.soil.half_space.density / reference_density;
  if (s == 1.0) return s;
  auto scale = [s](soil::SoilLayerParams& l) {
    l.young_modulus /= s;
    l.density /= s;
  };
  scale(site.soil.half_space);
  for (auto& l : site.soil.layers) scale(l);
  return s;
}

void ScaleReceiverResponse(screening::ScreeningResult& r, double s) {
  if (s == 1.0) return;
  const double f = 1.0 / s;
  for (auto& rr : r.receivers) {
    rr.velocity *= f;
    rr.spectrum *= f;
    rr.band_rms *= f;
    rr.indicators = indicators::ComputeVibrationIndicators(rr.velocity, r.dt);
    rr.ppv_per_axle_load = rr.indicators.ppv / r.axle_load;
  }
}

unevenness::PeriodicProfile ScaledProfile(const site::SiteParams& site, std::uint64_t seed, double level_factor) {
  const unevenness::PeriodicProfile p = unevenness::RunProfile(site.unevenness, seed, std::nullopt);
  if (p.lines().empty()) return p;
  std::vector<double> amplitudes, phases;
  for (const auto& l : p.lines()) {
    amplitudes.push_back(level_factor * l.amplitude);
    phases.push_back(l.phase);
  }
  return unevenness::PeriodicProfile(p.period(), p.first_index(), amplitudes, phases);
}

namespace {

// The samples grouped by their normalised site, in the order of their first sample (and
// the count of samples on a scaled soil).
std::vector<Group> GroupBySite(const std::vector<UncertainSample>& samples, const UncertaintyRunSetup& setup,
                               UncertaintyRunStats& stats) {
  std::vector<Group> groups;
  std::map<std::string, std::size_t> by_key;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    site::SiteParams site = samples[i].site;
    const double s = setup.soil_scaling ? NormaliseSoil(site, setup.reference_density) : 1.0;
    if (s != 1.0) ++stats.num_soil_scaled;
    const auto [it, inserted] = by_key.emplace(CanonicalText(site), groups.size());
    if (inserted) groups.push_back({std::move(site), {}, {}, false});
    groups[it->second].samples.push_back(i);
    groups[it->second].scales.push_back(s);
  }
  return groups;
}

// Each group's samples in at most `workers` contiguous chunks.
std::vector<Chunk> ChunksOf(const std::vector<Group>& groups, int workers) {
  std::vector<Chunk> chunks;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::size_t n = groups[g].samples.size();
    const std::size_t parts = std::min<std::size_t>(static_cast<std::size_t>(workers), n);
    for (std::size_t p = 0; p < parts; ++p) chunks.push_back({g, n * p / parts, n * (p + 1) / parts});
  }
  return chunks;
}

// The run of a group's sample k on the group's Screening (its unevenness scaled by its
// level factor), its response scaled back to its own soil, handed to on_result.
void RunSample(const screening::Screening& screen, const Group& g, std::size_t k,
               const std::vector<UncertainSample>& samples, const UncertaintyRunSetup& setup,
               const std::function<void(std::size_t, const screening::ScreeningResult&)>& on_result) {
  const bool full = setup.excitation == screening::Excitation::kFull;
  const UncertainSample& s = samples[g.samples[k]];
  screening::ScreeningCase c;
  c.speed = setup.speed;
  c.distances = setup.distances;
  c.excitation = setup.excitation;
  c.seed = s.seed;
  c.track_spectra = false;
  if (full && s.level_factor != 1.0) c.profile = ScaledProfile(g.site, s.seed, s.level_factor);
  screening::ScreeningResult r;
  try {
    r = screen.Run(s.vehicle, c);
  } catch (const ConfigError& e) {  // e.g. a soil so soft that the speed exceeds its Rayleigh speed
    throw ConfigError("sample " + std::to_string(s.index) + ": " + e.what());
  }
  ScaleReceiverResponse(r, g.scales[k]);
  on_result(g.samples[k], r);
}

}  // namespace

UncertaintyRunStats EvaluateSamples(
    const std::vector<UncertainSample>& samples, const UncertaintyRunSetup& setup,
    const std::function<void(std::size_t, const screening::ScreeningResult&)>& on_result) {
  UncertaintyRunStats stats;
  stats.num_samples = samples.size();
  if (samples.empty()) return stats;
  for (const auto& s : samples)
    if (!(s.level_factor >= 0.0)) throw ConfigError("unevenness level factor < 0 in a sample");

  // ---- groups of samples on one normalised site, in the order of their first sample
  std::vector<Group> groups = GroupBySite(samples, setup, stats);
  stats.num_sites = groups.size();

  const int workers = std::max(1, setup.num_workers > 0 ? setup.num_workers
                                                        : static_cast<int>(std::thread::hardware_concurrency()));
  const std::vector<Chunk> chunks = ChunksOf(groups, workers);

  screening::ScreeningSettings settings = setup.settings;
  // One memory cache of Green's tables for the whole study: samples that share a soil
  // (e.g. those that vary the track only) share its table.
  // With similar soils, a cache of the study's own: the caller's cache (e.g. the Python
  // module's) would serve its later runs views too.
  const bool similar = setup.similarity_reference && setup.similarity_reference->layers.empty();
  if (!settings.tables || similar) settings.tables = std::make_shared<soil::GreensTableCache>();
  if (similar) {
    soil::GreensSimilarity sim;
    sim.reference = *setup.similarity_reference;
    sim.min_scale = kSimilarSoilMinScale;
    sim.max_scale = kSimilarSoilMaxScale;
    sim.use_disk_cache = settings.use_disk_cache;
    sim.store = settings.store;
    settings.tables->SetSimilarity(sim);
    for (const Group& g : groups)
      if (soil::SimilarScale(sim, g.site.soil) > 0.0) stats.num_similar_soil += g.samples.size();
  }
  settings.num_threads = 1;
  settings.progress = {};
  ProgressCounter progress(setup.progress, samples.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> screenings{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex mutex;  // error, Group::warm
  std::condition_variable warmed;

  auto worker = [&] {
    std::unique_ptr<screening::Screening> screen;
    std::size_t screen_group = groups.size();
    try {
      for (std::size_t c = next++; c < chunks.size() && !failed; c = next++) {
        const Chunk& ch = chunks[c];
        Group& g = groups[ch.group];
        const bool first = ch.begin == 0;
        if (!first) {
          std::unique_lock lock(mutex);
          warmed.wait(lock, [&] { return g.warm || failed.load(); });
          if (failed) break;
        }
        if (screen_group != ch.group) {
          screen.reset();
          screening::ScreeningSettings st = settings;
          st.use_disk_cache = settings.use_disk_cache && (setup.cache_single_sample_sites || g.samples.size() > 1);
          screen = std::make_unique<screening::Screening>(g.site, st);
          screen_group = ch.group;
          ++screenings;
        }
        for (std::size_t k = ch.begin; k < ch.end && !failed; ++k) {
          if (setup.cancel && setup.cancel()) throw Cancelled("uncertainty study: cancelled");
          const ProgressTick tick{progress};
          RunSample(*screen, g, k, samples, setup, on_result);
          if (first && k == ch.begin) {
            std::lock_guard lock(mutex);
            g.warm = true;
            warmed.notify_all();
          }
        }
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      if (!error) error = std::current_exception();
      failed = true;
      warmed.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < workers; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  stats.num_screenings = screenings;
  return stats;
}

}  // namespace railvib::optimisation
