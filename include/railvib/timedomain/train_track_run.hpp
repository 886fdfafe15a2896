// The verification path's vehicle/track run (DESIGN.md "The verification path";
// [Kouroussis2015] sections 2.1-2.3, Eqs. (1), (2), (4), (5)): the whole train,
// every bogie a mechanically independent 5-DOF half model (vehicle/bogie_model.hpp),
// at constant speed over a flexible FE track section (track/track_model.hpp),
// nonlinear Hertz contact with loss of contact, Newmark average acceleration.
//
// Frame (the screening's, screening/screening.hpp): global track coordinate x with
// the receiver's foot point at x = 0, which is a sleeper (the middle sleeper of the
// FE section); the train runs towards +x, its nose passes x = 0 at t = 0, wheel k
// (a_k behind the nose) is at x_k(t) = v t - a_k and sees the unevenness
// h(x_k) of the run's profile: RandomProfile(site.unevenness, seed) (the screening's
// realisation), or a given unevenness::PeriodicProfile (e.g. a measured one), the
// same object the screening reads.
// Vertical quantities positive DOWNWARD. On the rigid lead-in each wheel's
// unevenness is faded in over unevenness_ramp_length of travel from where it starts
// (the static state is then on a locally smooth rail); beyond that, and everywhere on
// the FE section with the default lead-in, h is the screening's realisation.
//
// Track section. The FE track spans the flexible length L_flex centred on x = 0
// plus a transition zone of length L_tr at each end, over which each sleeper's pad
// and ballast stiffness and damping factor (TrackModel support_scale) rises from 1
// to transition_scale by a half cosine, x -> 1 + (S - 1) (1 - cos(pi u)) / 2, u the
// fraction of the zone crossed outwards. The rail is clamped (penalty springs on w
// and theta) at both end nodes, where it joins the rigid rail: a wheel beyond the
// FE section rides a rigid rail (rail deflection 0), so the rail deflection under a
// wheel is continuous when it enters and leaves the section. The foundation
// masses are not scaled (only pad and ballast).
//
// Contact (Eq. 2): delta_k = z_wk - w(x_k) - h(x_k), F_k = K_Hz delta_k^1.5 for
// delta_k > 0, else 0; w(x) = sum of the Hermite weights of Locate(x) (so the
// moving contact point sees the sleeper-passage stiffness variation). The force
// acts downward on the rail at x_k and upward on the wheel.
//
// Solution. (1) Static equilibrium of the whole system at t_start (gravity on every
// bogie; Newton on the nonlinear static problem, full sparse tangent; initial guess
// the statically determinate wheel loads P = N/2). (2) Newmark (timedomain/newmark.hpp)
// on the track and on each bogie, with Newton on the contact forces: each step, a
// predictor with the previous contact forces, then for each contact the scalar
// Hertz equation delta = delta_0 - c_k (F(delta) - F_0) with its point compliance
// c_k = N_k^T A_track^{-1} N_k + (A_bogie^{-1})_{ww} (Schur complement of the
// effective stiffness on the contact DOF; the element blocks of A_track^{-1} are
// computed once), then one corrective solve; repeated until every contact force
// changes by less than newton_tolerance * P (cross-compliances between contacts are
// what the repetition resolves; they are below 1e-4 for dt <= 1e-3 s).
// Loss-of-contact events (a contact force dropping to zero) are counted per wheel.
//
// Statistics. The wheels ring where the flexible track meets the transitions (the
// support stiffness changes by transition_scale over a few sleepers), so the contact
// force range and the loss-of-contact events are reported over the flexible section
// away from them, |x_k| <= L_flex / 2 - c with the clearance
// c = max(statistics_clearance, v statistics_settling_time); what happens elsewhere on
// the FE model (the transitions and the clearance next to them) and on the rigid rail
// is reported separately.
//
// Excitation modes as the screening's: axle-loads (constant forces N/2 moving on the
// rail, no vehicle), smooth (vehicle on a perfect rail: sleeper passage only), full
// (vehicle and the site's unevenness).
//
// Safeguards. Settings the method cannot support are refused before the run
// (CheckTrainTrackSettings): a time step coarser than MaxTimeStep, a recording rate
// below 2.5 max_freq. Divergence: any non-finite contact force or state, or a
// displacement above divergence_displacement, stops the run with a NumericalError, and
// so does a contact Newton that needs, on average over the steps so far, more than
// max_mean_newton_fraction of max_newton_iterations (checked with the energy). Energy: the
// exact discrete balance of the trapezoidal rule (newmark.hpp), summed over the
// track and every bogie, dT + dU + D = W_gravity + W_contact, is checked every
// energy_check_interval steps and at the end, relative to the largest of its terms
// and the static strain energy; a residual above energy_tolerance stops the run.
// Reported: kinetic energy T, strain energy U (changes from the static state),
// dissipated D, gravity work, net contact work and the Hertz potential, and the
// input through the moving contacts W_in = W_contact + dV_Hertz (unevenness and
// parametric excitation; 0 for fixed contacts).
//
// Recording. Every `decimation` steps (record interval dt_rec = decimation * dt,
// sample i at t_start + i dt_rec): ballast force Eq. (5) at every sleeper as the mean
// of the decimation step values ending at that instant (a boxcar whose transfer
// function timedomain/ground_response.hpp divides out), and point samples of the
// rail deflection at x = 0 and of every wheel's contact force.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "railvib/core/archive.hpp"
#include "railvib/core/types.hpp"
#include "railvib/site/excitation.hpp"
#include "railvib/site/site_params.hpp"
#include "railvib/unevenness/periodic_profile.hpp"
#include "railvib/vehicle/vehicle_params.hpp"

namespace railvib::timedomain {

using site::Excitation;  ///< the case description both paths share

struct TrainTrackSettings {
  double flexible_length = 300.0;     ///< L_flex [m], centred on x = 0 (default: the screening's +-150 m)
  double transition_length = 15.0;    ///< L_tr [m], each end
  double transition_scale = 20.0;     ///< S, support factor at the outer end of a transition [-]
  int elements_per_bay = 0;           ///< N_n; 0: the site's
  double dt = 0.0;                    ///< time step [s]; 0: DefaultTimeStep
  double max_freq = 100.0;            ///< highest frequency of interest [Hz]
  /// Recording rate [Hz] in [2.5 max_freq, 1/dt]; records every floor(1/(dt rate))
  /// steps; 0: >= 8 max_freq.
  double record_rate = 0.0;
  double lead_in_length = 20.0;       ///< nose this far before the FE section at the start [m]
  /// Each wheel's unevenness is faded in by a half cosine over this much travel from its
  /// start position (on the rigid lead-in), so that the run starts from a consistent
  /// static state without a shock [m]; 0: no fade.
  double unevenness_ramp_length = 20.0;
  double run_out_time = 0.25;         ///< time simulated after the tail leaves the FE section [s]
  double max_duration = 0.0;          ///< stop after this simulated time [s]; 0: the whole passage
  double newton_tolerance = 1e-7;     ///< contact force change / static wheel load [-] (7 mN for a Thalys wheel)
  int max_newton_iterations = 30;     ///< per step, >= 1
  /// The run fails when the mean contact Newton iterations per step exceed this
  /// fraction of max_newton_iterations (a converged run takes about 2) [-] in (0, 1].
  double max_mean_newton_fraction = 0.5;
  /// Contact statistics start this far inside the flexible section's ends [m] >= 0 ...
  double statistics_clearance = 10.0;
  /// ... or this long of travel after the wheel enters it, if longer [s] >= 0 (the
  /// bogie bounce, about 4 Hz at 50 % damping, decays by e in 0.08 s).
  double statistics_settling_time = 0.1;
  double energy_tolerance = 1e-6;     ///< relative energy-balance residual allowed [-]
  int energy_check_interval = 200;    ///< steps between energy checks
  double divergence_displacement = 0.05;  ///< |displacement| beyond this is divergence [m]
  double penalty_stiffness = 1e12;    ///< rail end clamps (w [N/m] and theta [N m/rad]) [-]
  /// Threads of the track's solves (core/split_banded_lu.hpp): 1, or 2 (more are not
  /// used); 0: 2 when the machine has two cores. The results are bit-identical either way.
  int num_threads = 0;
  /// Called with the fraction done (0..1) every few hundred steps; may be empty.
  std::function<void(double)> progress{};
};

/// The run's numerical settings as the [verification] preset table
/// (presets/verification/default.toml, `railvib preset dump verification/default`,
/// `verify --verification` and `--set-verification`): every field that can change a
/// result, with the bounds CheckTrainTrackSettings enforces on each field alone (the
/// time step's upper limit and the recording rate's range depend on the vehicle and on
/// max_freq: CheckTrainTrackSettings). Not listed: the progress callback.
template <class Archive>
void Serialize(Archive& a, TrainTrackSettings& s) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  a.Value("flexible_length_m", s.flexible_length, Bound::Positive(),
          "length of the flexible FE track section, centred on the receivers' foot point");
  a.Value("transition_length_m", s.transition_length, Bound::NonNegative(), "length of the transition zone at each end");
  a.Value("transition_scale", s.transition_scale, Bound::Range(1.0, kInf),
          "support stiffness and damping factor at the outer end of a transition");
  a.Value("elements_per_bay", s.elements_per_bay, Bound::Range(0.0, 32.0), "rail elements per sleeper bay (0: the site's)");
  a.Value("dt_s", s.dt, Bound::NonNegative(),
          "time step (0: the default, 1/(20 f) rounded down; at most 1/(10 f), f the higher of max_freq_Hz and the "
          "wheel-on-contact-spring frequency)");
  a.Value("max_freq_Hz", s.max_freq, Bound::Positive(),
          "highest frequency of interest (railvib verify: the screening's max_freq_Hz)");
  a.Value("record_rate_Hz", s.record_rate, Bound::NonNegative(),
          "recording rate of the forces, in [2.5 max_freq_Hz, 1/dt_s] (0: at least 8 max_freq_Hz)");
  a.Value("lead_in_length_m", s.lead_in_length, Bound::NonNegative(), "the nose starts this far before the FE section");
  a.Value("unevenness_ramp_length_m", s.unevenness_ramp_length, Bound::NonNegative(),
          "each wheel's unevenness is faded in over this much travel from its start (0: no fade)");
  a.Value("run_out_time_s", s.run_out_time, Bound::NonNegative(), "time simulated after the tail leaves the FE section");
  a.Value("max_duration_s", s.max_duration, Bound::NonNegative(), "stop after this simulated time (0: the whole passage)");
  a.Value("newton_tolerance", s.newton_tolerance, Bound::Positive(),
          "the contact Newton stops when every force changes by less than this fraction of the static wheel load");
  a.Value("max_newton_iterations", s.max_newton_iterations, Bound::Range(1.0, 1000.0),
          "contact Newton iterations allowed per step");
  a.Value("max_mean_newton_fraction", s.max_mean_newton_fraction, Bound::OpenClosed(0.0, 1.0),
          "the run fails when the mean Newton iterations per step exceed this fraction of max_newton_iterations");
  a.Value("statistics_clearance_m", s.statistics_clearance, Bound::NonNegative(),
          "contact statistics start this far inside the flexible section's ends ...");
  a.Value("statistics_settling_time_s", s.statistics_settling_time, Bound::NonNegative(),
          "... or this long of travel after the wheel enters it, if longer");
  a.Value("energy_tolerance", s.energy_tolerance, Bound::Positive(), "relative energy-balance residual allowed");
  a.Value("energy_check_interval", s.energy_check_interval, Bound::Range(1.0, kInf), "steps between energy checks");
  a.Value("divergence_displacement_m", s.divergence_displacement, Bound::Positive(),
          "a displacement beyond this is divergence");
  a.Value("penalty_stiffness_N_per_m", s.penalty_stiffness, Bound::Positive(),
          "the rail end clamps' penalty springs (N m/rad on the rotation)");
  a.Value("num_threads", s.num_threads, Bound::Range(0.0, 1024.0),
          "threads of the track's solves: 1 or 2 (0: 2 on a two-core machine, 1 in tune --verify, whose two runs share the cores); identical results");
}

struct EnergySummary {
  double kinetic = 0.0;          ///< T at the end [J]
  double strain_change = 0.0;    ///< U(end) - U(static) [J]
  double static_strain = 0.0;    ///< U at the static state [J]
  double dissipated = 0.0;       ///< D [J]
  double gravity_work = 0.0;     ///< W_gravity [J]
  double contact_work = 0.0;     ///< W_contact, net work of the contact forces on all bodies [J]
  double hertz_potential_change = 0.0;  ///< dV_Hertz = sum 2/5 K_Hz delta^2.5, end - start [J]
  double input_work = 0.0;       ///< W_in = W_contact + dV_Hertz [J]
  double residual = 0.0;         ///< dT + dU + D - W_gravity - W_contact [J]
  double relative_residual = 0.0;  ///< |residual| / scale [-]
};

struct TrainTrackResult {
  double speed = 0.0;                 ///< v [m/s]
  Excitation excitation{};
  double dt = 0.0;                    ///< time step [s]
  std::size_t num_steps = 0;
  double t_start = 0.0;               ///< first instant (static state) [s]
  std::size_t decimation = 1;         ///< steps per record
  double record_dt = 0.0;             ///< [s]
  double axle_load = 0.0;             ///< largest static axle load N [N]
  int elements_per_bay = 0;
  double flexible_length = 0.0;       ///< [m]
  double transition_length = 0.0;     ///< [m]
  double model_half_length = 0.0;     ///< FE section spans [-half, +half] [m]
  std::vector<double> sleeper_x;      ///< global sleeper positions [m]
  std::vector<double> wheel_offset;   ///< a_k behind the nose [m]
  std::vector<double> static_wheel_load;  ///< P_k [N], one rail
  /// ballast_force(i, j): one-rail ballast force at sleeper j, record i [N] (boxcar mean).
  Mat ballast_force;
  /// contact_force(i, k): contact force of wheel k at record i [N] (point sample).
  Mat contact_force;
  Vec rail_deflection;                ///< rail deflection at x = 0, record i [m]
  std::vector<int> loss_of_contact_events;  ///< per wheel, anywhere
  int total_loss_of_contact_events = 0;     ///< all wheels, anywhere
  /// Half length of the flexible section's part the statistics cover, L_flex / 2 - c
  /// (header: Statistics); <= 0: none [m].
  double statistics_half_length = 0.0;
  int flexible_loss_of_contact_events = 0;  ///< all wheels, |x| <= statistics_half_length
  int transition_loss_of_contact_events = 0;  ///< the others: transitions, clearance, rigid rail
  /// Contact force range over all wheels and steps with |x| <= statistics_half_length [N];
  /// NaN if no wheel was there.
  double min_contact_force = 0.0;
  double max_contact_force = 0.0;     ///< [N]
  /// The range on the rest of the FE model: the transitions and the clearance [N]; NaN if none.
  double transition_min_contact_force = 0.0;
  double transition_max_contact_force = 0.0;  ///< [N]
  double max_newton_iterations_used = 0.0;
  double mean_newton_iterations = 0.0;
  int static_newton_iterations = 0;
  Vec static_rail_state;              ///< track DOFs at the static state [m]
  Vec static_contact_force;           ///< per wheel, static state [N]
  Vec static_wheel_position;          ///< x_k of each wheel at the static state (t_start) [m]
  Vec static_rail_under_wheel;        ///< rail deflection under each wheel, static state [m]
  Vec static_compression;             ///< Hertz compression per wheel, static state [m]
  std::vector<Vec> bogie_static_state;  ///< z_c, z_b, theta_b, z_w1, z_w2 per bogie [m, rad]
  std::vector<Vec> bogie_final_state;   ///< the same at the end of the run
  EnergySummary energy{};
  std::vector<std::string> warnings;  ///< e.g. a time step coarser than advised
  double wall_time = 0.0;             ///< wall time of the run [s]

  std::size_t num_records() const { return static_cast<std::size_t>(rail_deflection.size()); }
  double record_time(std::size_t i) const { return t_start + static_cast<double>(i) * record_dt; }
};

/// The wheel-on-contact-spring frequency f_c = sqrt(k_H / m_w) / (2 pi) [Hz] of a
/// bogie type on a rigid rail (k_H linearised at the static wheel load, m_w the half
/// wheelset mass), the stiffest vehicle mode the contact creates.
double WheelContactFrequency(const vehicle::VehicleParams& vehicle);

/// Default time step: min(1/(20 max_freq), 1/(20 f_c)) rounded down to 1, 2 or 5 x 10^n
/// (2.5 x 10^n also allowed) [s].
double DefaultTimeStep(const vehicle::VehicleParams& vehicle, double max_freq);

/// The coarsest time step a run accepts [s]: 1 / (10 f), f the higher of max_freq and
/// (unless the excitation is axle loads, which have no contact spring) the
/// wheel-on-contact-spring frequency: ten steps per period of the stiffest mode the run
/// must resolve. There Newmark's average acceleration lengthens periods by
/// (omega dt)^2 / 12 = 3 %, and the contact Newton needs several times its usual two
/// iterations; DefaultTimeStep takes twenty steps per period.
double MaxTimeStep(const vehicle::VehicleParams& vehicle, double max_freq, Excitation excitation);

/// Checks the settings of a run before it starts (RunTrainTrack calls it too): lengths,
/// scales and tolerances in range, dt in (0, MaxTimeStep] (0: the default), elements per
/// bay in [1, 32] (0: the site's), the recording rate in [2.5 max_freq, 1/dt] (0: the
/// default). @throws ConfigError naming the field, the value and the allowed range.
void CheckTrainTrackSettings(const vehicle::VehicleParams& vehicle, double speed, Excitation excitation,
                             const TrainTrackSettings& settings);

/// The track stretch [m] whose profile the run needs: from where the nose starts (the
/// lead-in before the FE section) to the FE section's far end, [-half - lead_in, half],
/// half the FE section's half length (flexible section and transitions, whole bays).
/// The wheels ride the rigid rail beyond it too, but what they do there reaches the
/// ground only through their state entering the section. A measured profile must cover it.
std::pair<double, double> ProfileSpan(const site::SiteParams& site, const TrainTrackSettings& settings);

/// Runs the train over the track with the profile `profile` (excitation full; ignored
/// otherwise). @param speed v [m/s] > 0.
/// @throws ConfigError on bad settings (CheckTrainTrackSettings); NumericalError on
/// divergence, Newton failure (one step, or the mean near the maximum) or an
/// energy-balance violation.
TrainTrackResult RunTrainTrack(const site::SiteParams& site, const vehicle::VehicleParams& vehicle,
                               double speed, Excitation excitation, const unevenness::PeriodicProfile& profile,
                               const TrainTrackSettings& settings = {});

/// The same with the site's realisation RandomProfile(site.unevenness, seed).
TrainTrackResult RunTrainTrack(const site::SiteParams& site, const vehicle::VehicleParams& vehicle,
                               double speed, Excitation excitation, std::uint64_t seed,
                               const TrainTrackSettings& settings = {});

}  // namespace railvib::timedomain
