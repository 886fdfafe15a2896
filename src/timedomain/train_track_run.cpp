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

double DefaultTimeStep(const vehicle::VehicleParams& vehicle, double max_freq_hz) {
  const double f = std::max(max_freq_hz, WheelContactFrequency(vehicle));
  return RoundDownNice(1.0 / (20.0 * f));
}

double MaxTimeStep(const vehicle::VehicleParams& vehicle, double max_freq_hz, Excitation excitation) {
  const double f = excitation == Excitation::kAxleLoads ? max_freq_hz
                                                        : std::max(max_freq_hz, WheelContactFrequency(vehicle));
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
  if (!(s.max_freq_hz > 0.0) || !std::isfinite(s.max_freq_hz)) fail("max_freq_hz [Hz]", s.max_freq_hz, "(0, inf)");
  if (s.elements_per_bay < 0 || s.elements_per_bay > 32)
    fail("elements_per_bay", s.elements_per_bay, "[1, 32] (0: the site's)");
  if (s.max_newton_iterations < 1) fail("max_newton_iterations", s.max_newton_iterations, "[1, inf)");
  if (s.num_threads < 0) fail("num_threads", s.num_threads, "[0, inf) (0: the machine's, at most 2)");
  if (!(s.max_mean_newton_fraction > 0.0 && s.max_mean_newton_fraction <= 1.0))
    fail("max_mean_newton_fraction", s.max_mean_newton_fraction, "(0, 1]");
  if (!(s.statistics_clearance >= 0.0)) fail("statistics_clearance [m]", s.statistics_clearance, "[0, inf)");
  if (!(s.statistics_settling_time >= 0.0)) fail("statistics_settling_time [s]", s.statistics_settling_time, "[0, inf)");
  const double dt_max = MaxTimeStep(vehicle, s.max_freq_hz, excitation);
  if (!(s.dt >= 0.0) || !(s.dt <= dt_max)) {
    std::ostringstream m;
    m << "train/track settings: dt = " << s.dt << " s is outside the allowed range (0, " << dt_max
      << "] s (0: the default, " << DefaultTimeStep(vehicle, s.max_freq_hz) << " s): ten steps per period of the "
      << (excitation == Excitation::kAxleLoads ? "highest frequency " + GeneralNumber(s.max_freq_hz)
                                               : "wheel-on-contact-spring frequency " + GeneralNumber(WheelContactFrequency(vehicle)))
      << " Hz at least (Newmark's period error and the contact Newton grow beyond it)";
    throw ConfigError(m.str());
  }
  if (s.record_rate_hz != 0.0) {
    const double dt = s.dt > 0.0 ? s.dt : DefaultTimeStep(vehicle, s.max_freq_hz);
    const double lo = 2.5 * s.max_freq_hz, hi = 1.0 / dt;
    if (!(s.record_rate_hz >= lo) || !(s.record_rate_hz <= hi * (1.0 + 1e-12))) {
      std::ostringstream m;
      m << "train/track settings: record_rate_hz = " << s.record_rate_hz << " Hz is outside the allowed range ["
        << lo << ", " << hi << "] Hz (2.5 x the highest frequency " << s.max_freq_hz
        << " Hz, and at most one record per time step of " << dt << " s; 0: the default)";
      throw ConfigError(m.str());
    }
  }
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

TrainTrackResult RunTrainTrack(const site::SiteParams& site, const vehicle::VehicleParams& vehicle, double speed,
                               Excitation excitation, const unevenness::PeriodicProfile& rail_profile,
                               const TrainTrackSettings& s) {
  const auto wall_start = std::chrono::steady_clock::now();
  CheckTrainTrackSettings(vehicle, speed, excitation, s);

  TrainTrackResult r;
  r.speed = speed;
  r.excitation = excitation;
  track::TrackParams tp = site.track;
  if (s.elements_per_bay > 0) tp.elements_per_bay = s.elements_per_bay;
  r.elements_per_bay = tp.elements_per_bay;
  r.flexible_length = s.flexible_length;
  r.transition_length = s.transition_length;

  // ---- time step and recording (CheckTrainTrackSettings bounds both) ----
  r.dt = s.dt > 0.0 ? s.dt : DefaultTimeStep(vehicle, s.max_freq_hz);
  if (tp.elements_per_bay < 2)
    r.warnings.push_back("1 element per sleeper bay misrepresents the rail between sleepers (advised >= 4)");
  const double record_rate = s.record_rate_hz > 0.0 ? s.record_rate_hz : 8.0 * s.max_freq_hz;
  r.decimation = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(1.0 / (r.dt * record_rate) + 1e-9)));
  r.record_dt = r.dt * static_cast<double>(r.decimation);
  if (r.record_dt > 1.0 / (2.5 * s.max_freq_hz))
    r.warnings.push_back("recording interval " + GeneralNumber(r.record_dt) + " s is coarse for " + GeneralNumber(s.max_freq_hz) + " Hz");
  // ---- the part of the flexible section the contact statistics cover ----
  const double clearance = std::max(s.statistics_clearance, speed * s.statistics_settling_time);
  r.statistics_half_length = 0.5 * s.flexible_length - clearance;
  if (r.statistics_half_length <= 0.0)
    r.warnings.push_back("the flexible section (" + GeneralNumber(s.flexible_length) + " m) is not longer than twice the "
                         "statistics clearance (" + GeneralNumber(clearance) + " m): no contact force statistics on it");

  // ---- track section ----
  const double bay = tp.support.sleeper_spacing;
  const int n_half = HalfSectionBays(s, bay);
  const int num_sleepers = 2 * n_half + 1;
  const double half = n_half * bay;
  r.model_half_length = half;
  std::vector<double> scale(num_sleepers, 1.0);
  r.sleeper_x.resize(num_sleepers);
  for (int j = 0; j < num_sleepers; ++j) {
    const double x = (j - n_half) * bay;
    r.sleeper_x[j] = x;
    const double beyond = std::abs(x) - 0.5 * s.flexible_length;
    if (beyond > 0.0 && s.transition_length > 0.0) {
      const double u = std::min(1.0, beyond / s.transition_length);
      scale[j] = 1.0 + (s.transition_scale - 1.0) * 0.5 * (1.0 - std::cos(std::numbers::pi * u));
    } else if (beyond > 0.0) {
      scale[j] = s.transition_scale;
    }
  }
  const track::TrackModel model(tp, num_sleepers, scale);
  SpMat k_track = model.stiffness_matrix();
  {
    const int last = model.num_rail_nodes() - 1;
    for (int node : {0, last}) {
      k_track.coeffRef(model.rail_w_dof(node), model.rail_w_dof(node)) += s.penalty_stiffness;
      k_track.coeffRef(model.rail_theta_dof(node), model.rail_theta_dof(node)) += s.penalty_stiffness;
    }
  }
  const int nt = model.num_dofs();

  // ---- wheels and bogies ----
  std::vector<Wheel> wheels;
  std::vector<Bogie> bogies;
  double max_axle_load = 0.0;
  for (std::size_t b = 0; b < vehicle.bogies.size(); ++b) {
    const auto& pl = vehicle.bogies[b];
    const auto& type = vehicle::TypeOf(vehicle, pl);
    vehicle::BogieModel bm(type, pl.axle_spacing);
    max_axle_load = std::max(max_axle_load, vehicle::StaticAxleLoad(type));
    const double k_hz = vehicle::HertzCoefficient(vehicle.contact, type);
    for (int w = 0; w < 2; ++w) {
      Wheel wh;
      wh.offset = pl.centre_position + (w == 0 ? -0.5 : 0.5) * pl.axle_spacing;
      wh.bogie = excitation == Excitation::kAxleLoads ? -1 : static_cast<int>(b);
      wh.dof = kWheelDof[w];
      wh.static_load = bm.static_wheel_load();
      wh.hertz = k_hz;
      wh.force = wh.static_load;
      wheels.push_back(wh);
    }
    if (excitation != Excitation::kAxleLoads) {
      bogies.push_back(Bogie{bm, bm.gravity_force()});
    }
  }
  r.axle_load = max_axle_load;
  for (const auto& w : wheels) {
    r.wheel_offset.push_back(w.offset);
    r.static_wheel_load.push_back(w.static_load);
  }
  const double p_ref = max_axle_load / 2.0;
  const double a_last = wheels.back().offset;

  ProfileSampler profile;
  if (excitation == Excitation::kFull && !rail_profile.lines().empty()) {
    // Sampled at least as finely as the site's band asks (40 points per shortest
    // wavelength), and finer if the profile holds shorter wavelengths.
    const double shortest = units::kTwoPi / rail_profile.lines().back().wavenumber;
    profile = ProfileSampler(rail_profile, std::min(site.unevenness.min_wavelength, shortest));
  }

  // ---- timing ----
  r.t_start = (-half - s.lead_in_length) / speed;
  const double t_end = (half + a_last) / speed + s.run_out_time;
  const double duration = s.max_duration > 0.0 ? std::min(s.max_duration, t_end - r.t_start) : t_end - r.t_start;
  std::size_t num_steps = static_cast<std::size_t>(std::ceil(duration / r.dt - 1e-9));
  num_steps = ((num_steps + r.decimation - 1) / r.decimation) * r.decimation;
  r.num_steps = num_steps;

  auto locate = [&](Wheel& w, double t) {
    const double x = speed * t - w.offset;
    w.on_track = x >= -half && x <= half;
    if (w.on_track) w.point = model.Locate(x + half);
    w.h = profile.empty() ? 0.0 : profile(x);
    if (s.unevenness_ramp_length > 0.0) {
      const double u = speed * (t - r.t_start) / s.unevenness_ramp_length;
      if (u < 1.0) w.h *= 0.5 * (1.0 - std::cos(std::numbers::pi * std::max(0.0, u)));
    }
  };
  auto rail_w = [&](const Wheel& w, const Vec& q) {
    if (!w.on_track) return 0.0;
    double v = 0.0;
    for (int a = 0; a < 4; ++a) v += w.point.weights(a) * q(w.point.dofs[a]);
    return v;
  };

  // ---- static equilibrium (Newton on the whole system) ----
  for (auto& w : wheels) locate(w, r.t_start);
  Vec q_static = Vec::Zero(nt);
  std::vector<Vec> z_static(bogies.size(), Vec::Zero(vehicle::kNumBogieDofs));
  {
    Eigen::SimplicialLDLT<SpMat> kt_ldlt(k_track);
    if (kt_ldlt.info() != Eigen::Success) throw NumericalError("static equilibrium: track stiffness not factorisable");
    Vec f = Vec::Zero(nt);
    for (const auto& w : wheels)
      if (w.on_track)
        for (int a = 0; a < 4; ++a) f(w.point.dofs[a]) += w.point.weights(a) * w.static_load;
    q_static = kt_ldlt.solve(f);
    // Statically determinate initial guess for every bogie.
    for (std::size_t b = 0; b < bogies.size(); ++b) {
      const auto& km = bogies[b].model.stiffness_matrix();
      Vec z = Vec::Zero(vehicle::kNumBogieDofs);
      for (int wi = 0; wi < 2; ++wi) {
        const Wheel& w = wheels[2 * b + wi];
        z(w.dof) = rail_w(w, q_static) + w.h + contact::HertzStaticCompression(w.static_load, w.hertz);
      }
      const Eigen::Matrix3d kss = km.topLeftCorner<3, 3>();
      const Eigen::Vector3d rhs = bogies[b].gravity.head<3>() - km.topRightCorner<3, 2>() * z.tail<2>();
      z.head<3>() = kss.ldlt().solve(rhs);
      z_static[b] = z;
    }
    if (!bogies.empty()) {
      const int nb = static_cast<int>(bogies.size());
      const int n = nt + 5 * nb;
      Vec u(n);
      u.head(nt) = q_static;
      for (int b = 0; b < nb; ++b) u.segment(nt + 5 * b, 5) = z_static[b];
      std::vector<Triplet> kt;
      for (int c = 0; c < k_track.outerSize(); ++c)
        for (SpMat::InnerIterator it(k_track, c); it; ++it) kt.emplace_back(it.row(), it.col(), it.value());
      Vec fg = Vec::Zero(n);
      for (int b = 0; b < nb; ++b) {
        const auto& km = bogies[b].model.stiffness_matrix();
        for (int i = 0; i < 5; ++i) {
          fg(nt + 5 * b + i) = bogies[b].gravity(i);
          for (int j = 0; j < 5; ++j)
            if (km(i, j) != 0.0) kt.emplace_back(nt + 5 * b + i, nt + 5 * b + j, km(i, j));
        }
      }
      SpMat kfull(n, n);
      kfull.setFromTriplets(kt.begin(), kt.end());
      bool converged = false;
      for (int it = 1; it <= 50 && !converged; ++it) {
        Vec res = kfull * u - fg;
        std::vector<Triplet> jt = kt;
        for (auto& w : wheels) {
          // b = e_w - N; delta = b^T u - h
          std::vector<std::pair<int, double>> bvec{{nt + 5 * w.bogie + w.dof, 1.0}};
          if (w.on_track)
            for (int a = 0; a < 4; ++a) bvec.emplace_back(w.point.dofs[a], -w.point.weights(a));
          double delta = -w.h;
          for (auto [i, v] : bvec) delta += v * u(i);
          const double f = contact::HertzForce(delta, w.hertz);
          const double kk = contact::HertzTangentStiffness(delta, w.hertz);
          for (auto [i, v] : bvec) {
            res(i) += v * f;
            for (auto [j, vj] : bvec) jt.emplace_back(i, j, kk * v * vj);
          }
        }
        // Converged when the force residual is at round-off of the static loads.
        if (res.lpNorm<Eigen::Infinity>() <= 1e-11 * p_ref) {
          converged = true;
          break;
        }
        SpMat jac(n, n);
        jac.setFromTriplets(jt.begin(), jt.end());
        Eigen::SparseLU<SpMat> lu;
        lu.compute(jac);
        if (lu.info() != Eigen::Success)
          throw NumericalError("static equilibrium: singular tangent (a wheel without contact?)");
        const Vec du = lu.solve(-res);
        if (!du.allFinite()) throw NumericalError("static equilibrium: non-finite Newton update");
        u += du;
        r.static_newton_iterations = it;
        if (du.lpNorm<Eigen::Infinity>() <= 1e-16) converged = true;  // stagnation at round-off
      }
      if (!converged) throw NumericalError("static equilibrium: Newton did not converge");
      q_static = u.head(nt);
      for (int b = 0; b < nb; ++b) z_static[b] = u.segment(nt + 5 * b, 5);
    }
  }
  r.static_rail_state = q_static;

  // ---- dynamic run ----
  const int solve_threads = s.num_threads > 0 ? std::min(s.num_threads, 2)
                                              : (std::thread::hardware_concurrency() >= 2 ? 2 : 1);
  NewmarkIntegrator track_int(model.mass_matrix(), model.damping_matrix(), k_track, r.dt, solve_threads);
  // Element blocks of A_track^{-1} for the point compliances.
  const int num_nodes = model.num_rail_nodes();
  std::vector<Eigen::Matrix4d> blocks(num_nodes - 1, Eigen::Matrix4d::Zero());
  if (excitation != Excitation::kAxleLoads) {
    for (int k = 0; k < num_nodes; ++k) {
      for (int c = 0; c < 2; ++c) {
        const Vec col = track_int.InverseColumn(model.rail_w_dof(k) + c);
        if (k >= 1) {
          const int e = k - 1;
          const int d[4] = {model.rail_w_dof(e), model.rail_w_dof(e) + 1, model.rail_w_dof(k), model.rail_w_dof(k) + 1};
          for (int a = 0; a < 4; ++a) blocks[e](a, 2 + c) = col(d[a]);
        }
        if (k + 1 < num_nodes) {
          const int d[4] = {model.rail_w_dof(k), model.rail_w_dof(k) + 1, model.rail_w_dof(k + 1), model.rail_w_dof(k + 1) + 1};
          for (int a = 0; a < 4; ++a) blocks[k](a, c) = col(d[a]);
        }
      }
    }
  }
  // Element index from the w DOF of its first node.
  std::vector<int> elem_of_dof(nt, -1);
  for (int e = 0; e + 1 < num_nodes; ++e) elem_of_dof[model.rail_w_dof(e)] = e;

  auto track_force = [&](Vec& f) {
    f.setZero();
    for (const auto& w : wheels)
      if (w.on_track)
        for (int a = 0; a < 4; ++a) f(w.point.dofs[a]) += w.point.weights(a) * w.force;
  };
  // All bogies in one block-diagonal system (5 DOFs each, stacked).
  const int nv = 5 * static_cast<int>(bogies.size());
  std::unique_ptr<NewmarkIntegrator> veh_int;
  Vec gravity_all = Vec::Zero(nv), z0_all = Vec::Zero(nv);
  if (nv > 0) {
    std::vector<Triplet> mt, ct, kt;
    for (std::size_t b = 0; b < bogies.size(); ++b) {
      const int o = 5 * static_cast<int>(b);
      const auto& bm = bogies[b].model;
      for (int i = 0; i < 5; ++i) {
        gravity_all(o + i) = bogies[b].gravity(i);
        z0_all(o + i) = z_static[b](i);
        for (int j = 0; j < 5; ++j) {
          if (bm.mass_matrix()(i, j) != 0.0) mt.emplace_back(o + i, o + j, bm.mass_matrix()(i, j));
          if (bm.damping_matrix()(i, j) != 0.0) ct.emplace_back(o + i, o + j, bm.damping_matrix()(i, j));
          if (bm.stiffness_matrix()(i, j) != 0.0) kt.emplace_back(o + i, o + j, bm.stiffness_matrix()(i, j));
        }
      }
    }
    SpMat mv(nv, nv), cv(nv, nv), kv(nv, nv);
    mv.setFromTriplets(mt.begin(), mt.end());
    cv.setFromTriplets(ct.begin(), ct.end());
    kv.setFromTriplets(kt.begin(), kt.end());
    veh_int = std::make_unique<NewmarkIntegrator>(mv, cv, kv, r.dt);
    for (auto& w : wheels) {
      w.vdof = 5 * w.bogie + w.dof;
      w.inv_col = veh_int->InverseColumn(w.vdof).segment<5>(5 * w.bogie);
    }
  }
  auto vehicle_force = [&](Vec& f) {
    f = gravity_all;
    for (const auto& w : wheels)
      if (w.bogie >= 0) f(w.vdof) -= w.force;
  };

  // Initial contact forces and compressions from the static state.
  for (auto& w : wheels) {
    if (w.bogie < 0) {
      w.force = w.static_load;  // a moving constant load, on or off the FE section
      continue;
    }
    w.delta = z_static[w.bogie](w.dof) - rail_w(w, q_static) - w.h;
    w.force = contact::HertzForce(w.delta, w.hertz);
    w.in_contact = w.force > 0.0;
  }
  r.static_contact_force.resize(wheels.size());
  r.static_rail_under_wheel.resize(wheels.size());
  r.static_wheel_position.resize(wheels.size());
  r.static_compression.resize(wheels.size());
  for (std::size_t k = 0; k < wheels.size(); ++k) {
    r.static_contact_force(k) = wheels[k].force;
    r.static_rail_under_wheel(k) = rail_w(wheels[k], q_static);
    r.static_wheel_position(k) = speed * r.t_start - wheels[k].offset;
    r.static_compression(k) = wheels[k].bogie >= 0 ? wheels[k].delta : 0.0;
  }
  r.bogie_static_state = z_static;
  Vec ft(nt);
  track_force(ft);
  track_int.Initialize(r.t_start, q_static, Vec::Zero(nt), ft);
  Vec fv(nv);
  if (veh_int) {
    vehicle_force(fv);
    veh_int->Initialize(r.t_start, z0_all, Vec::Zero(nv), fv);
  }
  auto hertz_potential = [&] {
    double v = 0.0;
    for (const auto& w : wheels)
      if (w.bogie >= 0 && w.delta > 0.0) v += 0.4 * w.hertz * std::pow(w.delta, 2.5);
    return v;
  };
  const double strain0 = [&] {
    return track_int.StrainEnergy() + (veh_int ? veh_int->StrainEnergy() : 0.0);
  }();
  const double hertz0 = hertz_potential();

  const std::size_t num_records = num_steps / r.decimation + 1;
  r.ballast_force = Mat::Zero(num_records, num_sleepers);
  r.contact_force = Mat::Zero(num_records, wheels.size());
  r.rail_deflection = Vec::Zero(num_records);
  r.loss_of_contact_events.assign(wheels.size(), 0);
  const int centre_w = model.rail_w_dof(model.sleeper_node(n_half));
  std::vector<double> kb(num_sleepers), db(num_sleepers);
  for (int j = 0; j < num_sleepers; ++j) {
    kb[j] = model.BallastStiffness(j);
    db[j] = model.BallastDamping(j);
  }
  auto ballast = [&](int j) {
    const Vec& q = track_int.q();
    const Vec& v = track_int.q_dot();
    const int zs = model.sleeper_dof(j), zf = model.foundation_dof(j);
    return kb[j] * (q(zs) - q(zf)) + db[j] * (v(zs) - v(zf));
  };
  auto record = [&](std::size_t i) {
    for (std::size_t k = 0; k < wheels.size(); ++k) r.contact_force(i, k) = wheels[k].force;
    r.rail_deflection(i) = track_int.q()(centre_w);
  };
  for (int j = 0; j < num_sleepers; ++j) r.ballast_force(0, j) = ballast(j);
  record(0);

  EnergySummary& en = r.energy;
  auto energy_check = [&](double t) {
    double kin = track_int.KineticEnergy(), strain = track_int.StrainEnergy();
    double diss = track_int.dissipated_energy(), work = track_int.external_work(), wg = 0.0;
    if (veh_int) {
      kin += veh_int->KineticEnergy();
      strain += veh_int->StrainEnergy();
      diss += veh_int->dissipated_energy();
      work += veh_int->external_work();
      wg = gravity_all.dot(veh_int->q() - z0_all);
    }
    en.kinetic = kin;
    en.strain_change = strain - strain0;
    en.static_strain = strain0;
    en.dissipated = diss;
    en.gravity_work = wg;
    en.contact_work = work - wg;
    en.hertz_potential_change = hertz_potential() - hertz0;
    en.input_work = en.contact_work + en.hertz_potential_change;
    en.residual = kin + en.strain_change + diss - work;
    const double scale = std::max({std::abs(wg), std::abs(en.contact_work), kin, std::abs(en.strain_change),
                                   std::abs(diss), strain0, 1e-30});
    en.relative_residual = std::abs(en.residual) / scale;
    if (!(en.relative_residual <= s.energy_tolerance))
      throw NumericalError("energy balance violated at t = " + GeneralNumber(t) + " s: dT + dU + D - W = " + GeneralNumber(en.residual) +
                           " J, " + GeneralNumber(en.relative_residual) + " of the energy scale " + GeneralNumber(scale) +
                           " J (tolerance " + GeneralNumber(s.energy_tolerance) + ")");
  };

  std::vector<double> ballast_sum(num_sleepers, 0.0);
  Vec q(nt), dq(nt), rhs(nt);
  Vec z(nv);
  std::vector<double> dforce(wheels.size(), 0.0);
  double newton_total = 0.0;
  int newton_max = 0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double flex_min = kInf, flex_max = -kInf, trans_min = kInf, trans_max = -kInf;
  const double force_tol = s.newton_tolerance * p_ref;
  const double max_mean_newton = s.max_mean_newton_fraction * s.max_newton_iterations;
  // Mean Newton iterations are checked once this many steps have run (the first steps
  // after the static state may take a few more).
  constexpr std::size_t kNewtonMeanMinSteps = 100;

  for (std::size_t n = 0; n < num_steps; ++n) {
    const double t1 = r.t_start + static_cast<double>(n + 1) * r.dt;
    for (auto& w : wheels) {
      locate(w, t1);
      if (w.bogie >= 0) {
        w.compliance = w.inv_col(w.dof);
        if (w.on_track) {
          const int e = elem_of_dof[w.point.dofs[0]];
          w.compliance += w.point.weights.dot(blocks[e] * w.point.weights);
        }
      }
    }
    // Predictor with the previous contact forces.
    track_int.PrepareStep();
    track_force(ft);
    q = track_int.history() + ft;
    track_int.SolveEffective(q);
    if (veh_int) {
      veh_int->PrepareStep();
      vehicle_force(fv);
      z = veh_int->history() + fv;
      veh_int->SolveEffective(z);
    }
    int iterations = 0;
    if (!bogies.empty()) {
      for (;;) {
        ++iterations;
        double max_df = 0.0;
        for (std::size_t k = 0; k < wheels.size(); ++k) {
          Wheel& w = wheels[k];
          const double delta_cur = z(w.vdof) - rail_w(w, q) - w.h;
          double delta_new = 0.0;
          const double f_new = SolveContact(delta_cur + w.compliance * w.force, w.compliance, w.hertz, delta_cur, delta_new);
          dforce[k] = f_new - w.force;
          w.delta = delta_new;
          max_df = std::max(max_df, std::abs(dforce[k]));
        }
        if (!std::isfinite(max_df))
          throw NumericalError("divergence: non-finite contact force at t = " + GeneralNumber(t1) + " s");
        if (max_df <= force_tol) break;
        if (iterations > s.max_newton_iterations)
          throw NumericalError("contact Newton did not converge at t = " + GeneralNumber(t1) + " s (force change " +
                               GeneralNumber(max_df) + " N after " + std::to_string(iterations) + " iterations)");
        rhs.setZero();
        bool track_touched = false;
        for (std::size_t k = 0; k < wheels.size(); ++k) {
          Wheel& w = wheels[k];
          if (dforce[k] == 0.0) continue;
          if (w.on_track) {
            track_touched = true;
            for (int a = 0; a < 4; ++a) rhs(w.point.dofs[a]) += w.point.weights(a) * dforce[k];
          }
          z.segment<5>(5 * w.bogie) -= w.inv_col * dforce[k];
          w.force += dforce[k];
        }
        if (track_touched) {
          track_int.SolveEffective(rhs);
          q += rhs;
        }
      }
    }
    newton_total += iterations;
    newton_max = std::max(newton_max, iterations);
    // Commit.
    track_force(ft);
    track_int.Advance(q, ft);
    if (veh_int) {
      vehicle_force(fv);
      veh_int->Advance(z, fv);
    }
    for (std::size_t k = 0; k < wheels.size(); ++k) {
      Wheel& w = wheels[k];
      if (w.bogie < 0) continue;
      const bool contact_now = w.force > 0.0;
      const bool flexible = std::abs(speed * t1 - w.offset) <= r.statistics_half_length;
      if (w.in_contact && !contact_now) {
        ++r.loss_of_contact_events[k];
        ++(flexible ? r.flexible_loss_of_contact_events : r.transition_loss_of_contact_events);
      }
      w.in_contact = contact_now;
      if (flexible) {
        flex_min = std::min(flex_min, w.force);
        flex_max = std::max(flex_max, w.force);
      } else if (w.on_track) {
        trans_min = std::min(trans_min, w.force);
        trans_max = std::max(trans_max, w.force);
      }
    }
    for (int j = 0; j < num_sleepers; ++j) ballast_sum[j] += ballast(j);
    if ((n + 1) % r.decimation == 0) {
      const std::size_t i = (n + 1) / r.decimation;
      for (int j = 0; j < num_sleepers; ++j) {
        r.ballast_force(i, j) = ballast_sum[j] / static_cast<double>(r.decimation);
        ballast_sum[j] = 0.0;
      }
      record(i);
    }
    // Divergence and energy safeguards.
    if ((n + 1) % 50 == 0 || n + 1 == num_steps) {
      const Vec& qq = track_int.q();
      const double qmax = qq.lpNorm<Eigen::Infinity>();
      double zmax = 0.0;
      if (veh_int) zmax = (veh_int->q() - z0_all).lpNorm<Eigen::Infinity>();
      if (!std::isfinite(qmax) || !std::isfinite(zmax) || !track_int.q_dot().allFinite())
        throw NumericalError("divergence: non-finite state at t = " + GeneralNumber(t1) + " s");
      if (qmax > s.divergence_displacement || zmax > s.divergence_displacement)
        throw NumericalError("divergence: displacement " + GeneralNumber(std::max(qmax, zmax)) + " m exceeds " +
                             GeneralNumber(s.divergence_displacement) + " m at t = " + GeneralNumber(t1) + " s");
    }
    if ((n + 1) % static_cast<std::size_t>(std::max(1, s.energy_check_interval)) == 0 || n + 1 == num_steps) {
      energy_check(t1);
      const double mean = newton_total / static_cast<double>(n + 1);
      if (!bogies.empty() && n + 1 >= std::min(kNewtonMeanMinSteps, num_steps) && mean > max_mean_newton)
        throw NumericalError("contact Newton near its limit: " + GeneralNumber(mean) + " iterations per step on average by t = " +
                             GeneralNumber(t1) + " s, more than " + GeneralNumber(s.max_mean_newton_fraction) + " of the maximum " +
                             std::to_string(s.max_newton_iterations) + " (max_newton_iterations; a converged run "
                             "takes about 2): the time step " + GeneralNumber(r.dt) + " s is too coarse for these contacts, "
                             "or the maximum too small");
    }
    if (s.progress && ((n + 1) % 500 == 0 || n + 1 == num_steps))
      s.progress(static_cast<double>(n + 1) / static_cast<double>(num_steps));
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.min_contact_force = flex_min <= flex_max ? flex_min : nan;
  r.max_contact_force = flex_min <= flex_max ? flex_max : nan;
  r.transition_min_contact_force = trans_min <= trans_max ? trans_min : nan;
  r.transition_max_contact_force = trans_min <= trans_max ? trans_max : nan;
  if (excitation == Excitation::kAxleLoads) {  // constant loads: the static wheel load everywhere
    r.min_contact_force = r.max_contact_force = p_ref;
    r.transition_min_contact_force = r.transition_max_contact_force = p_ref;
  }
  for (int e : r.loss_of_contact_events) r.total_loss_of_contact_events += e;
  for (std::size_t b = 0; b < bogies.size(); ++b) r.bogie_final_state.push_back(veh_int->q().segment<5>(5 * b));
  r.mean_newton_iterations = num_steps > 0 ? newton_total / static_cast<double>(num_steps) : 0.0;
  r.max_newton_iterations_used = newton_max;
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return r;
}

}  // namespace railvib::timedomain
