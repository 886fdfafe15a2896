#include "railvib/timedomain/verification.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "railvib/core/fft.hpp"

namespace railvib::timedomain {

namespace {
double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Vec BandEnergiesOf(const Vec& velocity, double dt, const std::vector<bands::ThirdOctaveBand>& b) {
  return bands::BandEnergies(fft::ForwardFft(velocity, dt), b);
}
}  // namespace

VerificationResult RunVerification(const screening::Screening& screen, const vehicle::VehicleParams& vehicle,
                                   const VerificationCase& c) {
  const auto& ss = screen.settings();
  const auto& site = screen.site();
  VerificationResult out;

  screening::ScreeningCase sc;
  sc.speed = c.speed;
  sc.distances = c.distances;
  sc.excitation = c.excitation;
  sc.seed = c.seed;
  sc.track_spectra = false;
  TrainTrackSettings ts = c.train_track;
  ts.max_freq_hz = ss.max_freq_hz;
  // Both paths' inputs are checked before either runs (the screening takes seconds).
  screening::CheckCase(site, ss, sc);
  CheckTrainTrackSettings(vehicle, c.speed, c.excitation, ts);
  if (c.compare) {
    const auto t_scr = std::chrono::steady_clock::now();
    out.screening = screen.Run(vehicle, sc);
    out.screening_wall_time_s = SecondsSince(t_scr);
    for (const auto& w : out.screening.warnings) out.warnings.push_back("screening: " + w);
  }

  out.run = RunTrainTrack(site, vehicle, c.speed, c.excitation, c.seed, ts);
  for (const auto& w : out.run.warnings) out.warnings.push_back("time domain: " + w);

  GroundSettings gs;
  gs.max_freq_hz = ss.max_freq_hz;
  gs.max_distance_m = ss.max_distance_m;
  gs.taper_fraction = ss.taper_fraction;
  gs.df_hz = c.compare ? out.screening.df : 0.0;
  const auto t_ground = std::chrono::steady_clock::now();
  out.ground = ComputeGroundResponse(site, out.run, c.distances, gs);
  out.ground_wall_time_s = SecondsSince(t_ground);
  for (const auto& w : out.ground.warnings) out.warnings.push_back("ground: " + w);

  if (!c.compare) return out;
  out.comparison_bands = bands::ThirdOctaveBands(kComparisonLowestBandHz, kComparisonHighestBandHz);
  const auto& cb = out.comparison_bands;
  for (std::size_t r = 0; r < c.distances.size(); ++r) {
    const auto& td = out.ground.receivers[r];
    const auto& scr = out.screening.receivers[r];
    ReceiverComparison rc;
    rc.distance = c.distances[r];
    rc.ppv_ratio = td.indicators.ppv / scr.indicators.ppv;
    rc.band_energy = BandEnergiesOf(td.velocity, out.ground.dt, cb);
    rc.screening_band_energy = BandEnergiesOf(scr.velocity, out.screening.dt, cb);
    rc.level_difference_db.resize(static_cast<Eigen::Index>(cb.size()));
    // The screening drops |Psi| below kernel_tolerance of its peak, so band energies
    // below kernel_tolerance^2 of the largest band are at its numerical floor (e.g. the
    // bands above ~10 Hz of moving constant loads): no level difference there.
    const double floor = ss.kernel_tolerance * ss.kernel_tolerance *
                         std::max(rc.band_energy.maxCoeff(), rc.screening_band_energy.maxCoeff());
    for (std::size_t b = 0; b < cb.size(); ++b) {
      const auto i = static_cast<Eigen::Index>(b);
      const double a = rc.band_energy(i), s = rc.screening_band_energy(i);
      const double db = (a > floor && s > floor) ? 10.0 * std::log10(a / s) : std::nan("");
      rc.level_difference_db(i) = db;
      if (std::isfinite(db) && std::abs(db) > rc.max_abs_level_difference_db) {
        rc.max_abs_level_difference_db = std::abs(db);
        rc.worst_band_hz = cb[b].center_hz;
      }
    }
    out.receivers.push_back(std::move(rc));
  }
  return out;
}

}  // namespace railvib::timedomain
