// The verification path's train/track run: static equilibrium against the linear
// static solution, rest without drift, the moving load against the quasi-static
// deflection, loss of contact, the energy balance and divergence detection.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "railvib/contact/hertz.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/split_banded_lu.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/screening/track_receptance.hpp"
#include "railvib/timedomain/train_track_run.hpp"
#include "railvib/vehicle/bogie_model.hpp"

using namespace railvib;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {
// The Thalys preset cut down to its first bogie (fast runs).
vehicle::VehicleParams OneBogie() {
  auto v = io::LoadVehicle("thalys");
  v.bogies.resize(1);
  return v;
}

// A short section: 30 m flexible, 6 m transitions.
timedomain::TrainTrackSettings ShortSection() {
  timedomain::TrainTrackSettings s;
  s.flexible_length = 30.0;
  s.transition_length = 6.0;
  return s;
}

// Static rail deflection under each wheel of a bogie from TrackReceptance (a
// separate 121-sleeper FE track with free ends), by superposition of the two loads.
std::vector<double> ReceptanceStatic(const site::SiteParams& site, const std::vector<double>& x_rel, double load) {
  const screening::TrackReceptance tr(site.track);
  std::vector<double> w(x_rel.size(), 0.0);
  for (double xl : x_rel) {
    const Vec u = tr.StaticResponse(tr.centre() + xl, load);
    for (std::size_t i = 0; i < x_rel.size(); ++i) {
      const auto p = tr.model().Locate(tr.centre() + x_rel[i]);
      for (int a = 0; a < 4; ++a) w[i] += p.weights(a) * u(p.dofs[a]);
    }
  }
  return w;
}
}  // namespace

TEST_CASE("Train/track: static equilibrium of a bogie on the flexible track = linear static solution",
          "[timedomain][static]") {
  const auto site = io::LoadSite("mevergnies");
  const auto veh = OneBogie();
  auto s = ShortSection();
  // Start with the nose at x = +0.9 m (lead-in negative): wheels at -0.6 m and -3.6 m,
  // one on a sleeper and... both on sleepers (0.6 m bays), > 9 m from the transitions.
  s.lead_in_length = -(18.0 + 6.0) - 0.9;
  s.max_duration = 1e-3;
  const auto r = timedomain::RunTrainTrack(site, veh, 40.0, timedomain::Excitation::kSmooth, 1, s);
  const vehicle::BogieModel bm(veh.bogie_types[0], veh.bogies[0].axle_spacing);
  const double p = bm.static_wheel_load();
  const double k_hz = vehicle::HertzCoefficient(veh.contact, veh.bogie_types[0]);
  // The bogie is statically determinate: each wheel carries P = N/2 whatever the track
  // does; Newton converges to round-off (dimensionless).
  constexpr double kStaticsTolerance = 1e-9;
  REQUIRE(r.static_contact_force.size() == 2);
  CHECK_THAT(r.static_contact_force(0), WithinRel(p, kStaticsTolerance));
  CHECK_THAT(r.static_contact_force(1), WithinRel(p, kStaticsTolerance));
  // Linearised contact k_H = dF/d delta at P: the Hertz (secant) compression is
  // delta = (P/K)^(2/3) = 1.5 P / k_H.
  const double k_h = contact::LinearisedHertzStiffness(p, k_hz);
  CHECK_THAT(r.static_compression(0), WithinRel(1.5 * p / k_h, kStaticsTolerance));
  // Rail deflection under the wheels: the linear track stiffness under the two
  // loads P. The sections differ (31+12 m with clamped ends here, 72 m free there)
  // and the static response decays by e^{-beta x} (beta ~ 1/m) over >= 9 m to the
  // transitions: agreement to 1e-3 (dimensionless).
  constexpr double kSectionTolerance = 1e-3;
  const double x_front = 0.9 - veh.bogies[0].centre_position + 0.5 * veh.bogies[0].axle_spacing;
  const auto w_ref = ReceptanceStatic(site, {x_front, x_front - veh.bogies[0].axle_spacing}, p);
  CHECK_THAT(r.static_rail_under_wheel(0), WithinRel(w_ref[0], kSectionTolerance));
  CHECK_THAT(r.static_rail_under_wheel(1), WithinRel(w_ref[1], kSectionTolerance));
  // DESIGN.md: 0.7-1.0 mm static rail deflection under a Thalys wheel.
  CHECK(r.static_rail_under_wheel(0) > 0.5e-3);
  CHECK(r.static_rail_under_wheel(0) < 1.2e-3);
}

TEST_CASE("Train/track: a bogie at rest on a smooth rigid track stays at rest", "[timedomain][static]") {
  const auto site = io::LoadSite("mevergnies");
  const auto veh = OneBogie();
  auto s = ShortSection();
  s.lead_in_length = 200.0;  // 2 s at 40 m/s never reach the FE section
  s.max_duration = 2.0;
  s.newton_tolerance = 1e-9;
  const auto r = timedomain::RunTrainTrack(site, veh, 40.0, timedomain::Excitation::kSmooth, 1, s);
  REQUIRE(r.bogie_final_state.size() == 1);
  // The contact Newton stops at a force change of 1e-9 P = 7e-5 N; over the softest
  // spring (k2/2 = 1.2e6 N/m) that is 6e-11 m; no drift beyond it over 8000 steps (m).
  constexpr double kDriftTolerance = 1e-10;
  for (int i = 0; i < 5; ++i) {
    INFO("DOF " << i << " drift " << std::scientific << (r.bogie_final_state[0](i) - r.bogie_static_state[0](i)));
    CHECK_THAT(r.bogie_final_state[0](i) - r.bogie_static_state[0](i), WithinAbs(0.0, kDriftTolerance));
  }
  // Contact forces stay at P within 10x the contact Newton tolerance (1e-9 P) (dimensionless).
  constexpr double kForceTolerance = 1e-8;
  const double p = r.static_wheel_load[0];
  CHECK_THAT(r.contact_force.col(0).maxCoeff(), WithinRel(p, kForceTolerance));
  CHECK_THAT(r.contact_force.col(0).minCoeff(), WithinRel(p, kForceTolerance));
  CHECK(r.total_loss_of_contact_events == 0);
}

TEST_CASE("Train/track: a slow moving axle load gives the quasi-static deflection", "[timedomain][moving]") {
  const auto site = io::LoadSite("mevergnies");
  const auto veh = OneBogie();
  auto s = ShortSection();
  s.dt = 1e-3;
  const double speed = 2.0;  // far below any critical speed: quasi-static
  const auto r = timedomain::RunTrainTrack(site, veh, speed, timedomain::Excitation::kAxleLoads, 1, s);
  const double p = r.static_wheel_load[0];
  // Peak rail deflection at x = 0 (a sleeper) = static deflection with one wheel above
  // it and the other L_a = 3 m away (the larger of the two positions, by symmetry equal).
  const auto w_ref = ReceptanceStatic(site, {0.0, -3.0}, p);
  const double peak = r.rail_deflection.maxCoeff();
  // Damping forces d v dw/dx ~ 1e-3 of the elastic ones at 2 m/s, and the records are
  // 8 ms apart (1.6 cm of travel on a ~1 m wide peak): agreement to 0.5 % (dimensionless).
  constexpr double kQuasiStaticTolerance = 5e-3;
  CHECK_THAT(peak, WithinRel(w_ref[0], kQuasiStaticTolerance));
  // Before the load arrives and after it has left, the rail is at rest (m).
  CHECK_THAT(r.rail_deflection(0), WithinAbs(0.0, 1e-12));
  CHECK(std::abs(r.rail_deflection(r.num_records() - 1)) < 1e-3 * peak);
}

TEST_CASE("Train/track: a large unevenness makes the wheels lose contact, and it is reported",
          "[timedomain][contact]") {
  auto site = io::LoadSite("mevergnies");
  site.unevenness.roughness_constant *= 400.0;  // rms x 20: several mm
  const auto veh = OneBogie();
  auto s = ShortSection();
  const auto r = timedomain::RunTrainTrack(site, veh, 80.0, timedomain::Excitation::kFull, 7, s);
  CHECK(r.total_loss_of_contact_events > 0);
  // Lost somewhere on the FE model: the flexible section or the transitions.
  CHECK(std::min(r.min_contact_force, r.transition_min_contact_force) == 0.0);
  int sum = 0;
  for (int e : r.loss_of_contact_events) sum += e;
  CHECK(sum == r.total_loss_of_contact_events);
  // Every event is counted once, on the flexible section or elsewhere.
  CHECK(r.flexible_loss_of_contact_events + r.transition_loss_of_contact_events == r.total_loss_of_contact_events);
  // The energy safeguard still holds through the impacts.
  CHECK(r.energy.relative_residual < 1e-6);
}

TEST_CASE("Train/track: the small-unevenness run keeps contact with forces near P", "[timedomain][contact]") {
  const auto site = io::LoadSite("mevergnies");
  const auto veh = OneBogie();
  const auto r = timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kFull, 1, ShortSection());
  CHECK(r.total_loss_of_contact_events == 0);
  const double p = r.static_wheel_load[0];
  CHECK(r.min_contact_force > 0.5 * p);
  CHECK(r.max_contact_force < 1.5 * p);
  CHECK(r.mean_newton_iterations < 3.0);
}

TEST_CASE("Train/track: energy balance holds for an undamped vehicle and track", "[timedomain][energy]") {
  auto site = io::LoadSite("mevergnies");
  site.track.support.railpad_damping = 0.0;
  site.track.support.ballast_damping = 0.0;
  site.track.foundation.damping = 0.0;
  site.track.foundation.coupling_damping = 0.0;
  auto veh = OneBogie();
  veh.bogie_types[0].primary_damping = 0.0;
  veh.bogie_types[0].secondary_damping = 0.0;
  auto s = ShortSection();
  s.energy_tolerance = 1.0;  // checked below instead
  const auto r = timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kSmooth, 1, s);
  CHECK(r.energy.dissipated == 0.0);
  // Undamped: dT + dU = W_gravity + W_contact exactly for the trapezoidal rule; what is
  // left is round-off over ~4000 steps and the Newton tolerance (1e-9 P per contact).
  constexpr double kEnergyTolerance = 1e-7;
  CHECK(r.energy.relative_residual < kEnergyTolerance);
  // The energy put in by the moving contacts (sleeper passage) ends up as vibration.
  CHECK(r.energy.kinetic > 0.0);
}

TEST_CASE("Train/track: divergence is detected and stops the run", "[timedomain][safeguard]") {
  const auto site = io::LoadSite("mevergnies");
  const auto veh = OneBogie();
  auto s = ShortSection();
  s.divergence_displacement = 1e-5;  // far below the static deflections: must trip
  CHECK_THROWS_AS(timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kSmooth, 1, s), NumericalError);
  CHECK_THROWS_WITH(timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kSmooth, 1, s),
                    Catch::Contains("divergence"));
}

TEST_CASE("Train/track: a time step coarser than the method supports is refused", "[timedomain][settings]") {
  const auto site = io::LoadSite("mevergnies");
  const auto veh = OneBogie();
  auto s = ShortSection();
  s.max_duration = 0.02;
  // The Thalys: f_c ~ 190 Hz, so at least ten steps per period is dt <= 1/(10 f_c) ~ 5.2e-4 s,
  // and the default takes twenty, rounded down: 2.5e-4 s.
  const double dt_max = timedomain::MaxTimeStep(veh, 100.0, timedomain::Excitation::kSmooth);
  CHECK_THAT(dt_max, WithinRel(1.0 / (10.0 * timedomain::WheelContactFrequency(veh)), 1e-12));
  CHECK_THAT(timedomain::DefaultTimeStep(veh, 100.0), WithinRel(2.5e-4, 1e-12));
  s.dt = 4e-3;
  CHECK_THROWS_AS(timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kSmooth, 1, s), ConfigError);
  CHECK_THROWS_WITH(timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kSmooth, 1, s),
                    Catch::Contains("dt = 0.004 s is outside the allowed range (0, "));
  // Moving constant loads have no contact spring: only 10 steps per period of 100 Hz.
  CHECK_THAT(timedomain::MaxTimeStep(veh, 100.0, timedomain::Excitation::kAxleLoads), WithinRel(1e-3, 1e-12));
  // At the bound the run goes ahead.
  s.dt = dt_max;
  CHECK_NOTHROW(timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kSmooth, 1, s));
}

TEST_CASE("Train/track: a recording rate the ground response cannot use is refused", "[timedomain][settings]") {
  const auto site = io::LoadSite("mevergnies");
  const auto veh = OneBogie();
  auto s = ShortSection();
  s.record_rate = 200.0;     // below 2.5 x 100 Hz
  CHECK_THROWS_WITH(timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kSmooth, 1, s),
                    Catch::Contains("record_rate = 200 Hz is outside the allowed range [250, 4000] Hz"));
  s.record_rate = 8000.0;     // above one record per step of 2.5e-4 s
  CHECK_THROWS_AS(timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kSmooth, 1, s), ConfigError);
}

TEST_CASE("Train/track: every setting is checked against its bound, also when built in code", "[timedomain][settings]") {
  // A struct set in code (e.g. from Python) has not been through the preset's bounds:
  // the run checks every field itself, naming it, before anything runs.
  const auto site = io::LoadSite("mevergnies");
  const auto veh = OneBogie();
  const auto check = [&](auto set, const std::string& key) {
    auto s = ShortSection();
    set(s);
    CHECK_THROWS_WITH(timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kSmooth, 1, s),
                      Catch::Contains("key 'train_track." + key + "' = "));
  };
  check([](timedomain::TrainTrackSettings& s) { s.newton_tolerance = -1e-9; }, "newton_tolerance");
  check([](timedomain::TrainTrackSettings& s) { s.run_out_time = -1.0; }, "run_out_time_s");
  check([](timedomain::TrainTrackSettings& s) { s.max_duration = std::nan(""); }, "max_duration_s");
  check([](timedomain::TrainTrackSettings& s) { s.energy_check_interval = 0; }, "energy_check_interval");
  check([](timedomain::TrainTrackSettings& s) { s.penalty_stiffness = 0.0; }, "penalty_stiffness_N_per_m");
}

TEST_CASE("Train/track: a contact Newton near its iteration limit stops the run", "[timedomain][safeguard]") {
  const auto site = io::LoadSite("mevergnies");
  const auto veh = OneBogie();
  auto s = ShortSection();
  s.max_duration = 0.2;
  const auto ok = timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kSmooth, 1, s);
  // A converged run takes about two iterations per step (one correction and one
  // check); the mean limit is half the maximum, 15 of 30.
  CHECK(ok.mean_newton_iterations < 0.5 * s.max_newton_iterations);
  // With the maximum at the most this run used, no step fails on its own, but the
  // mean is above half the maximum: the run must stop and say why.
  REQUIRE(ok.mean_newton_iterations > 0.5 * ok.max_newton_iterations_used);
  s.max_newton_iterations = static_cast<int>(ok.max_newton_iterations_used);
  CHECK_THROWS_AS(timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kSmooth, 1, s), NumericalError);
  CHECK_THROWS_WITH(timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kSmooth, 1, s),
                    Catch::Contains("contact Newton near its limit"));
}

TEST_CASE("Train/track: contact statistics cover the flexible section away from the transitions",
          "[timedomain][contact]") {
  const auto site = io::LoadSite("mevergnies");
  const auto veh = OneBogie();
  auto s = ShortSection();
  s.flexible_length = 60.0;
  const double speed = 41.67;
  const auto r = timedomain::RunTrainTrack(site, veh, speed, timedomain::Excitation::kSmooth, 1, s);
  // Clearance max(10 m, v 0.1 s) = 10 m from each end of the 60 m section.
  CHECK_THAT(r.statistics_half_length, WithinAbs(20.0, 1e-12));
  // The statistics are the extremes of the recorded forces of wheels inside |x| <= 20 m
  // (records are a subset of the steps, so within them), and the transitions'
  // extremes are wider: the wheels ring where the support stiffness changes.
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = 0; i < r.num_records(); ++i)
    for (std::size_t k = 0; k < r.wheel_offset.size(); ++k) {
      const double x = speed * r.record_time(i) - r.wheel_offset[k];
      if (std::abs(x) > r.statistics_half_length) continue;
      lo = std::min(lo, r.contact_force(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)));
      hi = std::max(hi, r.contact_force(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)));
    }
  CHECK(r.min_contact_force <= lo);
  CHECK(r.max_contact_force >= hi);
  CHECK(r.transition_max_contact_force - r.transition_min_contact_force >
        r.max_contact_force - r.min_contact_force);
  // The static state is written for every wheel: its position is v t_start - a_k.
  REQUIRE(r.static_wheel_position.size() == static_cast<Eigen::Index>(r.wheel_offset.size()));
  CHECK_THAT(r.static_wheel_position(0), WithinRel(speed * r.t_start - r.wheel_offset[0], 1e-12));
}

TEST_CASE("Train/track: the track solves on one thread and on two give the same run bit for bit",
          "[timedomain][threads]") {
  const auto site = io::LoadSite("mevergnies");
  const auto veh = OneBogie();
  auto s = ShortSection();  // about 700 track DOFs: split (core/split_banded_lu.hpp)
  s.max_duration = 0.05;
  s.num_threads = 1;
  const auto one = timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kFull, 1, s);
  s.num_threads = 2;
  const auto two = timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kFull, 1, s);
  REQUIRE(one.num_records() > 10);
  REQUIRE(one.static_rail_state.size() >= SplitBandedLU::kMinSplitSize);  // the split is used
  REQUIRE(one.ballast_force.rows() == two.ballast_force.rows());
  REQUIRE(one.ballast_force.cols() == two.ballast_force.cols());
  // Exact equality: the split fixes every operation's order, the threads only who runs it.
  CHECK((one.ballast_force.array() == two.ballast_force.array()).all());
  CHECK((one.contact_force.array() == two.contact_force.array()).all());
  CHECK((one.rail_deflection.array() == two.rail_deflection.array()).all());
  s.num_threads = -1;
  CHECK_THROWS_AS(timedomain::RunTrainTrack(site, veh, 41.67, timedomain::Excitation::kFull, 1, s), ConfigError);
}
