#include "railvib/assessment/din4150_3.hpp"

#include <cmath>

#include "railvib/assessment/named_entries.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"

namespace railvib::assessment {

GuidelineInterpolation ParseGuidelineInterpolation(const std::string& name) {
  if (name == "linear") return GuidelineInterpolation::kLinear;
  if (name == "log-frequency") return GuidelineInterpolation::kLogFrequency;
  throw ConfigError("interpolation '" + name + "': accepted values are linear, log-frequency");
}

void Validate(const Din41503Criteria& c, const std::string& where) {
  ValidateEntries(c.building_types, where, "building",
                  [](const Din41503BuildingType& b, const std::string& key, std::size_t) {
    if (b.line.size() < 2)
      throw ConfigError(key + ".freq_hz: " + std::to_string(b.line.size()) + " points, at least 2 needed");
    for (std::size_t k = 0; k < b.line.size(); ++k) {
      const auto& p = b.line[k];
      // Built by appends: GCC 12's -Wrestrict misfires on "[" + std::to_string(k) + ...
      std::string at("[");
      at.append(std::to_string(k)).append("] = ");
      if (!(p.freq > 0.0) || !std::isfinite(p.freq))
        throw ConfigError(key + ".freq_hz" + at + std::to_string(p.freq) + ": outside the allowed range (0, inf) Hz");
      if (!(p.velocity > 0.0) || !std::isfinite(p.velocity))
        throw ConfigError(key + ".guideline_m_per_s" + at + std::to_string(p.velocity) +
                          ": outside the allowed range (0, inf) m/s");
      if (k > 0 && !(p.freq > b.line[k - 1].freq))
        throw ConfigError(key + ".freq_hz" + at + std::to_string(p.freq) + ": frequencies must increase");
    }
  });
}

const Din41503BuildingType& FindBuildingType(const Din41503Criteria& c, const std::string& name) {
  return FindEntry(c.building_types, name, "DIN 4150-3: unknown building type", "types");
}

double GuidelineValue(const Din41503BuildingType& b, GuidelineInterpolation interpolation, double freq) {
  const auto& l = b.line;
  if (freq <= l.front().freq) return l.front().velocity;
  if (freq >= l.back().freq) return l.back().velocity;
  std::size_t k = 1;
  while (l[k].freq < freq) ++k;
  const auto& a = l[k - 1];
  const auto& c = l[k];
  const double t = interpolation == GuidelineInterpolation::kLinear
                       ? (freq - a.freq) / (c.freq - a.freq)
                       : std::log(freq / a.freq) / std::log(c.freq / a.freq);
  return a.velocity + t * (c.velocity - a.velocity);
}

double DominantFrequency(const Vec& v, double dt) {
  if (v.size() == 0) throw ConfigError("DominantFrequency: empty velocity history");
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw ConfigError("DominantFrequency: dt = " + std::to_string(dt) + " must be positive and finite");
  if (0.5 / dt < kMinDominantHz)
    throw ConfigError("DominantFrequency: the Nyquist frequency " + std::to_string(0.5 / dt) + " Hz is below " +
                      std::to_string(kMinDominantHz) + " Hz");
  // Frequency resolution: at least 4 bins per kMinDominantHz (a record of >= 4 s).
  constexpr double kMinRecordSeconds = 4.0;
  const auto min_n = static_cast<std::size_t>(std::ceil(kMinRecordSeconds / (kMinDominantHz * dt)));
  const std::size_t n = fft::GoodFftSize(std::max(static_cast<std::size_t>(v.size()), min_n));
  Vec x = Vec::Zero(static_cast<Eigen::Index>(n));
  x.head(v.size()) = v;
  const fft::OneSidedSpectrum s = fft::ForwardFft(x, dt);
  double best = -1.0, best_hz = kMinDominantHz;
  for (Eigen::Index k = 0; k < s.values.size(); ++k) {
    const double f = s.frequency(static_cast<std::size_t>(k));
    if (f < kMinDominantHz * (1.0 - 1e-12)) continue;
    const double a = std::abs(s.values(k));
    if (a > best) {
      best = a;
      best_hz = f;
    }
  }
  return best_hz;
}

}  // namespace railvib::assessment
