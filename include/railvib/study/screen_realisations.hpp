// The realisations of one `railvib screen` case (also the Python module's
// railvib.Screening.run): after the case's first run, the runs of the further
// unevenness seeds, the PPV statistics over them, and with --assess the NS 8176 v_w,max
// of every realisation and each receiver's assessment (screen_assessment.hpp).
#pragma once

#include "railvib/screening/screening.hpp"
#include "railvib/study/screen_assessment.hpp"
#include "railvib/study/screen_report.hpp"

namespace railvib::study {

/// Completes `out` after its first run (out.result, seed sc.seed, with out.vehicle):
/// with excitation full and `realisations` > 1 the runs of seeds sc.seed + 1 ..
/// sc.seed + realisations - 1 (without the track spectra); per receiver the PPV of
/// every realisation (out.ppv_samples) and their mean, sample standard deviation and
/// 95th percentile (out.ppv_stats); with a non-empty `plan` the NS 8176 v_w,max of every
/// realisation (out.v_w_samples) and the receivers' metrics and criteria on the first
/// realisation's records (out.assessment).
void CompleteRealisations(const screening::Screening& screen, screening::ScreeningCase sc, int realisations,
                          const AssessmentPlan* plan, CaseOutcome& out);

/// The q-quantile of x by linear interpolation between order statistics (q in [0, 1]).
double Percentile(std::vector<double> x, double q);

}  // namespace railvib::study
