#include "railvib/screening/passage_spectrum.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"

namespace railvib::screening {
namespace {

void CheckPositive(double x, const char* name) {
  if (!(x > 0.0) || !std::isfinite(x)) {
    std::ostringstream s;
    s << "passage spectrum: " << name << " = " << x << " must be positive and finite";
    throw ConfigError(s.str());
  }
}

}  // namespace

double PassageFrequencyHz(double speed, double length) {
  CheckPositive(speed, "speed [m/s]");
  CheckPositive(length, "length [m]");
  return speed / length;
}

PassageFrequencies ComputePassageFrequencies(double speed, double axle_spacing,
                                             double bogie_distance, double carriage_length,
                                             double sleeper_spacing) {
  PassageFrequencies f;
  f.axle = PassageFrequencyHz(speed, axle_spacing);
  f.bogie = PassageFrequencyHz(speed, bogie_distance);
  f.carriage = PassageFrequencyHz(speed, carriage_length);
  f.sleeper = PassageFrequencyHz(speed, sleeper_spacing);
  return f;
}

double WheelbaseZeroHz(double speed, double axle_spacing, int order) {
  if (order < 0) throw ConfigError("WheelbaseZeroHz: order must be >= 0");
  return (2.0 * order + 1.0) * PassageFrequencyHz(speed, axle_spacing) / 2.0;
}

CVec AxleCombSpectrum(const std::vector<double>& axle_positions,
                      const std::vector<double>& axle_loads, double speed, const Vec& freq) {
  if (axle_positions.empty()) throw ConfigError("passage spectrum: the train has no axles");
  if (axle_positions.size() != axle_loads.size())
    throw ConfigError("passage spectrum: " + std::to_string(axle_positions.size()) +
                      " axle positions but " + std::to_string(axle_loads.size()) + " loads");
  CheckPositive(speed, "speed [m/s]");
  CVec s = CVec::Zero(freq.size());
  for (std::size_t k = 0; k < axle_positions.size(); ++k) {
    const double delay = axle_positions[k] / speed;  // t_k [s]
    for (Eigen::Index j = 0; j < freq.size(); ++j)
      s[j] += axle_loads[k] * std::polar(1.0, -units::kTwoPi * freq[j] * delay);
  }
  return s;
}

CVec AxleSequenceSpectrum(const std::vector<double>& axle_positions, double speed,
                          const Vec& freq) {
  return AxleCombSpectrum(axle_positions, std::vector<double>(axle_positions.size(), 1.0), speed,
                          freq);
}

}  // namespace railvib::screening
