#include "railvib/study/tuning_confirmation.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

#include "railvib/comparison/verification.hpp"
#include "railvib/io/toml_archive.hpp"
#include "railvib/core/units.hpp"
#include "railvib/screening/receiver_levels.hpp"

namespace railvib::study {
namespace {

std::vector<double> MeanOverSeeds(const std::vector<std::vector<double>>& x) {
  std::vector<double> m(x.front().size(), 0.0);
  for (const auto& row : x)
    for (std::size_t i = 0; i < row.size(); ++i) m[i] += row[i] / static_cast<double>(x.size());
  return m;
}

}  // namespace

namespace {

// Stops a run from inside its progress callback.
struct StopRun {};

// Runs run(0, ..) and run(1, ..) on two threads while the calling thread reports the
// pair's progress, the slower run's fraction, every kProgressInterval until both end.
// So progress is called from the caller's thread only (the Python module's main thread,
// which alone sees Ctrl-C), for as long as either run lasts; if it throws, both runs stop
// at their next progress callback and the exception is rethrown here. A run's own
// exception is rethrown after both have ended.
template <class Run>
void RunPair(const Run& run, const std::function<void(double)>& progress) {
  constexpr auto kProgressInterval = std::chrono::milliseconds(50);
  std::array<std::atomic<double>, 2> fraction{};
  std::array<std::exception_ptr, 2> errors{};
  std::atomic<bool> stop{false};
  int running = 2;  // guarded by m
  std::mutex m;
  std::condition_variable ended;
  auto body = [&](int which) {
    try {
      run(which, [&, which](double f) {
        if (stop.load()) throw StopRun{};
        fraction[static_cast<std::size_t>(which)].store(f);
      });
    } catch (const StopRun&) {
    } catch (...) {
      errors[static_cast<std::size_t>(which)] = std::current_exception();
    }
    std::lock_guard lock(m);
    --running;
    ended.notify_all();
  };
  std::thread first(body, 0), second(body, 1);
  std::exception_ptr reported;
  {
    std::unique_lock lock(m);
    while (!ended.wait_for(lock, kProgressInterval, [&] { return running == 0; })) {
      if (!progress || reported) continue;
      lock.unlock();
      try {
        progress(std::min(fraction[0].load(), fraction[1].load()));
      } catch (...) {
        reported = std::current_exception();
        stop = true;
      }
      lock.lock();
    }
  }
  first.join();
  second.join();
  if (reported) std::rethrow_exception(reported);
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace

Confirmation ConfirmInTimeDomain(const screening::Screening& screen, const optimisation::TuningResult& res,
                                 const optimisation::TuningSetup& setup, const std::vector<double>& reference,
                                 const ConfirmationProgress& progress,
                                 const comparison::VerificationSettings& settings) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t nd = setup.distances.size(), nt = setup.speeds.size() * nd, nk = setup.seeds.size();
  Confirmation c;
  c.td_before.assign(nk, std::vector<double>(nt, 0.0));
  c.td_after = c.scr_before = c.scr_after = c.td_before;
  const bool per_n = screening::IndicatorPerAxleLoad(setup.indicator);
  const std::size_t num_pairs = setup.speeds.size() * nk;
  std::size_t done = 0;
  for (std::size_t s = 0; s < setup.speeds.size(); ++s)
    for (std::size_t k = 0; k < nk; ++k) {
      const double speed = setup.speeds[s];
      char label[112];
      std::snprintf(label, sizeof label, "verify before and after, %.0f km/h, seed %llu (%zu/%zu)",
                    units::MpsToKmh(speed), static_cast<unsigned long long>(setup.seeds[k]), done + 1, num_pairs);
      const std::size_t pair = done++;
      if (progress) progress(pair, num_pairs, label, 0.0);
      std::vector<comparison::VerificationResult> runs(2);
      RunPair(
          [&](int which, const std::function<void(double)>& on_fraction) {
            comparison::VerificationCase vc;
            vc.speed = speed;
            vc.distances = setup.distances;
            vc.excitation = setup.excitation;
            vc.seed = setup.seeds[k];
            vc.train_track = settings.train_track;
            // The pair already fills both cores: each run's track solves on its own thread
            // (bit-identical to the split solve; its helper would spin against the other run).
            if (vc.train_track.num_threads == 0) vc.train_track.num_threads = 1;
            vc.ground = settings.ground;
            vc.train_track.progress = on_fraction;
            runs[static_cast<std::size_t>(which)] =
                comparison::RunVerification(screen, which == 0 ? res.initial_vehicle : res.tuned_vehicle, vc);
          },
          progress ? std::function<void(double)>([&](double f) { progress(pair, num_pairs, label, f); })
                   : std::function<void(double)>());
      for (int which = 0; which < 2; ++which) {
        const auto& ver = runs[static_cast<std::size_t>(which)];
        const auto& v = which == 0 ? res.initial_vehicle : res.tuned_vehicle;
        for (const auto& w : ver.warnings)
          c.warnings.push_back(std::string("verify ") + (which == 0 ? "before" : "after") + ", " +
                               io::FormatDouble(units::MpsToKmh(speed)) + " km/h: " + w);
        const double tp = screening::PassageTime(v, speed);
        const auto scr = screening::ComputeReceiverLevels(ver.screening, nullptr, tp, setup.band_range);
        const double scale = per_n ? 1.0 / ver.screening.axle_load : 1.0;
        for (std::size_t d = 0; d < nd; ++d) {
          const auto& g = ver.ground.receivers[d];
          const auto td = screening::LevelsOfVelocity(g.velocity, ver.ground.dt, g.distance, tp, ver.screening.bands,
                                                      setup.band_range);
          (which == 0 ? c.td_before : c.td_after)[k][s * nd + d] =
              screening::IndicatorAmplitude(td, setup.indicator) * scale;
          (which == 0 ? c.scr_before : c.scr_after)[k][s * nd + d] =
              screening::IndicatorAmplitude(scr[d], setup.indicator) * scale;
        }
        (which == 0 ? c.loss_of_contact_before : c.loss_of_contact_after) += ver.run.total_loss_of_contact_events;
      }
    }
  c.td_before_mean = MeanOverSeeds(c.td_before);
  c.td_after_mean = MeanOverSeeds(c.td_after);
  c.td = optimisation::ComparePairedLevels(optimisation::CombinedLevelsDb(c.td_before, setup.weights, reference),
                                  optimisation::CombinedLevelsDb(c.td_after, setup.weights, reference));
  c.scr = optimisation::ComparePairedLevels(optimisation::CombinedLevelsDb(c.scr_before, setup.weights, reference),
                                   optimisation::CombinedLevelsDb(c.scr_after, setup.weights, reference));
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

}  // namespace railvib::study
