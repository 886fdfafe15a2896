// DIN 4150-2 (1999-06), effects of vibration on people in buildings: the assessment of
// KB_Fmax and KB_FTr against the reference values A_u, A_o, A_r of a building (area)
// category, day or night.
//
// KB_F(t) and KB_Fmax are core/indicators.hpp (KB high-pass at 5.6 Hz, τ = 0.125 s).
//
// KB_FTr, the assessment value ("Beurteilungs-Schwingstärke"): the record is cut into
// cycles ("Takte") of T_c = 30 s; KB_FTi is the maximum of KB_F(t) within cycle i, and
// cycle maxima not above a floor (0.1 mm/s in the standard [M]) are set to zero. With
// the cycles of the assessment time T_r (day 06-22 h, 16 h; night 22-06 h, 8 h),
//   KB_FTm = sqrt((1/N) Σ_i KB_FTi²) over the N cycles of the exposure time T_e,
//   KB_FTr = KB_FTm sqrt(T_e / T_r) = sqrt((T_c / T_r) Σ_i KB_FTi²).
// For rail traffic the exposure is the passages of the period: a passage's record
// gives its cycle maxima (one cycle when the record is shorter than 30 s, as for a
// train passage of a few seconds), and n passages of the same train repeat them, so
//   KB_FTr = sqrt(n (T_c / T_r) Σ_{cycles of one passage} KB_FTi²).
// The cycles other than the passages' carry no vibration (no background). NOT modelled
// [gap]: the standard's surcharge for the rest periods of the day (Ruhezeiten) and its
// particular rules for rail traffic beyond this (the night-time A_o of rail traffic);
// the criteria file says so.
//
// Assessment (DIN 4150-2 section 6 [M]):
//   KB_Fmax <= A_u                     -> requirement met;
//   KB_Fmax >  A_o                     -> not met;
//   A_u < KB_Fmax <= A_o: KB_FTr <= A_r -> met, else not met.
// The reference values are inside the building; railvib's is the free-field vertical
// surface velocity (no building transfer).
#pragma once

#include <string>
#include <vector>

#include "railvib/core/types.hpp"

namespace railvib::assessment {

/// Time of day of the assessment.
enum class DayPeriod { kDay, kNight };
/// "day" | "night". @throws ConfigError listing them.
DayPeriod ParseDayPeriod(const std::string& name);
const char* DayPeriodName(DayPeriod p);

/// A_u, A_o, A_r of one category and period [m/s] (DIN gives them in mm/s).
struct Din41502Limits {
  double lower{};  ///< A_u [m/s]
  double upper{};  ///< A_o [m/s]
  double mean{};   ///< A_r, for KB_FTr [m/s]
};

/// One building (area) category, e.g. "residential".
struct Din41502Category {
  std::string name;
  std::string description;
  Din41502Limits day{}, night{};
};

/// The table of the standard, from a criteria file.
struct Din41502Criteria {
  std::string source;                        ///< standard, edition, table
  double cycle_time{30.0};                   ///< T_c [s]
  double cycle_maximum_floor{1e-4};          ///< KB_FTi at or below it count as 0 [m/s]
  double day_assessment_time{57600.0};       ///< T_r of the day (06-22 h) [s]
  double night_assessment_time{28800.0};     ///< T_r of the night (22-06 h) [s]
  std::vector<Din41502Category> categories;
};
/// @throws ConfigError naming `where` and the key (category[i].day_lower_m_per_s, ...) if
/// a value is not positive and finite, A_u > A_o, A_r > A_o, a name is empty or repeated.
void Validate(const Din41502Criteria& c, const std::string& where);
/// @throws ConfigError listing the categories.
const Din41502Category& FindCategory(const Din41502Criteria& c, const std::string& name);
const Din41502Limits& LimitsOf(const Din41502Category& c, DayPeriod p);
double AssessmentTime(const Din41502Criteria& c, DayPeriod p);

/// KB_FTi: the maximum of kb_f (KB_F(t_j), t_j = j dt) in each cycle [j T_c, (j+1) T_c),
/// values <= floor set to 0 [m/s]. @throws ConfigError on empty kb_f, dt or cycle <= 0.
std::vector<double> CycleMaxima(const Vec& kb_f, double dt, double cycle_length, double floor);

/// KB_FTr = sqrt(n (T_c / T_r) Σ KB_FTi²) (file comment) [m/s].
/// @param cycle_maxima of one passage [m/s]; @param num_passages n >= 0 in the period.
/// @throws ConfigError if n < 0, cycle_length or assessment_time <= 0, or the passages'
/// cycles do not fit in the assessment time.
double KbFTr(const std::vector<double>& cycle_maxima, double num_passages, double cycle_length, double assessment_time);

/// Outcome of the assessment.
struct Din41502Assessment {
  bool met{};          ///< requirement met
  std::string reason;  ///< "KB_Fmax <= A_u", "KB_Fmax > A_o", "KB_FTr <= A_r", "KB_FTr > A_r"
};
/// The decision rule of the file comment. @param kb_fmax, kb_ftr [m/s].
Din41502Assessment AssessDin41502(double kb_fmax, double kb_ftr, const Din41502Limits& limits);

}  // namespace railvib::assessment
