#include "railvib/core/indicators.hpp"

#include <cmath>
#include <string>

#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"

namespace railvib::indicators {
namespace {

void CheckSeries(const Vec& v, const char* what) {
  if (v.size() == 0) throw ConfigError(std::string(what) + ": empty velocity history");
}

void CheckPositive(double x, const char* name, const char* what) {
  if (!(x > 0.0) || !std::isfinite(x))
    throw ConfigError(std::string(what) + ": " + name + " = " + std::to_string(x) +
                      " must be positive and finite");
}

}  // namespace

double PeakParticleVelocity(const Vec& v) {
  CheckSeries(v, "PeakParticleVelocity");
  return v.cwiseAbs().maxCoeff();
}

double Rms(const Vec& v) {
  CheckSeries(v, "Rms");
  return std::sqrt(v.squaredNorm() / static_cast<double>(v.size()));
}

Vec RunningRms(const Vec& v, double dt, double window) {
  CheckSeries(v, "RunningRms");
  CheckPositive(dt, "dt", "RunningRms");
  CheckPositive(window, "window", "RunningRms");
  const Eigen::Index n = v.size();
  const auto m = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::llround(window / dt)));
  // Sliding sum of v² over the last m samples, in long double so that the
  // subtraction of the sample leaving the window does not lose the small values.
  Vec r(n);
  long double sum = 0.0L;
  for (Eigen::Index j = 0; j < n; ++j) {
    sum += static_cast<long double>(v[j]) * v[j];
    if (j >= m) sum -= static_cast<long double>(v[j - m]) * v[j - m];
    if (sum < 0.0L) sum = 0.0L;
    r[j] = std::sqrt(static_cast<double>(sum) * dt / window);
  }
  return r;
}

double MaxRunningRms(const Vec& v, double dt, double window) {
  return RunningRms(v, dt, window).maxCoeff();
}

double VelocityLevelVdB(double v_rms) { return units::Decibel(v_rms, units::kVelocityRefVdB); }

double VelocityLevelDbIso1683(double v_rms) {
  return units::Decibel(v_rms, units::kVelocityRefIso1683);
}

double KbWeightingMagnitude(double freq) {
  if (freq <= 0.0) return 0.0;
  const double r = kKbCornerHz / freq;
  return 1.0 / std::sqrt(1.0 + r * r);
}

Vec FirstOrderLowPass(const Vec& u, double dt, double time_constant, double y0) {
  CheckPositive(dt, "dt", "FirstOrderLowPass");
  CheckPositive(time_constant, "time constant", "FirstOrderLowPass");
  const Eigen::Index n = u.size();
  Vec y(n);
  if (n == 0) return y;
  const double a = dt / time_constant;
  const double decay = std::exp(-a);
  const double one_minus_decay = -std::expm1(-a);
  // 1 - (1 - e^{-a})/a, by its series for small a to avoid cancellation.
  const double ramp_gain =
      a < 1e-4 ? a / 2.0 - a * a / 6.0 + a * a * a / 24.0 : 1.0 - one_minus_decay / a;
  y[0] = y0;
  for (Eigen::Index j = 0; j + 1 < n; ++j)
    y[j + 1] = decay * y[j] + one_minus_decay * u[j] + ramp_gain * (u[j + 1] - u[j]);
  return y;
}

Vec KbWeightedVelocity(const Vec& v, double dt) {
  CheckSeries(v, "KbWeightedVelocity");
  const double time_constant = 1.0 / units::HzToRadPerS(kKbCornerHz);
  // KB = v - x, x the first-order low-pass of v at rest (x_0 = 0).
  return v - FirstOrderLowPass(v, dt, time_constant, 0.0);
}

Vec KbF(const Vec& v, double dt, double time_constant) {
  CheckSeries(v, "KbF");
  const Vec kb = KbWeightedVelocity(v, dt);
  const Vec mean_square = FirstOrderLowPass(kb.cwiseAbs2(), dt, time_constant, 0.0);
  return mean_square.cwiseMax(0.0).cwiseSqrt();
}

double KbFmax(const Vec& v, double dt) { return KbF(v, dt).maxCoeff(); }

double PNorm(const Vec& v, double p) {
  if (v.size() == 0) throw ConfigError("p-norm of an empty signal");
  if (!(p >= 1.0)) throw ConfigError("p-norm: p = " + std::to_string(p) + " must be >= 1");
  const double peak = v.cwiseAbs().maxCoeff();
  if (peak == 0.0) return 0.0;
  double sum = 0.0;
  const double inv_peak = 1.0 / peak;
  constexpr double kMaxIntegerPower = 64.0;
  const int ip = p <= kMaxIntegerPower ? static_cast<int>(p) : 0;
  if (ip > 0 && p == ip) {
    // Integer p (the default 12): x^p by binary powering, ~10x faster than std::pow
    // (the objective evaluates it on every sample of every receiver); the same value
    // to a few ulp.
    for (Eigen::Index j = 0; j < v.size(); ++j) {
      double x = std::abs(v[j]) * inv_peak, y = 1.0;
      for (int e = ip; e > 0; e >>= 1) {
        if (e & 1) y *= x;
        x *= x;
      }
      sum += y;
    }
  } else {
    for (Eigen::Index j = 0; j < v.size(); ++j) sum += std::pow(std::abs(v[j]) * inv_peak, p);
  }
  return peak * std::pow(sum / static_cast<double>(v.size()), 1.0 / p);
}

BandMaximum MaxOverBands(const Vec& band_values, const std::vector<bands::ThirdOctaveBand>& bands,
                         double lowest_nominal, double highest_nominal) {
  if (static_cast<std::size_t>(band_values.size()) != bands.size())
    throw ConfigError("MaxOverBands: " + std::to_string(band_values.size()) + " values for " +
                      std::to_string(bands.size()) + " bands");
  constexpr double kNominalTolerance = 1e-6;  // relative, as bands::ThirdOctaveIndexOfNominal
  BandMaximum m;
  for (std::size_t b = 0; b < bands.size(); ++b) {
    const double f = bands[b].nominal;
    if (f < lowest_nominal * (1.0 - kNominalTolerance) || f > highest_nominal * (1.0 + kNominalTolerance))
      continue;
    const double x = band_values(static_cast<Eigen::Index>(b));
    if (m.band < 0 || x > m.value) {
      m.value = x;
      m.nominal = f;
      m.band = static_cast<int>(b);
    }
  }
  if (m.band < 0)
    throw ConfigError("no one-third octave band with its centre in [" + std::to_string(lowest_nominal) + ", " +
                      std::to_string(highest_nominal) + "] Hz");
  return m;
}

VibrationIndicators ComputeVibrationIndicators(const Vec& v, double dt) {
  CheckSeries(v, "ComputeVibrationIndicators");
  CheckPositive(dt, "dt", "ComputeVibrationIndicators");
  VibrationIndicators ind;
  ind.ppv = PeakParticleVelocity(v);
  ind.rms = Rms(v);
  ind.max_running_rms = MaxRunningRms(v, dt);
  ind.vdb = VelocityLevelVdB(ind.max_running_rms);
  ind.db_iso1683 = VelocityLevelDbIso1683(ind.max_running_rms);
  ind.kb_fmax = KbFmax(v, dt);
  return ind;
}

}  // namespace railvib::indicators
