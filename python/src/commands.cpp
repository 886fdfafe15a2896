// The analysis commands in Python: modes, receptance, greens and the attenuation fit.
// Each sets up the library as its `railvib` command does (src/cli/cmd_modes.cpp,
// cmd_receptance.cpp, cmd_greens.cpp, cmd_fit.cpp) and returns what that command's
// --json prints (or its CSV columns) as dicts and numpy arrays.
#include <cmath>
#include <numbers>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "common.hpp"
#include "presets.hpp"
#include "railvib/core/error.hpp"
#include "railvib/optimisation/attenuation_fit.hpp"
#include "railvib/screening/coupled_bogie.hpp"
#include "railvib/screening/receptance_curves.hpp"
#include "railvib/soil/greens_function.hpp"
#include "railvib/soil/time_response.hpp"
#include "railvib/vehicle/bogie_model.hpp"

namespace railvib::python {

namespace {

// The first bogie of the train on the site's track, front wheel at midspan (as `railvib
// modes` and `railvib receptance`).
struct FirstBogie {
  vehicle::VehicleParams vehicle;
  site::SiteParams site;
  std::unique_ptr<screening::TrackReceptance> track;
  std::unique_ptr<vehicle::BogieModel> bogie;
  std::unique_ptr<screening::CoupledBogie> coupled;

  FirstBogie(vehicle::VehicleParams v, site::SiteParams s) : vehicle(std::move(v)), site(std::move(s)) {
    track = std::make_unique<screening::TrackReceptance>(site.track);
    const auto& placement = vehicle.bogies.front();
    bogie = std::make_unique<vehicle::BogieModel>(vehicle::TypeOf(vehicle, placement), placement.axle_spacing);
    const double x_front = track->centre() + 0.5 * site.track.support.sleeper_spacing;  // midspan
    coupled = std::make_unique<screening::CoupledBogie>(
        *bogie, vehicle::HertzCoefficient(vehicle.contact, bogie->params()), track.get(), x_front);
  }
};

py::list Modes(py::handle vehicle_arg, py::handle site_arg) {
  auto v = VehicleArg(vehicle_arg);
  auto s = SiteArg(site_arg);
  const std::string vehicle_source = VehicleObject(vehicle_arg)->source;
  std::vector<screening::CoupledMode> modes;
  std::string type_name;
  {
    py::gil_scoped_release release;
    const FirstBogie fb(std::move(v), std::move(s));
    modes = fb.coupled->Modes();
    type_name = vehicle::TypeOf(fb.vehicle, fb.vehicle.bogies.front()).name;
    std::string failed;
    for (const auto& m : modes)
      if (!m.converged) failed += std::string(failed.empty() ? "" : ", ") + screening::ModeLabelName(m.label);
    if (!failed.empty())  // as `railvib modes`: no trustworthy frequency, a run-time failure
      throw NumericalError("the coupled-bogie eigen-solution did not converge for " + failed + " of vehicle '" +
                           fb.vehicle.name + "' (bogie type '" + type_name + "'); check the suspension keys (`railvib "
                           "preset dump " + vehicle_source + "`)");
  }
  py::list out;
  for (const auto& m : modes) {
    py::dict d;
    d["label"] = screening::ModeLabelName(m.label);
    d["f0_hz"] = m.f0;
    d["damping_ratio"] = m.damping_ratio;
    d["overdamped"] = m.overdamped;
    d["kind"] = screening::ModeKindName(m.kind);
    d["label_share"] = m.label_share;
    d["eigenvalue_re_per_s"] = m.eigenvalue.real();
    d["eigenvalue_im_per_s"] = m.eigenvalue.imag();
    d["energy_share"] = std::vector<double>(m.energy_share.begin(), m.energy_share.end());
    d["converged"] = m.converged;
    out.append(d);
  }
  return out;
}

py::dict Receptance(py::handle vehicle_arg, py::handle site_arg, py::handle f) {
  const std::vector<double> freqs = FrequencyArg("f", f);
  auto v = VehicleArg(vehicle_arg);
  auto s = SiteArg(site_arg);
  screening::ReceptanceCurves c;
  {
    py::gil_scoped_release release;
    const FirstBogie fb(std::move(v), std::move(s));
    c = screening::ComputeReceptanceCurves(*fb.coupled, *fb.track, fb.track->centre(), freqs);
  }
  py::dict d;
  d["freq_hz"] = Array(c.freq);
  d["wheel_m_per_N"] = Array(c.wheel);
  d["car_body_m_per_N"] = Array(c.car_body);
  d["bogie_m_per_N"] = Array(c.bogie);
  d["track_above_sleeper_m_per_N"] = Array(c.track_above_sleeper);
  d["track_midspan_m_per_N"] = Array(c.track_midspan);
  return d;
}

void CheckPositiveOption(const std::string& option, double v) {  // as src/cli/cmd_greens.cpp
  if (!(v > 0.0) || !std::isfinite(v)) throw ConfigError(option + " = " + GeneralNumber(v) + " is outside the allowed range (0, inf)");
}

py::dict Greens(py::handle site_arg, py::handle r_arg, py::handle f, bool impulse, bool step, double time_df,
                double time_fmax, double taper, py::object progress) {
  // The checks of `railvib greens`, with the argument names for the options.
  const std::vector<double> r = NumbersArg("r_m", r_arg);
  CheckPositive("r_m", r);
  constexpr double kMaxDistance = 2000.0;  // [m], cmd_greens.cpp: the wavenumber integration's set-up
  for (double x : r)
    if (x > kMaxDistance)
      throw ConfigError("r_m: distance " + GeneralNumber(x) + " m is outside the allowed range (0, " + GeneralNumber(kMaxDistance) + "] m");
  const std::vector<double> freqs = FrequencyArg("f", f);
  const bool time = impulse || step;
  if (time) {
    CheckPositiveOption("time_df_hz", time_df);
    CheckPositiveOption("time_fmax_hz", time_fmax);
    if (!(time_fmax >= time_df))
      throw ConfigError("time_fmax_hz = " + GeneralNumber(time_fmax) + " Hz is outside the allowed range [time_df_hz = " +
                        GeneralNumber(time_df) + " Hz, inf)");
    if (!(taper >= 0.0 && taper <= 1.0)) throw ConfigError("taper = " + GeneralNumber(taper) + " is outside the allowed range [0, 1]");
    constexpr double kMaxTimeFrequencies = 1 << 20;  // memory guard for the time grid, as the CLI
    if (time_fmax / time_df > kMaxTimeFrequencies)
      throw ConfigError("time_fmax_hz / time_df_hz = " + GeneralNumber(time_fmax / time_df) +
                        " frequencies is outside the allowed range [1, 1048576]: raise time_df_hz or lower time_fmax_hz");
  }
  const auto site = SiteArg(site_arg);
  Interrupt interrupt(progress);
  std::vector<std::vector<Complex>> values(freqs.size(), std::vector<Complex>(r.size()));
  soil::SurfaceTimeResponse resp;
  try {
    py::gil_scoped_release release;
    const soil::GreensFunction g(site.soil);
    for (std::size_t k = 0; k < freqs.size(); ++k) {
      interrupt.Check(static_cast<double>(k) / static_cast<double>(freqs.size()));
      g.Evaluate(2.0 * std::numbers::pi * freqs[k], r, values[k]);
    }
    if (time) {  // no cancel hook inside: Ctrl-C takes effect when the responses are done
      const auto num_freqs = static_cast<std::size_t>(std::ceil(time_fmax / time_df - 1e-9)) + 1;
      soil::TimeResponseSettings topt;
      topt.taper_fraction = taper;
      resp = soil::SurfaceTimeResponses(g, r, time_df, num_freqs, topt);
    }
    interrupt.Check(1.0);
  } catch (const Interrupt::Interrupted&) {
    interrupt.Rethrow();
  }
  py::array_t<std::complex<double>> gm({static_cast<py::ssize_t>(r.size()), static_cast<py::ssize_t>(freqs.size())});
  auto gv = gm.mutable_unchecked<2>();
  for (std::size_t j = 0; j < r.size(); ++j)
    for (std::size_t k = 0; k < freqs.size(); ++k) gv(j, k) = values[k][j];
  py::dict d;
  d["site"] = site.name;
  d["time_convention"] = "exp(+i omega t)";
  d["distance_m"] = Array(r);
  d["freq_hz"] = Array(freqs);
  d["g_m_per_N"] = gm;
  if (time) {
    d["time_s"] = Array(resp.time);
    d["dt_s"] = resp.time[1] - resp.time[0];
    if (impulse) d["impulse_m_per_N_s"] = Array(Mat(resp.impulse.transpose()));
    if (step) d["step_m_per_N"] = Array(Mat(resp.step.transpose()));
  }
  return d;
}

py::dict FitAttenuation(py::handle d_arg, py::handle y_arg, const std::string& model, py::object n_fixed, double d_ref,
                        const std::string& loss, double loss_scale, double confidence) {
  optimisation::AttenuationFitSettings fo;
  fo.model = optimisation::ParseAttenuationModel(model);
  fo.reference_distance = d_ref;
  fo.loss = optimisation::ParseFitLoss(loss);
  fo.loss_scale = loss_scale;
  fo.confidence = confidence;
  if (!n_fixed.is_none()) {
    if (fo.model != optimisation::AttenuationModel::kBornitz)
      throw ConfigError("n_fixed applies to model='bornitz' (the power model with n fixed has nothing to fit but A)");
    fo.fixed_exponent = n_fixed.cast<double>();
  }
  const auto d = NumbersArg("distances_m", d_arg), y = NumbersArg("values", y_arg);
  optimisation::AttenuationFitResult f;
  {
    py::gil_scoped_release release;
    f = optimisation::FitAttenuation(d, y, fo);
  }
  py::dict out = FitResultDict(f);
  out["loss"] = loss;
  return out;
}

}  // namespace

py::dict FitResultDict(const optimisation::AttenuationFitResult& f) {
  py::dict d;
  d["model"] = optimisation::AttenuationModelName(f.model);
  d["fit_space"] = "log: residual ln(y) - ln(model)";
  d["reference_distance_m"] = f.reference_distance;
  d["num_points"] = f.num_points;
  d["dof"] = f.dof;
  d["confidence"] = f.confidence;
  d["t_quantile"] = f.t_quantile;
  d["r_squared"] = f.r_squared;
  d["residual_std_ln"] = f.residual_std;
  d["amplitude"] = f.amplitude;
  d["exponent"] = f.exponent;
  d["attenuation_per_m"] = f.attenuation;
  py::list params;
  for (const auto& p : f.parameters) {
    py::dict q;
    q["name"] = p.name;
    q["unit"] = p.unit;
    q["value"] = p.value;
    q["std_error"] = p.std_error;
    q["ci_lower"] = p.ci_lower;
    q["ci_upper"] = p.ci_upper;
    q["fixed"] = p.fixed;
    params.append(q);
  }
  d["parameters"] = params;
  d["fitted"] = f.fitted;
  d["residuals_ln"] = f.residuals;
  d["weights"] = f.weights;
  d["covariance"] = Array(f.covariance);
  d["covariance_names"] = f.covariance_names;
  d["solver"] = f.solver_report;
  return d;
}

void RegisterCommands(py::module_& m) {
  m.def("modes", &Modes, py::arg("vehicle") = "thalys", py::arg("site") = "mevergnies",
        "`railvib modes`: the vehicle modes of the first bogie coupled with the track through the linearised "
        "Hertz contact, front wheel at midspan ([Kouroussis2015] Table 2).\n\n"
        "Returns the list of `railvib modes --json`: per mode {label, f0_hz (undamped natural frequency [Hz]), "
        "damping_ratio [-] (>= 1 overdamped), overdamped, kind ('oscillatory', 'overdamped', 'critically damped'), label_share [-] "
        "(the energy share of the mode's label), eigenvalue_re_per_s, eigenvalue_im_per_s [1/s], "
        "energy_share (kinetic energy shares car body / bogie bounce / pitch / hop in phase / anti-phase), "
        "converged}. Raises railvib.NumericalError if a mode's eigen-iteration does not converge.");
  m.def("receptance", &Receptance, py::arg("vehicle") = "thalys", py::arg("site") = "mevergnies",
        py::arg("f") = "0:100:0.2",
        "`railvib receptance`: FRFs for a vertical unit force on the front wheel (at midspan) of the first bogie "
        "coupled with the track ([Kouroussis2015] Figs. 5-6), and the rail receptance of the track alone.\n\n"
        "f: 'min:max:step' [Hz] (the CLI's --f) or a list of frequencies [Hz].\n"
        "Returns {freq_hz, wheel_m_per_N, car_body_m_per_N, bogie_m_per_N, track_above_sleeper_m_per_N, "
        "track_midspan_m_per_N}: complex receptances [m/N], displacement positive downward (np.abs and np.angle "
        "give the CLI's *_abs_m_per_N and *_phase_rad columns).");
  m.def("greens", &Greens, py::arg("site") = "mevergnies", py::arg("r_m") = std::vector<double>{5.0, 10.0, 20.0},
        py::arg("f") = "1:100:0.5", py::arg("impulse") = false, py::arg("step") = false, py::arg("time_df_hz") = 0.25,
        py::arg("time_fmax_hz") = 200.0, py::arg("taper") = 0.2, py::arg("progress") = py::none(),
        "`railvib greens`: the soil's surface Green's function G(r, f) [m/N] (vertical displacement at distance r "
        "per unit vertical harmonic point load, exp(+i omega t), positive in the load direction), by wavenumber "
        "integration; homogeneous or layered.\n\n"
        "r_m: distances [m] in (0, 2000]. f: 'min:max:step' [Hz] or a list [Hz].\n"
        "impulse, step: also the responses to a unit impulse (1 N s) [m/(N s)] and a unit step (1 N from t = 0) "
        "[m/N], by inverse FFT of G on f = 0, time_df_hz, ..., time_fmax_hz with a cosine taper over the top "
        "`taper` of the band (the CLI's --time-df, --time-fmax, --taper).\n"
        "progress: optional callable(fraction) called between frequencies.\n"
        "Returns {distance_m, freq_hz, g_m_per_N (complex, shape (distances, frequencies)), and with impulse/step "
        "time_s, dt_s, impulse_m_per_N_s, step_m_per_N (shape (distances, samples))}. Releases the GIL; Ctrl-C is "
        "checked between frequencies (not inside the time responses' inverse FFT).");
  m.def("fit_attenuation", &FitAttenuation, py::arg("distances_m"), py::arg("values"), py::arg("model") = "power",
        py::arg("n_fixed") = py::none(), py::arg("d_ref_m") = 10.0, py::arg("loss") = "none",
        py::arg("loss_scale") = optimisation::kDefaultLossScale, py::arg("confidence") = 0.95,
        "The attenuation fit of `railvib fit` for one group: PPV(d) = A (d/d_ref)^-n ('power') or A (d/d_ref)^-n "
        "exp(-alpha (d - d_ref)) ('bornitz', n held at n_fixed if given), in log space (Ceres).\n\n"
        "values: PPV [m/s] or PPV/N, > 0, one per distance [m]. loss: 'none', 'huber', 'cauchy' (scale in ln "
        "units). Returns the group of `railvib fit --json`: parameters [{name, unit, value, std_error, ci_lower, "
        "ci_upper, fixed}], fitted, residuals_ln, weights, r_squared, residual_std_ln, dof, t_quantile, ... and "
        "amplitude, exponent, attenuation_per_m, covariance.");
}

}  // namespace railvib::python
