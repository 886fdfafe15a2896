#include "railvib/study/screen_realisations.hpp"

#include <algorithm>
#include <cmath>

#include "railvib/assessment/ns8176.hpp"

namespace railvib::study {

double Percentile(std::vector<double> x, double q) {
  std::sort(x.begin(), x.end());
  const double pos = q * (static_cast<double>(x.size()) - 1.0);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const double t = pos - static_cast<double>(i);
  return i + 1 < x.size() ? (1 - t) * x[i] + t * x[i + 1] : x.back();
}

void CompleteRealisations(const screening::Screening& screen, screening::ScreeningCase sc, int realisations,
                          const AssessmentPlan* plan, CaseOutcome& out) {
  const bool assess = plan != nullptr && !plan->empty();
  const std::size_t nr = out.result.receivers.size();
  // PPV statistics over realisations (seed, seed+1, ...).
  out.ppv_samples.assign(nr, {});
  // --assess: NS 8176 v_w,max of every realisation (its v_w,95 is over them).
  out.v_w_samples.assign(assess ? nr : 0, {});
  auto add_samples = [&](const screening::ScreeningResult& res) {
    for (std::size_t r = 0; r < nr; ++r) {
      out.ppv_samples[r].push_back(res.receivers[r].indicators.ppv);
      if (assess) out.v_w_samples[r].push_back(assessment::MaxWeightedVelocity(res.receivers[r].velocity, res.dt));
    }
  };
  add_samples(out.result);
  if (realisations > 1 && sc.excitation == screening::Excitation::kFull) {
    sc.track_spectra = false;
    const std::uint64_t seed = sc.seed;
    for (int k = 1; k < realisations; ++k) {
      sc.seed = seed + static_cast<std::uint64_t>(k);
      add_samples(screen.Run(out.vehicle, sc));
    }
  }
  if (assess)
    for (std::size_t r = 0; r < nr; ++r) {
      const auto& rr = out.result.receivers[r];
      out.assessment.push_back(AssessReceiver(*plan, kPathScreening, rr.distance, rr.velocity, out.result.dt,
                                              rr.indicators, out.v_w_samples[r]));
    }
  for (auto& samples : out.ppv_samples) {
    double mean = 0.0;
    for (double x : samples) mean += x;
    mean /= static_cast<double>(samples.size());
    double var = 0.0;
    for (double x : samples) var += (x - mean) * (x - mean);
    const double sd = samples.size() > 1 ? std::sqrt(var / static_cast<double>(samples.size() - 1)) : 0.0;
    out.ppv_stats.push_back({mean, sd, Percentile(samples, 0.95)});
  }
}

}  // namespace railvib::study
