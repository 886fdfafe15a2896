#include "railvib/study/verify_report.hpp"

#include <cmath>

#include "railvib/io/json.hpp"

namespace railvib::study {

// The receivers of a path as the tidy tables and the JSON take them.
namespace {

/// The output rows of a result's receivers: the screening's and the time domain's ground
/// results share these field names (receivers[].indicators, velocity, spectrum, band_rms,
/// and the result's bands, t0, dt, df).
template <class Result>
std::vector<ReceiverOutput> ReceiversOf(const Result& res, const char* path, double axle_load) {
  std::vector<ReceiverOutput> out;
  for (const auto& rr : res.receivers) {
    ReceiverOutput o;
    o.path = path;
    o.distance = rr.distance;
    o.axle_load = axle_load;
    o.indicators = rr.indicators;
    o.ppv_per_axle_load = rr.ppv_per_axle_load;
    o.bands = &res.bands;
    o.band_rms = rr.band_rms;
    o.ppv_mean = o.ppv_p95 = rr.indicators.ppv;
    o.velocity = &rr.velocity;
    o.t0 = res.t0;
    o.dt = res.dt;
    o.spectrum = &rr.spectrum;
    o.df = res.df;
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace

std::vector<ReceiverOutput> ScreeningReceivers(const screening::ScreeningResult& s, const char* path) {
  return ReceiversOf(s, path, s.axle_load);
}

std::vector<ReceiverOutput> GroundReceivers(const timedomain::GroundResult& g, double axle_load) {
  return ReceiversOf(g, kPathTimeDomain, axle_load);
}

std::vector<ReceiverOutput> VerifyReceivers(const comparison::VerificationResult& v, bool compare) {
  std::vector<ReceiverOutput> receivers = GroundReceivers(v.ground, v.run.axle_load);
  if (compare) {
    for (auto& r : ScreeningReceivers(v.screening, kPathScreening)) receivers.push_back(std::move(r));
    for (auto& r : ScreeningReceivers(v.screening_section, kPathScreeningSection)) receivers.push_back(std::move(r));
  }
  return receivers;
}

namespace {

// The run's numbers in verify's JSON: the case's settings, the contact statistics, the wall
// times and the energy balance.
void RunJson(io::JsonWriter& j, const comparison::VerificationResult& v, bool compare) {
  const auto& run = v.run;
  const auto& en = run.energy;
  const double scr_time = v.screening_wall_time, ground_time = v.ground_wall_time;
  auto finite_or_null = [](io::JsonWriter& j, const char* k, double x) -> io::JsonWriter& {
    return std::isfinite(x) ? j.Field(k, x) : j.Key(k).Null();
  };
  j.FieldBool("compared_with_screening", compare)
      .Field("axle_load_N", run.axle_load)
      .Field("dt_s", run.dt)
      .Field("record_dt_s", run.record_dt)
      .Key("num_steps").Integer(static_cast<long long>(run.num_steps))
      .Field("flexible_length_m", run.flexible_length)
      .Field("transition_length_m", run.transition_length)
      .Key("elements_per_bay").Integer(run.elements_per_bay)
      .Field("mean_newton_iterations", run.mean_newton_iterations)
      .Field("max_newton_iterations_used", run.max_newton_iterations_used)
      .Field("statistics_half_length_m", run.statistics_half_length)
      .Key("loss_of_contact_events").Integer(run.flexible_loss_of_contact_events)
      .Key("transition_loss_of_contact_events").Integer(run.transition_loss_of_contact_events);
  finite_or_null(j, "min_contact_force_N", run.min_contact_force);
  finite_or_null(j, "max_contact_force_N", run.max_contact_force);
  finite_or_null(j, "transition_min_contact_force_N", run.transition_min_contact_force);
  finite_or_null(j, "transition_max_contact_force_N", run.transition_max_contact_force);
  j.Field("time_domain_wall_time_s", run.wall_time)
      .Field("ground_wall_time_s", ground_time)
      .Field("screening_wall_time_s", scr_time)
      .Key("energy").BeginObject()
      .Field("kinetic_J", en.kinetic)
      .Field("strain_change_J", en.strain_change)
      .Field("dissipated_J", en.dissipated)
      .Field("gravity_work_J", en.gravity_work)
      .Field("contact_work_J", en.contact_work)
      .Field("input_work_J", en.input_work)
      .Field("relative_residual", en.relative_residual)
      .EndObject();
}

// The static state of every wheel in verify's JSON.
void StaticStateJson(io::JsonWriter& j, const timedomain::TrainTrackResult& run) {
  j.Key("static_state").BeginArray();
  for (std::size_t k = 0; k < run.wheel_offset.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    j.BeginObject()
        .Key("wheel").Integer(static_cast<long long>(k + 1))
        .Field("offset_behind_nose_m", run.wheel_offset[k])
        .Field("position_x_m", run.static_wheel_position(i))
        .Field("static_wheel_load_N", run.static_wheel_load[k])
        .Field("contact_force_N", run.static_contact_force(i))
        .Field("rail_deflection_m", run.static_rail_under_wheel(i))
        .Field("hertz_compression_m", run.static_compression(i))
        .EndObject();
  }
  j.EndArray();
}

// The comparison per receiver in verify's JSON: PPV ratios and band level differences.
void ComparisonJson(io::JsonWriter& j, const comparison::VerificationResult& v) {
  const auto& cmp_bands = v.comparison_bands;
  j.Key("comparison").BeginArray();
  for (const auto& rc : v.receivers) {
    const std::vector<double> bd(rc.level_difference.data(), rc.level_difference.data() + rc.level_difference.size());
    std::vector<double> nominal;
    for (const auto& b : cmp_bands) nominal.push_back(b.nominal);
    j.BeginObject()
        .Field("distance_m", rc.distance)
        .Field("ppv_ratio", rc.ppv_ratio)
        .Field("section_ppv_ratio", rc.section_ppv_ratio)
        .Field("max_abs_level_difference_db", rc.max_abs_level_difference)
        .Field("band_nominal_hz", nominal)
        .FieldOrNull("band_level_difference_db", bd)
        .EndObject();
  }
  j.EndArray();
}

}  // namespace

std::string VerifyJson(const CaseKey& key, const comparison::VerificationResult& v, bool compare,
                       const AssessmentPlan* plan, const std::vector<ReceiverAssessment>* assessment) {
  const std::vector<ReceiverOutput> receivers = VerifyReceivers(v, compare);
  io::JsonWriter j;
  j.BeginObject().Key("schema_version").Integer(kSchemaVersion).Field("command", "verify");
  KeyJson(j, key);
  RunJson(j, v, compare);
  StaticStateJson(j, v.run);
  j.Key("receivers").BeginArray();
  for (const auto& r : receivers) ReceiverJson(j, r);
  j.EndArray();
  ComparisonJson(j, v);
  if (plan && assessment) {
    j.Key("assessment").BeginArray();
    for (const auto& a : *assessment) AssessmentJson(j, a);
    j.EndArray();
    CriteriaSourcesJson(j, *plan);
  }
  j.EndObject();
  return j.str();
}

}  // namespace railvib::study
