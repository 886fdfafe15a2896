// A criterion to assess a receiver against, and its evaluation (issue 19, metrics):
//
//   ns8176:CLASS                     v_w,95 against the upper limit of vibration class
//                                    CLASS (A-D); the class reached is reported too
//   din4150-2:CATEGORY:day|night     KB_Fmax / KB_FTr against A_u, A_o, A_r
//   din4150-3:BUILDING               PPV against the guideline value at the dominant
//                                    frequency (short-term, structural damage)
//   fta:CATEGORY:frequent|occasional|infrequent   L_v [VdB] against the FTA criterion
//
// The tables are a CriteriaSet (ns8176.hpp, din4150_2.hpp, din4150_3.hpp,
// fta_criteria.hpp), read from data files by io/criteria_loader.hpp. The metrics of
// a receiver are computed once (ReceiverMetrics) and every criterion evaluated on them.
#pragma once

#include <string>
#include <vector>

#include "railvib/assessment/din4150_2.hpp"
#include "railvib/assessment/din4150_3.hpp"
#include "railvib/assessment/fta_criteria.hpp"
#include "railvib/assessment/ns8176.hpp"
#include "railvib/core/indicators.hpp"
#include "railvib/core/types.hpp"

namespace railvib::assessment {

enum class Standard { kNs8176, kDin41502, kDin41503, kFta };
/// "ns8176" | "din4150-2" | "din4150-3" | "fta". @throws ConfigError listing them.
Standard ParseStandard(const std::string& name);
const char* StandardName(Standard s);

/// Every criterion table, each with its source.
struct CriteriaSet {
  Ns8176Criteria ns8176;
  Din41502Criteria din4150_2;
  Din41503Criteria din4150_3;
  FtaCriteria fta;
};

/// One criterion of the file comment, parsed and checked against the tables.
struct CriterionSpec {
  std::string text;      ///< as given, e.g. "din4150-2:residential:night"
  Standard standard{};
  std::string category;  ///< NS 8176 class, DIN 4150-2 category, DIN 4150-3 building type, FTA category
  DayPeriod period{};    ///< DIN 4150-2
  EventFrequency events{};  ///< FTA
};
/// @throws ConfigError naming the text, the part that is wrong and the accepted values.
CriterionSpec ParseCriterion(const std::string& text, const CriteriaSet& criteria);

/// What the criteria need of one receiver, computed once.
struct ReceiverMetrics {
  double ppv{};                    ///< [m/s] (vertical component)
  double dominant_frequency{};     ///< of the record (din4150_3.hpp) [Hz]
  double kb_fmax{};                ///< [m/s]
  std::vector<double> kb_cycle_maxima;  ///< KB_FTi of one passage [m/s]
  StatisticalMaximum weighted_velocity{};  ///< NS 8176 v_w over the passages [m/s]
  double vdb{};                    ///< L_v [VdB]
};
/// The metrics of one passage's record v(t_j), t_j = j dt, with its indicators
/// (core/indicators.hpp, for PPV, KB_Fmax and L_v), and v_w,max of every passage
/// (realisation) in `v_w_max_per_passage` (this record's among them).
ReceiverMetrics MetricsOf(const Vec& v, double dt, const indicators::VibrationIndicators& ind,
                          const std::vector<double>& v_w_max_per_passage, const Din41502Criteria& din);

/// The outcome of one criterion at one receiver. Values in m/s except FTA's in VdB.
struct CriterionResult {
  std::string criterion;  ///< CriterionSpec::text
  Standard standard{};
  std::string metric;     ///< "v_w95", "KB_FTr", "PPV", "L_v"
  bool in_vdb{};          ///< value and limit in VdB (FTA), else m/s
  double value{};         ///< the metric
  double limit{};         ///< the limit it is compared with
  bool pass{};
  std::string reason;     ///< e.g. "KB_Fmax <= A_u", "v_w95 <= class C limit"
  std::string source;     ///< the source of the criterion table (standard, edition, table)
  std::string vibration_class;  ///< NS 8176: the class reached ("" above D)
  double kb_ftr{};        ///< DIN 4150-2 [m/s]
  Din41502Limits din_limits{};  ///< DIN 4150-2 A_u, A_o, A_r [m/s]
  double passages{};      ///< DIN 4150-2: passages in the assessment time
};

/// Evaluates `spec` on `m`. @param passages the train's passages in the DIN 4150-2
/// assessment time (day 16 h or night 8 h); used by din4150-2 only.
/// @throws ConfigError if a DIN 4150-2 criterion has passages < 0 or too many to fit.
CriterionResult Evaluate(const CriterionSpec& spec, const CriteriaSet& criteria, const ReceiverMetrics& m,
                         double passages);

}  // namespace railvib::assessment
