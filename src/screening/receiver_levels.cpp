#include "railvib/screening/receiver_levels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/core/indicators.hpp"
#include "railvib/core/units.hpp"

namespace railvib::screening {

namespace {
constexpr Indicator kAll[] = {Indicator::kPpv, Indicator::kPNorm,    Indicator::kRunningRms,   Indicator::kVdb,
                              Indicator::kKbF, Indicator::kBandMax, Indicator::kDynamicShare};
// A band is in the range when its nominal centre is within this relative tolerance
// of [lowest, highest] (as bands::ThirdOctaveIndexOfNominal).
constexpr double kNominalTolerance = 1e-6;

bool InRange(double nominal_hz, const BandRange& r) {
  return nominal_hz >= r.lowest * (1.0 - kNominalTolerance) && nominal_hz <= r.highest * (1.0 + kNominalTolerance);
}

// Band energies E_b [(m/s)^2 s] from the record's band rms values, which the
// screening gives as sqrt(E_b / T), T = n dt (core/bands.hpp).
Vec BandEnergiesFromRms(const Vec& band_rms, std::size_t num_samples, double dt) {
  return band_rms.cwiseAbs2() * (static_cast<double>(num_samples) * dt);
}

// Fills the band-based fields from the band energies of the record.
void FillBandLevels(ReceiverLevels& r, const Vec& band_energy, const std::vector<bands::ThirdOctaveBand>& bands,
                    const BandRange& range) {
  r.band_pass_by_rms = (band_energy / r.passage_time).cwiseMax(0.0).cwiseSqrt();
  const indicators::BandMaximum m = indicators::MaxOverBands(r.band_pass_by_rms, bands, range.lowest, range.highest);
  r.band_max = m.value;
  r.band_max_frequency = m.nominal;
  r.band_max_resolved = BandResolved(r.band_max, r.ppv);
  r.band_max_level = r.band_max_resolved ? units::Decibel(r.band_max, units::kVelocityRefIso1683)
                                      : std::numeric_limits<double>::quiet_NaN();
  // Smooth maximum, scaled by the largest band (no overflow).
  double sum = 0.0;
  for (std::size_t b = 0; b < bands.size(); ++b)
    if (InRange(bands[b].nominal, range) && r.band_max > 0.0)
      sum += std::pow(r.band_pass_by_rms(static_cast<Eigen::Index>(b)) / r.band_max, kBandPNormExponent);
  r.band_smooth_max = r.band_max > 0.0 ? r.band_max * std::pow(sum, 1.0 / kBandPNormExponent) : 0.0;
}

}  // namespace

const char* IndicatorName(Indicator i) {
  switch (i) {
    case Indicator::kPpv: return "ppv";
    case Indicator::kPNorm: return "pnorm";
    case Indicator::kRunningRms: return "running-rms";
    case Indicator::kVdb: return "vdb";
    case Indicator::kKbF: return "kbf";
    case Indicator::kBandMax: return "band-max";
    case Indicator::kDynamicShare: return "dynamic-share";
  }
  return "?";
}

Indicator ParseIndicator(const std::string& name) {
  for (Indicator i : kAll)
    if (name == IndicatorName(i)) return i;
  throw ConfigError("indicator '" + name +
                    "': accepted values are ppv, pnorm, running-rms, vdb, kbf, band-max, dynamic-share");
}

std::vector<Indicator> AllIndicators() { return {std::begin(kAll), std::end(kAll)}; }

const char* IndicatorUnit(Indicator i) { return i == Indicator::kDynamicShare ? "1" : "m/s"; }

bool IndicatorPerAxleLoad(Indicator i) { return i != Indicator::kDynamicShare; }

double IndicatorReportValue(Indicator i, double amplitude) {
  switch (i) {
    case Indicator::kVdb: return indicators::VelocityLevelVdB(amplitude);
    case Indicator::kBandMax: return units::Decibel(amplitude, units::kVelocityRefIso1683);
    case Indicator::kDynamicShare: return 20.0 * std::log10(amplitude);
    default: return units::MpsToMmps(amplitude);
  }
}

const char* IndicatorReportUnit(Indicator i) {
  switch (i) {
    case Indicator::kVdb: return "VdB";
    case Indicator::kBandMax: return "dB re 1e-9 m/s";
    case Indicator::kDynamicShare: return "dB";
    default: return "mm/s";
  }
}

void Validate(const BandRange& r, double max_freq) {
  auto check = [](const char* field, double f) {
    try {
      bands::ThirdOctaveIndexOfNominal(f);
    } catch (const ConfigError&) {
      std::ostringstream m;
      m << "band range: " << field << " = " << f
        << " Hz is not a nominal one-third octave centre (e.g. 4, 5, 6.3, 8, 10, 12.5, ..., 63, 80, 100)";
      throw ConfigError(m.str());
    }
  };
  check("lowest", r.lowest);
  check("highest", r.highest);
  if (r.lowest > r.highest) {
    std::ostringstream m;
    m << "band range: lowest = " << r.lowest << " Hz is above highest = " << r.highest << " Hz";
    throw ConfigError(m.str());
  }
  if (r.highest > max_freq * (1.0 + kNominalTolerance)) {
    std::ostringstream m;
    m << "band range: highest = " << r.highest << " Hz is above the screening's highest frequency "
      << max_freq << " Hz";
    throw ConfigError(m.str());
  }
}

double IndicatorAmplitude(const ReceiverLevels& r, Indicator i) {
  switch (i) {
    case Indicator::kPpv: return r.ppv;
    case Indicator::kPNorm: return r.pnorm;
    case Indicator::kRunningRms:
    case Indicator::kVdb: return r.max_running_rms;
    case Indicator::kKbF: return r.kb_fmax;
    case Indicator::kBandMax: return r.band_max;
    case Indicator::kDynamicShare: return r.dynamic_rms_ratio;
  }
  return 0.0;
}

double PassageTime(const vehicle::VehicleParams& vehicle, double speed) {
  const auto axles = vehicle::Axles(vehicle);
  double lo = axles.front().position, hi = lo;
  for (const auto& a : axles) {
    lo = std::min(lo, a.position);
    hi = std::max(hi, a.position);
  }
  RAILVIB_DEMAND(speed > 0.0 && hi > lo, "PassageTime: a train of at least two axles at a positive speed");
  return (hi - lo) / speed;
}

std::vector<ReceiverLevels> ComputeReceiverLevels(const ScreeningResult& full, const ScreeningResult* axle_loads,
                                                  double passage_time, const BandRange& range) {
  if (!(passage_time > 0.0)) throw ConfigError("receiver levels: passage time must be > 0");
  const bool dynamic = axle_loads != nullptr && full.excitation != Excitation::kAxleLoads;
  if (dynamic)
    RAILVIB_DEMAND(axle_loads->receivers.size() == full.receivers.size() &&
                       axle_loads->freq.size() == full.freq.size() && axle_loads->dt == full.dt,
                   "the axle-load reference must be on the full case's grid and receivers");
  std::vector<ReceiverLevels> out;
  for (std::size_t k = 0; k < full.receivers.size(); ++k) {
    const ReceiverResult& rr = full.receivers[k];
    ReceiverLevels r;
    r.distance = rr.distance;
    r.ppv = rr.indicators.ppv;
    r.pnorm = indicators::PNorm(rr.velocity, kTimePNormExponent);
    r.max_running_rms = rr.indicators.max_running_rms;
    r.vdb = rr.indicators.vdb;
    r.kb_fmax = rr.indicators.kb_fmax;
    r.passage_time = passage_time;
    const std::size_t n = static_cast<std::size_t>(rr.velocity.size());
    FillBandLevels(r, BandEnergiesFromRms(rr.band_rms, n, full.dt), full.bands, range);
    r.has_dynamic_share = dynamic;
    if (dynamic) {
      const ReceiverResult& qs = axle_loads->receivers[k];
      fft::OneSidedSpectrum diff, ref;
      diff.num_samples = ref.num_samples = n;
      diff.dt = ref.dt = full.dt;
      const auto bins = static_cast<Eigen::Index>(fft::NumOneSidedBins(n));
      diff.values = CVec::Zero(bins);
      ref.values = CVec::Zero(bins);
      const Eigen::Index m = rr.spectrum.size();
      diff.values.head(m) = rr.spectrum - qs.spectrum;
      ref.values.head(m) = qs.spectrum;
      r.dynamic_energy = bands::BandEnergies(diff, full.bands).sum();
      r.quasi_static_energy = bands::BandEnergies(ref, full.bands).sum();
      const double total = r.dynamic_energy + r.quasi_static_energy;
      r.dynamic_fraction = total > 0.0 ? r.dynamic_energy / total : 0.0;
      r.dynamic_rms_ratio =
          r.quasi_static_energy > 0.0 ? std::sqrt(r.dynamic_energy / r.quasi_static_energy) : 0.0;
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<ReceiverLevels> ComputeReceiverLevels(const Screening& screen, const vehicle::VehicleParams& vehicle,
                                                  const ScreeningCase& c, const ScreeningResult& full,
                                                  const BandRange& range) {
  const double tp = PassageTime(vehicle, c.speed);
  if (c.excitation == Excitation::kAxleLoads) return ComputeReceiverLevels(full, nullptr, tp, range);
  ScreeningCase qs = c;
  qs.excitation = Excitation::kAxleLoads;
  qs.track_spectra = false;
  const ScreeningResult ref = screen.Run(vehicle, qs);
  return ComputeReceiverLevels(full, &ref, tp, range);
}

ReceiverLevels LevelsOfVelocity(const Vec& velocity, double dt, double distance, double passage_time,
                                const std::vector<bands::ThirdOctaveBand>& bands_of_record, const BandRange& range) {
  const indicators::VibrationIndicators ind = indicators::ComputeVibrationIndicators(velocity, dt);
  ReceiverLevels r;
  r.distance = distance;
  r.ppv = ind.ppv;
  r.pnorm = indicators::PNorm(velocity, kTimePNormExponent);
  r.max_running_rms = ind.max_running_rms;
  r.vdb = ind.vdb;
  r.kb_fmax = ind.kb_fmax;
  r.passage_time = passage_time;
  FillBandLevels(r, bands::BandEnergies(fft::ForwardFft(velocity, dt), bands_of_record), bands_of_record, range);
  return r;
}

}  // namespace railvib::screening
