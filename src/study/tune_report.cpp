#include "railvib/study/tune_report.hpp"

#include <cstdio>

#include "railvib/core/units.hpp"
#include "railvib/io/toml_archive.hpp"
#include "railvib/screening/receiver_levels.hpp"

namespace railvib::study {

namespace opt = optimisation;

std::string TuneTerm(const opt::TuningSetup& setup, std::size_t i) {
  const std::size_t nd = setup.distances.size();
  char q[64];
  std::snprintf(q, sizeof q, "%.0f km/h, %g m", units::MpsToKmh(setup.speeds[i / nd]), setup.distances[i % nd]);
  return q;
}

namespace {

void AddRideRows(const opt::TuningResult& res, std::vector<TuneRow>& rows) {
  for (std::size_t t = 0; t < res.before.ride.size(); ++t) {
    const auto &b = res.before.ride[t], &a = res.after.ride[t];
    rows.push_back({"mode", "car body bounce (" + b.type + ")", "Hz", b.car_body_freq, a.car_body_freq});
    rows.push_back({"mode", "bogie bounce (" + b.type + ")", "Hz", b.bogie_bounce_freq, a.bogie_bounce_freq});
    rows.push_back({"mode", "bogie pitch (" + b.type + ")", "Hz", b.bogie_pitch_freq, a.bogie_pitch_freq});
    for (std::size_t m = 3; m < b.modes.size(); ++m)
      rows.push_back({"mode", std::string(screening::ModeLabelName(b.modes[m].label)) + " (" + b.type + ")", "Hz",
                      b.modes[m].f0, a.modes[m].f0});
    rows.push_back({"static", "m_c g / k2 (" + b.type + ")", "m", b.secondary_deflection, a.secondary_deflection});
  }
}

void AddLevelRows(const opt::TuningSetup& setup, const opt::TuningResult& res, std::vector<TuneRow>& rows) {
  const bool per_n = screening::IndicatorPerAxleLoad(setup.indicator);
  const std::string ind = screening::IndicatorName(setup.indicator);
  const std::size_t num_terms = res.before.reported.size();
  for (std::size_t i = 0; i < num_terms; ++i) {
    // The reported indicator in report units (mean over seeds of the amplitude).
    const double ab = res.before.reported[i] * (per_n ? res.before.axle_load : 1.0);
    const double aa = res.after.reported[i] * (per_n ? res.after.axle_load : 1.0);
    const bool db = std::string(screening::IndicatorReportUnit(setup.indicator)) != "mm/s";
    rows.push_back({"level", ind + " at " + TuneTerm(setup, i), screening::IndicatorReportUnit(setup.indicator),
                    screening::IndicatorReportValue(setup.indicator, ab),
                    screening::IndicatorReportValue(setup.indicator, aa), 0.0, 0.0, db});
  }
  if (setup.indicator == screening::Indicator::kBandMax) {
    const std::size_t nd = setup.distances.size();
    for (std::size_t i = 0; i < num_terms; ++i) {
      const auto& b = res.before.receivers[i / nd].front()[i % nd];
      const auto& a = res.after.receivers[i / nd].front()[i % nd];
      rows.push_back({"level",
                      "band of the maximum at " + TuneTerm(setup, i) + " (seed " + std::to_string(setup.seeds.front()) + ")",
                      "Hz", b.band_max_frequency, a.band_max_frequency, 0.0, 0.0, false, true});
    }
  }
}

}  // namespace

std::vector<TuneRow> TuneRows(const opt::TuningSetup& setup, const opt::TuningResult& res,
                              const Confirmation* confirmation) {
  const auto& r = res.optimiser;
  const bool per_n = screening::IndicatorPerAxleLoad(setup.indicator);
  const std::string ind = screening::IndicatorName(setup.indicator), per = per_n ? "/N" : "";
  const char* level_unit = per_n ? "m/s/N" : "-";
  const std::size_t num_terms = res.before.reported.size();
  std::vector<TuneRow> rows;
  const auto& bogie = res.initial_vehicle.bogie_types.front();
  for (std::size_t j = 0; j < res.parameters.size(); ++j)
    rows.push_back({"parameter", std::string(opt::SuspensionParameterName(res.parameters[j])) + " (" + bogie.name + ")",
                    opt::SuspensionParameterUnit(res.parameters[j]), opt::Field(bogie, res.parameters[j]),
                    r.optimum[j]});
  AddRideRows(res, rows);
  AddLevelRows(setup, res, rows);
  for (std::size_t i = 0; i < num_terms; ++i)
    rows.push_back({"objective", ind + per + " at " + TuneTerm(setup, i), level_unit, res.before.reported[i],
                    res.after.reported[i], res.before.reported_std_error[i], res.after.reported_std_error[i]});
  for (std::size_t i = 0; i < num_terms; ++i)
    rows.push_back({"objective", "PPV/N at " + TuneTerm(setup, i), "m/s/N", res.before.ppv_per_axle_load[i],
                    res.after.ppv_per_axle_load[i]});
  rows.push_back({"objective", "cost 1/2 sum r^2 (with penalties)", "-", r.initial_cost, r.final_cost});
  if (confirmation) {
    const Confirmation& c = *confirmation;
    for (std::size_t i = 0; i < num_terms; ++i)
      rows.push_back({"verify", ind + per + " time domain at " + TuneTerm(setup, i), level_unit, c.td_before_mean[i],
                      c.td_after_mean[i]});
    rows.push_back({"verify", "loss-of-contact events (time domain)", "-", static_cast<double>(c.loss_of_contact_before),
                    static_cast<double>(c.loss_of_contact_after)});
  }
  return rows;
}

std::vector<std::string> TuneFailures(const opt::TuningResult& res) {
  const auto& r = res.optimiser;
  std::vector<std::string> failures;
  if (!res.converged)
    failures.push_back("the optimisation did not converge (Ceres: " +
                       (r.termination.empty() ? std::string("?") : r.termination.back()) + " after " +
                       std::to_string(r.num_iterations) + " iterations; raise --max-iterations)");
  std::vector<std::string> violated;
  const auto& types = res.after.ride;
  for (std::size_t g = 0; g < res.after.constraint_violations.size(); ++g) {
    const double v = res.after.constraint_violations[g];
    if (v <= opt::kRideConstraintTolerance) continue;
    const std::size_t t = g / opt::kNumConstraintsPerType;
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s (%s) violated by %.2f%%", opt::ConstraintName(static_cast<int>(g % 4)),
                  t < types.size() ? types[t].type.c_str() : "?", 100.0 * v);
    violated.push_back(buf);
  }
  if (!violated.empty()) {
    std::string m = "ride constraints not met at the optimum within " +
                    io::FormatDouble(100.0 * opt::kRideConstraintTolerance) + "%: ";
    for (std::size_t k = 0; k < violated.size(); ++k) m += (k ? "; " : "") + violated[k];
    failures.push_back(m);
  }
  return failures;
}

}  // namespace railvib::study
