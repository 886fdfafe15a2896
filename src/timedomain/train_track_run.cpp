#include "railvib/timedomain/train_track_run.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>
#include <thread>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include "railvib/contact/hertz.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/core/format.hpp"
#include "railvib/core/units.hpp"
#include "railvib/timedomain/newmark.hpp"
#include "railvib/track/track_model.hpp"
#include "railvib/unevenness/profile.hpp"
#include "railvib/unevenness/periodic_profile.hpp"
#include "railvib/vehicle/bogie_model.hpp"

namespace railvib::timedomain {

namespace {

constexpr int kWheelDof[2] = {vehicle::Index(vehicle::BogieDof::kWheel1), vehicle::Index(vehicle::BogieDof::kWheel2)};

// Round down to 1, 2, 2.5 or 5 x 10^n.
double RoundDownNice(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {5.0, 2.5, 2.0, 1.0})
    if (m * p <= x * (1.0 + 1e-12)) return m * p;
  return p;
}

// Unevenness sampled once over its period on a fine grid (one inverse FFT) and
// interpolated by 4-point cubic Lagrange: every wheel sees the same profile, so
// this replaces ~1e4 cosines per wheel and step. With 40 points per shortest
// wavelength the interpolation error is below 1e-5 of the amplitude.
class ProfileSampler {
 public:
  static constexpr double kPointsPerMinWavelength = 40.0;
  ProfileSampler() = default;
  ProfileSampler(const unevenness::PeriodicProfile& profile, double min_wavelength) {
    if (profile.lines().empty()) return;
    period_ = profile.period();
    const auto k_max = static_cast<std::size_t>(profile.last_index()) + 1;
    const auto n_fine = static_cast<std::size_t>(std::ceil(period_ / (min_wavelength / kPointsPerMinWavelength)));
    const std::size_t n = fft::GoodFftSize(std::max(n_fine, 2 * k_max + 2));
    h_ = profile.SamplePeriod(n);
    dx_ = period_ / static_cast<double>(n);
  }
  bool empty() const { return h_.size() == 0; }
  double operator()(double x) const {
    if (empty()) return 0.0;
    const auto n = static_cast<long>(h_.size());
    double u = std::fmod(x / dx_, static_cast<double>(n));
    if (u < 0) u += static_cast<double>(n);
    const long i = static_cast<long>(std::floor(u));
    const double s = u - static_cast<double>(i);
    auto at = [&](long j) { return h_(((j % n) + n) % n); };
    const double pm = at(i - 1), p0 = at(i), p1 = at(i + 1), p2 = at(i + 2);
    // 4-point Lagrange interpolation (exact for cubics).
    return (-s * (s - 1) * (s - 2) / 6.0) * pm + ((s + 1) * (s - 1) * (s - 2) / 2.0) * p0 +
           (-(s + 1) * s * (s - 2) / 2.0) * p1 + ((s + 1) * s * (s - 1) / 6.0) * p2;
  }

 private:
  Vec h_;
  double dx_ = 1.0, period_ = 1.0;
};

struct Wheel {
  double offset = 0.0;       // a_k [m]
  int bogie = -1;            // -1: a moving constant load (axle-loads mode)
  int dof = 0;               // local DOF in the bogie
  double static_load = 0.0;  // P [N]
  double hertz = 0.0;        // K_Hz
  double force = 0.0;        // current contact force [N]
  double delta = 0.0;        // current compression [m]
  bool in_contact = true;
  // Per-step geometry.
  bool on_track = false;
  track::RailPoint point{};
  double compliance = 0.0;
  double h = 0.0;
  int vdof = 0;                 // DOF in the stacked vehicle vector (5 b + dof)
  Eigen::Matrix<double, 5, 1> inv_col = Eigen::Matrix<double, 5, 1>::Zero();  // A_vehicle^{-1} e_vdof in its bogie block
};

struct Bogie {
  vehicle::BogieModel model;
  Vec gravity;
};

// Contact force F solving delta = s - c F(delta), s = delta at zero force
// (delta_cur + c F_used), F(delta) = K delta^1.5: monotone in delta, so Newton
// safeguarded by bisection on [0, s] always converges.
double SolveContact(double s, double c, double hertz, double delta_guess, double& delta_out) {
  if (s <= 0.0) {
    delta_out = s;
    return 0.0;
  }
  if (c <= 0.0) {
    delta_out = s;
    return contact::HertzForce(s, hertz);
  }
  double lo = 0.0, hi = s;
  double d = std::clamp(delta_guess, 0.0, s);
  if (d <= 0.0) d = 0.5 * s;
  for (int it = 0; it < 100; ++it) {
    const double f = contact::HertzForce(d, hertz);
    const double phi = d - s + c * f;
    if (phi > 0) hi = d; else lo = d;
    const double dphi = 1.0 + c * contact::HertzTangentStiffness(d, hertz);
    double next = d - phi / dphi;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - d) <= 1e-15 * s + 1e-18) {
      d = next;
      break;
    }
    d = next;
  }
  delta_out = d;
  return contact::HertzForce(d, hertz);
}

}  // namespace

double WheelContactFrequency(const vehicle::VehicleParams& vehicle) {
  double f_max = 0.0;
  for (const auto& b : vehicle.bogies) {
    const auto& type = vehicle::TypeOf(vehicle, b);
    const vehicle::BogieModel m(type, b.axle_spacing);
    const double k_h = vehicle::ContactStiffness(vehicle.contact, m);
    f_max = std::max(f_max, std::sqrt(k_h / (0.5 * type.wheelset_mass)) / (2.0 * std::numbers::pi));
  }
  return f_max;
}

double DefaultTimeStep(const vehicle::VehicleParams& vehicle, double max_freq) {
  const double f = std::max(max_freq, WheelContactFrequency(vehicle));
  return RoundDownNice(1.0 / (20.0 * f));
}

double MaxTimeStep(const vehicle::VehicleParams& vehicle, double max_freq, Excitation excitation) {
  const double f = excitation == Excitation::kAxleLoads ? max_freq
                                                        : std::max(max_freq, WheelContactFrequency(vehicle));
  return 1.0 / (10.0 * f);
}

void CheckTrainTrackSettings(const vehicle::VehicleParams& vehicle, double speed, Excitation excitation,
                             const TrainTrackSettings& s) {
  auto fail = [](const std::string& field, double value, const std::string& range) {
    throw ConfigError("train/track settings: " + field + " = " + GeneralNumber(value) + " is outside the allowed range " + range);
  };
  if (!(speed > 0.0) || !std::isfinite(speed)) fail("speed [m/s]", speed, "(0, inf)");
  if (!(s.flexible_length > 0.0) || !std::isfinite(s.flexible_length)) fail("flexible_length [m]", s.flexible_length, "(0, inf)");
  if (!(s.transition_length >= 0.0) || !std::isfinite(s.transition_length))
    fail("transition_length [m]", s.transition_length, "[0, inf)");
  if (!(s.transition_scale >= 1.0) || !std::isfinite(s.transition_scale)) fail("transition_scale", s.transition_scale, "[1, inf)");
  if (!(s.max_freq > 0.0) || !std::isfinite(s.max_freq)) fail("max_freq [Hz]", s.max_freq, "(0, inf)");
  if (s.elements_per_bay < 0 || s.elements_per_bay > 32)
    fail("elements_per_bay", s.elements_per_bay, "[1, 32] (0: the site's)");
  if (s.max_newton_iterations < 1) fail("max_newton_iterations", s.max_newton_iterations, "[1, inf)");
  if (s.num_threads < 0) fail("num_threads", s.num_threads, "[0, inf) (0: the machine's, at most 2)");
  if (!(s.max_mean_newton_fraction > 0.0 && s.max_mean_newton_fraction <= 1.0))
    fail("max_mean_newton_fraction", s.max_mean_newton_fraction, "(0, 1]");
  if (!(s.statistics_clearance >= 0.0)) fail("statistics_clearance [m]", s.statistics_clearance, "[0, inf)");
  if (!(s.statistics_settling_time >= 0.0)) fail("statistics_settling_time [s]", s.statistics_settling_time, "[0, inf)");
  const double dt_max = MaxTimeStep(vehicle, s.max_freq, excitation);
  if (!(s.dt >= 0.0) || !(s.dt <= dt_max)) {
    std::ostringstream m;
    m << "train/track settings: dt = " << s.dt << " s is outside the allowed range (0, " << dt_max
      << "] s (0: the default, " << DefaultTimeStep(vehicle, s.max_freq) << " s): ten steps per period of the "
      << (excitation == Excitation::kAxleLoads ? "highest frequency " + GeneralNumber(s.max_freq)
                                               : "wheel-on-contact-spring frequency " + GeneralNumber(WheelContactFrequency(vehicle)))
      << " Hz at least (Newmark's period error and the contact Newton grow beyond it)";
    throw ConfigError(m.str());
  }
  if (s.record_rate != 0.0) {
    const double dt = s.dt > 0.0 ? s.dt : DefaultTimeStep(vehicle, s.max_freq);
    const double lo = 2.5 * s.max_freq, hi = 1.0 / dt;
    if (!(s.record_rate >= lo) || !(s.record_rate <= hi * (1.0 + 1e-12))) {
      std::ostringstream m;
      m << "train/track settings: record_rate = " << s.record_rate << " Hz is outside the allowed range ["
        << lo << ", " << hi << "] Hz (2.5 x the highest frequency " << s.max_freq
        << " Hz, and at most one record per time step of " << dt << " s; 0: the default)";
      throw ConfigError(m.str());
    }
  }
  // Every other field against its bound in Serialize (the preset's; a struct built in code,
  // e.g. from Python, has not been through a preset). Except the lead-in: in code it may
  // be negative, the nose starting inside the section (a static state's tests), if finite.
  if (!std::isfinite(s.lead_in_length)) fail("lead_in_length [m]", s.lead_in_length, "(-inf, inf)");
  TrainTrackSettings bounded = s;
  bounded.lead_in_length = std::max(bounded.lead_in_length, 0.0);
  ValidateBounds(bounded, "train_track");
}

namespace {
// Sleepers of the FE section on either side of x = 0: the flexible half length and a
// transition, in whole bays.
int HalfSectionBays(const TrainTrackSettings& s, double bay) {
  return static_cast<int>(std::ceil((0.5 * s.flexible_length + s.transition_length) / bay - 1e-9));
}
}  // namespace

std::pair<double, double> ProfileSpan(const site::SiteParams& site, const TrainTrackSettings& s) {
  const double bay = site.track.support.sleeper_spacing;
  const double half = HalfSectionBays(s, bay) * bay;
  return {-half - s.lead_in_length, half};
}

TrainTrackResult RunTrainTrack(const site::SiteParams& site, const vehicle::VehicleParams& vehicle, double speed,
                               Excitation excitation, std::uint64_t seed, const TrainTrackSettings& s) {
  return RunTrainTrack(site, vehicle, speed, excitation,
                       excitation == Excitation::kFull ? unevenness::PeriodicProfile(
                                                             unevenness::RandomProfile(site.unevenness, seed))
                                                       : unevenness::PeriodicProfile(),
                       s);
}

namespace {

// One run of RunTrainTrack, in the stages of the file comment (train_track_run.hpp):
// the recording plan, the FE track section, the wheels and bogies, the timing, the
// static equilibrium, the integrators and point compliances, the initial state; then
// the steps (geometry, predictor, contact Newton, commit, statistics, records,
// safeguards) and the summary. The members are what the stages share.
class TrainTrackRun {
 public:
  TrainTrackRun(const site::SiteParams& site, const vehicle::VehicleParams& vehicle, double speed,
                Excitation excitation, const unevenness::PeriodicProfile& rail_profile, const TrainTrackSettings& s)
      : site_(site), vehicle_(vehicle), speed_(speed), excitation_(excitation), rail_profile_(rail_profile), s_(s),
        wall_start_(std::chrono::steady_clock::now()) {}

  TrainTrackResult Run() {
    CheckTrainTrackSettings(vehicle_, speed_, excitation_, s_);
    PlanRecording();
    BuildSection();
    BuildWheels();
    PlanTiming();
    SolveStaticEquilibrium();
    SetupIntegrators();
    InitialiseState();
    for (std::size_t n = 0; n < r_.num_steps; ++n) Step(n);
    Summarise();
    return std::move(r_);
  }

 private:
  // ---- setup stages ----
  void PlanRecording();
  void BuildSection();
  void BuildWheels();
  void PlanTiming();
  void SolveStaticEquilibrium();
  void StaticInitialGuess();
  void StaticNewton();
  void SetupIntegrators();
  void InitialiseState();
  // ---- one time step and its parts ----
  void Step(std::size_t n);
  void UpdateGeometry(double t1);
  int SolveContacts(double t1);
  void CommitStep();
  void UpdateContactStatistics(double t1);
  void RecordStep(std::size_t n);
  void CheckSafeguards(std::size_t n, double t1);
  void CheckEnergy(double t);
  void Summarise();
  // ---- helpers ----
  void Locate(Wheel& w, double t) const;
  double RailW(const Wheel& w, const Vec& q) const;
  void TrackForce(Vec& f) const;
  void VehicleForce(Vec& f) const;
  double HertzPotential() const;
  double Ballast(int j) const;
  void Record(std::size_t i);

  const site::SiteParams& site_;
  const vehicle::VehicleParams& vehicle_;
  const double speed_;
  const Excitation excitation_;
  const unevenness::PeriodicProfile& rail_profile_;
  const TrainTrackSettings& s_;
  const std::chrono::steady_clock::time_point wall_start_;
  TrainTrackResult r_;

  // Track section.
  track::TrackParams tp_;
  int n_half_ = 0, num_sleepers_ = 0, nt_ = 0;
  double half_ = 0.0;
  std::unique_ptr<track::TrackModel> model_;
  SpMat k_track_;
  // Wheels, bogies, profile.
  std::vector<Wheel> wheels_;
  std::vector<Bogie> bogies_;
  double p_ref_ = 0.0, a_last_ = 0.0;
  ProfileSampler profile_;
  // Static state.
  Vec q_static_;
  std::vector<Vec> z_static_;
  // Integrators and point compliances.
  std::unique_ptr<NewmarkIntegrator> track_int_, veh_int_;
  std::vector<Eigen::Matrix4d> blocks_;  // element blocks of A_track^{-1}
  std::vector<int> elem_of_dof_;         // element index from the w DOF of its first node
  int nv_ = 0;                           // all bogies stacked (5 DOFs each)
  Vec gravity_all_, z0_all_;
  // Energy reference, records, step state and statistics.
  double strain0_ = 0.0, hertz0_ = 0.0;
  int centre_w_ = 0;
  std::vector<double> kb_, db_, ballast_sum_;
  Vec ft_, fv_, q_, rhs_, z_;
  std::vector<double> dforce_;
  double newton_total_ = 0.0;
  int newton_max_ = 0;
  double flex_min_ = std::numeric_limits<double>::infinity(), flex_max_ = -std::numeric_limits<double>::infinity();
  double trans_min_ = std::numeric_limits<double>::infinity(), trans_max_ = -std::numeric_limits<double>::infinity();
  double force_tol_ = 0.0, max_mean_newton_ = 0.0;
};

// Mean Newton iterations are checked once this many steps have run (the first steps
// after the static state may take a few more).
constexpr std::size_t kNewtonMeanMinSteps = 100;

// Time step and recording (CheckTrainTrackSettings bounds both), and the part of the
// flexible section the contact statistics cover.
void TrainTrackRun::PlanRecording() {
  r_.speed = speed_;
  r_.excitation = excitation_;
  tp_ = site_.track;
  if (s_.elements_per_bay > 0) tp_.elements_per_bay = s_.elements_per_bay;
  r_.elements_per_bay = tp_.elements_per_bay;
  r_.flexible_length = s_.flexible_length;
  r_.transition_length = s_.transition_length;

  r_.dt = s_.dt > 0.0 ? s_.dt : DefaultTimeStep(vehicle_, s_.max_freq);
  if (tp_.elements_per_bay < 2)
    r_.warnings.push_back("1 element per sleeper bay misrepresents the rail between sleepers (advised >= 4)");
  const double record_rate = s_.record_rate > 0.0 ? s_.record_rate : 8.0 * s_.max_freq;
  r_.decimation = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(1.0 / (r_.dt * record_rate) + 1e-9)));
  r_.record_dt = r_.dt * static_cast<double>(r_.decimation);
  if (r_.record_dt > 1.0 / (2.5 * s_.max_freq))
    r_.warnings.push_back("recording interval " + GeneralNumber(r_.record_dt) + " s is coarse for " +
                          GeneralNumber(s_.max_freq) + " Hz");
  const double clearance = std::max(s_.statistics_clearance, speed_ * s_.statistics_settling_time);
  r_.statistics_half_length = 0.5 * s_.flexible_length - clearance;
  if (r_.statistics_half_length <= 0.0)
    r_.warnings.push_back("the flexible section (" + GeneralNumber(s_.flexible_length) +
                          " m) is not longer than twice the statistics clearance (" + GeneralNumber(clearance) +
                          " m): no contact force statistics on it");
}

// The FE section: sleepers at x_j = (j - n_half) L, the transitions' support scale, the
// rail clamped at both ends by penalty springs.
void TrainTrackRun::BuildSection() {
  const double bay = tp_.support.sleeper_spacing;
  n_half_ = HalfSectionBays(s_, bay);
  num_sleepers_ = 2 * n_half_ + 1;
  half_ = n_half_ * bay;
  r_.model_half_length = half_;
  std::vector<double> scale(num_sleepers_, 1.0);
  r_.sleeper_x.resize(num_sleepers_);
  for (int j = 0; j < num_sleepers_; ++j) {
    const double x = (j - n_half_) * bay;
    r_.sleeper_x[j] = x;
    const double beyond = std::abs(x) - 0.5 * s_.flexible_length;
    if (beyond > 0.0 && s_.transition_length > 0.0) {
      const double u = std::min(1.0, beyond / s_.transition_length);
      scale[j] = 1.0 + (s_.transition_scale - 1.0) * 0.5 * (1.0 - std::cos(std::numbers::pi * u));
    } else if (beyond > 0.0) {
      scale[j] = s_.transition_scale;
    }
  }
  model_ = std::make_unique<track::TrackModel>(tp_, num_sleepers_, scale);
  k_track_ = model_->stiffness_matrix();
  const int last = model_->num_rail_nodes() - 1;
  for (int node : {0, last}) {
    k_track_.coeffRef(model_->rail_w_dof(node), model_->rail_w_dof(node)) += s_.penalty_stiffness;
    k_track_.coeffRef(model_->rail_theta_dof(node), model_->rail_theta_dof(node)) += s_.penalty_stiffness;
  }
  nt_ = model_->num_dofs();
}

// Two wheels per bogie (moving constant loads in axle-loads mode), the bogie models and
// the rail profile's sampler.
void TrainTrackRun::BuildWheels() {
  double max_axle_load = 0.0;
  for (std::size_t b = 0; b < vehicle_.bogies.size(); ++b) {
    const auto& pl = vehicle_.bogies[b];
    const auto& type = vehicle::TypeOf(vehicle_, pl);
    vehicle::BogieModel bm(type, pl.axle_spacing);
    max_axle_load = std::max(max_axle_load, vehicle::StaticAxleLoad(type));
    const double k_hz = vehicle::HertzCoefficient(vehicle_.contact, type);
    for (int w = 0; w < 2; ++w) {
      Wheel wh;
      wh.offset = pl.centre_position + (w == 0 ? -0.5 : 0.5) * pl.axle_spacing;
      wh.bogie = excitation_ == Excitation::kAxleLoads ? -1 : static_cast<int>(b);
      wh.dof = kWheelDof[w];
      wh.static_load = bm.static_wheel_load();
      wh.hertz = k_hz;
      wh.force = wh.static_load;
      wheels_.push_back(wh);
    }
    if (excitation_ != Excitation::kAxleLoads) bogies_.push_back(Bogie{bm, bm.gravity_force()});
  }
  r_.axle_load = max_axle_load;
  for (const auto& w : wheels_) {
    r_.wheel_offset.push_back(w.offset);
    r_.static_wheel_load.push_back(w.static_load);
  }
  p_ref_ = max_axle_load / 2.0;
  a_last_ = wheels_.back().offset;
  if (excitation_ == Excitation::kFull && !rail_profile_.lines().empty()) {
    // Sampled at least as finely as the site's band asks (40 points per shortest
    // wavelength), and finer if the profile holds shorter wavelengths.
    const double shortest = units::kTwoPi / rail_profile_.lines().back().wavenumber;
    profile_ = ProfileSampler(rail_profile_, std::min(site_.unevenness.min_wavelength, shortest));
  }
}

// From the lead-in before the section to the run-out after the last wheel has left it,
// in whole records.
void TrainTrackRun::PlanTiming() {
  r_.t_start = (-half_ - s_.lead_in_length) / speed_;
  const double t_end = (half_ + a_last_) / speed_ + s_.run_out_time;
  const double duration = s_.max_duration > 0.0 ? std::min(s_.max_duration, t_end - r_.t_start) : t_end - r_.t_start;
  std::size_t num_steps = static_cast<std::size_t>(std::ceil(duration / r_.dt - 1e-9));
  num_steps = ((num_steps + r_.decimation - 1) / r_.decimation) * r_.decimation;
  r_.num_steps = num_steps;
}

void TrainTrackRun::Locate(Wheel& w, double t) const {
  const double x = speed_ * t - w.offset;
  w.on_track = x >= -half_ && x <= half_;
  if (w.on_track) w.point = model_->Locate(x + half_);
  w.h = profile_.empty() ? 0.0 : profile_(x);
  if (s_.unevenness_ramp_length > 0.0) {
    const double u = speed_ * (t - r_.t_start) / s_.unevenness_ramp_length;
    if (u < 1.0) w.h *= 0.5 * (1.0 - std::cos(std::numbers::pi * std::max(0.0, u)));
  }
}

double TrainTrackRun::RailW(const Wheel& w, const Vec& q) const {
  if (!w.on_track) return 0.0;
  double v = 0.0;
  for (int a = 0; a < 4; ++a) v += w.point.weights(a) * q(w.point.dofs[a]);
  return v;
}

// Newton on the whole nonlinear static problem (track, bogies under gravity, Hertz
// contacts), from the statically determinate wheel loads.
void TrainTrackRun::SolveStaticEquilibrium() {
  StaticInitialGuess();
  if (!bogies_.empty()) StaticNewton();
  r_.static_rail_state = q_static_;
}

// The start of the Newton iteration: the track under the statically determinate wheel
// loads, and each bogie on its wheels there.
void TrainTrackRun::StaticInitialGuess() {
  for (auto& w : wheels_) Locate(w, r_.t_start);
  q_static_ = Vec::Zero(nt_);
  z_static_.assign(bogies_.size(), Vec::Zero(vehicle::kNumBogieDofs));
  Eigen::SimplicialLDLT<SpMat> kt_ldlt(k_track_);
  if (kt_ldlt.info() != Eigen::Success) throw NumericalError("static equilibrium: track stiffness not factorisable");
  Vec f = Vec::Zero(nt_);
  for (const auto& w : wheels_)
    if (w.on_track)
      for (int a = 0; a < 4; ++a) f(w.point.dofs[a]) += w.point.weights(a) * w.static_load;
  q_static_ = kt_ldlt.solve(f);
  // Statically determinate initial guess for every bogie.
  for (std::size_t b = 0; b < bogies_.size(); ++b) {
    const auto& km = bogies_[b].model.stiffness_matrix();
    Vec z = Vec::Zero(vehicle::kNumBogieDofs);
    for (int wi = 0; wi < 2; ++wi) {
      const Wheel& w = wheels_[2 * b + wi];
      z(w.dof) = RailW(w, q_static_) + w.h + contact::HertzStaticCompression(w.static_load, w.hertz);
    }
    const Eigen::Matrix3d kss = km.topLeftCorner<3, 3>();
    const Eigen::Vector3d rhs = bogies_[b].gravity.head<3>() - km.topRightCorner<3, 2>() * z.tail<2>();
    z.head<3>() = kss.ldlt().solve(rhs);
    z_static_[b] = z;
  }
}

// Newton on the coupled static problem u = (q, z_1, .., z_nb): track and bogie stiffness,
// gravity, and the Hertz contacts' forces and tangent stiffness.
void TrainTrackRun::StaticNewton() {
  const int nb = static_cast<int>(bogies_.size());
  const int n = nt_ + 5 * nb;
  Vec u(n);
  u.head(nt_) = q_static_;
  for (int b = 0; b < nb; ++b) u.segment(nt_ + 5 * b, 5) = z_static_[b];
  std::vector<Triplet> kt;
  for (int c = 0; c < k_track_.outerSize(); ++c)
    for (SpMat::InnerIterator it(k_track_, c); it; ++it) kt.emplace_back(it.row(), it.col(), it.value());
  Vec fg = Vec::Zero(n);
  for (int b = 0; b < nb; ++b) {
    const auto& km = bogies_[b].model.stiffness_matrix();
    for (int i = 0; i < 5; ++i) {
      fg(nt_ + 5 * b + i) = bogies_[b].gravity(i);
      for (int j = 0; j < 5; ++j)
        if (km(i, j) != 0.0) kt.emplace_back(nt_ + 5 * b + i, nt_ + 5 * b + j, km(i, j));
    }
  }
  SpMat kfull(n, n);
  kfull.setFromTriplets(kt.begin(), kt.end());
  bool converged = false;
  for (int it = 1; it <= 50 && !converged; ++it) {
    Vec res = kfull * u - fg;
    std::vector<Triplet> jt = kt;
    for (auto& w : wheels_) {
      // b = e_w - N; delta = b^T u - h
      std::vector<std::pair<int, double>> bvec{{nt_ + 5 * w.bogie + w.dof, 1.0}};
      if (w.on_track)
        for (int a = 0; a < 4; ++a) bvec.emplace_back(w.point.dofs[a], -w.point.weights(a));
      double delta = -w.h;
      for (auto [i, v] : bvec) delta += v * u(i);
      const double fh = contact::HertzForce(delta, w.hertz);
      const double kk = contact::HertzTangentStiffness(delta, w.hertz);
      for (auto [i, v] : bvec) {
        res(i) += v * fh;
        for (auto [j, vj] : bvec) jt.emplace_back(i, j, kk * v * vj);
      }
    }
    // Converged when the force residual is at round-off of the static loads.
    if (res.lpNorm<Eigen::Infinity>() <= 1e-11 * p_ref_) {
      converged = true;
      break;
    }
    SpMat jac(n, n);
    jac.setFromTriplets(jt.begin(), jt.end());
    Eigen::SparseLU<SpMat> lu;
    lu.compute(jac);
    if (lu.info() != Eigen::Success) throw NumericalError("static equilibrium: singular tangent (a wheel without contact?)");
    const Vec du = lu.solve(-res);
    if (!du.allFinite()) throw NumericalError("static equilibrium: non-finite Newton update");
    u += du;
    r_.static_newton_iterations = it;
    if (du.lpNorm<Eigen::Infinity>() <= 1e-16) converged = true;  // stagnation at round-off
  }
  if (!converged) throw NumericalError("static equilibrium: Newton did not converge");
  q_static_ = u.head(nt_);
  for (int b = 0; b < nb; ++b) z_static_[b] = u.segment(nt_ + 5 * b, 5);
}

// The track's and the bogies' Newmark integrators, and what the contact Newton needs of
// their effective stiffness: the element blocks of A_track^{-1} and each wheel's column
// of A_vehicle^{-1}.
void TrainTrackRun::SetupIntegrators() {
  const int solve_threads = s_.num_threads > 0 ? std::min(s_.num_threads, 2)
                                               : (std::thread::hardware_concurrency() >= 2 ? 2 : 1);
  track_int_ = std::make_unique<NewmarkIntegrator>(model_->mass_matrix(), model_->damping_matrix(), k_track_, r_.dt,
                                                   solve_threads);
  const int num_nodes = model_->num_rail_nodes();
  blocks_.assign(num_nodes - 1, Eigen::Matrix4d::Zero());
  if (excitation_ != Excitation::kAxleLoads) {
    for (int k = 0; k < num_nodes; ++k) {
      for (int c = 0; c < 2; ++c) {
        const Vec col = track_int_->InverseColumn(model_->rail_w_dof(k) + c);
        if (k >= 1) {
          const int e = k - 1;
          const int d[4] = {model_->rail_w_dof(e), model_->rail_w_dof(e) + 1, model_->rail_w_dof(k),
                            model_->rail_w_dof(k) + 1};
          for (int a = 0; a < 4; ++a) blocks_[e](a, 2 + c) = col(d[a]);
        }
        if (k + 1 < num_nodes) {
          const int d[4] = {model_->rail_w_dof(k), model_->rail_w_dof(k) + 1, model_->rail_w_dof(k + 1),
                            model_->rail_w_dof(k + 1) + 1};
          for (int a = 0; a < 4; ++a) blocks_[k](a, c) = col(d[a]);
        }
      }
    }
  }
  elem_of_dof_.assign(nt_, -1);
  for (int e = 0; e + 1 < num_nodes; ++e) elem_of_dof_[model_->rail_w_dof(e)] = e;

  // All bogies in one block-diagonal system (5 DOFs each, stacked).
  nv_ = 5 * static_cast<int>(bogies_.size());
  gravity_all_ = Vec::Zero(nv_);
  z0_all_ = Vec::Zero(nv_);
  if (nv_ > 0) {
    std::vector<Triplet> mt, ct, kt;
    for (std::size_t b = 0; b < bogies_.size(); ++b) {
      const int o = 5 * static_cast<int>(b);
      const auto& bm = bogies_[b].model;
      for (int i = 0; i < 5; ++i) {
        gravity_all_(o + i) = bogies_[b].gravity(i);
        z0_all_(o + i) = z_static_[b](i);
        for (int j = 0; j < 5; ++j) {
          if (bm.mass_matrix()(i, j) != 0.0) mt.emplace_back(o + i, o + j, bm.mass_matrix()(i, j));
          if (bm.damping_matrix()(i, j) != 0.0) ct.emplace_back(o + i, o + j, bm.damping_matrix()(i, j));
          if (bm.stiffness_matrix()(i, j) != 0.0) kt.emplace_back(o + i, o + j, bm.stiffness_matrix()(i, j));
        }
      }
    }
    SpMat mv(nv_, nv_), cv(nv_, nv_), kv(nv_, nv_);
    mv.setFromTriplets(mt.begin(), mt.end());
    cv.setFromTriplets(ct.begin(), ct.end());
    kv.setFromTriplets(kt.begin(), kt.end());
    veh_int_ = std::make_unique<NewmarkIntegrator>(mv, cv, kv, r_.dt);
    for (auto& w : wheels_) {
      w.vdof = 5 * w.bogie + w.dof;
      w.inv_col = veh_int_->InverseColumn(w.vdof).segment<5>(5 * w.bogie);
    }
  }
}

void TrainTrackRun::TrackForce(Vec& f) const {
  f.setZero();
  for (const auto& w : wheels_)
    if (w.on_track)
      for (int a = 0; a < 4; ++a) f(w.point.dofs[a]) += w.point.weights(a) * w.force;
}

void TrainTrackRun::VehicleForce(Vec& f) const {
  f = gravity_all_;
  for (const auto& w : wheels_)
    if (w.bogie >= 0) f(w.vdof) -= w.force;
}

double TrainTrackRun::HertzPotential() const {
  double v = 0.0;
  for (const auto& w : wheels_)
    if (w.bogie >= 0 && w.delta > 0.0) v += 0.4 * w.hertz * std::pow(w.delta, 2.5);
  return v;
}

double TrainTrackRun::Ballast(int j) const {
  const Vec& q = track_int_->q();
  const Vec& v = track_int_->q_dot();
  const int zs = model_->sleeper_dof(j), zf = model_->foundation_dof(j);
  return kb_[j] * (q(zs) - q(zf)) + db_[j] * (v(zs) - v(zf));
}

void TrainTrackRun::Record(std::size_t i) {
  for (std::size_t k = 0; k < wheels_.size(); ++k) r_.contact_force(i, k) = wheels_[k].force;
  r_.rail_deflection(i) = track_int_->q()(centre_w_);
}

// The contact forces and compressions of the static state, the integrators started from
// it, the energy reference and the first record.
void TrainTrackRun::InitialiseState() {
  for (auto& w : wheels_) {
    if (w.bogie < 0) {
      w.force = w.static_load;  // a moving constant load, on or off the FE section
      continue;
    }
    w.delta = z_static_[w.bogie](w.dof) - RailW(w, q_static_) - w.h;
    w.force = contact::HertzForce(w.delta, w.hertz);
    w.in_contact = w.force > 0.0;
  }
  r_.static_contact_force.resize(wheels_.size());
  r_.static_rail_under_wheel.resize(wheels_.size());
  r_.static_wheel_position.resize(wheels_.size());
  r_.static_compression.resize(wheels_.size());
  for (std::size_t k = 0; k < wheels_.size(); ++k) {
    r_.static_contact_force(k) = wheels_[k].force;
    r_.static_rail_under_wheel(k) = RailW(wheels_[k], q_static_);
    r_.static_wheel_position(k) = speed_ * r_.t_start - wheels_[k].offset;
    r_.static_compression(k) = wheels_[k].bogie >= 0 ? wheels_[k].delta : 0.0;
  }
  r_.bogie_static_state = z_static_;
  ft_.resize(nt_);
  TrackForce(ft_);
  track_int_->Initialize(r_.t_start, q_static_, Vec::Zero(nt_), ft_);
  fv_.resize(nv_);
  if (veh_int_) {
    VehicleForce(fv_);
    veh_int_->Initialize(r_.t_start, z0_all_, Vec::Zero(nv_), fv_);
  }
  strain0_ = track_int_->StrainEnergy() + (veh_int_ ? veh_int_->StrainEnergy() : 0.0);
  hertz0_ = HertzPotential();

  const std::size_t num_records = r_.num_steps / r_.decimation + 1;
  r_.ballast_force = Mat::Zero(num_records, num_sleepers_);
  r_.contact_force = Mat::Zero(num_records, wheels_.size());
  r_.rail_deflection = Vec::Zero(num_records);
  r_.loss_of_contact_events.assign(wheels_.size(), 0);
  centre_w_ = model_->rail_w_dof(model_->sleeper_node(n_half_));
  kb_.resize(num_sleepers_);
  db_.resize(num_sleepers_);
  for (int j = 0; j < num_sleepers_; ++j) {
    kb_[j] = model_->BallastStiffness(j);
    db_[j] = model_->BallastDamping(j);
  }
  for (int j = 0; j < num_sleepers_; ++j) r_.ballast_force(0, j) = Ballast(j);
  Record(0);

  ballast_sum_.assign(num_sleepers_, 0.0);
  q_.resize(nt_);
  rhs_.resize(nt_);
  z_.resize(nv_);
  dforce_.assign(wheels_.size(), 0.0);
  force_tol_ = s_.newton_tolerance * p_ref_;
  max_mean_newton_ = s_.max_mean_newton_fraction * s_.max_newton_iterations;
}

// The energy balance dT + dU + D - W at t, into r_.energy; refused beyond the tolerance.
void TrainTrackRun::CheckEnergy(double t) {
  EnergySummary& en = r_.energy;
  double kin = track_int_->KineticEnergy(), strain = track_int_->StrainEnergy();
  double diss = track_int_->dissipated_energy(), work = track_int_->external_work(), wg = 0.0;
  if (veh_int_) {
    kin += veh_int_->KineticEnergy();
    strain += veh_int_->StrainEnergy();
    diss += veh_int_->dissipated_energy();
    work += veh_int_->external_work();
    wg = gravity_all_.dot(veh_int_->q() - z0_all_);
  }
  en.kinetic = kin;
  en.strain_change = strain - strain0_;
  en.static_strain = strain0_;
  en.dissipated = diss;
  en.gravity_work = wg;
  en.contact_work = work - wg;
  en.hertz_potential_change = HertzPotential() - hertz0_;
  en.input_work = en.contact_work + en.hertz_potential_change;
  en.residual = kin + en.strain_change + diss - work;
  const double scale = std::max({std::abs(wg), std::abs(en.contact_work), kin, std::abs(en.strain_change),
                                 std::abs(diss), strain0_, 1e-30});
  en.relative_residual = std::abs(en.residual) / scale;
  if (!(en.relative_residual <= s_.energy_tolerance))
    throw NumericalError("energy balance violated at t = " + GeneralNumber(t) + " s: dT + dU + D - W = " +
                         GeneralNumber(en.residual) + " J, " + GeneralNumber(en.relative_residual) +
                         " of the energy scale " + GeneralNumber(scale) + " J (tolerance " +
                         GeneralNumber(s_.energy_tolerance) + ")");
}

void TrainTrackRun::Step(std::size_t n) {
  const double t1 = r_.t_start + static_cast<double>(n + 1) * r_.dt;
  UpdateGeometry(t1);
  // Predictor with the previous contact forces.
  track_int_->PrepareStep();
  TrackForce(ft_);
  q_ = track_int_->history() + ft_;
  track_int_->SolveEffective(q_);
  if (veh_int_) {
    veh_int_->PrepareStep();
    VehicleForce(fv_);
    z_ = veh_int_->history() + fv_;
    veh_int_->SolveEffective(z_);
  }
  const int iterations = bogies_.empty() ? 0 : SolveContacts(t1);
  newton_total_ += iterations;
  newton_max_ = std::max(newton_max_, iterations);
  CommitStep();
  UpdateContactStatistics(t1);
  RecordStep(n);
  CheckSafeguards(n, t1);
  if (s_.progress && ((n + 1) % 500 == 0 || n + 1 == r_.num_steps))
    s_.progress(static_cast<double>(n + 1) / static_cast<double>(r_.num_steps));
}

// Each wheel's position, unevenness and point compliance at t1.
void TrainTrackRun::UpdateGeometry(double t1) {
  for (auto& w : wheels_) {
    Locate(w, t1);
    if (w.bogie >= 0) {
      w.compliance = w.inv_col(w.dof);
      if (w.on_track) {
        const int e = elem_of_dof_[w.point.dofs[0]];
        w.compliance += w.point.weights.dot(blocks_[e] * w.point.weights);
      }
    }
  }
}

// The contact Newton of one step (file comment of train_track_run.hpp): the scalar
// Hertz equation per contact with its point compliance, then one corrective solve,
// until no contact force changes by more than the tolerance. Returns the iterations.
int TrainTrackRun::SolveContacts(double t1) {
  int iterations = 0;
  for (;;) {
    ++iterations;
    double max_df = 0.0;
    for (std::size_t k = 0; k < wheels_.size(); ++k) {
      Wheel& w = wheels_[k];
      const double delta_cur = z_(w.vdof) - RailW(w, q_) - w.h;
      double delta_new = 0.0;
      const double f_new = SolveContact(delta_cur + w.compliance * w.force, w.compliance, w.hertz, delta_cur, delta_new);
      dforce_[k] = f_new - w.force;
      w.delta = delta_new;
      max_df = std::max(max_df, std::abs(dforce_[k]));
    }
    if (!std::isfinite(max_df))
      throw NumericalError("divergence: non-finite contact force at t = " + GeneralNumber(t1) + " s");
    if (max_df <= force_tol_) break;
    if (iterations > s_.max_newton_iterations)
      throw NumericalError("contact Newton did not converge at t = " + GeneralNumber(t1) + " s (force change " +
                           GeneralNumber(max_df) + " N after " + std::to_string(iterations) + " iterations)");
    rhs_.setZero();
    bool track_touched = false;
    for (std::size_t k = 0; k < wheels_.size(); ++k) {
      Wheel& w = wheels_[k];
      if (dforce_[k] == 0.0) continue;
      if (w.on_track) {
        track_touched = true;
        for (int a = 0; a < 4; ++a) rhs_(w.point.dofs[a]) += w.point.weights(a) * dforce_[k];
      }
      z_.segment<5>(5 * w.bogie) -= w.inv_col * dforce_[k];
      w.force += dforce_[k];
    }
    if (track_touched) {
      track_int_->SolveEffective(rhs_);
      q_ += rhs_;
    }
  }
  return iterations;
}

void TrainTrackRun::CommitStep() {
  TrackForce(ft_);
  track_int_->Advance(q_, ft_);
  if (veh_int_) {
    VehicleForce(fv_);
    veh_int_->Advance(z_, fv_);
  }
}

// Loss-of-contact events and the contact force range, on the flexible section and
// elsewhere on the FE model (file comment, "Statistics").
void TrainTrackRun::UpdateContactStatistics(double t1) {
  for (std::size_t k = 0; k < wheels_.size(); ++k) {
    Wheel& w = wheels_[k];
    if (w.bogie < 0) continue;
    const bool contact_now = w.force > 0.0;
    const bool flexible = std::abs(speed_ * t1 - w.offset) <= r_.statistics_half_length;
    if (w.in_contact && !contact_now) {
      ++r_.loss_of_contact_events[k];
      ++(flexible ? r_.flexible_loss_of_contact_events : r_.transition_loss_of_contact_events);
    }
    w.in_contact = contact_now;
    if (flexible) {
      flex_min_ = std::min(flex_min_, w.force);
      flex_max_ = std::max(flex_max_, w.force);
    } else if (w.on_track) {
      trans_min_ = std::min(trans_min_, w.force);
      trans_max_ = std::max(trans_max_, w.force);
    }
  }
}

// The ballast forces averaged over each record interval, and the record.
void TrainTrackRun::RecordStep(std::size_t n) {
  for (int j = 0; j < num_sleepers_; ++j) ballast_sum_[j] += Ballast(j);
  if ((n + 1) % r_.decimation != 0) return;
  const std::size_t i = (n + 1) / r_.decimation;
  for (int j = 0; j < num_sleepers_; ++j) {
    r_.ballast_force(i, j) = ballast_sum_[j] / static_cast<double>(r_.decimation);
    ballast_sum_[j] = 0.0;
  }
  Record(i);
}

// Divergence (every 50 steps), the energy balance and the contact Newton's mean effort.
void TrainTrackRun::CheckSafeguards(std::size_t n, double t1) {
  const std::size_t num_steps = r_.num_steps;
  if ((n + 1) % 50 == 0 || n + 1 == num_steps) {
    const Vec& qq = track_int_->q();
    const double qmax = qq.lpNorm<Eigen::Infinity>();
    double zmax = 0.0;
    if (veh_int_) zmax = (veh_int_->q() - z0_all_).lpNorm<Eigen::Infinity>();
    if (!std::isfinite(qmax) || !std::isfinite(zmax) || !track_int_->q_dot().allFinite())
      throw NumericalError("divergence: non-finite state at t = " + GeneralNumber(t1) + " s");
    if (qmax > s_.divergence_displacement || zmax > s_.divergence_displacement)
      throw NumericalError("divergence: displacement " + GeneralNumber(std::max(qmax, zmax)) + " m exceeds " +
                           GeneralNumber(s_.divergence_displacement) + " m at t = " + GeneralNumber(t1) + " s");
  }
  if ((n + 1) % static_cast<std::size_t>(std::max(1, s_.energy_check_interval)) == 0 || n + 1 == num_steps) {
    CheckEnergy(t1);
    const double mean = newton_total_ / static_cast<double>(n + 1);
    if (!bogies_.empty() && n + 1 >= std::min(kNewtonMeanMinSteps, num_steps) && mean > max_mean_newton_)
      throw NumericalError("contact Newton near its limit: " + GeneralNumber(mean) +
                           " iterations per step on average by t = " + GeneralNumber(t1) + " s, more than " +
                           GeneralNumber(s_.max_mean_newton_fraction) + " of the maximum " +
                           std::to_string(s_.max_newton_iterations) +
                           " (max_newton_iterations; a converged run takes about 2): the time step " +
                           GeneralNumber(r_.dt) + " s is too coarse for these contacts, or the maximum too small");
  }
}

void TrainTrackRun::Summarise() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r_.min_contact_force = flex_min_ <= flex_max_ ? flex_min_ : nan;
  r_.max_contact_force = flex_min_ <= flex_max_ ? flex_max_ : nan;
  r_.transition_min_contact_force = trans_min_ <= trans_max_ ? trans_min_ : nan;
  r_.transition_max_contact_force = trans_min_ <= trans_max_ ? trans_max_ : nan;
  if (excitation_ == Excitation::kAxleLoads) {  // constant loads: the static wheel load everywhere
    r_.min_contact_force = r_.max_contact_force = p_ref_;
    r_.transition_min_contact_force = r_.transition_max_contact_force = p_ref_;
  }
  for (int e : r_.loss_of_contact_events) r_.total_loss_of_contact_events += e;
  for (std::size_t b = 0; b < bogies_.size(); ++b) r_.bogie_final_state.push_back(veh_int_->q().segment<5>(5 * b));
  r_.mean_newton_iterations = r_.num_steps > 0 ? newton_total_ / static_cast<double>(r_.num_steps) : 0.0;
  r_.max_newton_iterations_used = newton_max_;
  r_.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
}

}  // namespace

TrainTrackResult RunTrainTrack(const site::SiteParams& site, const vehicle::VehicleParams& vehicle, double speed,
                               Excitation excitation, const unevenness::PeriodicProfile& rail_profile,
                               const TrainTrackSettings& s) {
  return TrainTrackRun(site, vehicle, speed, excitation, rail_profile, s).Run();
}

}  // namespace railvib::timedomain
