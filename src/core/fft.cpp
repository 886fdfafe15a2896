#include "railvib/core/fft.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <fftw3.h>

#include "fftw_planner.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"

namespace railvib::fft {
namespace {

// The r2c and c2r plans of one size. Planned on scratch arrays with
// FFTW_UNALIGNED so that they may be executed on any arrays (new-array execute).
struct PlanPair {
  fftw_plan forward = nullptr;
  fftw_plan inverse = nullptr;
  ~PlanPair() {
    if (forward) fftw_destroy_plan(forward);
    if (inverse) fftw_destroy_plan(inverse);
  }
};

class PlanCache {
 public:
  const PlanPair& Get(std::size_t n) {
    std::lock_guard<std::mutex> lock(internal::FftwPlannerMutex());  // the map and FFTW's planner
    auto it = plans_.find(n);
    if (it != plans_.end()) return *it->second;
    auto pair = std::make_unique<PlanPair>();
    const int size = static_cast<int>(n);
    double* real = fftw_alloc_real(n);
    fftw_complex* cplx = fftw_alloc_complex(NumOneSidedBins(n));
    RAILVIB_DEMAND(real != nullptr && cplx != nullptr, "fftw_alloc failed");
    pair->forward = fftw_plan_dft_r2c_1d(size, real, cplx,
                                         FFTW_ESTIMATE | FFTW_UNALIGNED | FFTW_PRESERVE_INPUT);
    pair->inverse = fftw_plan_dft_c2r_1d(size, cplx, real,
                                         FFTW_ESTIMATE | FFTW_UNALIGNED | FFTW_DESTROY_INPUT);
    fftw_free(real);
    fftw_free(cplx);
    RAILVIB_DEMAND(pair->forward != nullptr && pair->inverse != nullptr,
                   "FFTW could not create a plan of size " + std::to_string(n));
    const PlanPair& ref = *pair;
    plans_.emplace(n, std::move(pair));
    return ref;
  }

 private:
  std::map<std::size_t, std::unique_ptr<PlanPair>> plans_;
};

PlanCache& Cache() {
  static PlanCache cache;
  return cache;
}

void CheckGrid(std::size_t n, double dt, const char* what) {
  if (n == 0) throw ConfigError(std::string(what) + ": empty series");
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw ConfigError(std::string(what) + ": series too long for FFTW's int sizes");
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw ConfigError(std::string(what) + ": sampling interval dt = " + std::to_string(dt) +
                      " s must be positive and finite");
}

}  // namespace

double FrequencyStep(std::size_t num_samples, double dt) {
  CheckGrid(num_samples, dt, "FrequencyStep");
  return 1.0 / (static_cast<double>(num_samples) * dt);
}

Vec OneSidedFrequencies(std::size_t num_samples, double dt) {
  const double df = FrequencyStep(num_samples, dt);
  const std::size_t m = NumOneSidedBins(num_samples);
  Vec f(static_cast<Eigen::Index>(m));
  for (std::size_t k = 0; k < m; ++k) f[static_cast<Eigen::Index>(k)] = static_cast<double>(k) * df;
  return f;
}

double OneSidedWeight(std::size_t k, std::size_t num_samples) {
  if (k == 0) return 1.0;
  if (num_samples % 2 == 0 && k == num_samples / 2) return 1.0;
  return 2.0;
}

std::size_t GoodFftSize(std::size_t n) {
  if (n <= 1) return 1;
  for (std::size_t m = n;; ++m) {
    std::size_t r = m;
    for (std::size_t p : {2u, 3u, 5u, 7u})
      while (r % p == 0) r /= p;
    if (r == 1) return m;
  }
}

OneSidedSpectrum ForwardFft(const Vec& x, double dt) {
  const std::size_t n = static_cast<std::size_t>(x.size());
  CheckGrid(n, dt, "ForwardFft");
  const PlanPair& plans = Cache().Get(n);
  OneSidedSpectrum s;
  s.num_samples = n;
  s.dt = dt;
  s.values.resize(static_cast<Eigen::Index>(NumOneSidedBins(n)));
  // r2c was planned with FFTW_PRESERVE_INPUT: the input is only read.
  fftw_execute_dft_r2c(plans.forward, const_cast<double*>(x.data()),
                       reinterpret_cast<fftw_complex*>(s.values.data()));
  s.values *= dt;
  return s;
}

Vec InverseFft(const OneSidedSpectrum& spectrum) {
  const std::size_t n = spectrum.num_samples;
  CheckGrid(n, spectrum.dt, "InverseFft");
  if (static_cast<std::size_t>(spectrum.values.size()) != NumOneSidedBins(n))
    throw ConfigError("InverseFft: spectrum has " + std::to_string(spectrum.values.size()) +
                      " bins, expected n/2 + 1 = " + std::to_string(NumOneSidedBins(n)) +
                      " for n = " + std::to_string(n));
  const PlanPair& plans = Cache().Get(n);
  CVec work = spectrum.values;  // c2r destroys its input
  work[0] = Complex(work[0].real(), 0.0);
  if (n % 2 == 0) {
    const auto last = work.size() - 1;
    work[last] = Complex(work[last].real(), 0.0);
  }
  Vec x(static_cast<Eigen::Index>(n));
  fftw_execute_dft_c2r(plans.inverse, reinterpret_cast<fftw_complex*>(work.data()), x.data());
  x *= spectrum.df();  // FFTW's c2r is unnormalised: x_j = df Σ X_k e^{+i...}
  return x;
}

double SpectrumEnergy(const OneSidedSpectrum& spectrum) {
  const std::size_t n = spectrum.num_samples;
  CheckGrid(n, spectrum.dt, "SpectrumEnergy");
  double sum = 0.0;
  for (Eigen::Index k = 0; k < spectrum.values.size(); ++k)
    sum += OneSidedWeight(static_cast<std::size_t>(k), n) * std::norm(spectrum.values[k]);
  return sum * spectrum.df();
}

CVec WindowTransform(const Vec& x, double t0, double dt, double window_begin, double window_end, double df,
                     std::size_t num_bins) {
  if (!(dt > 0.0) || !std::isfinite(dt) || !(df > 0.0) || !std::isfinite(df))
    throw ConfigError("WindowTransform: dt = " + std::to_string(dt) + " s and df = " + std::to_string(df) +
                      " Hz must be positive and finite");
  CVec out = CVec::Zero(static_cast<Eigen::Index>(num_bins));
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double t = t0 + static_cast<double>(j) * dt;
    const double weight = std::min(t + 0.5 * dt, window_end) - std::max(t - 0.5 * dt, window_begin);
    if (!(weight > 0.0)) continue;
    // e^{-i 2π k df t} by rotation in k: one complex product per bin.
    const Complex step = std::polar(1.0, -units::kTwoPi * df * t);
    Complex term(x[j] * weight, 0.0);
    for (Eigen::Index k = 0; k < out.size(); ++k) {
      out[k] += term;
      term *= step;
    }
  }
  return out;
}

}  // namespace railvib::fft
