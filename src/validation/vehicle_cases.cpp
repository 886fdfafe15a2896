// Validation runners for the vehicle on the track: the coupled modes (the
// paper's Table 2) and the FRFs and wheel receptances (Figs. 5-6).
#include <algorithm>
#include <cmath>

#include "railvib/screening/coupled_bogie.hpp"
#include "railvib/screening/receptance_curves.hpp"
#include "railvib/core/format.hpp"
#include "case_context.hpp"

namespace railvib::validation {
namespace {

const std::vector<std::string> kTrains{"thalys", "eurostar", "ice", "freight"};

// Short metric names of the mode labels.
const char* Key(screening::ModeLabel l) {
  switch (l) {
    case screening::ModeLabel::kCarBodyBounce: return "car_body_bounce";
    case screening::ModeLabel::kBogieBounce: return "bogie_bounce";
    case screening::ModeLabel::kBogiePitch: return "bogie_pitch";
    case screening::ModeLabel::kAxleHopInPhase: return "axle_hop_in_phase";
    case screening::ModeLabel::kAxleHopAntiPhase: return "axle_hop_anti_phase";
    default: return "unknown";
  }
}

// The first bogie of a train on the site's track, front wheel at midspan (as
// `railvib modes` and `railvib receptance`).
struct Coupled {
  screening::TrackReceptance track;
  vehicle::BogieModel bogie;
  screening::CoupledBogie coupled;
  Coupled(const io::VehicleParams& v, const io::SiteParams& s)
      : track(s.track),
        bogie(vehicle::TypeOf(v, v.bogies.front()), v.bogies.front().axle_spacing),
        coupled(bogie, vehicle::HertzCoefficient(v.contact, bogie.params()), &track,
                track.centre() + 0.5 * s.track.support.sleeper_spacing) {}
};

// Local maxima of |h| on the grid, above f_min, sorted by decreasing |h|.
std::vector<std::pair<double, double>> Peaks(const std::vector<double>& f, const CVec& h, double f_min) {
  std::vector<std::pair<double, double>> p;
  for (std::size_t k = 1; k + 1 < f.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    const double a = std::abs(h(i - 1)), b = std::abs(h(i)), c = std::abs(h(i + 1));
    if (f[k] >= f_min && b > a && b >= c) p.emplace_back(f[k], b);
  }
  std::sort(p.begin(), p.end(), [](auto& x, auto& y) { return x.second > y.second; });
  return p;
}

// The mode of label l (a default mode if none has it).
screening::CoupledMode ModeWithLabel(const std::vector<screening::CoupledMode>& modes, screening::ModeLabel l) {
  for (const auto& m : modes)
    if (m.label == l) return m;
  return screening::CoupledMode{};
}

// One train's Table 2 metrics and CSV rows: f0, zeta and energy share per mode, the labels
// found, the modes converged and the order of the suspended and unsprung modes.
void AddModeMetrics(CaseContext& c, const std::string& vehicle, const std::vector<screening::CoupledMode>& modes,
                    io::CsvTable& csv) {
  int found = 0, converged = 0;
  std::array<bool, 5> seen{};
  for (const auto& m : modes) {
    const auto li = static_cast<std::size_t>(m.label);
    if (li < 5 && !seen[li]) {
      seen[li] = true;
      ++found;
    }
    converged += m.converged ? 1 : 0;
    const std::string k = vehicle + "." + Key(m.label);
    c.AddMetric(k + ".f0_hz", m.f0, "Hz", "undamped natural frequency, coupled with the track");
    c.AddMetric(k + ".damping_ratio", m.damping_ratio, "-", m.overdamped ? "overdamped (zeta >= 1)" : "");
    c.AddMetric(k + ".energy_share", m.energy_share[li < 5 ? li : 0], "-",
                "kinetic energy share of the mode's own label (labelling confidence)");
    csv.AddRow({vehicle, std::string(screening::ModeLabelName(m.label)), m.f0, m.damping_ratio,
                m.overdamped ? 1.0 : 0.0, m.converged ? 1.0 : 0.0, m.energy_share[0], m.energy_share[1],
                m.energy_share[2], m.energy_share[3], m.energy_share[4]});
  }
  c.AddMetric(vehicle + ".labels_found", found, "-", "distinct labels among the modes (5 expected)");
  c.AddMetric(vehicle + ".modes_converged", converged, "-", "modes whose nonlinear iteration converged");
  auto f0 = [&](screening::ModeLabel l) {
    for (const auto& m : modes)
      if (m.label == l) return m.f0;
    return std::nan("");
  };
  using L = screening::ModeLabel;
  c.AddMetric(vehicle + ".suspended_below_unsprung",
              std::max({f0(L::kCarBodyBounce), f0(L::kBogieBounce), f0(L::kBogiePitch)}) <
                      std::min(f0(L::kAxleHopInPhase), f0(L::kAxleHopAntiPhase))
                  ? 1.0
                  : 0.0,
              "-", "1 if every suspended-mass mode lies below both axle hop modes");
  c.AddMetric(vehicle + ".car_body_below_bogie", f0(L::kCarBodyBounce) < f0(L::kBogieBounce) ? 1.0 : 0.0, "-",
              "1 if car body bounce lies below bogie bounce");
}

// Table 2 as a markdown table: f0 and zeta per mode (rows) and train (columns).
std::string Table2Markdown(const std::vector<std::string>& trains,
                           const std::vector<std::vector<screening::CoupledMode>>& all) {
  std::string table =
      "Table 2 as computed by railvib (one bogie coupled with the track, linearised Hertz contact, front wheel at "
      "midspan):\n\n| mode |";
  for (const auto& name : trains) table += " " + name + " f0 [Hz] | " + name + " ζ [-] |";
  table += "\n|---|";
  for (std::size_t i = 0; i < trains.size(); ++i) table += "---|---|";
  table += "\n";
  for (int l = 0; l < 5; ++l) {
    table += std::string("| ") + screening::ModeLabelName(static_cast<screening::ModeLabel>(l)) + " |";
    for (const auto& modes : all) {
      const screening::CoupledMode* m = nullptr;
      for (const auto& x : modes)
        if (static_cast<int>(x.label) == l) m = &x;
      table += m ? std::string(" ") + FormatNumber("%.2f", m->f0) + " | " + FormatNumber("%.3f", m->damping_ratio) + " |" : " - | - |";
    }
    table += "\n";
  }
  return table;
}

// A figure beside Table 2: f0 per mode and train (log scale), and zeta.
void PlotModes(CaseContext& c, const std::string& site_name, const std::vector<std::string>& trains,
               const std::vector<std::vector<screening::CoupledMode>>& all) {
  io::Figure fig;
  fig.title = "Table 2 (railvib): coupled vehicle/track modes, " + site_name;
  io::PlotPanel pf, pz;
  pf.title = "natural frequencies (x: 1 car body bounce, 2 bogie bounce, 3 bogie pitch, 4 hop in phase, 5 hop anti-phase)";
  pf.x_axis = {"mode number [-]", false, 0.5, 5.5};
  pf.y_axis = {"f0 [Hz]", true, {}, {}};
  pz.title = "damping ratios";
  pz.x_axis = pf.x_axis;
  pz.y_axis = {"damping ratio [-]", true, {}, {}};
  for (std::size_t t = 0; t < all.size(); ++t) {
    io::PlotSeries sf{trains[t], {}, {}, io::PlotStyle::kLinesPoints}, sz = sf;
    for (const auto& m : all[t]) {
      sf.x.push_back(static_cast<double>(m.label) + 1.0);
      sf.y.push_back(m.f0);
      sz.x.push_back(static_cast<double>(m.label) + 1.0);
      sz.y.push_back(std::max(m.damping_ratio, 1e-4));
    }
    pf.series.push_back(sf);
    pz.series.push_back(sz);
  }
  fig.panels = {pf, pz};
  c.Plot(fig, "table2_modes.png", "f0 and damping ratio of the five coupled modes of each train");
}

// Static limits (see README): a static force on wheel 1 leaves both primary
// springs unloaded, so wheel 1 sits on its contact spring and the rail,
// wheel 2 follows the rail under wheel 2, and the bogie and car body sit at
// the mean of the two wheels.
void AddStaticReceptanceMetrics(CaseContext& c, const std::string& vehicle, const Coupled& cb,
                                const screening::ReceptanceCurves& r) {
  const Eigen::Matrix2cd rt = cb.coupled.TrackAtWheels(Complex(0.0, 0.0));
  const double kh = cb.coupled.contact_stiffness();
  const double zw1 = 1.0 / kh + rt(0, 0).real(), zw2 = rt(1, 0).real();
  c.AddMetric(vehicle + ".wheel_static_ratio", std::abs(r.wheel(0)) / zw1, "-",
              "|H_wheel(0)| / (1/k_H + R_t,11(0))");
  c.AddMetric(vehicle + ".bogie_static_ratio", std::abs(r.bogie(0)) / (0.5 * (zw1 + zw2)), "-",
              "|H_bogie(0)| / ((z_w1 + z_w2)/2)");
  c.AddMetric(vehicle + ".car_body_static_ratio", std::abs(r.car_body(0)) / std::abs(r.bogie(0)), "-",
              "|H_car(0)| / |H_bogie(0)| (secondary spring unloaded)");
  c.AddMetric(vehicle + ".wheel_static_m_per_N", std::abs(r.wheel(0)), "m/N", "static wheel receptance");
}

// The FRFs' peaks against the modes: car body and bogie peaks, the wheel receptance's
// decrease and its extremum nearest the bogie pitch mode.
void AddReceptancePeakMetrics(CaseContext& c, const std::string& vehicle,
                              const std::vector<screening::CoupledMode>& modes, const std::vector<double>& f,
                              const screening::ReceptanceCurves& r) {
  const auto cbb = ModeWithLabel(modes, screening::ModeLabel::kCarBodyBounce);
  const auto pk_c = Peaks(f, r.car_body, 0.3);
  const double fc = pk_c.empty() ? std::nan("") : pk_c.front().first;
  c.AddMetric(vehicle + ".car_body_peak_hz", fc, "Hz", "largest peak of the car body FRF");
  c.AddMetric(vehicle + ".car_body_peak_over_f0", fc / cbb.f0, "-",
              "car body FRF peak / car body bounce f0 (expected near 1 for light damping)");
  // Bogie FRF: its largest peak lies at one of the modes; which one.
  const auto pk_b = Peaks(f, r.bogie, 0.3);
  double best = INFINITY;
  std::string which;
  if (!pk_b.empty())
    for (const auto& m : modes) {
      const double d = std::abs(pk_b.front().first - m.f0) / m.f0;
      if (d < best) {
        best = d;
        which = screening::ModeLabelName(m.label);
      }
    }
  c.AddMetric(vehicle + ".bogie_peak_hz", pk_b.empty() ? std::nan("") : pk_b.front().first, "Hz",
              "largest peak of the bogie FRF (nearest mode: " + which + ")");
  c.AddMetric(vehicle + ".bogie_peak_mode_mismatch", best, "-",
              "|f_peak - f0| / f0 for the mode nearest the bogie FRF's largest peak (" + which + ")");
  // Fig. 6: overall decrease of the wheel receptance with frequency.
  const auto i_end = static_cast<Eigen::Index>(f.size() - 1);
  c.AddMetric(vehicle + ".wheel_decrease_db", 20.0 * std::log10(std::abs(r.wheel(i_end)) / std::abs(r.wheel(0))),
              "dB", "wheel receptance at f_max relative to the static value");
  // Bogie pitch seen in the wheel receptance: nearest local extremum.
  const auto pitch = ModeWithLabel(modes, screening::ModeLabel::kBogiePitch);
  double near = INFINITY;
  for (std::size_t k = 1; k + 1 < f.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    const double a = std::abs(r.wheel(i - 1)), b = std::abs(r.wheel(i)), d = std::abs(r.wheel(i + 1));
    if ((b > a && b >= d) || (b < a && b <= d)) near = std::min(near, std::abs(f[k] - pitch.f0) / pitch.f0);
  }
  c.AddMetric(vehicle + ".wheel_extremum_near_pitch", near, "-",
              "|f - f0_pitch| / f0_pitch for the wheel receptance's extremum nearest the bogie pitch mode");
}

// One train's panel of Fig. 5 (car body and bogie FRFs, 0-20 Hz, the modes as markers) and
// its wheel receptance series of Fig. 6.
void AddReceptancePanels(io::Figure& fig5, io::PlotPanel& p6, const std::string& vehicle,
                         const std::vector<screening::CoupledMode>& modes, const std::vector<double>& f,
                         const screening::ReceptanceCurves& r, double f_max) {
  io::PlotPanel p5;
  p5.title = vehicle + " (markers: coupled modes)";
  p5.x_axis = {"frequency [Hz]", false, 0.0, std::min(f_max, 20.0)};
  p5.y_axis = {"receptance [m/N]", true, {}, {}};
  io::PlotSeries sc{"car body", {}, {}}, sb{"bogie", {}, {}}, sw{vehicle, {}, {}};
  for (std::size_t k = 1; k < f.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    if (f[k] <= 20.0) {
      sc.x.push_back(f[k]);
      sc.y.push_back(std::abs(r.car_body(i)));
      sb.x.push_back(f[k]);
      sb.y.push_back(std::abs(r.bogie(i)));
    }
    sw.x.push_back(f[k]);
    sw.y.push_back(std::abs(r.wheel(i)));
  }
  p5.series = {sc, sb};
  for (const auto& m : modes)
    if (m.f0 < 20.0) p5.markers.push_back({m.f0, Key(m.label)});
  fig5.panels.push_back(p5);
  p6.series.push_back(sw);
}

}  // namespace

void RunModes(CaseContext& c) {
  const auto site = c.Site(c.String("site", "mevergnies"));
  io::CsvTable csv({"vehicle", "mode", "f0_hz", "damping_ratio", "overdamped", "converged", "share_car_body",
                    "share_bogie_bounce", "share_bogie_pitch", "share_hop_in_phase", "share_hop_anti_phase"});
  std::vector<std::vector<screening::CoupledMode>> all;
  const auto trains = c.Strings("vehicles", kTrains);
  for (const auto& name : trains) {
    const auto v = c.Vehicle(name);
    const Coupled cb(v, site);
    const auto modes = cb.coupled.Modes();
    all.push_back(modes);
    AddModeMetrics(c, v.name, modes, csv);
  }
  c.Note(Table2Markdown(trains, all));
  c.Csv(csv, "table2_modes.csv", "Table 2: f0 and damping ratio of the five modes per train, with energy shares");
  PlotModes(c, site.name, trains, all);
}

void RunReceptance(CaseContext& c) {
  const auto site = c.Site(c.String("site", "mevergnies"));
  const double f_max = c.Number("f_max_hz", 100.0), df = c.Number("df_hz", 0.1);
  std::vector<double> f;
  for (int k = 0; k * df <= f_max + 1e-9; ++k) f.push_back(k * df);
  io::CsvTable csv({"vehicle", "freq_hz", "wheel_abs_m_per_N", "car_body_abs_m_per_N", "bogie_abs_m_per_N",
                    "track_above_sleeper_abs_m_per_N", "track_midspan_abs_m_per_N"});
  io::Figure fig5, fig6;
  fig5.title = "Fig. 5 (railvib): car body and bogie FRFs, unit vertical force on the front wheel";
  fig6.title = "Fig. 6 (railvib): first wheel receptance including the track (wheel at midspan)";
  io::PlotPanel p6;
  p6.x_axis = {"frequency [Hz]", false, 0.0, f_max};
  p6.y_axis = {"wheel receptance [m/N]", true, {}, {}};
  for (const auto& name : c.Strings("vehicles", kTrains)) {
    const auto v = c.Vehicle(name);
    const Coupled cb(v, site);
    const auto modes = cb.coupled.Modes();
    const auto r = screening::ComputeReceptanceCurves(cb.coupled, cb.track, cb.track.centre(), f);
    for (std::size_t k = 0; k < f.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      csv.AddRow({v.name, f[k], std::abs(r.wheel(i)), std::abs(r.car_body(i)), std::abs(r.bogie(i)),
                  std::abs(r.track_above_sleeper(i)), std::abs(r.track_midspan(i))});
    }
    AddStaticReceptanceMetrics(c, v.name, cb, r);
    AddReceptancePeakMetrics(c, v.name, modes, f, r);
    AddReceptancePanels(fig5, p6, v.name, modes, f, r, f_max);
  }
  fig6.panels = {p6};
  c.Csv(csv, "frf.csv", "FRFs (Fig. 5), wheel receptance (Fig. 6) and rail receptances, magnitudes");
  c.Plot(fig5, "fig5_frf.png", "car body and bogie displacement per unit front-wheel force, 0-20 Hz, log |H|");
  c.Plot(fig6, "fig6_wheel_receptance.png", "first wheel receptance including the track, 0-100 Hz");
}

}  // namespace railvib::validation
