// Validation runner: the closed-form oracles of tests/oracles/ as figures.
//  - moving load on a Winkler beam (Fryba 1972) vs the Floquet track bay with
//    dense supports;
//  - Lamb's problem (Pekeris 1955) vs the inverse FFT of the half-space G;
//  - Boussinesq vs G at low frequency;
//  - a single-DOF oscillator under Newmark (average acceleration).
// The oracle headers are header-only test code (tests/oracles/, the layer `oracles`,
// not installed); the validation runner includes them from the source tree.
#include <algorithm>
#include <cmath>

#include "oracles/boussinesq.hpp"
#include "oracles/lamb_pekeris.hpp"
#include "oracles/moving_load_winkler.hpp"
#include "oracles/sdof_oscillator.hpp"
#include "railvib/core/format.hpp"
#include "railvib/core/units.hpp"
#include "railvib/soil/greens_function.hpp"
#include "railvib/soil/time_response.hpp"
#include "railvib/timedomain/newmark.hpp"
#include "railvib/track/floquet_bay.hpp"
#include "case_context.hpp"

namespace railvib::validation {
namespace {

SpMat Scalar(double v) {
  SpMat m(1, 1);
  m.insert(0, 0) = v;
  return m;
}

void Fryba(CaseContext& c) {
  // Rigid ballast and foundation, railpads every `spacing` (smeared k = k_p / L):
  // the discretely supported rail tends to the Winkler beam (as in test_moving_load.cpp).
  const double spacing = c.Number("fryba_support_spacing_m", 0.1), v = c.Number("fryba_speed_m_per_s", 40.0);
  track::TrackParams p;
  p.rail = {210e9, 3055e-8, 7850.0, 76.9e-4};
  p.support = {spacing, 120e6 * spacing / 0.6, 4e3 * spacing / 0.6, 150.0, 1e13, 0.0};
  p.foundation = {380.0, 1e13, 0.0, 0.0, 0.0};
  p.elements_per_bay = 2;
  const track::FloquetBay bay(p);
  const oracles::MovingLoadWinklerBeam beam(track::RailBendingStiffness(p.rail), p.support.railpad_stiffness / spacing,
                                            p.support.railpad_damping / spacing, track::RailMassPerLength(p.rail));
  io::Figure fig;
  fig.title = "Moving load on a Winkler beam: Floquet track bay (supports every " + FormatNumber("%g", spacing) +
              " m) vs Fryba (1972), v = " + FormatNumber("%g", v) + " m/s";
  io::CsvTable csv({"load_freq_hz", "freq_hz", "floquet_abs_m_s_per_N", "fryba_abs_m_s_per_N", "relative_error"});
  double worst = 0.0;
  for (double load_hz : {0.0, 30.0}) {
    io::PlotPanel pn;
    pn.title = load_hz == 0.0 ? "constant load" : "harmonic load at " + FormatNumber("%g", load_hz) + " Hz";
    pn.x_axis = {"frequency at the fixed point [Hz]", false, 0.0, 60.0};
    pn.y_axis = {"|w(x = 0, f)| per unit load [m s/N]", true, {}, {}};
    io::PlotSeries sn{"railvib Floquet bay", {}, {}, io::PlotStyle::kPoints}, so{"Fryba (closed form)", {}, {}};
    for (double f = 0.5; f <= 60.0 + 1e-9; f += 0.5) {
      const double omega = units::HzToRadPerS(f), lo = units::HzToRadPerS(load_hz);
      const Complex w = bay.Solve((omega - lo) / v, omega, v).rail_at_sleeper;
      const Complex e = beam.Deflection(omega, lo, v);
      const double err = std::abs(w - e) / std::abs(e);
      worst = std::max(worst, err);
      csv.AddRow({load_hz, f, std::abs(w), std::abs(e), err});
      sn.x.push_back(f);
      sn.y.push_back(std::abs(w));
      so.x.push_back(f);
      so.y.push_back(std::abs(e));
    }
    pn.series = {so, sn};
    fig.panels.push_back(pn);
  }
  c.AddMetric("fryba.max_relative_error", worst, "-",
              "max |w_Floquet - w_Fryba| / |w_Fryba| above a support, 0.5-60 Hz, constant and 30 Hz loads");
  c.Csv(csv, "oracle_fryba.csv", "rail deflection at a fixed point, Floquet bay vs Fryba");
  c.Plot(fig, "oracle_fryba.png", "moving constant and harmonic load: Floquet track vs Fryba's Winkler beam");
}

void Lamb(CaseContext& c) {
  // mu = 1e7 Pa, rho = 1000 kg/m^3: c_S = 100 m/s; nu = 1/4; no damping.
  soil::SoilParams s;
  s.damping_model = "hysteretic";
  s.half_space.poisson_ratio = oracles::LambPekeris::kPoissonRatio;
  s.half_space.density = 1000.0;
  s.half_space.young_modulus = 2.0 * 1e7 * 1.25;
  const double mu = 1e7, cs = 100.0, r = 10.0;
  const oracles::LambPekeris pekeris(mu, cs);
  const double df = c.Number("lamb_df_hz", 2.0);
  const auto nf = static_cast<std::size_t>(c.Number("lamb_num_freqs", 501));
  const soil::GreensFunction g(s);
  const double dist[] = {r};
  const auto resp = soil::SurfaceTimeResponses(g, dist, df, nf);
  const Eigen::Index n = resp.time.size();
  const double scale = units::kPi * mu * r;  // W = u pi mu r / P
  const double u_static = pekeris.StepResponse(r, 1.0);
  io::CsvTable csv({"tau", "time_s", "W_railvib", "W_pekeris"});
  io::PlotSeries sn{"railvib: inverse FFT of G (f_max = " + FormatNumber("%g", df * (nf - 1)) + " Hz)", {}, {}},
      so{"Pekeris (1955)", {}, {}};
  double worst = 0.0;
  Eigen::Index i_p = 0, i_r = 0;
  while (i_p < n && std::abs(resp.step(i_p, 0)) < 0.02 * u_static) ++i_p;
  for (Eigen::Index i = 0; i < n / 2; ++i) {
    const double t = resp.time(i), tau = cs * t / r;
    if (resp.step(i, 0) < resp.step(i_r, 0)) i_r = i;
    const double wn = resp.step(i, 0) * scale, wo = pekeris.StepResponse(r, t) * scale;
    if (tau <= 3.0) {
      csv.AddRow({tau, t, wn, wo});
      sn.x.push_back(tau);
      sn.y.push_back(wn);
      so.x.push_back(tau);
      so.y.push_back(std::max(wo, -1.0));
    }
    const bool away = (tau > 0.62 && tau < 0.95) || (tau > 1.2 && tau < 4.0) || tau < 0.5;
    if (away) worst = std::max(worst, std::abs(resp.step(i, 0) - pekeris.StepResponse(r, t)) / u_static);
  }
  const double dtau = cs * (resp.time(1) - resp.time(0)) / r;
  c.AddMetric("lamb.p_arrival_error_tau", std::abs(cs * resp.time(i_p) / r - oracles::LambPekeris::TauP()), "-",
              "|tau_P(railvib) - 1/sqrt(3)|, onset at 2 % of the static value (d tau = " + FormatNumber("%.4f", dtau) + ")");
  c.AddMetric("lamb.rayleigh_arrival_error_tau", std::abs(cs * resp.time(i_r) / r - oracles::LambPekeris::TauR()),
              "-", "|tau of the deepest trough - tau_R|");
  c.AddMetric("lamb.max_error_over_static", worst, "-",
              "max |u - u_Pekeris| / u_static away from the arrivals (tau < 0.5, 0.62-0.95, 1.2-4)");
  io::Figure fig;
  fig.title = "Lamb's problem: surface step response, nu = 1/4, r = 10 m, c_S = 100 m/s";
  io::PlotPanel pn;
  pn.x_axis = {"dimensionless time tau = c_S t / r [-]", false, 0.0, 3.0};
  pn.y_axis = {"W = u pi mu r / P [-] (Pekeris clipped at -1: Rayleigh singularity)", false, -1.0, 1.0};
  pn.series = {so, sn};
  pn.markers = {{oracles::LambPekeris::TauP(), "P"}, {1.0, "S"}, {oracles::LambPekeris::TauR(), "R"}};
  fig.panels = {pn};
  c.Csv(csv, "oracle_lamb.csv", "step response W(tau), railvib vs Pekeris");
  c.Plot(fig, "oracle_lamb.png", "Lamb's problem: inverse FFT of railvib's G vs Pekeris' closed form");
}

void Boussinesq(CaseContext& c, const io::SiteParams& site) {
  const soil::GreensFunction g(site.soil);
  const oracles::Boussinesq b(site.soil.half_space.young_modulus, site.soil.half_space.poisson_ratio);
  const double f_low = 0.01;
  io::CsvTable csv({"r_m", "G_static_m_per_N", "G_low_freq_re_m_per_N", "boussinesq_m_per_N"});
  io::PlotSeries s0{"railvib G(r, 0)", {}, {}, io::PlotStyle::kPoints}, s1{"railvib Re G(r, 0.01 Hz)", {}, {}, io::PlotStyle::kPoints},
      so{"Boussinesq (1 - nu) / (2 pi mu r)", {}, {}};
  double worst0 = 0.0, worst1 = 0.0;
  for (double r : {0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0}) {
    const double e = b.SurfaceFlexibility(r);
    const double v0 = g(r, 0.0).real(), v1 = g(r, units::HzToRadPerS(f_low)).real();
    worst0 = std::max(worst0, std::abs(v0 - e) / e);
    worst1 = std::max(worst1, std::abs(v1 - e) / e);
    csv.AddRow({r, v0, v1, e});
    s0.x.push_back(r), s0.y.push_back(v0);
    s1.x.push_back(r), s1.y.push_back(v1);
    so.x.push_back(r), so.y.push_back(e);
  }
  c.AddMetric("boussinesq.static_max_relative_error", worst0, "-", "G(r, omega = 0) vs Boussinesq, r = 0.5-5 m");
  c.AddMetric("boussinesq.low_freq_max_relative_error", worst1, "-",
              "Re G(r, 0.01 Hz) (wavenumber integral) vs Boussinesq, r = 0.5-5 m (k_S r <= 1.8e-3)");
  io::Figure fig;
  fig.title = "Boussinesq: static surface flexibility of the " + site.name + " half-space";
  io::PlotPanel pn;
  pn.x_axis = {"distance r [m]", true, {}, {}};
  pn.y_axis = {"vertical surface displacement per unit load [m/N]", true, {}, {}};
  pn.series = {so, s0, s1};
  fig.panels = {pn};
  c.Csv(csv, "oracle_boussinesq.csv", "static flexibility, railvib vs Boussinesq");
  c.Plot(fig, "oracle_boussinesq.png", "Boussinesq vs railvib's G at omega = 0 and 0.01 Hz");
}

void Sdof(CaseContext& c) {
  const double m = 1.0, cc = 4.0, k = 2500.0;  // zeta = 0.04, f_n = 7.96 Hz
  oracles::SdofOscillator o(m, cc, k);
  o.SetCase(100.0, 31.0, 0.0, 0.0);
  const double t_end = 1.7;
  auto run = [&](int n, io::PlotSeries* s) {
    const double dt = t_end / n;
    timedomain::NewmarkIntegrator nm(Scalar(m), Scalar(cc), Scalar(k), dt);
    Vec f(1);
    f(0) = o.Force(0.0);
    nm.Initialize(0.0, Vec::Constant(1, o.Displacement(0.0)), Vec::Constant(1, o.Velocity(0.0)), f);
    double err = 0.0;
    for (int i = 1; i <= n; ++i) {
      f(0) = o.Force(i * dt);
      nm.Step(f);
      err = std::max(err, std::abs(nm.q()(0) - o.Displacement(i * dt)));
      if (s) s->x.push_back(i * dt), s->y.push_back(1e3 * nm.q()(0));
    }
    return err;
  };
  io::PlotSeries sn{"Newmark, dt = " + FormatNumber("%.2g", t_end / 400) + " s", {}, {}, io::PlotStyle::kPoints}, so{"exact", {}, {}};
  const double e1 = run(400, &sn), e2 = run(800, nullptr), e3 = run(1600, nullptr);
  double amp = 0.0;
  io::CsvTable csv({"time_s", "newmark_m", "exact_m"});
  for (std::size_t i = 0; i < sn.x.size(); ++i) csv.AddRow({sn.x[i], sn.y[i] * 1e-3, o.Displacement(sn.x[i])});
  for (double t = 0.0; t <= t_end; t += t_end / 4000) {
    so.x.push_back(t);
    so.y.push_back(1e3 * o.Displacement(t));
    amp = std::max(amp, std::abs(o.Displacement(t)));
  }
  c.AddMetric("sdof.convergence_ratio_1", e1 / e2, "-", "error(dt) / error(dt/2), 400 -> 800 steps (2nd order: 4)");
  c.AddMetric("sdof.convergence_ratio_2", e2 / e3, "-", "error(dt/2) / error(dt/4), 800 -> 1600 steps");
  c.AddMetric("sdof.max_error_over_amplitude_400", e1 / amp, "-", "sup |x - x_exact| / max |x_exact|, 400 steps");
  io::Figure fig;
  fig.title = "SDOF oscillator under Newmark (average acceleration): m = 1 kg, c = 4 N s/m, k = 2500 N/m, "
              "F = 100 cos(31 t) N";
  io::PlotPanel pn;
  pn.x_axis = {"time [s]", false, 0.0, t_end};
  pn.y_axis = {"displacement [mm]", false, {}, {}};
  pn.series = {so, sn};
  fig.panels = {pn};
  c.Csv(csv, "oracle_sdof.csv", "SDOF displacement, Newmark (400 steps) vs exact");
  c.Plot(fig, "oracle_sdof.png", "SDOF oscillator: Newmark vs the closed form");
}

}  // namespace

void RunOracles(CaseContext& c) {
  const auto site = c.Site(c.String("site", "mevergnies"));
  Fryba(c);
  Lamb(c);
  Boussinesq(c, site);
  Sdof(c);
}

}  // namespace railvib::validation
