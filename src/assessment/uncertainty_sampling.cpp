#include "railvib/assessment/uncertainty_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "railvib/core/error.hpp"

namespace railvib::assessment {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Num(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

// "(lo, <rest>" (GCC 12 warns, falsely, of an overlapping memcpy in "(" + std::string).
std::string Interval(char open, double lo, const char* rest) {
  std::ostringstream s;
  s.precision(10);
  s << open << lo << ", " << rest;
  return s.str();
}

[[noreturn]] void Fail(const std::string& where, const Distribution& d, const std::string& field, double value,
                       const std::string& range) {
  throw ConfigError(where + ": distribution '" + DistributionKindName(d.kind) + "': '" + field + "' = " + Num(value) +
                    " is outside the allowed range " + range);
}

// The (log-)normal's location and scale in the space it is normal in.
struct NormalSpace {
  double mu, sigma;
};
NormalSpace NormalSpaceOf(const Distribution& d) {
  if (d.kind == DistributionKind::kNormal) return {d.mean, d.sd};
  const double s2 = std::log1p((d.sd / d.mean) * (d.sd / d.mean));
  return {std::log(d.mean) - 0.5 * s2, std::sqrt(s2)};
}

// The bounds in the normal space: ln for the lognormal (a lower bound <= 0 is no bound).
std::pair<double, double> NormalSpaceBounds(const Distribution& d) {
  if (d.kind == DistributionKind::kNormal) return {d.lower_bound, d.upper_bound};
  const double lo = d.lower_bound > 0.0 ? std::log(d.lower_bound) : -kInf;
  const double hi = d.upper_bound > 0.0 ? std::log(d.upper_bound) : -kInf;
  return {lo, hi};
}

// CDF of the normal-space variable at a bound (infinite bounds give 0 and 1 exactly).
double CdfAt(const NormalSpace& n, double x) {
  if (x == -kInf) return 0.0;
  if (x == kInf) return 1.0;
  if (n.sigma == 0.0) return x >= n.mu ? 1.0 : 0.0;
  return StandardNormalCdf((x - n.mu) / n.sigma);
}

// The discrete values inside the bounds, with their weights.
void RetainedDiscrete(const Distribution& d, std::vector<double>& values, std::vector<double>& weights) {
  values.clear();
  weights.clear();
  for (std::size_t k = 0; k < d.values.size(); ++k) {
    if (d.values[k] < d.lower_bound || d.values[k] > d.upper_bound) continue;
    values.push_back(d.values[k]);
    weights.push_back(d.weights.empty() ? 1.0 : d.weights[k]);
  }
}

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t CounterBits(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t h = SplitMix64(seed ^ 0x5241494c56494232ULL);  // "RAILVIB2"
  h = SplitMix64(h ^ a);
  h = SplitMix64(h ^ (b * 0xd1b54a32d192ed03ULL));
  return SplitMix64(h ^ (c * 0x8cb92ba72f3d8dd7ULL));
}

// Streams of CounterBits.
constexpr std::uint64_t kStreamVariate = 0;
constexpr std::uint64_t kStreamPermutation = 1;

}  // namespace

DistributionKind ParseDistributionKind(const std::string& name) {
  if (name == "normal") return DistributionKind::kNormal;
  if (name == "lognormal") return DistributionKind::kLognormal;
  if (name == "uniform") return DistributionKind::kUniform;
  if (name == "discrete") return DistributionKind::kDiscrete;
  if (name == "uniform_integer") return DistributionKind::kUniformInteger;
  throw ConfigError("distribution '" + name +
                    "' is not one of the accepted values: \"normal\", \"lognormal\", \"uniform\", \"discrete\", "
                    "\"uniform_integer\"");
}

const char* DistributionKindName(DistributionKind k) {
  switch (k) {
    case DistributionKind::kNormal: return "normal";
    case DistributionKind::kLognormal: return "lognormal";
    case DistributionKind::kUniform: return "uniform";
    case DistributionKind::kDiscrete: return "discrete";
    case DistributionKind::kUniformInteger: return "uniform_integer";
  }
  return "?";
}

void Validate(const Distribution& d, const std::string& where) {
  if (std::isnan(d.lower_bound)) Fail(where, d, "bounds[0]", d.lower_bound, "[-inf, inf]");
  if (std::isnan(d.upper_bound)) Fail(where, d, "bounds[1]", d.upper_bound, "[-inf, inf]");
  if (!(d.lower_bound < d.upper_bound))
    Fail(where, d, "bounds[1]", d.upper_bound, Interval('(', d.lower_bound, "inf]: above bounds[0]"));
  double retained = 1.0;
  switch (d.kind) {
    case DistributionKind::kNormal:
    case DistributionKind::kLognormal: {
      const bool log = d.kind == DistributionKind::kLognormal;
      if (!std::isfinite(d.mean) || (log && !(d.mean > 0.0)))
        Fail(where, d, "mean", d.mean, log ? "(0, inf): a lognormal variable is positive" : "(-inf, inf)");
      if (!std::isfinite(d.sd) || d.sd < 0.0 || (log && d.sd == 0.0))
        Fail(where, d, "sd", d.sd, log ? "(0, inf)" : "[0, inf)");
      if (log && !(d.upper_bound > 0.0))
        Fail(where, d, "bounds[1]", d.upper_bound, "(0, inf]: a lognormal variable is positive");
      const NormalSpace n = NormalSpaceOf(d);
      const auto [lo, hi] = NormalSpaceBounds(d);
      retained = CdfAt(n, hi) - CdfAt(n, lo);
      // A point mass (sd = 0) inside the bounds is kept whole.
      if (n.sigma == 0.0) retained = (d.mean >= d.lower_bound && d.mean <= d.upper_bound) ? 1.0 : 0.0;
      break;
    }
    case DistributionKind::kUniform:
    case DistributionKind::kUniformInteger: {
      const bool integer = d.kind == DistributionKind::kUniformInteger;
      if (!std::isfinite(d.low) || (integer && d.low != std::floor(d.low)))
        Fail(where, d, "low", d.low, integer ? "the integers" : "(-inf, inf)");
      if (!std::isfinite(d.high) || d.high < d.low || (integer && d.high != std::floor(d.high)))
        Fail(where, d, "high", d.high, Interval('[', d.low, integer ? "inf), an integer" : "inf)"));
      if (integer && (d.low < 0.0 || d.high > 9007199254740992.0))
        Fail(where, d, d.low < 0.0 ? "low" : "high", d.low < 0.0 ? d.low : d.high, "[0, 2^53]");
      const double lo = std::max(d.low, d.lower_bound), hi = std::min(d.high, d.upper_bound);
      retained = integer ? (std::floor(hi) >= std::ceil(lo) ? 1.0 : 0.0)
                 : d.high > d.low ? std::max(0.0, hi - lo) / (d.high - d.low)
                                  : (d.low >= d.lower_bound && d.low <= d.upper_bound ? 1.0 : 0.0);
      break;
    }
    case DistributionKind::kDiscrete: {
      if (d.values.empty()) throw ConfigError(where + ": distribution 'discrete': 'values' is empty: give at least one");
      if (!d.weights.empty() && d.weights.size() != d.values.size())
        throw ConfigError(where + ": distribution 'discrete': 'weights' has " + std::to_string(d.weights.size()) +
                          " entries, 'values' " + std::to_string(d.values.size()) + ": give one weight per value");
      for (std::size_t k = 0; k < d.values.size(); ++k)
        if (!std::isfinite(d.values[k])) Fail(where, d, "values[" + std::to_string(k) + "]", d.values[k], "(-inf, inf)");
      double total = 0.0;
      for (std::size_t k = 0; k < d.weights.size(); ++k) {
        if (!std::isfinite(d.weights[k]) || d.weights[k] < 0.0)
          Fail(where, d, "weights[" + std::to_string(k) + "]", d.weights[k], "[0, inf)");
        total += d.weights[k];
      }
      if (!d.weights.empty() && !(total > 0.0))
        throw ConfigError(where + ": distribution 'discrete': the weights sum to 0: give at least one positive weight");
      std::vector<double> v, w;
      RetainedDiscrete(d, v, w);
      const double kept = std::accumulate(w.begin(), w.end(), 0.0);
      retained = d.weights.empty() ? static_cast<double>(v.size()) / static_cast<double>(d.values.size())
                                   : kept / total;
      break;
    }
  }
  if (!(retained >= kMinRetainedProbability))
    throw ConfigError(where + ": bounds [" + Num(d.lower_bound) + ", " + Num(d.upper_bound) + "] keep a probability of " +
                      Num(retained) + " of the " + DistributionKindName(d.kind) +
                      " distribution: they exclude its support (at least " + Num(kMinRetainedProbability) +
                      " must lie inside)");
}

double StandardNormalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

double StandardNormalQuantile(double p) {
  // Acklam's algorithm (relative error 1.15e-9), then one Halley step.
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01,  -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  if (!(p > 0.0)) return -kInf;
  if (!(p < 1.0)) return kInf;
  constexpr double kLow = 0.02425;
  double x;
  if (p < kLow) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (p <= 1.0 - kLow) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2.0 * 3.14159265358979323846) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

double Quantile(const Distribution& d, double u) {
  switch (d.kind) {
    case DistributionKind::kNormal:
    case DistributionKind::kLognormal: {
      const NormalSpace n = NormalSpaceOf(d);
      double z;
      if (n.sigma == 0.0) {
        z = n.mu;
      } else {
        const auto [lo, hi] = NormalSpaceBounds(d);
        const double f_lo = CdfAt(n, lo), f_hi = CdfAt(n, hi);
        z = n.mu + n.sigma * StandardNormalQuantile(f_lo + u * (f_hi - f_lo));
        z = std::clamp(z, lo, hi);  // round-off at the bounds
      }
      const double x = d.kind == DistributionKind::kNormal ? z : std::exp(z);
      return std::clamp(x, d.lower_bound, d.upper_bound);
    }
    case DistributionKind::kUniform: {
      const double lo = std::max(d.low, d.lower_bound), hi = std::min(d.high, d.upper_bound);
      return std::clamp(lo + u * (hi - lo), lo, hi);
    }
    case DistributionKind::kUniformInteger: {
      const double lo = std::ceil(std::max(d.low, d.lower_bound)), hi = std::floor(std::min(d.high, d.upper_bound));
      return std::min(hi, lo + std::floor(u * (hi - lo + 1.0)));
    }
    case DistributionKind::kDiscrete: {
      std::vector<double> v, w;
      RetainedDiscrete(d, v, w);
      const double total = std::accumulate(w.begin(), w.end(), 0.0);
      double cumulative = 0.0;
      for (std::size_t k = 0; k < v.size(); ++k) {
        cumulative += w[k];
        if (u * total < cumulative) return v[k];
      }
      for (std::size_t k = v.size(); k-- > 0;)  // u * total rounded up to the total
        if (w[k] > 0.0) return v[k];
      return v.back();
    }
  }
  return 0.0;
}

namespace {

double StandardNormalPdf(double z) {
  if (!std::isfinite(z)) return 0.0;
  return std::exp(-0.5 * z * z) / std::sqrt(2.0 * 3.14159265358979323846);
}
// z φ(z), 0 at ±inf.
double ZPdf(double z) { return std::isfinite(z) ? z * StandardNormalPdf(z) : 0.0; }

}  // namespace

DistributionMoments Moments(const Distribution& d) {
  switch (d.kind) {
    case DistributionKind::kNormal:
    case DistributionKind::kLognormal: {
      const NormalSpace n = NormalSpaceOf(d);
      if (n.sigma == 0.0) return {d.mean, 0.0};
      const auto [lo, hi] = NormalSpaceBounds(d);
      const double alpha = lo == -kInf ? -kInf : (lo - n.mu) / n.sigma;
      const double beta = hi == kInf ? kInf : (hi - n.mu) / n.sigma;
      const double z = CdfAt(n, hi) - CdfAt(n, lo);
      if (d.kind == DistributionKind::kNormal) {
        const double r = (StandardNormalPdf(alpha) - StandardNormalPdf(beta)) / z;
        const double var = n.sigma * n.sigma * (1.0 + (ZPdf(alpha) - ZPdf(beta)) / z - r * r);
        return {n.mu + n.sigma * r, std::sqrt(std::max(0.0, var))};
      }
      auto moment = [&](double k) {
        const double p = StandardNormalCdf(beta - k * n.sigma) - StandardNormalCdf(alpha - k * n.sigma);
        return std::exp(k * n.mu + 0.5 * k * k * n.sigma * n.sigma) * p / z;
      };
      const double m1 = moment(1.0), m2 = moment(2.0);
      return {m1, std::sqrt(std::max(0.0, m2 - m1 * m1))};
    }
    case DistributionKind::kUniform: {
      const double lo = std::max(d.low, d.lower_bound), hi = std::min(d.high, d.upper_bound);
      return {0.5 * (lo + hi), (hi - lo) / std::sqrt(12.0)};
    }
    case DistributionKind::kUniformInteger: {
      const double lo = std::ceil(std::max(d.low, d.lower_bound)), hi = std::floor(std::min(d.high, d.upper_bound));
      const double m = hi - lo + 1.0;
      return {0.5 * (lo + hi), std::sqrt((m * m - 1.0) / 12.0)};
    }
    case DistributionKind::kDiscrete: {
      std::vector<double> v, w;
      RetainedDiscrete(d, v, w);
      const double total = std::accumulate(w.begin(), w.end(), 0.0);
      double mean = 0.0, var = 0.0;
      for (std::size_t k = 0; k < v.size(); ++k) mean += w[k] * v[k] / total;
      for (std::size_t k = 0; k < v.size(); ++k) var += w[k] * (v[k] - mean) * (v[k] - mean) / total;
      return {mean, std::sqrt(var)};
    }
  }
  return {};
}

SamplingMethod ParseSamplingMethod(const std::string& name) {
  if (name == "mc") return SamplingMethod::kMonteCarlo;
  if (name == "lhs") return SamplingMethod::kLatinHypercube;
  throw ConfigError("sampling method '" + name + "' is not one of the accepted values: mc (Monte Carlo), lhs (Latin hypercube)");
}

const char* SamplingMethodName(SamplingMethod m) { return m == SamplingMethod::kMonteCarlo ? "mc" : "lhs"; }

double CounterUniform(std::uint64_t seed, std::uint64_t sample, std::uint64_t input, std::uint64_t stream) {
  const std::uint64_t bits = CounterBits(seed, sample, input, stream) >> 11;
  return (static_cast<double>(bits) + 0.5) * 0x1.0p-53;
}

UnitDesign::UnitDesign(SamplingMethod method, std::size_t num_samples, std::size_t num_inputs, std::uint64_t seed)
    : method_(method), num_samples_(num_samples), num_inputs_(num_inputs), seed_(seed) {
  if (num_samples < 1) throw ConfigError("number of samples 0: give at least 1 sample");
  if (num_samples > 0xffffffffULL)
    throw ConfigError("number of samples " + std::to_string(num_samples) + ": at most 2^32 - 1");
  if (method != SamplingMethod::kLatinHypercube) return;
  permutations_.resize(num_inputs);
  for (std::size_t j = 0; j < num_inputs; ++j) {
    auto& p = permutations_[j];
    p.resize(num_samples);
    std::iota(p.begin(), p.end(), 0U);
    // Fisher-Yates from the top, each swap's index from its own counter: π_j depends on
    // (seed, j, N) only.
    for (std::size_t k = num_samples; k-- > 1;) {
      const std::uint64_t r = CounterBits(seed, k, j, kStreamPermutation);
      // Onto 0..k by the remainder: a bias of at most (k + 1) / 2^64 < 2^-32 for k < 2^32.
      const auto pick = static_cast<std::size_t>(r % (static_cast<std::uint64_t>(k) + 1));
      std::swap(p[k], p[pick]);
    }
  }
}

double UnitDesign::At(std::size_t sample, std::size_t input) const {
  const double u = CounterUniform(seed_, sample, input, kStreamVariate);
  if (method_ == SamplingMethod::kMonteCarlo) return u;
  // (π + u) / N rounds to 1 when u is within an ulp of 1: keep it inside (0, 1).
  const double v = (static_cast<double>(permutations_[input][sample]) + u) / static_cast<double>(num_samples_);
  return std::min(v, 1.0 - 0x1.0p-53);
}

std::size_t UnitDesign::Stratum(std::size_t sample, std::size_t input) const {
  if (method_ == SamplingMethod::kLatinHypercube) return permutations_[input][sample];
  return std::min(num_samples_ - 1, static_cast<std::size_t>(At(sample, input) * static_cast<double>(num_samples_)));
}

}  // namespace railvib::assessment
