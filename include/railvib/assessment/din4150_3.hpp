// DIN 4150-3, effects of vibration on structures: the guideline values of the peak
// component velocity at the foundation for short-term vibration, frequency dependent,
// by building type (the table of the criteria file: presets/criteria/din4150-3.toml).
//
// The guideline line of a building type is piecewise: given as points (f_k, v_k) in
// increasing frequency (1, 10, 50, 100 Hz in the standard), constant below the first
// point and above the last (the standard: above 100 Hz at least the 100 Hz value), and
// between points interpolated linearly in f ("linear") or in log f ("log-frequency"):
// which one the standard's figure means is stated in the criteria file.
//
// The frequency is the dominant frequency of the record: here the frequency of the
// largest |V(f)| of the velocity spectrum above kMinDominantHz. The standard asks for
// the largest of the three components; railvib's velocity is the vertical component
// only, which the report states.
#pragma once

#include <string>
#include <vector>

#include "railvib/core/types.hpp"

namespace railvib::assessment {

/// How the guideline line runs between its points.
enum class GuidelineInterpolation { kLinear, kLogFrequency };
/// "linear" | "log-frequency". @throws ConfigError listing them.
GuidelineInterpolation ParseGuidelineInterpolation(const std::string& name);

/// One point of a guideline line.
struct GuidelinePoint {
  double freq{};      ///< [Hz]
  double velocity{};  ///< guideline value of the peak component velocity [m/s]
};

/// One building type, e.g. "dwellings".
struct Din41503BuildingType {
  std::string name;
  std::string description;
  std::vector<GuidelinePoint> line;  ///< increasing frequency
};

struct Din41503Criteria {
  std::string source;
  GuidelineInterpolation interpolation{GuidelineInterpolation::kLinear};
  std::vector<Din41503BuildingType> building_types;
};
/// @throws ConfigError naming `where` and the key (building[i].freq_hz ...) if a line has
/// fewer than 2 points, a frequency or velocity is not positive and finite, or the
/// frequencies do not increase, or a name is empty or repeated.
void Validate(const Din41503Criteria& c, const std::string& where);
/// @throws ConfigError listing the building types.
const Din41503BuildingType& FindBuildingType(const Din41503Criteria& c, const std::string& name);

/// The guideline value at `freq` [Hz] (file comment) [m/s]. @pre freq > 0.
double GuidelineValue(const Din41503BuildingType& b, GuidelineInterpolation interpolation, double freq);

/// Lowest frequency of the dominant-frequency search [Hz] (the lower end of the
/// standard's frequency range; below it the mean of a finite record dominates).
inline constexpr double kMinDominantHz = 1.0;

/// The frequency of the largest |V(f)| at f >= kMinDominantHz of v(t_j), t_j = j dt
/// (zero-padded to at least kMinDominantHz^-1 * 4 s for resolution) [Hz].
/// @throws ConfigError on empty v, dt <= 0 or a Nyquist frequency below kMinDominantHz.
double DominantFrequency(const Vec& v, double dt);

}  // namespace railvib::assessment
