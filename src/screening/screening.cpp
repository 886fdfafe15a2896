#include "railvib/screening/screening.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <mutex>
#include <sstream>
#include <thread>

#include "moving_load_transfer.hpp"
#include "transfer_cache.hpp"
#include "railvib/contact/hertz.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/core/parallel.hpp"
#include "railvib/core/units.hpp"
#include "railvib/screening/track_receptance.hpp"
#include "railvib/soil/greens_function.hpp"
#include "railvib/soil/static_moving_load.hpp"
#include "railvib/track/floquet_bay.hpp"
#include "railvib/unevenness/profile.hpp"
#include "railvib/vehicle/bogie_model.hpp"

namespace railvib::screening {

using internal::ReceiverTransfer;
using internal::SpeedTransfer;
using internal::TransferCache;

namespace {

// Record: the time window covers the train and the lead distance on either side
// (ScreeningSettings) plus this margin [s].
constexpr double kRecordMargin = 1.0;
// The ground transfers' served receiver distance is rounded up to this [m].
constexpr double kGroundDistanceStep = 50.0;
// Speed limits relative to the slowest Rayleigh speed of the soil (screening.hpp).
constexpr double kWarnRayleighFraction = 0.5;
constexpr double kRefuseRayleighFraction = 1.0;
// Resolution of the cached track receptance at the contact points [Hz]: the
// damped track's receptance is smooth at this scale (linear interpolation error
// below 1e-4 relative, test_screening.cpp).
constexpr double kContactTableStep = 0.25;
// Static receptance samples along a bay for the sleeper-passage excitation.
constexpr int kParametricSamples = 16;
// Harmonics of the sleeper-passage excitation kept.
constexpr int kParametricHarmonics = 4;
// Default number of bays in the profile period when the rail is perfect.
constexpr int kDefaultPeriodBays = 1024;

// The profile period in sleeper bays (ProfilePeriod).
int ProfilePeriodBays(const site::SiteParams& s) {
  if (s.unevenness.psd_model == "none") return kDefaultPeriodBays;
  const double l = s.track.support.sleeper_spacing;
  const double bays = s.unevenness.profile_period / l;
  const int period_bays = static_cast<int>(std::lround(bays));
  if (std::abs(bays - period_bays) > 1e-6 * bays || period_bays % 64 != 0) {
    std::ostringstream m;
    m << "key 'unevenness.profile_period_m' = " << s.unevenness.profile_period
      << ": the screening needs a whole number of sleeper bays that is a multiple of 64 (e.g. " << 1024 * l
      << " m = 1024 x " << l << " m)";
    throw ConfigError(m.str());
  }
  return period_bays;
}



// The record: the passage plus the lead on both sides (and the case's span), on a fast
// FFT size that is a multiple of kRecordSizeQuantum (2^a 3^b 5^c 7^d times 32: the
// verification's record interval 1/(8 f_max) then fits the same frequency step); the
// rounding is shared between the two ends.
struct RecordPlan {
  int num_samples = 0;
  double t0 = 0.0;  ///< time of the first sample [s]
};
RecordPlan PlanRecord(double train_length, const ScreeningSettings& st, const ScreeningCase& c) {
  const double v = c.speed;
  const double d_far = *std::max_element(c.distances.begin(), c.distances.end());
  const double lead = std::max(st.record_lead, st.record_lead_per_distance * d_far);
  double t_begin = -(lead / v + kRecordMargin), t_end = (train_length + lead) / v + kRecordMargin;
  if (c.record_span) {
    t_begin = std::min(t_begin, c.record_span->first);
    t_end = std::max(t_end, c.record_span->second);
  }
  const double record_needed = t_end - t_begin;
  constexpr std::size_t kRecordSizeQuantum = 32;
  RecordPlan r;
  r.num_samples = static_cast<int>(
      kRecordSizeQuantum *
      fft::GoodFftSize(static_cast<std::size_t>(std::ceil(record_needed * st.sample_rate / kRecordSizeQuantum))));
  r.t0 = t_begin - 0.5 * (r.num_samples / st.sample_rate - record_needed);
  return r;
}

struct ContactTable {  // C_t(f) at two midspan points L_a apart
  double step_hz = kContactTableStep;
  std::vector<Eigen::Matrix2cd> values;
  Eigen::Matrix2cd At(double freq_hz) const {
    const double u = freq_hz / step_hz;
    const std::size_t i = std::min(static_cast<std::size_t>(u), values.size() - 2);
    const double t = u - static_cast<double>(i);
    return (1.0 - t) * values[i] + t * values[i + 1];
  }
};

/// Bogies sharing dynamics and wheelbase: one contact-force response.
struct BogieGroup {
  const vehicle::BogieTypeParams* type;
  double axle_spacing;
  std::vector<double> front_axle_offsets;  ///< a of each bogie's front axle [m]
};

// The train as the screening sees it: its axles, its bogies grouped by identical
// dynamics and wheelbase, its length and its largest static axle load.
struct TrainLayout {
  std::vector<vehicle::Axle> axles;
  std::vector<BogieGroup> groups;
  double length = 0.0;     ///< nose to last axle [m]
  double axle_load = 0.0;  ///< [N]
};

TrainLayout LayoutOf(const vehicle::VehicleParams& vehicle) {
  TrainLayout t;
  t.axles = vehicle::Axles(vehicle);
  for (const auto& a : t.axles) t.length = std::max(t.length, a.position);
  for (const auto& b : vehicle.bogies) {
    const vehicle::BogieTypeParams& type = vehicle::TypeOf(vehicle, b);
    auto it = std::find_if(t.groups.begin(), t.groups.end(), [&](const BogieGroup& g) {
      return g.type == &type && g.axle_spacing == b.axle_spacing;
    });
    if (it == t.groups.end()) {
      t.groups.push_back({&type, b.axle_spacing, {}});
      it = t.groups.end() - 1;
    }
    it->front_axle_offsets.push_back(b.centre_position - 0.5 * b.axle_spacing);
  }
  for (const auto& a : t.axles) t.axle_load = std::max(t.axle_load, a.static_load);
  return t;
}

// Contact-force line responses R[n] over absolute line indices -n_max..n_max;
// R[-n] = conj(R[n]) is the response to the conjugate (negative-frequency) part
// of the real unevenness line.
struct LineResponse {
  long n_max = 0;
  CVec values;  // index n + n_max
  void Resize(long nmax) {
    n_max = nmax;
    values = CVec::Zero(2 * nmax + 1);
  }
  void Add(long n, Complex r) {
    if (n <= 0 || n > n_max) return;
    values(n + n_max) += r;
    values(-n + n_max) += std::conj(r);
  }
};

// The innermost loops of a screening (bins x window per receiver), written on the
// real and imaginary parts (std::complex<double> is layout-compatible with
// double[2]): std::complex's operator* carries an Annex G NaN/inf recovery branch
// that keeps a plain loop scalar and serial (4x slower, measured). The sum order
// differs from a plain loop only by round-off.

// sum_i a_i b_i over m terms. The pragma lets the compiler keep the real and
// imaginary sums in vector lanes (a reassociation of the sums: round-off only); it
// needs -fopenmp-simd, which enables no OpenMP runtime (CMakeLists.txt).
template <class T>
Complex DotSpan(const Complex* ac, const std::complex<T>* bc, long m) {
  const auto* a = reinterpret_cast<const double*>(ac);
  const auto* b = reinterpret_cast<const T*>(bc);
  double re = 0.0, im = 0.0;
#pragma omp simd reduction(+ : re, im)
  for (long i = 0; i < m; ++i) {
    const double ar = a[2 * i], ai = a[2 * i + 1];
    const double br = static_cast<double>(b[2 * i]), bi = static_cast<double>(b[2 * i + 1]);
    re += ar * br - ai * bi;
    im += ar * bi + ai * br;
  }
  return {re, im};
}

// sum_i a_i b_i and sum_i a_i c_i in one pass over a: Psi windows do not fit in the
// cache for four receivers (~13 MB each), so the receiver sums are bound by reading
// them, and a source pair should read them once.
template <class T>
std::pair<Complex, Complex> DotSpan2(const std::complex<T>* ac, const Complex* bc, const Complex* cc, long m) {
  const auto* a = reinterpret_cast<const T*>(ac);
  const auto* b = reinterpret_cast<const double*>(bc);
  const auto* c = reinterpret_cast<const double*>(cc);
  double re1 = 0.0, im1 = 0.0, re2 = 0.0, im2 = 0.0;
#pragma omp simd reduction(+ : re1, im1, re2, im2)
  for (long i = 0; i < m; ++i) {
    const double ar = static_cast<double>(a[2 * i]), ai = static_cast<double>(a[2 * i + 1]);
    const double br = b[2 * i], bi = b[2 * i + 1], cr = c[2 * i], ci = c[2 * i + 1];
    re1 += ar * br - ai * bi;
    im1 += ar * bi + ai * br;
    re2 += ar * cr - ai * ci;
    im2 += ar * ci + ai * cr;
  }
  return {{re1, im1}, {re2, im2}};
}

// Line amplitudes c[n] for lines n = lo .. hi (c points at n = lo).
struct LineSpan {
  long lo = 0, hi = -1;
  const Complex* c = nullptr;
};

// sum_n Psi_n c_n over the lines both the window and the span hold.
template <class T>
Complex WindowDot(const internal::Window& w, const std::complex<T>* psi, const LineSpan& line) {
  const long lo = std::max(w.begin, line.lo);
  const long hi = std::min(w.begin + w.length - 1, line.hi);
  if (hi < lo) return {0.0, 0.0};
  return DotSpan(line.c + (lo - line.lo), psi + (lo - w.begin), hi - lo + 1);
}

// WindowDot for two line spans over the same lines, reading the window once.
template <class T>
std::pair<Complex, Complex> WindowDot2(const internal::Window& w, const std::complex<T>* psi, const LineSpan& line1,
                                       const LineSpan& line2) {
  const long lo = std::max(w.begin, line1.lo);
  const long hi = std::min(w.begin + w.length - 1, line1.hi);
  if (hi < lo) return {};
  return DotSpan2(psi + (lo - w.begin), line1.c + (lo - line1.lo), line2.c + (lo - line2.lo), hi - lo + 1);
}

// comb(k) += amplitude * exp(-i 2 pi k df delay) for all k, by a complex
// rotation (one exp per axle instead of one per bin; the recurrence's round-off
// grows to ~bins * eps ~ 1e-12, far below the screening's tolerances).
void AddComb(CVec& comb, double amplitude, double delay, double df) {
  const Complex step = std::exp(Complex(0.0, -units::kTwoPi * df * delay));
  Complex z(amplitude, 0.0);
  for (Eigen::Index k = 0; k < comb.size(); ++k) {
    comb(k) += z;
    z *= step;
  }
}

// One wheel position of a bogie group: its axle comb S(omega_k) and its contact-force
// line responses R[n].
struct WheelSource {
  CVec comb;
  LineResponse lines;
};

// The static field of the axle loads (one-rail wheel loads N/2 at each rail seat): taken
// out of the spectra before the inverse FFT and added back sample by sample
// (screening.hpp, step 4).
struct StaticLoads {
  CVec comb;                          ///< sum_k (N_k / 2) e^{-i omega t_k} on the bins
  std::vector<double> delays;         ///< t_k = a_k / v [s]
  Vec wheel_loads;                    ///< N_k / 2 [N]
};


}  // namespace

struct Screening::Impl {
  site::SiteParams site;
  ScreeningSettings settings;
  track::FloquetBay bay;
  TransferCache disk;
  int num_threads;
  int period_bays;
  mutable std::mutex mutex;
  mutable std::map<std::pair<double, int>, std::unique_ptr<SpeedTransfer>> speeds;
  // (df, bins, farthest receiver served)
  mutable std::map<std::tuple<double, int, double>, std::unique_ptr<soil::GroundTransfer>> ground;
  mutable std::map<double, ContactTable> contact_tables;  // by wheelbase
  mutable std::unique_ptr<TrackReceptance> track_receptance;
  mutable std::vector<Complex> parametric_alpha;  // alpha_p, p = 0..harmonics
  mutable double contact_table_max_hz = 0.0;

  Impl(const site::SiteParams& s, ScreeningSettings st)
      : site(s), settings(st), bay(s.track), disk(s, st),
        num_threads(st.num_threads > 0 ? st.num_threads
                                       : std::max(1, static_cast<int>(std::thread::hardware_concurrency()))) {
    period_bays = ProfilePeriodBays(s);
    Validate(settings);
    if (!settings.tables) settings.tables = std::make_shared<soil::GreensTableCache>();
  }

  const TrackReceptance& Receptance() const {
    if (!track_receptance) track_receptance = std::make_unique<TrackReceptance>(site.track);
    return *track_receptance;
  }

  const ContactTable& Contact(double wheelbase, double max_hz) const {
    auto it = contact_tables.find(wheelbase);
    if (it != contact_tables.end() && (it->second.values.size() - 1) * kContactTableStep >= max_hz)
      return it->second;
    const TrackReceptance& t = Receptance();
    const double x1 = t.centre() + 0.5 * site.track.support.sleeper_spacing;
    ContactTable table;
    const int n = static_cast<int>(std::ceil(max_hz / kContactTableStep)) + 2;
    if (!disk.LoadContact(wheelbase, kContactTableStep, static_cast<std::size_t>(n), table.values)) {
      table.values.resize(n);
      for (int i = 0; i < n; ++i) {
        const CMat h = t.Evaluate(Complex(0.0, units::kTwoPi * i * kContactTableStep), {x1, x1 + wheelbase});
        table.values[i] = h.topLeftCorner<2, 2>();
      }
      disk.SaveContact(wheelbase, kContactTableStep, table.values);
    }
    return contact_tables[wheelbase] = std::move(table);
  }

  // Fourier coefficients alpha_p of the static rail receptance under the load
  // as the load moves over one bay from the sleeper at x = 0.
  const std::vector<Complex>& ParametricAlpha() const {
    if (!parametric_alpha.empty()) return parametric_alpha;
    const TrackReceptance& t = Receptance();
    const double l = site.track.support.sleeper_spacing;
    std::vector<double> alpha(kParametricSamples);
    for (int m = 0; m < kParametricSamples; ++m) {
      const double x = t.centre() + l * m / kParametricSamples;
      const Vec u = t.StaticResponse(x, 1.0);
      const track::RailPoint p = t.model().Locate(x);
      double w = 0.0;
      for (int a = 0; a < 4; ++a) w += p.weights[a] * u(p.dofs[a]);
      alpha[m] = w;
    }
    parametric_alpha.assign(kParametricHarmonics + 1, Complex(0.0, 0.0));
    for (int p = 0; p <= kParametricHarmonics; ++p)
      for (int m = 0; m < kParametricSamples; ++m)
        parametric_alpha[p] += alpha[m] * std::exp(Complex(0.0, -units::kTwoPi * p * m / kParametricSamples)) /
                               static_cast<double>(kParametricSamples);
    return parametric_alpha;
  }

  /// The ground transfer on (df, bins) serving receivers to d_far (one that serves
  /// farther gives the same answers: the reach follows each receiver's own distance).
  const soil::GroundTransfer& Ground(double df, int bins, double d_far) const {
    for (const auto& [key, t] : ground)
      if (std::get<0>(key) == df && std::get<1>(key) == bins && std::get<2>(key) >= d_far) return *t;
    // Served distances rounded up to kGroundDistanceStep, so that what-ifs nearby share.
    const double extra = std::ceil(d_far / kGroundDistanceStep) * kGroundDistanceStep;
    soil::GreensTableSettings opt;
    opt.num_threads = static_cast<unsigned>(num_threads);
    opt.use_disk_cache = settings.use_disk_cache;
    opt.store = settings.store;
    opt.memory = settings.tables;
    if (settings.progress) opt.progress = [this](double f) { settings.progress("Green's table", f); };
    const soil::TrackFootprint footprint{site.track.support.sleeper_spacing, site.track.track_gauge};
    soil::GroundTransferSettings gs = settings.ground;
    gs.max_receiver_distance = extra;
    auto t = std::make_unique<soil::GroundTransfer>(site.soil, footprint, df, static_cast<std::size_t>(bins), gs, opt);
    return *(ground[std::make_tuple(df, bins, extra)] = std::move(t));
  }

  SpeedTransfer& Speed(double v, int num_samples) const {
    auto key = std::make_pair(v, num_samples);
    auto it = speeds.find(key);
    if (it != speeds.end()) return *it->second;
    auto s = std::make_unique<SpeedTransfer>();
    s->speed = v;
    s->num_samples = num_samples;
    s->dt = 1.0 / settings.sample_rate;
    s->df = 1.0 / (num_samples * s->dt);
    s->num_bins = std::min(num_samples / 2 + 1, static_cast<int>(std::floor(settings.max_freq / s->df)) + 1);
    s->period_bays = period_bays;
    s->dphi = units::kTwoPi / (period_bays * site.track.support.sleeper_spacing);
    if (!disk.LoadSpeed(*s)) {
      internal::SampleTrack(bay, *s, num_threads);
      disk.SaveSpeed(*s);
    }
    internal::SetLines(*s);
    return *(speeds[key] = std::move(s));
  }

  ReceiverTransfer& Receiver(SpeedTransfer& s, double d, double d_far,
                             const std::optional<soil::TrackSection>& section, bool dynamic) const {
    // The ground transfer is built only when a receiver's transfer is neither in memory
    // nor on disk.
    auto ground_for = [&]() -> const soil::GroundTransfer& { return Ground(s.df, s.num_bins, std::max(d, d_far)); };
    ProgressFn progress;
    if (settings.progress) {
      std::ostringstream stage;
      stage << "receiver at " << d << " m";
      progress = [this, name = stage.str()](double f) { settings.progress(name, f); };
    }
    auto add_dynamic = [&](ReceiverTransfer& r) {
      if (!dynamic || r.has_dynamic) return;
      internal::AddDynamicLines(s, ground_for(), settings.kernel_tolerance, r, num_threads, progress);
      disk.SaveReceiver(s, r);
    };
    for (auto& r : s.receivers)
      if (r.distance == d && r.section == section) {
        add_dynamic(r);
        return r;
      }
    ReceiverTransfer rt;
    rt.distance = d;
    rt.section = section;
    if (disk.LoadReceiver(s, rt)) {
      add_dynamic(rt);
    } else {
      rt = internal::BuildReceiverTransfer(s, ground_for(), settings.kernel_tolerance, d, section, num_threads,
                                           dynamic, progress);
      disk.SaveReceiver(s, rt);
    }
    return Keep(s, std::move(rt));
  }

  /// Adds a receiver's static reference spectrum and keeps it with its speed.
  ReceiverTransfer& Keep(SpeedTransfer& s, ReceiverTransfer rt) const {
    rt.static_spectrum = CVec::Zero(s.num_bins);
    const soil::StaticMovingLoad qs(site.soil);
    const double y_near = rt.distance - 0.5 * site.track.track_gauge, y_far = rt.distance + 0.5 * site.track.track_gauge;
    for (int k = 1; k < s.num_bins; ++k) {
      const double omega = units::kTwoPi * k * s.df;
      rt.static_spectrum(k) = qs.DisplacementSpectrum(s.speed, y_near, omega) + qs.DisplacementSpectrum(s.speed, y_far, omega);
    }
    s.receivers.push_back(std::move(rt));
    return s.receivers.back();
  }

  /// Reads from the disk cache, side by side on the threads, the receivers at `distances`
  /// that are not yet in memory (each file is a few MB: reading them one after the other
  /// is the larger part of a warm run).
  void LoadReceivers(SpeedTransfer& s, const std::vector<double>& distances,
                     const std::optional<soil::TrackSection>& section) const {
    if (!disk.enabled()) return;
    std::vector<ReceiverTransfer> wanted;
    for (double d : distances) {
      const bool held = std::any_of(s.receivers.begin(), s.receivers.end(),
                                    [&](const ReceiverTransfer& r) { return r.distance == d && r.section == section; });
      const bool listed = std::any_of(wanted.begin(), wanted.end(), [&](const ReceiverTransfer& r) { return r.distance == d; });
      if (held || listed) continue;
      wanted.emplace_back();
      wanted.back().distance = d;
      wanted.back().section = section;
    }
    std::vector<char> loaded(wanted.size(), 0);
    ParallelFor(static_cast<int>(wanted.size()), num_threads,
                [&](int i) { loaded[static_cast<std::size_t>(i)] = disk.LoadReceiver(s, wanted[static_cast<std::size_t>(i)]); });
    for (std::size_t i = 0; i < wanted.size(); ++i)
      if (loaded[i]) Keep(s, std::move(wanted[i]));
  }

  // The static reference's velocity shapes of each axle at each receiver sample (kept
  // with the receiver while the train's axle delays stay the same).
  void StaticShapes(ReceiverTransfer& r, const std::vector<double>& delays, double v, int num_samples, double dt,
                    double t0) const {
    if (r.static_delays == delays && r.static_shapes.rows() == num_samples && r.static_t0 == t0) return;
    const soil::StaticMovingLoad qs(site.soil);
    const double y_near = r.distance - 0.5 * site.track.track_gauge, y_far = r.distance + 0.5 * site.track.track_gauge;
    r.static_shapes.resize(num_samples, static_cast<Eigen::Index>(delays.size()));
    for (std::size_t a = 0; a < delays.size(); ++a)
      for (int i = 0; i < num_samples; ++i) {
        const double tau = t0 + i * dt - delays[a];
        r.static_shapes(i, static_cast<Eigen::Index>(a)) = qs.Velocity(v, y_near, tau) + qs.Velocity(v, y_far, tau);
      }
    r.static_delays = delays;
    r.static_t0 = t0;
  }

  // ---- the stages of Run (defined with it)
  /// The speed against the soil's Rayleigh speed: refused at it, a warning from half of it.
  void CheckSpeed(double v, std::vector<std::string>& warnings) const;
  /// The dynamic wheel forces of every bogie group, folded onto the line grid (step 3),
  /// and the first group's contact-force lines into `res`.
  std::vector<WheelSource> DynamicSources(const vehicle::VehicleParams& vehicle, const ScreeningCase& c,
                                          const std::vector<BogieGroup>& groups, const SpeedTransfer& sp,
                                          ScreeningResult& res) const;
  /// One bogie group's front and rear wheel sources.
  std::pair<WheelSource, WheelSource> GroupSources(const vehicle::VehicleParams& vehicle, const BogieGroup& g,
                                                   const unevenness::PeriodicProfile& profile, const SpeedTransfer& sp,
                                                   double f_line_max, double v, bool first_group,
                                                   ScreeningResult& res) const;
  /// The receivers' spectra, records and indicators (step 4) and the track spectra, in
  /// batches of at most max_receivers_in_memory.
  void ComputeReceivers(const ScreeningCase& c, SpeedTransfer& sp, const StaticLoads& loads,
                        const std::vector<WheelSource>& sources, int num_samples, ScreeningResult& res) const;
  /// One batch of receivers, c.distances[first ..] (and the track spectra with the first):
  /// their transfers read or built, spectra bin by bin, then records and indicators.
  void ComputeBatch(const ScreeningCase& c, SpeedTransfer& sp, const StaticLoads& loads,
                    const std::vector<WheelSource>& sources, const std::vector<LineSpan>& source_lines,
                    const CVec& to_t0, int num_samples, std::size_t first,
                    const std::vector<double>& batch_distances, ScreeningResult& res) const;
};

double ProfilePeriod(const site::SiteParams& site) {
  return ProfilePeriodBays(site) * site.track.support.sleeper_spacing;
}

std::pair<double, double> ProfileSpan(const ScreeningSettings& st, const ScreeningCase& c) {
  if (c.distances.empty()) throw ConfigError("distances: give at least one receiver distance");
  const double d_far = *std::max_element(c.distances.begin(), c.distances.end());
  const double lead = std::max(st.record_lead, st.record_lead_per_distance * d_far);
  return {-lead, lead};
}

double MinReceiverDistance(const track::TrackParams& track) {
  return soil::MinReceiverDistance({track.support.sleeper_spacing, track.track_gauge});
}
double MaxReceiverDistance(const ScreeningSettings&) { return kMaxReceiverDistance; }

void CheckCase(const site::SiteParams& site, const ScreeningSettings& st, const ScreeningCase& c) {
  const double v = c.speed;
  if (!(v >= kMinSpeed) || !(v <= kMaxSpeed)) {
    std::ostringstream m;
    m << "speed " << units::MpsToKmh(v) << " km/h is outside the allowed range [" << units::MpsToKmh(kMinSpeed)
      << ", " << units::MpsToKmh(kMaxSpeed) << "] km/h";
    throw ConfigError(m.str());
  }
  const double d_min = MinReceiverDistance(site.track);
  const double d_max = MaxReceiverDistance(st);
  if (c.distances.empty()) throw ConfigError("distances: give at least one receiver distance");
  for (double d : c.distances)
    if (!(d >= d_min) || !(d <= d_max)) {
      std::ostringstream m;
      m << "receiver distance " << d << " m is outside the allowed range [" << d_min << ", " << d_max
        << "] m (from the track centre line; at least 1 m beyond the outer rail seat)";
      throw ConfigError(m.str());
    }
  if (c.profile && c.profile->period() > 0.0) {
    const double lp = ProfilePeriod(site);
    if (std::abs(c.profile->period() - lp) > 1e-9 * lp) {
      std::ostringstream m;
      m.precision(10);
      m << "profile: period " << c.profile->period() << " m differs from the site's profile period " << lp
        << " m (unevenness.profile_period_m, the screening's line spacing)";
      throw ConfigError(m.str());
    }
  }
}

Screening::Screening(const site::SiteParams& site, ScreeningSettings settings)
    : impl_(std::make_unique<Impl>(site, settings)) {}
Screening::~Screening() = default;
Screening::Screening(Screening&&) noexcept = default;
Screening& Screening::operator=(Screening&&) noexcept = default;
const site::SiteParams& Screening::site() const { return impl_->site; }
const ScreeningSettings& Screening::settings() const { return impl_->settings; }

Screening::CacheStats Screening::cache_stats() const {
  const Impl& im = *impl_;
  std::lock_guard<std::mutex> lock(im.mutex);
  CacheStats c;
  c.num_speed_transfers = im.speeds.size();
  for (const auto& [key, s] : im.speeds) c.num_receiver_transfers += s->receivers.size();
  c.num_ground_transfers = im.ground.size();
  c.num_contact_tables = im.contact_tables.size();
  c.num_disk_loads = static_cast<std::size_t>(im.disk.loads());
  c.num_disk_saves = static_cast<std::size_t>(im.disk.saves());
  return c;
}

namespace {

double SlowestShearSpeed(const soil::SoilParams& s) {
  auto cs = [](const soil::SoilLayerParams& m) { return std::sqrt(soil::ShearModulus(m) / m.density); };
  double c = cs(s.half_space);
  for (const auto& l : s.layers) c = std::min(c, cs(l));
  return c;
}

// Slowest Rayleigh speed of the soil's materials [m/s].
double SlowestRayleighSpeed(const soil::SoilParams& s) {
  auto cr = [](const soil::SoilLayerParams& m) {
    return std::sqrt(soil::ShearModulus(m) / m.density) / soil::RayleighSlownessRatio(m.poisson_ratio);
  };
  double c = cr(s.half_space);
  for (const auto& l : s.layers) c = std::min(c, cr(l));
  return c;
}

}  // namespace

namespace {

// The dynamic sources' sum over a Psi window at bin k (line n = 0, the constant loads,
// carries no dynamic amplitude: LineResponse keeps n >= 1); the static comb's term is
// added by the callers from the n = 0 line of every bin.
template <class T>
Complex DynamicValue(int k, const internal::Window& w, const std::complex<T>* psi,
                     const std::vector<WheelSource>& sources, const std::vector<LineSpan>& source_lines) {
  Complex value(0.0, 0.0);
  std::size_t s = 0;
  for (; s + 1 < sources.size(); s += 2) {  // a bogie group's front and rear wheels: same lines
    const auto [d1, d2] = WindowDot2(w, psi, source_lines[s], source_lines[s + 1]);
    value += sources[s].comb(k) * d1 + sources[s + 1].comb(k) * d2;
  }
  if (s < sources.size()) value += sources[s].comb(k) * WindowDot(w, psi, source_lines[s]);
  return value;
}

// The static comb, the axles' delays and wheel loads, and the passage spectrum and
// frequencies (Eqs. 6-9) into `res`. The passage spectrum sum_k N_k e^{-i omega t_k}
// (AxleCombSpectrum) is twice the static comb of the one-rail wheel loads on this
// uniform grid, evaluated by the comb's rotation recurrence rather than one exp per axle
// and bin.
StaticLoads StaticLoadsOf(const vehicle::VehicleParams& vehicle, const TrainLayout& train, double v, double df,
                          int bins, double sleeper_spacing, ScreeningResult& res) {
  StaticLoads loads;
  loads.wheel_loads.resize(static_cast<Eigen::Index>(train.axles.size()));
  for (std::size_t a = 0; a < train.axles.size(); ++a) {
    loads.delays.push_back(train.axles[a].position / v);
    loads.wheel_loads(static_cast<Eigen::Index>(a)) = 0.5 * train.axles[a].static_load;
  }
  loads.comb = CVec::Zero(bins);
  for (const auto& a : train.axles) AddComb(loads.comb, 0.5 * a.static_load, a.position / v, df);
  res.passage_spectrum = 2.0 * loads.comb;
  res.passage = ComputePassageFrequencies(v, vehicle.nominal.axle_spacing, vehicle.nominal.bogie_distance,
                                          vehicle.nominal.carriage_length, sleeper_spacing);
  return loads;
}

}  // namespace

ScreeningResult Screening::Run(const vehicle::VehicleParams& vehicle, const ScreeningCase& c) const {
  const Impl& im = *impl_;
  std::lock_guard<std::mutex> lock(im.mutex);
  const ScreeningSettings& st = im.settings;
  const double v = c.speed;
  CheckCase(im.site, st, c);

  ScreeningResult res;
  res.speed = v;
  res.excitation = c.excitation;
  im.CheckSpeed(v, res.warnings);
  const TrainLayout train = LayoutOf(vehicle);
  res.axle_load = train.axle_load;

  // ---- record and cached transfers
  const RecordPlan record = PlanRecord(train.length, st, c);
  SpeedTransfer& sp = im.Speed(v, record.num_samples);
  const int bins = sp.num_bins;
  res.dt = sp.dt;
  res.df = sp.df;
  res.t0 = record.t0;
  res.freq.resize(bins);
  for (int k = 0; k < bins; ++k) res.freq[k] = k * sp.df;

  const StaticLoads loads = StaticLoadsOf(vehicle, train, v, sp.df, bins, im.site.track.support.sleeper_spacing, res);
  const std::vector<WheelSource> sources = c.excitation != Excitation::kAxleLoads
                                               ? im.DynamicSources(vehicle, c, train.groups, sp, res)
                                               : std::vector<WheelSource>{};
  // One-third octave bands from 1 Hz to the last centre within the computed range.
  for (const auto& b : bands::ThirdOctaveBands(1.0, 1000.0))
    if (b.center <= st.max_freq * (1.0 + 1e-9)) res.bands.push_back(b);
  im.ComputeReceivers(c, sp, loads, sources, record.num_samples, res);
  return res;
}

void Screening::Impl::CheckSpeed(double v, std::vector<std::string>& warnings) const {
  const double c_r = SlowestRayleighSpeed(site.soil);
  if (v >= kRefuseRayleighFraction * c_r) {
    std::ostringstream m;
    m << "speed " << units::MpsToKmh(v) << " km/h reaches the soil's Rayleigh wave speed ("
      << units::MpsToKmh(c_r) << " km/h): there is no subsonic steady state, and the decoupled track/soil model "
      << "(a frequency-independent foundation under the track) does not hold; screen speeds below "
      << units::MpsToKmh(kWarnRayleighFraction * c_r) << " km/h on this site";
    throw ConfigError(m.str());
  }
  if (v > kWarnRayleighFraction * c_r) {
    std::ostringstream m;
    m << "speed " << units::MpsToKmh(v) << " km/h is " << std::lround(100.0 * v / c_r)
      << " % of the soil's Rayleigh wave speed (" << units::MpsToKmh(c_r)
      << " km/h): the soil amplifies the quasi-static field, which the track's foundation model does not feel; "
      << "the linear screening holds below " << units::MpsToKmh(kWarnRayleighFraction * c_r) << " km/h here";
    warnings.push_back(m.str());
  }
}

std::vector<WheelSource> Screening::Impl::DynamicSources(const vehicle::VehicleParams& vehicle,
                                                         const ScreeningCase& c, const std::vector<BogieGroup>& groups,
                                                         const SpeedTransfer& sp, ScreeningResult& res) const {
  const double v = c.speed;
  const double l = site.track.support.sleeper_spacing;
  const double f_line_max = settings.max_freq * (1.0 + v / (0.9 * SlowestShearSpeed(site.soil))) + v / l;
  // The rail profile: the given one or the site's realisation of the seed (one concept,
  // unevenness::PeriodicProfile; the time domain reads the same).
  const unevenness::PeriodicProfile profile = c.excitation == Excitation::kFull
                                                  ? unevenness::RunProfile(site.unevenness, c.seed, c.profile)
                                                  : unevenness::PeriodicProfile();
  if (!profile.lines().empty()) {
    const double lp = profile.period();
    if (std::abs(lp - sp.period_bays * l) > 1e-9 * lp) throw InternalError("profile period differs from the screening's");
  }
  std::vector<WheelSource> sources;
  for (const BogieGroup& g : groups) {
    auto [front, rear] = GroupSources(vehicle, g, profile, sp, f_line_max, v, &g == &groups.front(), res);
    sources.push_back(std::move(front));
    sources.push_back(std::move(rear));
  }
  return sources;
}

std::pair<WheelSource, WheelSource> Screening::Impl::GroupSources(const vehicle::VehicleParams& vehicle,
                                                                  const BogieGroup& g,
                                                                  const unevenness::PeriodicProfile& profile,
                                                                  const SpeedTransfer& sp, double f_line_max, double v,
                                                                  bool first_group, ScreeningResult& res) const {
  const int N = sp.period_bays;
  const int bins = sp.num_bins;
  const double l = site.track.support.sleeper_spacing;
  const auto& alpha = ParametricAlpha();
  const vehicle::BogieModel bogie(*g.type, g.axle_spacing);
  const double k_h = vehicle::ContactStiffness(vehicle.contact, bogie);
  const ContactTable& ct = Contact(g.axle_spacing, f_line_max);
  const double p_wheel = bogie.static_wheel_load();
  // Lines: (index n on the dphi grid, complex amplitude h_n of Re sum h_n e^{i phi_n x}).
  std::vector<std::pair<long, Complex>> lines;
  for (const auto& line : profile.lines()) {
    if (v * line.wavenumber > units::kTwoPi * f_line_max) break;
    lines.emplace_back(std::lround(line.wavenumber / sp.dphi), unevenness::LineComplexAmplitude(line, 0.0));
  }
  if (settings.parametric_excitation)
    for (int p = 1; p <= kParametricHarmonics; ++p) {
      if (v * p / l > f_line_max) break;
      lines.emplace_back(static_cast<long>(p) * N, 2.0 * p_wheel * alpha[p]);
    }
  const long n_max = std::lround(units::kTwoPi * f_line_max / (v * sp.dphi));
  WheelSource front{CVec::Zero(bins), {}}, rear{CVec::Zero(bins), {}};
  front.lines.Resize(n_max);
  rear.lines.Resize(n_max);
  // Each line's dynamic wheel forces: a 5x5 solve per line, spread over the threads.
  std::vector<std::pair<Complex, Complex>> line_forces(lines.size());  // (front, rear)
  constexpr int kLinesPerTask = 128;
  const int num_lines = static_cast<int>(lines.size());
  ParallelFor((num_lines + kLinesPerTask - 1) / kLinesPerTask, num_threads, [&](int task) {
    for (int i = task * kLinesPerTask; i < std::min(num_lines, (task + 1) * kLinesPerTask); ++i) {
      const auto [n, h] = lines[static_cast<std::size_t>(i)];
      const double phi = n * sp.dphi;
      const double omega = v * phi;
      const Eigen::Matrix2cd total =
          contact::AddContactCompliance<Eigen::Matrix2cd>(bogie.WheelReceptance(omega) + ct.At(omega / units::kTwoPi), k_h);
      const Eigen::Matrix2cd a = total.inverse();
      // Unevenness at the wheels relative to each wheel's own position:
      // front sees h e^{-i phi a_f}, rear h e^{-i phi (a_f + L_a)}.
      const Complex rear_phase = std::exp(Complex(0.0, -phi * g.axle_spacing));
      const Complex half = 0.5 * h;  // positive-frequency component of Re(h e^{i Omega t})
      line_forces[static_cast<std::size_t>(i)] = {-(a(0, 0) + a(0, 1) * rear_phase) * half,
                                                  -(a(1, 0) / rear_phase + a(1, 1)) * half};
    }
  });
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const long n = lines[i].first;
    const auto& [g_front, g_rear] = line_forces[i];
    front.lines.Add(n, g_front);
    rear.lines.Add(n, g_rear);
    const double omega = v * (n * sp.dphi);
    if (first_group && omega <= units::kTwoPi * settings.max_freq) {
      res.contact_line_freq.push_back(omega / units::kTwoPi);
      res.contact_line_amplitude.push_back(2.0 * std::abs(g_front));
    }
  }
  for (double a0 : g.front_axle_offsets) {
    AddComb(front.comb, 1.0, a0 / v, sp.df);
    AddComb(rear.comb, 1.0, (a0 + g.axle_spacing) / v, sp.df);
  }
  return {std::move(front), std::move(rear)};
}

void Screening::Impl::ComputeReceivers(const ScreeningCase& c, SpeedTransfer& sp, const StaticLoads& loads,
                                       const std::vector<WheelSource>& sources, int num_samples,
                                       ScreeningResult& res) const {
  const ScreeningSettings& st = settings;
  const track::TrackParams& tp = site.track;
  const int bins = sp.num_bins;
  // Bin by bin, spread over the threads: each receiver's (and each track spectrum's)
  // value is the static comb times Psi at n = 0 plus, per source, its axle comb times
  // the dot product of its line amplitudes with the Psi window. (Summing the sources'
  // amplitudes first is no gain: the union of the receivers' windows at a bin is
  // about twice one window.)
  std::vector<LineSpan> source_lines;
  for (const WheelSource& s : sources) {
    RAILVIB_DEMAND(s.lines.n_max == sources.front().lines.n_max, "wheel sources on different line grids");
    source_lines.push_back({-s.lines.n_max, s.lines.n_max, s.lines.values.data()});
  }
  if (c.track_spectra) {
    res.rail_deflection = CVec::Zero(bins);
    res.ballast_force = CVec::Zero(bins);
  }
  // Tasks: each receiver (and the track spectra, if asked for) over one of
  // kBinChunks contiguous bin ranges, spread over the threads. Receiver-major order
  // streams each receiver's Psi windows once (measured 1.2x faster than bin-major);
  // the chunks balance the threads when the receivers do not divide evenly.
  // The time-origin shift exp(i omega_k t0), the same for every receiver.
  CVec to_t0(bins);
  for (int k = 0; k < bins; ++k) to_t0(k) = std::exp(Complex(0.0, units::kTwoPi * res.freq[k] * res.t0));
  if (c.track_spectra && sp.track_spectra_runs++ > 0 && sp.track_lines_rail.empty()) {
    sp.track_lines_rail.resize(bins);
    sp.track_lines_ballast.resize(bins);
    ParallelFor(bins, num_threads, [&](int k) {
      internal::ZoneLines(sp, k, sp.zones[k].rail, tp.support.sleeper_spacing, sp.track_lines_rail[k]);
      internal::ZoneLines(sp, k, sp.zones[k].ballast, tp.support.sleeper_spacing, sp.track_lines_ballast[k]);
    });
  }
  // The receivers in batches of at most max_receivers_in_memory (all at once when that
  // is 0 or not exceeded): a batch's transfers are read or built, its spectra and time
  // histories computed, and, when the run is batched, its transfers let go before the
  // next batch (each receiver's arithmetic is the same either way).
  const std::size_t num_receivers = c.distances.size();
  const std::size_t batch = st.max_receivers_in_memory > 0
                                ? std::min(num_receivers, static_cast<std::size_t>(st.max_receivers_in_memory))
                                : num_receivers;
  const bool batched = batch < num_receivers;
  res.receivers.resize(num_receivers);
  for (std::size_t first = 0; first < num_receivers; first += batch) {
    const std::size_t last = std::min(num_receivers, first + batch);
    const std::vector<double> batch_distances(c.distances.begin() + static_cast<std::ptrdiff_t>(first),
                                              c.distances.begin() + static_cast<std::ptrdiff_t>(last));
    ComputeBatch(c, sp, loads, sources, source_lines, to_t0, num_samples, first, batch_distances, res);
    if (batched)
      std::erase_if(sp.receivers, [&](const ReceiverTransfer& t) {
        return t.section == c.dynamic_section &&
               std::find(batch_distances.begin(), batch_distances.end(), t.distance) != batch_distances.end();
      });
  }
}

void Screening::Impl::ComputeBatch(const ScreeningCase& c, SpeedTransfer& sp, const StaticLoads& loads,
                                   const std::vector<WheelSource>& sources, const std::vector<LineSpan>& source_lines,
                                   const CVec& to_t0, int num_samples, std::size_t first,
                                   const std::vector<double>& batch_distances, ScreeningResult& res) const {
  const track::TrackParams& tp = site.track;
  const double v = c.speed;
  const int N = sp.period_bays;
  const int bins = sp.num_bins;
  const double d_far = *std::max_element(c.distances.begin(), c.distances.end());
  const bool dynamic_loads = c.excitation != Excitation::kAxleLoads;
  const CVec& comb_static = loads.comb;
  const std::size_t one_sided = fft::NumOneSidedBins(static_cast<std::size_t>(num_samples));
  std::vector<ReceiverTransfer*> receivers;
  LoadReceivers(sp, batch_distances, c.dynamic_section);
  for (double d : batch_distances) receivers.push_back(&Receiver(sp, d, d_far, c.dynamic_section, dynamic_loads));
  for (ReceiverTransfer* r : receivers) StaticShapes(*r, loads.delays, v, num_samples, sp.dt, res.t0);
  std::vector<CVec> spectra(receivers.size(), CVec::Zero(static_cast<Eigen::Index>(one_sided)));
  const bool with_track = c.track_spectra && first == 0;
  constexpr int kBinChunks = 4;
  const int num_units = static_cast<int>(receivers.size()) + (with_track ? 1 : 0);
  ParallelFor(num_units * kBinChunks, num_threads, [&](int task) {
    const auto unit = static_cast<std::size_t>(task / kBinChunks);
    const int chunk = task % kBinChunks;
    const int k_begin = bins * chunk / kBinChunks, k_end = bins * (chunk + 1) / kBinChunks;
    if (unit < receivers.size()) {
      const auto& tr = *receivers[unit];
      for (int k = std::max(k_begin, 1); k < k_end; ++k) {
        Complex dynamic_part = 0.0;
        if (!sources.empty()) {
          const internal::Window& w = tr.windows[k];
          dynamic_part = DynamicValue(k, w, tr.values.data() + w.offset, sources, source_lines);
        }
        spectra[unit](k) = (comb_static(k) * tr.psi_static(k) + dynamic_part) * to_t0(k);
      }
      return;
    }
    const bool stored = !sp.track_lines_rail.empty();
    CVec rail, ballast;
    for (int k = k_begin; k < k_end; ++k) {  // track spectra at the sleeper at x = 0 (paper Fig. 8)
      const internal::Window full{sp.first_line[k], N, 0};
      if (!stored) {
        internal::ZoneLines(sp, k, sp.zones[k].rail, tp.support.sleeper_spacing, rail);
        internal::ZoneLines(sp, k, sp.zones[k].ballast, tp.support.sleeper_spacing, ballast);
      }
      const Complex* rail_lines = stored ? sp.track_lines_rail[k].data() : rail.data();
      const Complex* ballast_lines = stored ? sp.track_lines_ballast[k].data() : ballast.data();
      res.rail_deflection(k) = comb_static(k) * sp.phi_static_rail(k) + DynamicValue(k, full, rail_lines, sources, source_lines);
      res.ballast_force(k) =
          comb_static(k) * sp.phi_static_ballast(k) + DynamicValue(k, full, ballast_lines, sources, source_lines);
    }
  });
  // Then the receivers' time histories and indicators, one receiver per thread.
  ParallelFor(static_cast<int>(receivers.size()), num_threads, [&](int r) {
    fft::OneSidedSpectrum spec;
    spec.values = std::move(spectra[static_cast<std::size_t>(r)]);
    spec.num_samples = static_cast<std::size_t>(num_samples);
    spec.dt = sp.dt;
    const ReceiverTransfer& tr = *receivers[static_cast<std::size_t>(r)];
    ReceiverResult rr;
    rr.distance = tr.distance;
    rr.spectrum = spec.values.head(bins);
    fft::OneSidedSpectrum rest = spec;
    for (int k = 1; k < bins; ++k)
      rest.values(k) -=
          Complex(0.0, units::kTwoPi * res.freq[k]) * comb_static(k) * tr.static_spectrum(k) * to_t0(k);
    rr.velocity = fft::InverseFft(rest) + tr.static_shapes * loads.wheel_loads;
    if (!rr.velocity.allFinite()) throw NumericalError("screening produced a non-finite ground velocity");
    rr.indicators = indicators::ComputeVibrationIndicators(rr.velocity, sp.dt);
    rr.ppv_per_axle_load = rr.indicators.ppv / res.axle_load;
    rr.band_rms = bands::BandRms(spec, res.bands);
    res.receivers[first + static_cast<std::size_t>(r)] = std::move(rr);
  });
}

CostEstimate Screening::EstimateCost(const vehicle::VehicleParams& vehicle, const ScreeningCase& c) const {
  const Impl& im = *impl_;
  const ScreeningSettings& st = im.settings;
  CheckCase(im.site, st, c);
  double train_length = 0.0;
  for (const auto& a : vehicle::Axles(vehicle)) train_length = std::max(train_length, a.position);
  CostEstimate e;
  e.num_samples = PlanRecord(train_length, st, c).num_samples;
  const double df = st.sample_rate / e.num_samples;
  e.num_bins = std::min(e.num_samples / 2 + 1, static_cast<int>(std::floor(st.max_freq / df)) + 1);
  e.num_lines = im.period_bays;
  e.num_receivers = c.distances.size();
  const double bins_lines = static_cast<double>(e.num_bins) * e.num_lines;
  // Bytes: the track transfer holds two double-precision complex values per bin and
  // zone sample (Phi of the ballast force and of the rail, internal::ZoneSamples), each
  // receiver at most one single-precision complex value per bin and line (its Psi
  // windows), and the receiver being built one double-precision value per bin and line
  // before its windows are cut; the ground transfer's remainder table about one complex
  // value per bin and 0.14 m of distance over its smallest reach (12 points per Rayleigh
  // wavelength of 1.6 m at 100 Hz on a soft soil).
  constexpr double kTrackBytesPerBin = 2 * 16.0 * (internal::kKappaSamples + 3);
  constexpr double kReceiverBytesPerBinLine = 8.0, kBuildBytesPerBinLine = 16.0;
  constexpr double kGreensSpacing = 0.14;  // [m]
  const double greens = 16.0 * e.num_bins * (st.ground.remainder_reach / kGreensSpacing);
  // An axle-loads run builds no dynamic lines (its receivers hold a few values per bin).
  const double receiver_lines = c.excitation == Excitation::kAxleLoads ? 0.0 : bins_lines;
  // A run holds at most max_receivers_in_memory receivers' transfers at once.
  const std::size_t held = st.max_receivers_in_memory > 0
                               ? std::min(e.num_receivers, static_cast<std::size_t>(st.max_receivers_in_memory))
                               : e.num_receivers;
  e.cache_memory = kTrackBytesPerBin * e.num_bins + kBuildBytesPerBinLine * receiver_lines +
                  kReceiverBytesPerBinLine * receiver_lines * static_cast<double>(held) + greens;
  // CPU seconds, calibrated on the Thalys at 150 km/h (1601 bins x 1024 lines, axle
  // loads, 4 to 160 receivers; measured 1.3 s + 0.13 s per receiver of user time, and
  // 7.6 MB per receiver against the 13 MB bound above): both parts scale with
  // bins x lines. The Green's table (built once per site and record length, then read
  // from the disk cache) is not included.
  constexpr double kReceiverSecondsPerBinLine = 8e-8, kTrackSecondsPerBinLine = 4.5e-7;
  e.seconds = bins_lines * kTrackSecondsPerBinLine +
              receiver_lines * kReceiverSecondsPerBinLine * static_cast<double>(e.num_receivers);
  return e;
}

}  // namespace railvib::screening
