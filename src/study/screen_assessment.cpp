#include "railvib/study/screen_assessment.hpp"

#include <cmath>
#include <cstdio>
#include <set>

#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/criteria_loader.hpp"

namespace railvib::study {
namespace {

using assessment::CriterionResult;
using assessment::Standard;


std::string Printed(double value, bool in_vdb) {
  char buf[48];
  if (in_vdb) std::snprintf(buf, sizeof buf, "%.1f VdB", value);
  else std::snprintf(buf, sizeof buf, "%.4g mm/s", units::MpsToMmps(value));
  return buf;
}

std::string Note(const CriterionResult& r, const assessment::ReceiverMetrics& m) {
  char buf[256];
  switch (r.standard) {
    case Standard::kNs8176:
      std::snprintf(buf, sizeof buf, "class %s (v_w,95 over %d realisation%s)",
                    r.vibration_class.empty() ? "above D" : r.vibration_class.c_str(),
                    m.weighted_velocity.num_passages, m.weighted_velocity.num_passages == 1 ? "" : "s");
      return buf;
    case Standard::kDin41502:
      std::snprintf(buf, sizeof buf, "%s (KB_Fmax %.4g, KB_FTr %.4g mm/s; %g passages)", r.reason.c_str(),
                    units::MpsToMmps(m.kb_fmax), units::MpsToMmps(r.kb_ftr), r.passages);
      return buf;
    case Standard::kDin41503:
    case Standard::kFta: return r.reason;
  }
  return r.reason;
}

std::set<Standard> UsedStandards(const AssessmentPlan& plan) {
  std::set<Standard> used;
  for (const auto& s : plan.specs) used.insert(s.standard);
  return used;
}

const std::string& SourceOf(const AssessmentPlan& plan, Standard s) {
  switch (s) {
    case Standard::kNs8176: return plan.criteria.ns8176.source;
    case Standard::kDin41502: return plan.criteria.din4150_2.source;
    case Standard::kDin41503: return plan.criteria.din4150_3.source;
    case Standard::kFta: break;
  }
  return plan.criteria.fta.source;
}

}  // namespace

AssessmentPlan PlanAssessment(const AssessSettings& o) {
  AssessmentPlan plan;
  if (!o.given()) {
    if (!o.criteria_files.empty())
      throw ConfigError("--criteria " + o.criteria_files.front() + " without --assess: say which criteria to assess");
    if (o.passages >= 0.0) throw ConfigError("--passages is used by --assess din4150-2:...: give --assess");
    return plan;
  }
  plan.criteria = io::LoadCriteria(o.criteria_files);
  bool din2 = false;
  for (const auto& text : o.criteria_specs) {
    plan.specs.push_back(assessment::ParseCriterion(text, plan.criteria));
    din2 = din2 || plan.specs.back().standard == Standard::kDin41502;
  }
  if (din2) {
    if (!(o.passages >= 0.0) || !std::isfinite(o.passages))
      throw ConfigError("--assess din4150-2:... needs --passages N >= 0: the train's passages in the assessment "
                        "time (day 06-22 h or night 22-06 h), for KB_FTr");
    plan.passages = o.passages;
    // Each passage takes at least one 30-s cycle: refuse before the run what cannot fit.
    for (const auto& s : plan.specs) {
      if (s.standard != Standard::kDin41502) continue;
      const auto& din = plan.criteria.din4150_2;
      const double t_r = assessment::AssessmentTime(din, s.period);
      if (o.passages * din.cycle_time > t_r * (1.0 + 1e-12))
        throw ConfigError("--passages " + io::CsvNumber(o.passages) + " with " + s.text + ": at least one " +
                          io::CsvNumber(din.cycle_time) + "-s cycle each, more than the assessment time of " +
                          io::CsvNumber(t_r) + " s; the allowed range is [0, " + io::CsvNumber(t_r / din.cycle_time) +
                          "]");
    }
  } else if (o.passages >= 0.0) {
    throw ConfigError("--passages is used by din4150-2 criteria only, and --assess has none");
  }
  return plan;
}

ReceiverAssessment AssessReceiver(const AssessmentPlan& plan, const std::string& path, double distance, const Vec& v,
                                  double dt, const indicators::VibrationIndicators& ind,
                                  const std::vector<double>& v_w_max_per_passage) {
  ReceiverAssessment a;
  a.path = path;
  a.distance = distance;
  a.metrics = assessment::MetricsOf(v, dt, ind, v_w_max_per_passage, plan.criteria.din4150_2);
  for (const auto& s : plan.specs) a.results.push_back(assessment::Evaluate(s, plan.criteria, a.metrics, plan.passages));
  return a;
}

std::vector<std::string> AssessmentColumns() {
  return {"path",          "distance_m",          "criterion",          "standard",
          "metric",        "value_m_per_s",       "value_vdb",          "limit_m_per_s",
          "limit_vdb",     "pass",                "reason",             "vibration_class",
          "realisations",  "v_w_mean_m_per_s",    "v_w_std_m_per_s",    "v_w95_m_per_s",
          "kb_fmax_m_per_s", "kb_ftr_m_per_s",    "a_u_m_per_s",        "a_o_m_per_s",
          "a_r_m_per_s",   "passages",            "ppv_m_per_s",        "dominant_frequency_hz",
          "vdb",           "criteria_source"};
}

void AddAssessmentRows(io::CsvTable& csv, const CaseKey& key, const ReceiverAssessment& a) {
  // The case key cells, as KeyPrefix writes them (run_output.hpp).
  const auto key_cells = [&] {
    std::vector<io::CsvTable::Cell> c{static_cast<double>(key.case_index), key.vehicle, key.site, key.overrides,
                                      key.excitation};
    c.push_back(key.seed ? io::CsvTable::Cell{static_cast<double>(*key.seed)} : io::CsvTable::Cell{std::string()});
    c.insert(c.end(), {key.profile, key.speed, units::MpsToKmh(key.speed)});
    return c;
  }();
  const auto& m = a.metrics;
  const io::CsvTable::Cell empty = std::string();
  for (const auto& r : a.results) {
    for (double x : {r.value, r.limit, m.ppv, m.kb_fmax, m.vdb, m.weighted_velocity.v_w95, r.kb_ftr})
      if (!std::isfinite(x))
        throw NumericalError("assessment.csv: a non-finite value for criterion " + r.criterion + " at " +
                             io::CsvNumber(a.distance) + " m");
    const bool din2 = r.standard == Standard::kDin41502;
    std::vector<io::CsvTable::Cell> row = key_cells;
    row.insert(row.end(),
               {a.path, a.distance, r.criterion, std::string(assessment::StandardName(r.standard)), r.metric,
                r.in_vdb ? empty : io::CsvTable::Cell{r.value}, r.in_vdb ? io::CsvTable::Cell{r.value} : empty,
                r.in_vdb ? empty : io::CsvTable::Cell{r.limit}, r.in_vdb ? io::CsvTable::Cell{r.limit} : empty,
                std::string(r.pass ? "pass" : "fail"), r.reason,
                r.standard == Standard::kNs8176 ? io::CsvTable::Cell{r.vibration_class} : empty,
                static_cast<double>(m.weighted_velocity.num_passages), m.weighted_velocity.mean,
                m.weighted_velocity.std_dev, m.weighted_velocity.v_w95, m.kb_fmax,
                din2 ? io::CsvTable::Cell{r.kb_ftr} : empty, din2 ? io::CsvTable::Cell{r.din_limits.lower} : empty,
                din2 ? io::CsvTable::Cell{r.din_limits.upper} : empty,
                din2 ? io::CsvTable::Cell{r.din_limits.mean} : empty, din2 ? io::CsvTable::Cell{r.passages} : empty,
                m.ppv, m.dominant_frequency, m.vdb, r.source});
    csv.AddRow(std::move(row));
  }
}

std::string AssessmentCsv(const CaseKey& key, const std::vector<ReceiverAssessment>& receivers) {
  io::CsvTable csv(KeyColumns(AssessmentColumns()));
  for (const auto& a : receivers) AddAssessmentRows(csv, key, a);
  return csv.ToString();
}

void AssessmentJson(io::JsonWriter& j, const ReceiverAssessment& a) {
  const auto& m = a.metrics;
  for (const auto& r : a.results) {
    j.BeginObject().Field("path", a.path).Field("distance_m", a.distance).Field("criterion", r.criterion);
    j.Field("standard", assessment::StandardName(r.standard)).Field("metric", r.metric);
    if (r.in_vdb) j.Field("value_vdb", r.value).Field("limit_vdb", r.limit);
    else j.Field("value_m_per_s", r.value).Field("limit_m_per_s", r.limit);
    j.FieldBool("pass", r.pass).Field("reason", r.reason).Field("criteria_source", r.source);
    switch (r.standard) {
      case Standard::kNs8176:
        j.Key("vibration_class");
        if (r.vibration_class.empty()) j.Null();
        else j.String(r.vibration_class);
        j.Key("realisations").Integer(m.weighted_velocity.num_passages);
        j.Field("v_w_mean_m_per_s", m.weighted_velocity.mean).Field("v_w_std_m_per_s", m.weighted_velocity.std_dev);
        j.Field("v_w95_m_per_s", m.weighted_velocity.v_w95);
        break;
      case Standard::kDin41502:
        j.Field("kb_fmax_m_per_s", m.kb_fmax).Field("kb_ftr_m_per_s", r.kb_ftr);
        j.Field("a_u_m_per_s", r.din_limits.lower).Field("a_o_m_per_s", r.din_limits.upper);
        j.Field("a_r_m_per_s", r.din_limits.mean).Field("passages", r.passages);
        break;
      case Standard::kDin41503:
        j.Field("ppv_m_per_s", m.ppv).Field("dominant_frequency_hz", m.dominant_frequency);
        break;
      case Standard::kFta: j.Field("vdb", m.vdb); break;
    }
    j.EndObject();
  }
}

void CriteriaSourcesJson(io::JsonWriter& j, const AssessmentPlan& plan) {
  j.Key("criteria_sources").BeginObject();
  for (Standard s : UsedStandards(plan)) j.Field(assessment::StandardName(s), SourceOf(plan, s));
  j.EndObject();
}

void PrintAssessmentHeader(const std::string& first_column, std::ostream& out) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "\nassessment\n%-26s %6s  %-34s %-8s %14s %14s  %-7s %s\n", first_column.c_str(), "d [m]",
                "criterion", "metric", "value", "limit", "verdict", "note");
  out << buf;
}

void PrintAssessmentRows(const std::string& label, const ReceiverAssessment& a, std::ostream& out) {
  for (const auto& r : a.results) {
    char buf[512];
    std::snprintf(buf, sizeof buf, "%-26s %6.1f  %-34s %-8s %14s %14s  %-7s %s\n", label.c_str(), a.distance,
                  r.criterion.c_str(), r.metric.c_str(), Printed(r.value, r.in_vdb).c_str(),
                  Printed(r.limit, r.in_vdb).c_str(), r.pass ? "pass" : "FAIL", Note(r, a.metrics).c_str());
    out << buf;
  }
}

void PrintAssessment(const AssessmentPlan& plan, const std::vector<ReceiverAssessment>& receivers, std::ostream& out) {
  PrintAssessmentHeader("path", out);
  for (const auto& a : receivers) PrintAssessmentRows(a.path, a, out);
  PrintAssessmentNotes(plan, out);
}

void PrintAssessmentNotes(const AssessmentPlan& plan, std::ostream& out) {
  out << "(the criteria hold inside buildings; railvib's velocity is the vertical free-field surface velocity, "
         "with no building transfer. v_w: W_m (ISO 2631-2) weighted, slow 1-s rms, v_w,95 = mean + 1.8 sd over "
         "the realisations; DIN 4150-3: the guideline value at the record's dominant frequency. Sources:\n";
  for (Standard s : UsedStandards(plan))
    out << "  " << assessment::StandardName(s) << ": " << SourceOf(plan, s) << "\n";
  out << ")\n";
}

}  // namespace railvib::study
