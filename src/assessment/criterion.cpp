#include "railvib/assessment/criterion.hpp"

#include <cstdio>

#include "railvib/core/error.hpp"

namespace railvib::assessment {
namespace {

std::vector<std::string> SplitColon(const std::string& s) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : s) {
    if (c == ':') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

}  // namespace

Standard ParseStandard(const std::string& name) {
  if (name == "ns8176") return Standard::kNs8176;
  if (name == "din4150-2") return Standard::kDin41502;
  if (name == "din4150-3") return Standard::kDin41503;
  if (name == "fta") return Standard::kFta;
  throw ConfigError("standard '" + name + "': accepted values are ns8176, din4150-2, din4150-3, fta");
}

const char* StandardName(Standard s) {
  switch (s) {
    case Standard::kNs8176: return "ns8176";
    case Standard::kDin41502: return "din4150-2";
    case Standard::kDin41503: return "din4150-3";
    case Standard::kFta: return "fta";
  }
  return "?";
}

CriterionSpec ParseCriterion(const std::string& text, const CriteriaSet& criteria) {
  const auto parts = SplitColon(text);
  CriterionSpec s;
  s.text = text;
  try {
    s.standard = ParseStandard(parts[0]);
    const std::size_t want = (s.standard == Standard::kDin41502 || s.standard == Standard::kFta) ? 3 : 2;
    if (parts.size() != want) {
      static const char* const kForms[] = {"ns8176:CLASS", "din4150-2:CATEGORY:day|night", "din4150-3:BUILDING",
                                           "fta:CATEGORY:frequent|occasional|infrequent"};
      throw ConfigError(std::to_string(parts.size()) + " parts, the form is " +
                        kForms[static_cast<int>(s.standard)]);
    }
    s.category = parts[1];
    switch (s.standard) {
      case Standard::kNs8176: ClassLimit(criteria.ns8176, s.category); break;
      case Standard::kDin41502:
        FindCategory(criteria.din4150_2, s.category);
        s.period = ParseDayPeriod(parts[2]);
        break;
      case Standard::kDin41503: FindBuildingType(criteria.din4150_3, s.category); break;
      case Standard::kFta:
        FindCategory(criteria.fta, s.category);
        s.events = ParseEventFrequency(parts[2]);
        break;
    }
  } catch (const ConfigError& e) {
    throw ConfigError("criterion '" + text + "': " + e.what());
  }
  return s;
}

ReceiverMetrics MetricsOf(const Vec& v, double dt, const indicators::VibrationIndicators& ind,
                          const std::vector<double>& v_w_max_per_passage, const Din41502Criteria& din) {
  ReceiverMetrics m;
  m.ppv = ind.ppv;
  m.kb_fmax = ind.kb_fmax;
  m.vdb = ind.vdb;
  m.dominant_frequency = DominantFrequency(v, dt);
  m.kb_cycle_maxima = CycleMaxima(indicators::KbF(v, dt), dt, din.cycle_time, din.cycle_maximum_floor);
  m.weighted_velocity = StatisticalMaximumOf(v_w_max_per_passage);
  return m;
}

CriterionResult Evaluate(const CriterionSpec& spec, const CriteriaSet& criteria, const ReceiverMetrics& m,
                         double passages) {
  CriterionResult r;
  r.criterion = spec.text;
  r.standard = spec.standard;
  switch (spec.standard) {
    case Standard::kNs8176: {
      r.metric = "v_w95";
      r.value = m.weighted_velocity.v_w95;
      r.limit = ClassLimit(criteria.ns8176, spec.category);
      r.pass = r.value <= r.limit;
      r.vibration_class = VibrationClass(criteria.ns8176, r.value);
      r.reason = std::string("v_w95 ") + (r.pass ? "<=" : ">") + " class " + spec.category + " limit";
      r.source = criteria.ns8176.source;
      break;
    }
    case Standard::kDin41502: {
      const auto& din = criteria.din4150_2;
      r.metric = "KB_FTr";
      r.din_limits = LimitsOf(FindCategory(din, spec.category), spec.period);
      r.passages = passages;
      r.kb_ftr = KbFTr(m.kb_cycle_maxima, passages, din.cycle_time, AssessmentTime(din, spec.period));
      const auto a = AssessDin41502(m.kb_fmax, r.kb_ftr, r.din_limits);
      r.pass = a.met;
      r.reason = a.reason;
      r.source = din.source;
      // The value and limit that decided: KB_Fmax against A_u or A_o, or KB_FTr against A_r.
      if (a.reason.rfind("KB_Fmax <=", 0) == 0) {
        r.metric = "KB_Fmax";
        r.value = m.kb_fmax;
        r.limit = r.din_limits.lower;
      } else if (a.reason.rfind("KB_Fmax >", 0) == 0) {
        r.metric = "KB_Fmax";
        r.value = m.kb_fmax;
        r.limit = r.din_limits.upper;
      } else {
        r.value = r.kb_ftr;
        r.limit = r.din_limits.mean;
      }
      break;
    }
    case Standard::kDin41503: {
      const auto& t = FindBuildingType(criteria.din4150_3, spec.category);
      r.metric = "PPV";
      r.value = m.ppv;
      r.limit = GuidelineValue(t, criteria.din4150_3.interpolation, m.dominant_frequency);
      r.pass = r.value <= r.limit;
      char buf[96];
      std::snprintf(buf, sizeof buf, "PPV %s guideline at %.3g Hz", r.pass ? "<=" : ">", m.dominant_frequency);
      r.reason = buf;
      r.source = criteria.din4150_3.source;
      break;
    }
    case Standard::kFta: {
      r.metric = "L_v";
      r.in_vdb = true;
      r.value = m.vdb;
      r.limit = FtaLimit(FindCategory(criteria.fta, spec.category), spec.events);
      r.pass = r.value <= r.limit;
      r.reason = std::string("L_v ") + (r.pass ? "<=" : ">") + " " + EventFrequencyName(spec.events) +
                 "-event criterion";
      r.source = criteria.fta.source;
      break;
    }
  }
  return r;
}

}  // namespace railvib::assessment
