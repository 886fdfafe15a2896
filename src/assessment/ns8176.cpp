#include "railvib/assessment/ns8176.hpp"

#include <cmath>

#include "railvib/assessment/named_entries.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/indicators.hpp"

namespace railvib::assessment {

void Validate(const Ns8176Criteria& c, const std::string& where) {
  ValidateEntries(c.classes, where, "class", [&](const Ns8176Class& k, const std::string& key, std::size_t i) {
    if (!(k.max_weighted_velocity > 0.0) || !std::isfinite(k.max_weighted_velocity))
      throw ConfigError(key + ".max_v_w95_m_per_s = " + std::to_string(k.max_weighted_velocity) +
                        ": outside the allowed range (0, inf) m/s");
    if (i > 0 && !(k.max_weighted_velocity > c.classes[i - 1].max_weighted_velocity))
      throw ConfigError(key + ".max_v_w95_m_per_s = " + std::to_string(k.max_weighted_velocity) +
                        ": must exceed the previous class's limit " +
                        std::to_string(c.classes[i - 1].max_weighted_velocity) + " m/s (classes best first)");
  });
}

Vec WeightedVelocityHistory(const Vec& v, double dt, double time_constant) {
  const Vec weighted = WeightVelocity(v, dt, WmWeighting());
  const Vec mean_square = indicators::FirstOrderLowPass(weighted.cwiseAbs2(), dt, time_constant, 0.0);
  return mean_square.cwiseMax(0.0).cwiseSqrt();
}

double MaxWeightedVelocity(const Vec& v, double dt) { return WeightedVelocityHistory(v, dt).maxCoeff(); }

StatisticalMaximum StatisticalMaximumOf(const std::vector<double>& per_passage) {
  if (per_passage.empty()) throw ConfigError("NS 8176 statistical maximum: no passages");
  StatisticalMaximum s;
  s.num_passages = static_cast<int>(per_passage.size());
  for (double x : per_passage) s.mean += x;
  s.mean /= static_cast<double>(per_passage.size());
  if (per_passage.size() > 1) {
    double var = 0.0;
    for (double x : per_passage) var += (x - s.mean) * (x - s.mean);
    s.std_dev = std::sqrt(var / static_cast<double>(per_passage.size() - 1));
  }
  s.v_w95 = s.mean + kNs8176SigmaFactor * s.std_dev;
  return s;
}

std::string VibrationClass(const Ns8176Criteria& c, double v_w95) {
  for (const auto& k : c.classes)
    if (v_w95 <= k.max_weighted_velocity) return k.name;
  return "";
}

double ClassLimit(const Ns8176Criteria& c, const std::string& name) {
  return FindEntry(c.classes, name, "NS 8176: unknown vibration class", "classes").max_weighted_velocity;
}

}  // namespace railvib::assessment
