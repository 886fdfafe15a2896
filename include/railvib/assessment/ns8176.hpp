// NS 8176 (Norway), vibration in buildings from land-based transport: the weighted
// velocity v_w, its statistical maximum v_w,95 and the vibration class A-D.
//
//  v_w(t)  = sqrt((1/τ) ∫_0^t v_W²(ξ) e^{-(t-ξ)/τ} dξ), τ = 1 s ("slow" exponential
//            time weighting, ISO 8041), of the W_m-weighted velocity v_W
//            (frequency_weighting.hpp); v_w,max = max_t v_w(t) per passage.
//  v_w,95  = mean + 1.8 σ of v_w,max over passages (NS 8176:2005, the statistical
//            maximum value; the standard asks for at least 15 passages [M]). Here the
//            passages are the unevenness realisations of the screening: σ is the sample
//            standard deviation (n - 1), 0 for a single realisation (then v_w,95 is v_w,max
//            of that one passage, and the report says how many realisations are behind it).
//  class   = the first class of the table (ordered A, B, C, D) whose upper limit of
//            v_w,95 is not exceeded; none when v_w,95 is above the last class's limit.
// The class limits are data (presets/criteria/ns8176.toml, with the standard cited).
// railvib's velocity is the vertical free-field surface velocity: no building transfer.
#pragma once

#include <string>
#include <vector>

#include "railvib/assessment/frequency_weighting.hpp"
#include "railvib/core/types.hpp"

namespace railvib::assessment {

/// Time constant of the "slow" exponential time weighting (ISO 8041; NS 8176) [s].
inline constexpr double kSlowTimeConstant = 1.0;
/// Multiplier of σ in v_w,95 = mean + 1.8 σ (NS 8176:2005) [-].
inline constexpr double kNs8176SigmaFactor = 1.8;

/// One vibration class: its name and the upper limit of v_w,95.
struct Ns8176Class {
  std::string name;                 ///< "A" .. "D"
  double max_weighted_velocity{};   ///< upper limit of v_w,95 [m/s]
};

/// The class table of NS 8176, from a criteria file.
struct Ns8176Criteria {
  std::string source;               ///< the standard, edition and table the numbers are from
  std::vector<Ns8176Class> classes; ///< best (A) first, limits increasing
};
/// @throws ConfigError naming `where` and classes[i].key if a limit is not positive and
/// finite, the limits do not increase, a name is empty or repeated, or there is no class.
void Validate(const Ns8176Criteria& c, const std::string& where);

/// v_w(t) of the file comment on the record plus the weighting's padding [m/s].
/// @param v velocity [m/s]; @param dt [s]. @throws ConfigError on empty v or dt <= 0.
Vec WeightedVelocityHistory(const Vec& v, double dt, double time_constant = kSlowTimeConstant);

/// v_w,max = max_t v_w(t) [m/s].
double MaxWeightedVelocity(const Vec& v, double dt);

/// Statistics of v_w,max over passages.
struct StatisticalMaximum {
  int num_passages{};  ///< n
  double mean{};       ///< [m/s]
  double std_dev{};    ///< sample standard deviation (n - 1; 0 for n = 1) [m/s]
  double v_w95{};      ///< mean + 1.8 std_dev [m/s]
};
/// @throws ConfigError if `per_passage` is empty.
StatisticalMaximum StatisticalMaximumOf(const std::vector<double>& per_passage);

/// The class of v_w,95 (file comment), or "" when it is above every class.
std::string VibrationClass(const Ns8176Criteria& c, double v_w95);

/// The upper limit of class `name` [m/s]. @throws ConfigError listing the classes.
double ClassLimit(const Ns8176Criteria& c, const std::string& name);

}  // namespace railvib::assessment
