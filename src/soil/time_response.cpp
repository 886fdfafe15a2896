// Impulse and step responses of the soil surface by inverse FFT; see time_response.hpp.
#include "railvib/soil/time_response.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"

namespace railvib::soil {

SurfaceTimeResponse TimeResponseFromSpectra(std::span<const double> distances, const CMat& spectra,
                                            double df, const TimeResponseSettings& options) {
  const Eigen::Index nk = spectra.rows();
  if (nk < 2 || spectra.cols() != static_cast<Eigen::Index>(distances.size()))
    throw ConfigError("time response: need >= 2 frequencies and one spectrum column per distance");
  if (!(df > 0.0)) throw ConfigError("time response: df must be > 0 Hz");
  if (!(options.taper_fraction >= 0.0 && options.taper_fraction <= 1.0)) {
    std::ostringstream s;
    s << "time response: taper_fraction = " << options.taper_fraction
      << " is outside the allowed range [0, 1]";
    throw ConfigError(s.str());
  }
  const std::size_t k_max = static_cast<std::size_t>(nk - 1);
  const std::size_t n = 2 * k_max;
  const double dt = 1.0 / (static_cast<double>(n) * df);
  const double f_max = static_cast<double>(k_max) * df;
  const double f_taper = (1.0 - options.taper_fraction) * f_max;
  CVec weights(nk);
  for (Eigen::Index k = 0; k < nk; ++k) {
    const double f = static_cast<double>(k) * df;
    weights[k] = (f <= f_taper || options.taper_fraction == 0.0)
                     ? 1.0
                     : 0.5 * (1.0 + std::cos(std::numbers::pi * (f - f_taper) / (f_max - f_taper)));
  }
  SurfaceTimeResponse out;
  out.distances.assign(distances.begin(), distances.end());
  out.time = Vec::LinSpaced(static_cast<Eigen::Index>(n), 0.0, dt * static_cast<double>(n - 1));
  out.impulse.resize(static_cast<Eigen::Index>(n), spectra.cols());
  out.step.resize(static_cast<Eigen::Index>(n), spectra.cols());
  for (Eigen::Index j = 0; j < spectra.cols(); ++j) {
    fft::OneSidedSpectrum spec;
    spec.values = spectra.col(j).cwiseProduct(weights);
    spec.num_samples = n;
    spec.dt = dt;
    const Vec h = fft::InverseFft(spec);
    out.impulse.col(j) = h;
    double acc = 0.0;
    out.step(0, j) = 0.0;
    for (std::size_t i = 1; i < n; ++i) {
      acc += 0.5 * (h[static_cast<Eigen::Index>(i - 1)] + h[static_cast<Eigen::Index>(i)]) * dt;
      out.step(static_cast<Eigen::Index>(i), j) = acc;
    }
  }
  return out;
}

SurfaceTimeResponse SurfaceTimeResponses(const GreensFunction& g, std::span<const double> distances,
                                         double df, std::size_t num_freqs,
                                         const TimeResponseSettings& options) {
  CMat spectra(static_cast<Eigen::Index>(num_freqs), static_cast<Eigen::Index>(distances.size()));
  std::vector<Complex> row(distances.size());
  for (std::size_t k = 0; k < num_freqs; ++k) {
    g.Evaluate(2.0 * std::numbers::pi * df * static_cast<double>(k), distances, row);
    for (std::size_t j = 0; j < distances.size(); ++j)
      spectra(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(j)) = row[j];
  }
  return TimeResponseFromSpectra(distances, spectra, df, options);
}

SurfaceTimeResponse SurfaceTimeResponses(const GreensTable& table, std::span<const double> distances,
                                         const TimeResponseSettings& options) {
  const std::size_t nf = table.num_freqs();
  CMat spectra(static_cast<Eigen::Index>(nf), static_cast<Eigen::Index>(distances.size()));
  std::vector<Complex> row(distances.size());
  for (std::size_t k = 0; k < nf; ++k) {
    table.Evaluate(k, distances, row);
    for (std::size_t j = 0; j < distances.size(); ++j)
      spectra(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(j)) = row[j];
  }
  return TimeResponseFromSpectra(distances, spectra, table.grid().df, options);
}

}  // namespace railvib::soil
