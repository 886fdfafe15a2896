// `railvib tune --verify` (and the Python module's tune(verify=True)): the initial and the
// tuned vehicle through the time-domain verification (comparison/verification.hpp) at
// every tuning speed and seed, the reported indicator (per axle load where the indicator
// is) of both paths per (seed, term), and the paired comparison of each path's change
// (optimisation/vehicle_tuning.hpp ComparePairedLevels).
//
// Threads. The before and after runs of a (speed, seed) are independent and
// single-threaded: they run side by side on two threads (the Screening object serialises
// its own use), so a pair costs about one run's wall time.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "railvib/comparison/verification.hpp"
#include "railvib/optimisation/vehicle_tuning.hpp"
#include "railvib/screening/screening.hpp"

namespace railvib::study {

struct Confirmation {
  std::vector<std::vector<double>> td_before, td_after, scr_before, scr_after;  ///< [seed][term]
  std::vector<double> td_before_mean, td_after_mean;  ///< per term, over seeds
  optimisation::PairedChange td, scr;                 ///< time domain's and screening's change
  int loss_of_contact_before = 0, loss_of_contact_after = 0;
  double seconds = 0.0;                               ///< wall time of the runs [s]
  /// The verification's warnings, each as "verify before|after, <speed> km/h: <text>".
  std::vector<std::string> warnings;
  /// The time domain confirms the tuning: its change is significant and a reduction.
  bool confirmed() const { return td.significant && td.mean < 0.0; }
};

/// Called before each (speed, seed) pair, number `pair` of `num_pairs` (from 0), with its
/// label ("verify before and after, 150 km/h, seed 1 (1/3)") and fraction 0, then every
/// 50 ms while the pair's two time-domain runs last, with the slower run's fraction done.
/// Always from the calling thread (the runs are on two others), so a caller that can only
/// see an interrupt on its own thread (Python's main thread) sees it during the whole pair.
/// It may throw (e.g. Cancelled) to stop the runs: they stop at their next progress step
/// and the exception is rethrown. Empty: no progress.
using ConfirmationProgress =
    std::function<void(std::size_t pair, std::size_t num_pairs, const std::string& label, double fraction)>;

/// Runs both vehicles of `result` at every speed and seed of `setup` on `screen`'s site.
/// `reference`: the per-term reference of the combined level (TuningResult::before.reported).
/// `settings`: the time-domain runs' numerical settings (`railvib verify`'s; their progress
/// is the pair's, and what RunVerification takes from the screening it takes).
/// @throws what comparison::RunVerification throws.
Confirmation ConfirmInTimeDomain(const screening::Screening& screen, const optimisation::TuningResult& result,
                                 const optimisation::TuningSetup& setup, const std::vector<double>& reference,
                                 const ConfirmationProgress& progress = {},
                                 const comparison::VerificationSettings& settings = {});

}  // namespace railvib::study
