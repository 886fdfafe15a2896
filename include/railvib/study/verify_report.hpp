// The JSON of `railvib verify --json` and the receivers of its paths (the tidy tables'
// rows), shared by the CLI and the Python module's railvib.verify.
#pragma once

#include <string>
#include <vector>

#include "railvib/screening/screening.hpp"
#include "railvib/comparison/verification.hpp"
#include "railvib/study/run_output.hpp"
#include "railvib/study/screen_assessment.hpp"

namespace railvib::study {

/// The receivers of a path as the tidy tables and the JSON take them.
std::vector<ReceiverOutput> ScreeningReceivers(const screening::ScreeningResult& s, const char* path);
std::vector<ReceiverOutput> GroundReceivers(const timedomain::GroundResult& g, double axle_load);
/// The time domain's receivers, then (compared) the screening on the infinite track and
/// the like-for-like screening on the run's section.
std::vector<ReceiverOutput> VerifyReceivers(const comparison::VerificationResult& v, bool compare);
/// `railvib verify --json` (docs/output-formats.md); with `plan` (--assess) also the
/// receivers' `assessment` and the `criteria_sources`.
std::string VerifyJson(const CaseKey& key, const comparison::VerificationResult& v, bool compare,
                       const AssessmentPlan* plan = nullptr, const std::vector<ReceiverAssessment>* assessment = nullptr);

}  // namespace railvib::study
