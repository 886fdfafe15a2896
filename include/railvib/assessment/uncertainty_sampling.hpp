// Sampling of uncertain inputs for `railvib assess` (issue 19, uncertainty): the input
// distributions, their truncation, and Monte Carlo or Latin-hypercube designs whose every
// number is a pure function of (sample seed, sample index, input index).
//
// Distributions (x the input in its preset key's SI unit):
//   normal        N(mean, sd²)
//   lognormal     ln x ~ N(mu, s²) with the arithmetic mean and sd of x given:
//                 s² = ln(1 + (sd/mean)²), mu = ln(mean) - s²/2 (mean > 0)
//   uniform       U[low, high]
//   discrete      values v_k with weights w_k (default equal), P(x = v_k) = w_k / Σ w
//   uniform_integer  the integers low..high, equally likely (unevenness seeds)
// Optional bounds [lower, upper] truncate any of them: the distribution conditioned on
// lower <= x <= upper. Each draw is the inverse CDF of the truncated distribution at a
// unit variate u in (0, 1): x = F⁻¹(F(lower) + u (F(upper) - F(lower))). So the
// Latin-hypercube strata of u are strata of equal probability of x, truncated or not.
//
// Unit variates. u(i, j) for sample i and input j:
//   Monte Carlo:     u = U(seed, i, j)
//   Latin hypercube: u = (π_j(i) + U(seed, i, j)) / N, π_j a permutation of 0..N-1
//                    (Fisher-Yates on a stream of its own, from (seed, j) only)
// with U a counter-based generator: splitmix64 (Steele, Lea and Flood 2014) applied
// along the chain (seed, i, j, stream), its top 53 bits as (k + 1/2) 2^-53. No state is
// carried from one sample to the next, so a sample's inputs do not depend on the
// threads, the shards or which other samples are drawn: shard i/N of a study draws
// exactly the rows the whole study draws.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace railvib::assessment {

enum class DistributionKind { kNormal, kLognormal, kUniform, kDiscrete, kUniformInteger };
/// "normal" | "lognormal" | "uniform" | "discrete" | "uniform_integer".
/// @throws ConfigError listing the accepted names.
DistributionKind ParseDistributionKind(const std::string& name);
const char* DistributionKindName(DistributionKind k);

struct Distribution {
  DistributionKind kind{DistributionKind::kNormal};
  double mean{};                     ///< normal, lognormal: arithmetic mean [unit of x]
  double sd{};                       ///< normal, lognormal: standard deviation [unit of x]
  double low{};                      ///< uniform, uniform_integer: lower end [unit of x]
  double high{};                     ///< uniform, uniform_integer: upper end [unit of x]
  std::vector<double> values{};      ///< discrete: the values [unit of x]
  std::vector<double> weights{};     ///< discrete: their weights (empty: equal) [-]
  double lower_bound{-std::numeric_limits<double>::infinity()};  ///< truncation [unit of x]
  double upper_bound{std::numeric_limits<double>::infinity()};   ///< truncation [unit of x]
};

/// Smallest probability the truncation may keep: bounds that keep less exclude the
/// distribution's support (a draw would be all round-off) [-].
inline constexpr double kMinRetainedProbability = 1e-12;

/// Checks the parameters and the bounds. @param where names the input in messages,
/// e.g. "study.toml: input[2] (site:soil.half_space.young_modulus_Pa)".
/// @throws ConfigError naming `where`, the field, its value and the allowed range: sd < 0
/// (normal) or <= 0 (lognormal), lognormal mean <= 0, low > high, empty or non-finite
/// values, negative or all-zero weights, lower_bound >= upper_bound, or bounds keeping
/// less than kMinRetainedProbability of the distribution.
void Validate(const Distribution& d, const std::string& where);

/// x = F⁻¹ of the truncated distribution at u in (0, 1) (file comment), inside the bounds.
/// @pre Validate(d) passed.
double Quantile(const Distribution& d, double u);

/// The mean and standard deviation of a distribution after its truncation (exact):
///   normal on [a, b] (standardised α, β; Z = Φ(β) - Φ(α)):
///     mean = μ + σ (φ(α) - φ(β)) / Z,
///     var  = σ² [1 + (α φ(α) - β φ(β)) / Z - ((φ(α) - φ(β)) / Z)²];
///   lognormal (ln x ~ N(μ, s²)) on [a, b]: E[x^k] = exp(k μ + k² s²/2)
///     (Φ(β - k s) - Φ(α - k s)) / Z for k = 1, 2, α and β standardised in ln x;
///   uniform on [max(low, lower), min(high, upper)]: the midpoint, width/√12;
///   uniform_integer on the m integers a..b kept: (a + b)/2, sd √((m² - 1)/12);
///   discrete: the weighted mean and sd of the values kept.
/// The first-order estimate of `railvib assess` expands about this mean with this sd.
/// @pre Validate(d) passed.
struct DistributionMoments {
  double mean{};     ///< [unit of x]
  double std_dev{};  ///< [unit of x]
};
DistributionMoments Moments(const Distribution& d);

/// The standard normal CDF Φ(z) and its inverse Φ⁻¹(p), p in (0, 1) (Acklam's rational
/// approximation refined by one Halley step on erfc: ~1e-15 relative).
double StandardNormalCdf(double z);
double StandardNormalQuantile(double p);

enum class SamplingMethod { kMonteCarlo, kLatinHypercube };
/// "mc" | "lhs". @throws ConfigError listing them.
SamplingMethod ParseSamplingMethod(const std::string& name);
const char* SamplingMethodName(SamplingMethod m);

/// The counter-based unit variate U(seed, sample, input, stream) in (0, 1) (file comment).
double CounterUniform(std::uint64_t seed, std::uint64_t sample, std::uint64_t input, std::uint64_t stream);

/// The unit variates u(i, j) of a design of N samples (file comment).
class UnitDesign {
 public:
  /// @throws ConfigError if num_samples < 1.
  UnitDesign(SamplingMethod method, std::size_t num_samples, std::size_t num_inputs, std::uint64_t seed);
  /// u(i, j) in (0, 1). @pre i < num_samples, j < num_inputs.
  double At(std::size_t sample, std::size_t input) const;
  /// The stratum π_j(i) of sample i (Latin hypercube; Monte Carlo: floor(N u)).
  std::size_t Stratum(std::size_t sample, std::size_t input) const;
  std::size_t num_samples() const { return num_samples_; }
  std::size_t num_inputs() const { return num_inputs_; }

 private:
  SamplingMethod method_;
  std::size_t num_samples_, num_inputs_;
  std::uint64_t seed_;
  std::vector<std::vector<std::uint32_t>> permutations_;  ///< π_j (Latin hypercube)
};

}  // namespace railvib::assessment
