#include "railvib/timedomain/ground_response.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <thread>

#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/core/format.hpp"
#include "railvib/core/parallel.hpp"
#include "railvib/soil/static_moving_load.hpp"
#include "railvib/track/floquet_bay.hpp"

namespace railvib::timedomain {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;



/// Frequency grid of the output: n samples at the record interval, df = 1/(n dt).
std::size_t ChooseSize(const TrainTrackResult& run, const GroundSettings& gs, std::size_t lead_samples, double& df) {
  const std::size_t n_min = lead_samples + run.num_records() +
                            static_cast<std::size_t>(std::ceil(gs.padding_time / run.record_dt));
  if (gs.df > 0.0) {
    const double len = 1.0 / (gs.df * run.record_dt);
    const auto nn = static_cast<std::size_t>(std::llround(len));
    if (nn >= n_min && std::abs(len - static_cast<double>(nn)) < 1e-6 * len) {
      df = gs.df;
      return nn;
    }
  }
  const std::size_t n = fft::GoodFftSize(n_min);
  df = 1.0 / (static_cast<double>(n) * run.record_dt);
  return n;
}

}  // namespace

soil::TrackSection DynamicSection(const TrainTrackResult& run, const GroundSettings& gs) {
  soil::TrackSection s;
  s.half_length = 0.5 * run.flexible_length;
  s.clearance = gs.window_clearance;
  s.taper = gs.window_taper;
  // A short section keeps the window's proportions: clearance and taper take at most
  // kMaxWindowShare of the half length.
  constexpr double kMaxWindowShare = 0.6;
  const double used = s.clearance + s.taper;
  if (used > kMaxWindowShare * s.half_length) {
    const double scale = kMaxWindowShare * s.half_length / used;
    s.clearance *= scale;
    s.taper *= scale;
  }
  return s;
}

namespace {

void CheckGroundInputs(const soil::TrackFootprint& footprint, const TrainTrackResult& run,
                       const std::vector<double>& distances, const GroundSettings& gs) {
  if (distances.empty()) throw ConfigError("ground response: no receiver distances");
  for (double d : distances)
    if (!(d >= soil::MinReceiverDistance(footprint)))
      throw ConfigError("ground response: distance " + GeneralNumber(d) + " m is below the smallest allowed, " +
                        GeneralNumber(soil::MinReceiverDistance(footprint)) + " m");
  ValidateBounds(gs, "ground");  // each field against its bound in Serialize, naming its key
  if (run.num_records() < 2) throw ConfigError("ground response: the run recorded fewer than 2 samples");
}

// What every receiver's response is built from: the record grid, the steady
// quasi-static part (the comb of the static wheel loads and Phi(omega/v) of the periodic
// track) and the run's dynamic ballast forces at the sleepers of the flexible section.
struct GroundSources {
  std::size_t n = 0, bins = 0, lead_samples = 0;
  CVec to_t0;                 // e^{i omega t0}: spectra with time origin t = 0 -> record origin t0
  CVec comb, phi;             // sum_w P_w e^{-i omega a_w / v}; ballast force per unit load at omega/v
  std::vector<double> xs;     // the flexible section's sleepers [m]
  std::vector<CVec> dforce;   // w_s dF_s(f_k), record origin t0
};

// omega_k = 2 pi f_k of the result's grid [rad/s].
double Omega(const GroundResult& out, std::size_t k) { return kTwoPi * out.freq[k]; }

// The steady quasi-static part: comb of the static wheel loads and Phi(omega/v).
void QuasiStaticPart(const site::SiteParams& site, const TrainTrackResult& run, const GroundResult& out,
                     GroundSources& src) {
  const double v = run.speed;
  const auto nb = static_cast<Eigen::Index>(src.bins);
  track::TrackParams tp = site.track;
  tp.elements_per_bay = run.elements_per_bay;
  const track::FloquetBay bay(tp);
  src.comb = CVec::Zero(nb);
  src.phi = CVec::Zero(nb);
  for (std::size_t k = 1; k < src.bins; ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    for (std::size_t w = 0; w < run.wheel_offset.size(); ++w)
      src.comb(i) += run.static_wheel_load[w] * std::polar(1.0, -Omega(out, k) * run.wheel_offset[w] / v);
    src.phi(i) = bay.Solve(Omega(out, k) / v, Omega(out, k), v).ballast_force;
  }
}

// The run's dynamic part at the sleepers of the flexible section: each sleeper's
// recorded ballast force less the quasi-static part, undone of the recording's boxcar.
void DynamicPart(const TrainTrackResult& run, const GroundSettings& gs, const GroundResult& out, GroundSources& src) {
  const double v = run.speed;
  const auto nb = static_cast<Eigen::Index>(src.bins);
  const soil::TrackSection section = DynamicSection(run, gs);
  std::vector<int> sleepers;
  std::vector<double> weights;
  for (int s = 0; s < static_cast<int>(run.sleeper_x.size()); ++s) {
    const double w = section.Weight(run.sleeper_x[s]);
    if (w <= 0.0) continue;
    sleepers.push_back(s);
    src.xs.push_back(run.sleeper_x[s]);
    weights.push_back(w);
  }
  // Boxcar of the recording: H(f) = (1/D) sum_m e^{-i 2 pi f m dt}.
  CVec h_box(nb);
  const auto d_box = static_cast<int>(run.decimation);
  for (std::size_t k = 0; k < src.bins; ++k) {
    Complex acc(0.0, 0.0);
    for (int m = 0; m < d_box; ++m) acc += std::polar(1.0, -Omega(out, k) * m * run.dt);
    h_box(static_cast<Eigen::Index>(k)) = acc / static_cast<double>(d_box);
  }
  const std::size_t num_records = run.num_records();
  src.dforce.assign(sleepers.size(), CVec());
  ParallelFor(static_cast<int>(sleepers.size()), static_cast<int>(gs.num_threads ? gs.num_threads : 2), [&](int i) {
    Vec series = Vec::Zero(static_cast<Eigen::Index>(src.n));
    series.segment(static_cast<Eigen::Index>(src.lead_samples), static_cast<Eigen::Index>(num_records)) =
        run.ballast_force.col(sleepers[static_cast<std::size_t>(i)]);
    const auto spec = fft::ForwardFft(series, run.record_dt);
    CVec f = spec.values.head(nb).cwiseQuotient(h_box);
    const double x = src.xs[static_cast<std::size_t>(i)];
    for (std::size_t k = 0; k < src.bins; ++k) {
      const auto j = static_cast<Eigen::Index>(k);
      f(j) -= src.comb(j) * src.phi(j) * std::polar(1.0, -Omega(out, k) * x / v) * src.to_t0(j);
    }
    src.dforce[static_cast<std::size_t>(i)] = weights[static_cast<std::size_t>(i)] * f;
  });
}

// One receiver: the dynamic sleeper forces through the ground transfer, the quasi-static
// line on the infinite track, the static field in closed form (taken out of the spectrum
// before the inverse FFT and added back sample by sample), and the indicators.
GroundReceiver ReceiverResponse(double d, const TrainTrackResult& run, const soil::TrackFootprint& footprint,
                                const soil::GroundTransfer& ground, const soil::StaticMovingLoad& qs,
                                const GroundSources& src, const GroundResult& out, int threads) {
  const double v = run.speed;
  const auto nb = static_cast<Eigen::Index>(src.bins);
  const double y_near = d - 0.5 * footprint.track_gauge, y_far = d + 0.5 * footprint.track_gauge;
  CVec full = CVec::Zero(nb), dyn = CVec::Zero(nb), rest = CVec::Zero(nb);
  ParallelFor(static_cast<int>(src.bins) - 1, threads, [&](int km1) {
    const std::size_t k = static_cast<std::size_t>(km1) + 1;
    const auto j = static_cast<Eigen::Index>(k);
    const double omega = Omega(out, k);
    std::vector<Complex> g(src.xs.size());
    ground.SleeperGreens(k, d, src.xs, g);
    Complex acc(0.0, 0.0);
    for (std::size_t s = 0; s < src.xs.size(); ++s) acc += src.dforce[s](j) * g[s];
    const Complex iw(0.0, omega);
    const Complex quasi = src.comb(j) * src.phi(j) * ground.Floquet(k, d, omega / v) * src.to_t0(j);
    const Complex reference =
        src.comb(j) * (qs.DisplacementSpectrum(v, y_near, omega) + qs.DisplacementSpectrum(v, y_far, omega)) * src.to_t0(j);
    dyn(j) = iw * acc;
    full(j) = iw * (acc + quasi);
    rest(j) = iw * (acc + quasi - reference);
  });
  fft::OneSidedSpectrum v_spec;
  v_spec.num_samples = src.n;
  v_spec.dt = run.record_dt;
  v_spec.values = CVec::Zero(static_cast<Eigen::Index>(fft::NumOneSidedBins(src.n)));
  v_spec.values.head(nb) = rest;
  GroundReceiver rec;
  rec.distance = d;
  rec.velocity = fft::InverseFft(v_spec);
  for (std::size_t i = 0; i < static_cast<std::size_t>(rec.velocity.size()); ++i) {
    const double t = out.time(i);
    for (std::size_t w = 0; w < run.wheel_offset.size(); ++w) {
      const double tau = t - run.wheel_offset[w] / v;
      rec.velocity(static_cast<Eigen::Index>(i)) +=
          run.static_wheel_load[w] * (qs.Velocity(v, y_near, tau) + qs.Velocity(v, y_far, tau));
    }
  }
  if (!rec.velocity.allFinite()) throw NumericalError("ground response: non-finite velocity at d = " + GeneralNumber(d) + " m");
  v_spec.values.head(nb) = full;
  rec.spectrum = full.cwiseQuotient(src.to_t0);
  rec.indicators = indicators::ComputeVibrationIndicators(rec.velocity, out.dt);
  rec.ppv_per_axle_load = rec.indicators.ppv / run.axle_load;
  rec.band_rms = bands::BandRms(v_spec, out.bands);
  rec.band_energy = bands::BandEnergies(v_spec, out.bands);
  fft::OneSidedSpectrum d_spec = v_spec;
  d_spec.values.head(nb) = dyn;
  const double e_full = rec.band_energy.sum(), e_dyn = bands::BandEnergies(d_spec, out.bands).sum();
  rec.dynamic_energy_share = e_full > 0.0 ? e_dyn / e_full : 0.0;
  return rec;
}

}  // namespace

GroundResult ComputeGroundResponse(const site::SiteParams& site, const TrainTrackResult& run,
                                   const std::vector<double>& distances, const GroundSettings& gs) {
  const soil::TrackFootprint footprint{site.track.support.sleeper_spacing, site.track.track_gauge};
  CheckGroundInputs(footprint, run, distances, gs);

  GroundResult out;
  GroundSources src;
  out.dt = run.record_dt;
  src.lead_samples = static_cast<std::size_t>(std::ceil(gs.lead_time / run.record_dt));
  out.t0 = run.t_start - static_cast<double>(src.lead_samples) * run.record_dt;
  src.n = ChooseSize(run, gs, src.lead_samples, out.df);
  src.bins = std::min(fft::NumOneSidedBins(src.n), static_cast<std::size_t>(std::floor(gs.max_freq / out.df)) + 1);
  if (src.bins < 2) throw ConfigError("ground response: max_freq leaves no frequency above 0");
  out.freq.resize(src.bins);
  for (std::size_t k = 0; k < src.bins; ++k) out.freq[k] = static_cast<double>(k) * out.df;
  out.bands = bands::ThirdOctaveBands(1.0, 100.0);
  src.to_t0.resize(static_cast<Eigen::Index>(src.bins));
  for (std::size_t k = 0; k < src.bins; ++k)
    src.to_t0(static_cast<Eigen::Index>(k)) = std::polar(1.0, Omega(out, k) * out.t0);
  QuasiStaticPart(site, run, out, src);
  DynamicPart(run, gs, out, src);

  soil::GreensTableSettings topt;
  topt.num_threads = gs.num_threads;
  topt.memory = gs.tables;
  soil::GroundTransferSettings ground_settings = gs.ground;
  ground_settings.max_receiver_distance = *std::max_element(distances.begin(), distances.end());
  const soil::GroundTransfer ground(site.soil, footprint, out.df, src.bins, ground_settings, topt);
  const soil::StaticMovingLoad qs(site.soil);
  const int threads = static_cast<int>(gs.num_threads ? gs.num_threads : std::max(1u, std::thread::hardware_concurrency()));
  for (double d : distances) out.receivers.push_back(ReceiverResponse(d, run, footprint, ground, qs, src, out, threads));
  return out;
}

}  // namespace railvib::timedomain
