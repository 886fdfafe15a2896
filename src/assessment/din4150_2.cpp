#include "railvib/assessment/din4150_2.hpp"

#include <cmath>

#include "railvib/assessment/named_entries.hpp"
#include "railvib/core/error.hpp"

namespace railvib::assessment {
namespace {

void CheckPositive(double x, const std::string& key, const std::string& unit) {
  if (!(x > 0.0) || !std::isfinite(x))
    throw ConfigError(key + " = " + std::to_string(x) + ": outside the allowed range (0, inf) " + unit);
}

void CheckLimits(const Din41502Limits& l, const std::string& key, const char* period) {
  const std::string p = key + "." + period;
  CheckPositive(l.lower, p + "_lower_m_per_s", "m/s");
  CheckPositive(l.upper, p + "_upper_m_per_s", "m/s");
  CheckPositive(l.mean, p + "_mean_m_per_s", "m/s");
  if (l.lower > l.upper)
    throw ConfigError(p + "_lower_m_per_s = " + std::to_string(l.lower) + ": must not exceed " + p +
                      "_upper_m_per_s = " + std::to_string(l.upper) + " (A_u <= A_o)");
  if (l.mean > l.upper)
    throw ConfigError(p + "_mean_m_per_s = " + std::to_string(l.mean) + ": must not exceed " + p +
                      "_upper_m_per_s = " + std::to_string(l.upper) + " (A_r <= A_o)");
}

}  // namespace

DayPeriod ParseDayPeriod(const std::string& name) {
  if (name == "day") return DayPeriod::kDay;
  if (name == "night") return DayPeriod::kNight;
  throw ConfigError("time of day '" + name + "': accepted values are day, night");
}

const char* DayPeriodName(DayPeriod p) { return p == DayPeriod::kDay ? "day" : "night"; }

void Validate(const Din41502Criteria& c, const std::string& where) {
  CheckPositive(c.cycle_time, where + ": cycle_s", "s");
  if (!(c.cycle_maximum_floor >= 0.0) || !std::isfinite(c.cycle_maximum_floor))
    throw ConfigError(where + ": cycle_maximum_floor_m_per_s = " + std::to_string(c.cycle_maximum_floor) +
                      ": outside the allowed range [0, inf) m/s");
  CheckPositive(c.day_assessment_time, where + ": day_assessment_time_s", "s");
  CheckPositive(c.night_assessment_time, where + ": night_assessment_time_s", "s");
  ValidateEntries(c.categories, where, "category", [](const Din41502Category& k, const std::string& key, std::size_t) {
    CheckLimits(k.day, key, "day");
    CheckLimits(k.night, key, "night");
  });
}

const Din41502Category& FindCategory(const Din41502Criteria& c, const std::string& name) {
  return FindEntry(c.categories, name, "DIN 4150-2: unknown category", "categories");
}

const Din41502Limits& LimitsOf(const Din41502Category& c, DayPeriod p) {
  return p == DayPeriod::kDay ? c.day : c.night;
}

double AssessmentTime(const Din41502Criteria& c, DayPeriod p) {
  return p == DayPeriod::kDay ? c.day_assessment_time : c.night_assessment_time;
}

std::vector<double> CycleMaxima(const Vec& kb_f, double dt, double cycle_length, double floor) {
  if (kb_f.size() == 0) throw ConfigError("CycleMaxima: empty KB_F history");
  CheckPositive(dt, "CycleMaxima: dt", "s");
  CheckPositive(cycle_length, "CycleMaxima: cycle", "s");
  std::vector<double> maxima;
  for (Eigen::Index j = 0; j < kb_f.size(); ++j) {
    // The cycle of t_j = j dt; a small tolerance keeps t_j = k T_c in cycle k.
    const auto cycle = static_cast<std::size_t>(std::floor(static_cast<double>(j) * dt / cycle_length + 1e-9));
    if (cycle >= maxima.size()) maxima.resize(cycle + 1, 0.0);
    maxima[cycle] = std::max(maxima[cycle], kb_f[j]);
  }
  for (double& m : maxima)
    if (m <= floor) m = 0.0;
  return maxima;
}

double KbFTr(const std::vector<double>& cycle_maxima, double num_passages, double cycle_length, double assessment_time) {
  if (!(num_passages >= 0.0) || !std::isfinite(num_passages))
    throw ConfigError("KB_FTr: number of passages " + std::to_string(num_passages) + " must be >= 0");
  CheckPositive(cycle_length, "KB_FTr: cycle", "s");
  CheckPositive(assessment_time, "KB_FTr: assessment time", "s");
  const double exposure = num_passages * static_cast<double>(cycle_maxima.size()) * cycle_length;
  if (exposure > assessment_time * (1.0 + 1e-12))
    throw ConfigError("KB_FTr: " + std::to_string(num_passages) + " passages of " +
                      std::to_string(cycle_maxima.size()) + " cycles of " + std::to_string(cycle_length) +
                      " s do not fit in the assessment time of " + std::to_string(assessment_time) + " s");
  double sum = 0.0;
  for (double m : cycle_maxima) sum += m * m;
  return std::sqrt(num_passages * cycle_length / assessment_time * sum);
}

Din41502Assessment AssessDin41502(double kb_fmax, double kb_ftr, const Din41502Limits& limits) {
  if (kb_fmax <= limits.lower) return {true, "KB_Fmax <= A_u"};
  if (kb_fmax > limits.upper) return {false, "KB_Fmax > A_o"};
  if (kb_ftr <= limits.mean) return {true, "KB_FTr <= A_r"};
  return {false, "KB_FTr > A_r"};
}

}  // namespace railvib::assessment
