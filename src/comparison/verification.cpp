#include "railvib/comparison/verification.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "railvib/core/archive.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/core/format.hpp"
#include "railvib/unevenness/profile.hpp"

namespace railvib::comparison {

using site::Excitation;
using timedomain::CheckTrainTrackSettings;
using timedomain::ComputeGroundResponse;
using timedomain::DynamicSection;
using timedomain::GroundSettings;
using timedomain::RunTrainTrack;
using timedomain::TrainTrackSettings;

namespace {
double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A velocity record v(t_j), t_j = t0 + j dt.
struct Record {
  const Vec& velocity;
  double t0, dt;
  double begin() const { return t0 - 0.5 * dt; }  // the first sample's cell starts here
  double end() const { return begin() + static_cast<double>(velocity.size()) * dt; }
};

// The time domain's spectrum on the screening's grid: the screening's spectrum plus the
// transform of the two records' difference over their common window (verification.hpp).
CVec ComparisonSpectrum(const Record& td, const Record& scr, const CVec& scr_spectrum, double df) {
  const double begin = std::max(scr.begin(), td.begin());
  const double end = std::min(scr.end(), td.end());
  if (!(end > begin)) return scr_spectrum;
  const auto bins = static_cast<std::size_t>(scr_spectrum.size());
  return scr_spectrum + fft::WindowTransform(td.velocity, td.t0, td.dt, begin, end, df, bins) -
         fft::WindowTransform(scr.velocity, scr.t0, scr.dt, begin, end, df, bins);
}
}  // namespace

Vec BandEnergiesOf(const CVec& spectrum, double df, const std::vector<bands::ThirdOctaveBand>& b) {
  fft::OneSidedSpectrum s;
  s.values = spectrum;
  s.num_samples = 2 * static_cast<std::size_t>(spectrum.size());  // every bin is an interior one (weight 2)
  s.dt = 1.0 / (static_cast<double>(s.num_samples) * df);
  return bands::BandEnergies(s, b);
}

namespace {

// The comparison at receiver r (at `distance`): the PPV ratios, the time domain's spectrum
// on the screening's window, both paths' band energies and their level differences.
ReceiverComparison CompareReceiver(const VerificationResult& out, std::size_t r, double distance) {
  const auto& cb = out.comparison_bands;
  const auto& td = out.ground.receivers[r];
  const auto& scr = out.screening_section.receivers[r];
  ReceiverComparison rc;
  rc.distance = distance;
  rc.ppv_ratio = td.indicators.ppv / scr.indicators.ppv;
  rc.section_ppv_ratio = scr.indicators.ppv / out.screening.receivers[r].indicators.ppv;
  rc.spectrum = ComparisonSpectrum({td.velocity, out.ground.t0, out.ground.dt},
                                   {scr.velocity, out.screening_section.t0, out.screening_section.dt},
                                   scr.spectrum, out.screening_section.df);
  rc.band_energy = BandEnergiesOf(rc.spectrum, out.screening_section.df, cb);
  rc.screening_band_energy = BandEnergiesOf(scr.spectrum, out.screening_section.df, cb);
  rc.level_difference.resize(static_cast<Eigen::Index>(cb.size()));
  // Bands more than 60 dB below the largest hold nothing a comparison can score: there
  // the constant loads' field is evanescent (e^{-2 omega d/v}) and what is left is the
  // screening's kernel truncation and the run's numerical noise.
  const double floor = kComparisonFloor * std::max(rc.band_energy.maxCoeff(), rc.screening_band_energy.maxCoeff());
  for (std::size_t b = 0; b < cb.size(); ++b) {
    const auto i = static_cast<Eigen::Index>(b);
    const double a = rc.band_energy(i), s = rc.screening_band_energy(i);
    const double db = (a > floor && s > floor) ? 10.0 * std::log10(a / s) : std::nan("");
    rc.level_difference(i) = db;
    if (std::isfinite(db) && std::abs(db) > rc.max_abs_level_difference) {
      rc.max_abs_level_difference = std::abs(db);
      rc.worst_band_frequency = cb[b].center;
    }
  }
  return rc;
}

}  // namespace

void CheckTakenFromScreening(const VerificationSettings& s, const screening::ScreeningSettings& ss, bool compare,
                             const std::string& prefix) {
  const VerificationSettings defaults{};
  // A value is refused when it is neither the default nor what the screening gives.
  const auto check = [&](const std::string& key, double given, double fallback, double used,
                         const std::string& screening_key) {
    if (given == fallback || given == used) return;
    throw ConfigError("key '" + JoinKey(prefix, key) + "' = " + GeneralNumber(given) +
                      " is not used: railvib verify takes it from the screening (" + screening_key + " = " +
                      GeneralNumber(used) + "); leave it at its default, " + GeneralNumber(fallback) +
                      ", and set the screening's instead");
  };
  check("max_freq_Hz", s.train_track.max_freq, defaults.train_track.max_freq, ss.max_freq, "screening.max_freq_Hz");
  check("ground.max_freq_Hz", s.ground.max_freq, defaults.ground.max_freq, ss.max_freq, "screening.max_freq_Hz");
  const std::string given = CanonicalText(s.ground.ground);
  if (given != CanonicalText(defaults.ground.ground) && given != CanonicalText(ss.ground))
    throw ConfigError("table '" + JoinKey(prefix, "ground.ground") +
                      "' is not used: railvib verify takes the ground transfer from the screening ([screening.ground]); "
                      "leave it at its defaults and set the screening's instead");
  if (!compare) return;
  const auto check_compared = [&](const std::string& key, double given, double fallback, const std::string& what) {
    if (given == fallback) return;
    throw ConfigError("key '" + JoinKey(prefix, key) + "' = " + GeneralNumber(given) +
                      " is not used: compared with the screening, railvib verify takes " + what +
                      "; leave it at its default, " + GeneralNumber(fallback) + ", or run the time domain alone");
  };
  check_compared("ground.df_Hz", s.ground.df, defaults.ground.df, "the screening's frequency step");
  check_compared("ground.lead_time_s", s.ground.lead_time, defaults.ground.lead_time,
                 "the lead time from the start of the screening's record");
}

VerificationSettings AsRunWith(VerificationSettings s, const screening::ScreeningSettings& ss) {
  s.train_track.max_freq = ss.max_freq;
  s.ground.max_freq = ss.max_freq;
  s.ground.ground = ss.ground;
  return s;
}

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
  sc.profile = c.profile;
  sc.track_spectra = false;
  auto [ts, gs] = AsRunWith({c.train_track, c.ground}, ss);
  // Both paths' inputs are checked before either runs (each takes seconds).
  screening::CheckCase(site, ss, sc);
  CheckTrainTrackSettings(vehicle, c.speed, c.excitation, ts);
  ValidateBounds(gs, "ground");

  // The time domain first: the screenings' records then cover its span (and the ground
  // response uses their frequency step, so that the two paths share one grid).
  out.run = RunTrainTrack(site, vehicle, c.speed, c.excitation,
                          c.excitation == Excitation::kFull ? unevenness::RunProfile(site.unevenness, c.seed, c.profile)
                                                            : unevenness::PeriodicProfile(),
                          ts);
  for (const auto& w : out.run.warnings) out.warnings.push_back("time domain: " + w);

  gs.tables = ss.tables;  // the screening's Green's tables in memory, shared
  if (c.compare) {
    sc.record_span = std::make_pair(out.run.t_start, out.run.record_time(out.run.num_records() - 1) + gs.padding_time);
    const auto t_scr = std::chrono::steady_clock::now();
    out.screening = screen.Run(vehicle, sc);
    // The like-for-like screening: its dynamic loads over the run's section only.
    sc.dynamic_section = DynamicSection(out.run, gs);
    out.screening_section = screen.Run(vehicle, sc);
    out.screening_wall_time = SecondsSince(t_scr);
    for (const auto& w : out.screening.warnings) out.warnings.push_back("screening: " + w);
    gs.df = out.screening.df;
    // Start the ground record where the screening's starts (the quasi-static field of the
    // approaching train is in closed form there): both time histories cover one window.
    gs.lead_time = std::max(0.0, out.run.t_start - out.screening.t0);
  }
  const auto t_ground = std::chrono::steady_clock::now();
  out.ground = ComputeGroundResponse(site, out.run, c.distances, gs);
  out.ground_wall_time = SecondsSince(t_ground);
  for (const auto& w : out.ground.warnings) out.warnings.push_back("ground: " + w);

  if (!c.compare) return out;
  out.comparison_bands = bands::ThirdOctaveBands(kComparisonLowestBandHz, kComparisonHighestBandHz);
  for (std::size_t r = 0; r < c.distances.size(); ++r) {
    ReceiverComparison rc = CompareReceiver(out, r, c.distances[r]);
    out.receivers.push_back(std::move(rc));
  }
  return out;
}

}  // namespace railvib::comparison
