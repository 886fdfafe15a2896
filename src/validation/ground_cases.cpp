// Validation runners on the screening path: rail deflection (Fig. 8), ground
// velocity histories and spectra (Figs. 9-10), PPV and PPV/N against distance
// (Figs. 11-12) and speed (Fig. 13); and the verification of the screening
// against the nonlinear time-domain path.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>

#include "railvib/core/bands.hpp"
#include "railvib/core/fft.hpp"
#include "railvib/core/format.hpp"
#include "railvib/core/units.hpp"
#include "railvib/optimisation/attenuation_fit.hpp"
#include "railvib/screening/receiver_levels.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/comparison/verification.hpp"
#include "case_context.hpp"

namespace railvib::validation {
namespace {

using screening::Excitation;
const std::vector<std::string> kTrains{"thalys", "eurostar", "ice", "freight"};
const Excitation kModes[] = {Excitation::kAxleLoads, Excitation::kSmooth, Excitation::kFull};

std::string Key(Excitation e) {
  switch (e) {
    case Excitation::kAxleLoads: return "axle_loads";
    case Excitation::kSmooth: return "smooth";
    default: return "full";
  }
}
std::string Legend(Excitation e) {
  switch (e) {
    case Excitation::kAxleLoads: return "moving axle loads";
    case Excitation::kSmooth: return "multibody, perfect track";
    default: return "multibody with unevenness";
  }
}

// The screening of one site, shared by the runs of a case (its caches persist).
struct Study {
  io::SiteParams site;
  std::unique_ptr<screening::Screening> screen;
  std::uint64_t seed = 1;
  explicit Study(CaseContext& c) : site(c.Site(c.String("site", "mevergnies"))) {
    screening::ScreeningSettings s;
    s.max_freq = c.Number("max_freq_hz", s.max_freq);
    screen = std::make_unique<screening::Screening>(site, s);
    seed = static_cast<std::uint64_t>(c.Number("seed", 1.0));
    c.Note("Screening settings: max_freq_hz = " + FormatNumber("%g", s.max_freq) + " Hz, sample_rate_hz = " +
           FormatNumber("%g", s.sample_rate) + " Hz, record lead max(" + FormatNumber("%g", s.record_lead) + " m, " +
           FormatNumber("%g", s.record_lead_per_distance) + " x farthest receiver), ground transfer over the infinite track" +
           ", parametric (sleeper-passage) excitation " + (s.parametric_excitation ? "on" : "off") +
           "; unevenness seed " + std::to_string(seed) + ".");
  }
  screening::ScreeningResult Run(const io::VehicleParams& v, double kmh, Excitation e, std::vector<double> d,
                                 bool track_spectra = false) const {
    screening::ScreeningCase sc;
    sc.speed = units::KmhToMps(kmh);
    sc.distances = std::move(d);
    sc.excitation = e;
    sc.seed = seed;
    sc.track_spectra = track_spectra;
    return screen->Run(v, sc);
  }
};

// Band energies of a one-sided spectrum X(f_k) on the uniform grid f_k = k df
// (fft.hpp convention: E_b = df sum w_k |X_k|^2, w = 1 at DC, else 2).
std::vector<double> BandEnergy(const CVec& x, double df, const std::vector<bands::ThirdOctaveBand>& b) {
  std::vector<double> e(b.size(), 0.0);
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const double f = static_cast<double>(k) * df;
    for (std::size_t j = 0; j < b.size(); ++j)
      if (f >= b[j].lower && f < b[j].upper) e[j] += df * (k == 0 ? 1.0 : 2.0) * std::norm(x(k));
  }
  return e;
}

double Db(double energy_ratio) { return 10.0 * std::log10(energy_ratio); }

// Level of the band holding f minus the mean level of its two neighbours [dB]
// (energies in any unit): how far a line at f stands out of a one-third octave plot.
double BandProminenceDb(const std::vector<double>& e, const std::vector<bands::ThirdOctaveBand>& b, double f) {
  for (std::size_t j = 1; j + 1 < b.size(); ++j)
    if (f >= b[j].lower && f < b[j].upper)
      return Db(e[j]) - 0.5 * (Db(e[j - 1]) + Db(e[j + 1]));
  return std::nan("");
}

double TrainLength(const io::VehicleParams& v) {
  double l = 0.0;
  for (const auto& a : vehicle::Axles(v)) l = std::max(l, a.position);
  return l;
}

// Band level in dB re 1e-9 m/s of band rms values.
double VdB9(double rms) { return rms > 0.0 ? 20.0 * std::log10(rms / 1e-9) : std::nan(""); }

}  // namespace

// ---------------------------------------------------------------- Fig. 8
namespace {

// The peak metrics of the rail deflection spectrum (axle loads).
void AddDeflectionPeakMetrics(CaseContext& c, const io::VehicleParams& v, const screening::ScreeningResult& ra) {
  const auto& p = ra.passage;
  const double df = ra.df;
  // Dominant peaks of |U| (axle loads) in 1-30 Hz: local maxima over +-0.4 f_c (so that
  // the side lobes of the finite train's comb, v/L_train apart, are not counted); on a
  // harmonic of f_c or f_b within the comb's resolution v/L_train (or 1.5 df).
  const double resolution = std::max(1.5 * df, ra.speed / TrainLength(v));
  const double half_window = 0.4 * p.carriage;
  std::vector<std::pair<double, double>> peaks;
  for (std::size_t k = 1; k + 1 < ra.freq.size(); ++k) {
    const double f = ra.freq[k];
    if (f < 1.0 || f > 30.0) continue;
    const double b = std::abs(ra.rail_deflection(static_cast<Eigen::Index>(k)));
    bool is_max = true;
    for (std::size_t j = 0; j < ra.freq.size() && is_max; ++j)
      if (j != k && std::abs(ra.freq[j] - f) <= half_window &&
          std::abs(ra.rail_deflection(static_cast<Eigen::Index>(j))) > b)
        is_max = false;
    if (is_max) peaks.emplace_back(f, b);
  }
  std::sort(peaks.begin(), peaks.end(), [](auto& x, auto& y) { return x.second > y.second; });
  const std::size_t n_top = std::min<std::size_t>(5, peaks.size());
  int on = 0;
  std::string list;
  for (std::size_t j = 0; j < n_top; ++j) {
    const double f = peaks[j].first;
    auto off = [&](double base) { return std::abs(f - base * std::max(1.0, std::round(f / base))); };
    const bool hit = off(p.carriage) <= resolution || off(p.bogie) <= resolution;
    on += hit ? 1 : 0;
    list += (list.empty() ? "" : ", ") + FormatNumber("%.2f", f) + (hit ? "" : " (off)");
  }
  c.AddMetric(v.name + ".top_peaks_on_harmonics", n_top ? static_cast<double>(on) / n_top : std::nan(""), "-",
              "share of the 5 dominant peaks of |U(f)| (axle loads, 1-30 Hz, maxima over +-0.4 f_c) on a "
              "multiple of f_c or f_b within the comb resolution " + FormatNumber("%.3f", resolution) + " Hz; peaks at " +
                  list + " Hz");
  c.AddMetric(v.name + ".largest_peak_hz", n_top ? peaks[0].first : std::nan(""), "Hz",
              "largest peak of the rail deflection spectrum (axle loads)");
}

// Observation (i): multibody close to axle loads at low frequency; the bands' rows of the CSV.
void AddDeflectionBandMetrics(CaseContext& c, const io::VehicleParams& v, const std::vector<double>& ea,
                              const std::vector<double>& ef, const std::vector<bands::ThirdOctaveBand>& bands,
                              io::CsvTable& band_csv) {
  double worst_low = 0.0, e_a_low = 0.0, e_f_low = 0.0, e_a_all = 0.0, e_f_all = 0.0;
  for (std::size_t j = 0; j < bands.size(); ++j) {
    const double d = Db(ef[j] / ea[j]);
    band_csv.AddRow({v.name, bands[j].center, bands[j].label, std::sqrt(ea[j]), std::sqrt(ef[j]),
                     std::isfinite(d) ? io::CsvTable::Cell{d} : io::CsvTable::Cell{std::string("")}});
    if (!std::isfinite(d)) continue;  // a band without a bin of the grid
    if (bands[j].nominal <= 10.0) {
      worst_low = std::max(worst_low, std::abs(d));
      e_a_low += ea[j];
      e_f_low += ef[j];
    }
    if (bands[j].nominal <= 31.5) {
      e_a_all += ea[j];
      e_f_all += ef[j];
    }
  }
  c.AddMetric(v.name + ".low_freq_max_band_diff_db", worst_low, "dB",
              "max |multibody - axle loads| over the 1-10 Hz bands of the rail deflection");
  c.AddMetric(v.name + ".low_freq_level_diff_db", Db(e_f_low / e_a_low), "dB",
              "multibody - axle loads, rail deflection energy 1-10 Hz");
  c.AddMetric(v.name + ".level_diff_1_31_db", Db(e_f_all / e_a_all), "dB",
              "multibody - axle loads, rail deflection energy 1-31.5 Hz (paper: freight slightly lower)");
}

// Max |x| within 0.5 Hz of f_s over the median |x| within f_s +- 10 Hz, on the grid freq_hz.
double NarrowbandProminence(const std::vector<double>& freq_hz, const CVec& x, double sleeper_hz) {
  std::vector<double> win;
  double at = 0.0;
  for (std::size_t k = 0; k < freq_hz.size(); ++k) {
    const double f = freq_hz[k];
    const double m = std::abs(x(static_cast<Eigen::Index>(k)));
    if (std::abs(f - sleeper_hz) <= 10.0) win.push_back(m);
    if (std::abs(f - sleeper_hz) <= 0.5) at = std::max(at, m);
  }
  if (win.empty()) return std::nan("");
  std::nth_element(win.begin(), win.begin() + win.size() / 2, win.end());
  return at / win[win.size() / 2];
}

// One train's panels of Fig. 8 (top passage spectrum, middle narrowband deflection, bottom
// bands), and its rows of the narrowband CSV.
void AddDeflectionPanels(io::Figure& fig, io::CsvTable& narrow, const io::VehicleParams& v,
                         const screening::ScreeningResult& ra, const screening::ScreeningResult& rf,
                         const std::vector<double>& ea, const std::vector<double>& ef,
                         const std::vector<bands::ThirdOctaveBand>& bands, double f_plot) {
  const auto& p = ra.passage;
  const double n_axle = ra.axle_load;
  io::PlotPanel pt, pn, pb;
  pt.title = v.name + ": train passage excitation (axle sequence, markers f_c, f_b, f_a)";
  pt.x_axis = {"frequency [Hz]", false, 0.0, f_plot};
  pt.y_axis = {"|sum exp(-i 2 pi f x_k / v)| [-]", false, 0.0, {}};
  pn.title = v.name + ": rail deflection at x = 0 (above a sleeper)";
  pn.x_axis = pt.x_axis;
  pn.y_axis = {"|U(f)| [m/Hz]", true, {}, {}};
  pb.title = v.name + ": rail deflection, one-third octave bands";
  pb.x_axis = {"one-third octave band centre frequency [Hz]", true, 1.0, 80.0};
  pb.y_axis = {"band sqrt(energy) [m s^0.5]", true, {}, {}};
  io::PlotSeries sp{"", {}, {}}, sa{"moving axle loads", {}, {}}, sm{"multibody with unevenness", {}, {}};
  for (std::size_t k = 1; k < ra.freq.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    narrow.AddRow({v.name, ra.freq[k], std::abs(ra.passage_spectrum(i)) / n_axle, std::abs(ra.rail_deflection(i)),
                   std::abs(rf.rail_deflection(i))});
    if (ra.freq[k] > f_plot) continue;
    sp.x.push_back(ra.freq[k]);
    sp.y.push_back(std::abs(ra.passage_spectrum(i)) / n_axle);
    sa.x.push_back(ra.freq[k]);
    sa.y.push_back(std::abs(ra.rail_deflection(i)));
    sm.x.push_back(ra.freq[k]);
    sm.y.push_back(std::abs(rf.rail_deflection(i)));
  }
  pt.series = {sp};
  pt.legend = false;
  pt.markers = {{p.carriage, "f_c"}, {p.bogie, "f_b"}, {p.axle, "f_a"}};
  pn.series = {sa, sm};
  {  // clip the deep interference notches: 4 decades below the largest value
    double mx = 0.0;
    for (double y : sa.y) mx = std::max(mx, y);
    if (mx > 0.0) pn.y_axis.min = 1e-4 * mx;
  }
  io::PlotSeries ba{"moving axle loads", {}, {}, io::PlotStyle::kLinesPoints},
      bm{"multibody with unevenness", {}, {}, io::PlotStyle::kLinesPoints};
  for (std::size_t j = 0; j < bands.size(); ++j) {
    ba.x.push_back(bands[j].center);
    ba.y.push_back(std::sqrt(ea[j]));
    bm.x.push_back(bands[j].center);
    bm.y.push_back(std::sqrt(ef[j]));
  }
  pb.series = {ba, bm};
  fig.panels.insert(fig.panels.end(), {pt, pn, pb});
}

}  // namespace

void RunDeflection(CaseContext& c) {
  Study st(c);
  const double kmh = c.Number("speed_kmh", 150.0), f_plot = c.Number("f_plot_max_hz", 40.0);
  const auto bands = bands::ThirdOctaveBands(1.0, 80.0);
  io::Figure fig;
  fig.title = "Fig. 8 (railvib): rail deflection at " + FormatNumber("%g", kmh) + " km/h, " + st.site.name;
  fig.panel_height_px = 330;
  io::CsvTable narrow({"vehicle", "freq_hz", "passage_axle_count_abs", "rail_deflection_axle_loads_abs_m_per_hz",
                       "rail_deflection_multibody_abs_m_per_hz"});
  io::CsvTable band_csv({"vehicle", "band_center_hz", "band_label_hz", "axle_loads_sqrt_energy_m_sqrt_s",
                         "multibody_sqrt_energy_m_sqrt_s", "difference_db"});
  for (const auto& name : c.Strings("vehicles", kTrains)) {
    const auto v = c.Vehicle(name);
    const auto ra = st.Run(v, kmh, Excitation::kAxleLoads, {10.0}, true);
    const auto rf = st.Run(v, kmh, Excitation::kFull, {10.0}, true);
    const auto& p = ra.passage;
    c.AddMetric(v.name + ".f_a_hz", p.axle, "Hz", "axle passage frequency v/L_a, Eq. (6)");
    c.AddMetric(v.name + ".f_b_hz", p.bogie, "Hz", "bogie passage frequency v/L_b, Eq. (7)");
    c.AddMetric(v.name + ".f_c_hz", p.carriage, "Hz", "carriage passage frequency v/L_c, Eq. (8)");
    c.AddMetric(v.name + ".f_s_hz", p.sleeper, "Hz", "sleeper passage frequency v/L, Eq. (9)");
    const double df = ra.df;
    AddDeflectionPeakMetrics(c, v, ra);
    const auto ea = BandEnergy(ra.rail_deflection, df, bands), ef = BandEnergy(rf.rail_deflection, df, bands);
    AddDeflectionBandMetrics(c, v, ea, ef, bands, band_csv);
    // Observation (iii): f_s not visible in the rail deflection (axle loads and multibody).
    c.AddMetric(v.name + ".f_s_prominence_multibody", NarrowbandProminence(ra.freq, rf.rail_deflection, p.sleeper),
                "-", "narrowband: max |U| within 0.5 Hz of f_s / median |U| over f_s +- 10 Hz (multibody)");
    c.AddMetric(v.name + ".f_s_band_prominence_multibody_db", BandProminenceDb(ef, bands, p.sleeper), "dB",
                "one-third octave band holding f_s minus the geometric mean of its two neighbours (multibody)");
    c.AddMetric(v.name + ".f_s_band_prominence_axle_loads_db", BandProminenceDb(ea, bands, p.sleeper), "dB",
                "the same for the moving axle loads");
    AddDeflectionPanels(fig, narrow, v, ra, rf, ea, ef, bands, f_plot);
  }
  c.Csv(narrow, "fig8_rail_deflection.csv", "passage spectrum (axle count) and rail deflection spectra");
  c.Csv(band_csv, "fig8_rail_deflection_bands.csv", "rail deflection per one-third octave band, both models");
  c.Plot(fig, "fig8_rail_deflection.png",
         "per train: passage excitation with f_c, f_b, f_a; rail deflection spectrum; one-third octave bands");
}

// ---------------------------------------------------------------- Figs. 9-10
namespace {

using RunsByExcitation = std::map<Excitation, screening::ScreeningResult>;

// Per excitation: the PPV metric, the band rows and the time-history rows (one train).
void AddGroundRecords(CaseContext& c, const io::VehicleParams& v, const RunsByExcitation& r, double d,
                      io::CsvTable& th, io::CsvTable& bt) {
  const auto& bands = r.at(Excitation::kFull).bands;
  for (auto e : kModes) {
    const auto& rr = r.at(e).receivers[0];
    c.AddMetric(v.name + "." + Key(e) + ".ppv_mm_per_s", units::MpsToMmps(rr.indicators.ppv), "mm/s",
                "PPV at " + FormatNumber("%g", d) + " m, " + Legend(e));
    for (std::size_t j = 0; j < bands.size(); ++j)
    {
      const double lv = VdB9(rr.band_rms(static_cast<Eigen::Index>(j)));
      bt.AddRow({v.name, Key(e), bands[j].center, bands[j].label, rr.band_rms(static_cast<Eigen::Index>(j)),
                 std::isfinite(lv) ? io::CsvTable::Cell{lv} : io::CsvTable::Cell{std::string("")}});
    }
    const double t_end = TrainLength(v) / r.at(e).speed + 1.0;
    for (Eigen::Index i = 0; i < rr.velocity.size(); ++i) {
      const double t = r.at(e).time(static_cast<std::size_t>(i));
      if (t >= -1.0 && t <= t_end) th.AddRow({v.name, Key(e), t, rr.velocity(i)});
    }
  }
}

// Band-level gap (band energy ratio in dB) of band rms a over b in the bands [lo, hi].
double BandGapDb(const Vec& a, const Vec& b, const std::vector<bands::ThirdOctaveBand>& bands, double lo, double hi) {
  double ea = 0.0, eb = 0.0;
  for (std::size_t j = 0; j < bands.size(); ++j)
    if (bands[j].nominal >= lo && bands[j].nominal <= hi) {
      ea += a(static_cast<Eigen::Index>(j)) * a(static_cast<Eigen::Index>(j));
      eb += b(static_cast<Eigen::Index>(j)) * b(static_cast<Eigen::Index>(j));
    }
  return Db(ea / eb);
}

// The PPV ratio and the band-level gaps between the excitation models (one train).
void AddGroundGapMetrics(CaseContext& c, const io::VehicleParams& v, const RunsByExcitation& r) {
  const auto& bands = r.at(Excitation::kFull).bands;
  const auto& ra = r.at(Excitation::kAxleLoads).receivers[0];
  const auto& rs = r.at(Excitation::kSmooth).receivers[0];
  const auto& rf = r.at(Excitation::kFull).receivers[0];
  c.AddMetric(v.name + ".ppv_ratio_full_over_axle_loads", rf.indicators.ppv / ra.indicators.ppv, "-",
              "PPV multibody with unevenness / moving axle loads (paper: higher for the detailed model)");
  // Band-level gaps (band energy ratios in dB) over low and mid/high ranges.
  const double hi_gap = BandGapDb(rf.band_rms, rs.band_rms, bands, 20.0, 80.0);
  const double lo_gap = BandGapDb(rf.band_rms, rs.band_rms, bands, 1.0, 5.0);
  c.AddMetric(v.name + ".unevenness_gain_20_80_db", hi_gap, "dB",
              "full - perfect track, band energy 20-80 Hz (paper: unevenness dominates mid/high frequencies)");
  c.AddMetric(v.name + ".unevenness_gain_1_5_db", lo_gap, "dB", "full - perfect track, band energy 1-5 Hz");
  c.AddMetric(v.name + ".gap_high_minus_low_db", hi_gap - lo_gap, "dB",
              "the unevenness gain at 20-80 Hz minus that at 1-5 Hz (> 0: the gap is a mid/high-frequency one)");
  c.AddMetric(v.name + ".smooth_vs_axle_loads_1_5_db", BandGapDb(rs.band_rms, ra.band_rms, bands, 1.0, 5.0), "dB",
              "perfect-track multibody - axle loads, 1-5 Hz (paper: gap less dominant but not negligible)");
}

// Sleeper passage frequency not visible: the narrowband spectrum at f_s vs its neighbourhood,
// and its one-third octave band vs its neighbours (one train).
void AddSleeperProminenceMetrics(CaseContext& c, const io::VehicleParams& v, const RunsByExcitation& r) {
  const auto& bands = r.at(Excitation::kFull).bands;
  const double fs = r.at(Excitation::kFull).passage.sleeper, dfr = r.at(Excitation::kFull).df;
  for (auto e : {Excitation::kFull, Excitation::kSmooth}) {
    const auto& sp = r.at(e).receivers[0].spectrum;
    std::vector<double> win;
    double at = 0.0;
    for (Eigen::Index k = 0; k < sp.size(); ++k) {
      const double f = static_cast<double>(k) * dfr;
      if (std::abs(f - fs) <= 10.0) win.push_back(std::abs(sp(k)));
      if (std::abs(f - fs) <= 0.5) at = std::max(at, std::abs(sp(k)));
    }
    double med = std::nan("");
    if (!win.empty()) {
      std::nth_element(win.begin(), win.begin() + win.size() / 2, win.end());
      med = win[win.size() / 2];
    }
    {
      std::vector<double> en;
      const auto& br = r.at(e).receivers[0].band_rms;
      for (Eigen::Index j = 0; j < br.size(); ++j) en.push_back(br(j) * br(j));
      c.AddMetric(v.name + "." + Key(e) + ".f_s_band_prominence_db", BandProminenceDb(en, bands, fs), "dB",
                  "one-third octave band holding f_s minus the mean level of its neighbours (" + Legend(e) + ")");
    }
    c.AddMetric(v.name + "." + Key(e) + ".f_s_prominence", at / med, "-",
                "max |V| within 0.5 Hz of f_s = " + FormatNumber("%.1f", fs) + " Hz / median |V| over f_s +- 10 Hz (" +
                    Legend(e) + ")");
  }
}

// One train's panels of Fig. 9 (velocity histories) and Fig. 10 (one-third octave levels).
void AddGroundPanels(io::Figure& f9, io::Figure& f10, const io::VehicleParams& v, const RunsByExcitation& r) {
  const auto& bands = r.at(Excitation::kFull).bands;
  const double fs = r.at(Excitation::kFull).passage.sleeper;
  io::PlotPanel p9;
  p9.title = v.name;
  p9.x_axis = {"time [s] (nose at the receiver's foot point at t = 0)", false, -1.0,
               TrainLength(v) / r.at(Excitation::kFull).speed + 1.0};
  p9.y_axis = {"vertical velocity [mm/s]", false, {}, {}};
  for (auto e : {Excitation::kFull, Excitation::kAxleLoads}) {
    io::PlotSeries s{Legend(e), {}, {}, io::PlotStyle::kLines, 1.0};
    const auto& rr = r.at(e).receivers[0];
    for (Eigen::Index i = 0; i < rr.velocity.size(); ++i) {
      const double t = r.at(e).time(static_cast<std::size_t>(i));
      if (t < p9.x_axis.min.value() || t > p9.x_axis.max.value()) continue;
      s.x.push_back(t);
      s.y.push_back(units::MpsToMmps(rr.velocity(i)));
    }
    p9.series.push_back(s);
  }
  f9.panels.push_back(p9);
  io::PlotPanel p10;
  p10.title = v.name + " (marker: f_s)";
  p10.x_axis = {"one-third octave band centre frequency [Hz]", true, 1.0, 100.0};
  p10.y_axis = {"velocity level [dB re 1e-9 m/s]", false, {}, {}};
  p10.markers = {{fs, "f_s"}};
  for (auto e : kModes) {
    io::PlotSeries s{Legend(e), {}, {}, io::PlotStyle::kLinesPoints};
    const auto& rr = r.at(e).receivers[0];
    for (std::size_t j = 0; j < bands.size(); ++j) {
      s.x.push_back(bands[j].center);
      s.y.push_back(VdB9(rr.band_rms(static_cast<Eigen::Index>(j))));
    }
    p10.series.push_back(s);
  }
  f10.panels.push_back(p10);
}

}  // namespace

void RunGround(CaseContext& c) {
  Study st(c);
  const double kmh = c.Number("speed_kmh", 150.0), d = c.Number("distance_m", 10.0);
  io::Figure f9, f10;
  f9.title = "Fig. 9 (railvib): vertical ground velocity at " + FormatNumber("%g", d) + " m, " + FormatNumber("%g", kmh) + " km/h";
  f10.title = "Fig. 10 (railvib): one-third octave spectra of the vertical ground velocity at " + FormatNumber("%g", d) +
              " m, " + FormatNumber("%g", kmh) + " km/h";
  f9.panel_height_px = 300;
  f10.panel_height_px = 330;
  io::CsvTable th({"vehicle", "excitation", "time_s", "velocity_m_per_s"});
  io::CsvTable bt({"vehicle", "excitation", "band_center_hz", "band_label_hz", "band_rms_m_per_s", "level_db_re_1e-9_m_per_s"});
  for (const auto& name : c.Strings("vehicles", kTrains)) {
    const auto v = c.Vehicle(name);
    RunsByExcitation r;
    for (auto e : kModes) r.emplace(e, st.Run(v, kmh, e, {d}));
    AddGroundRecords(c, v, r, d, th, bt);
    AddGroundGapMetrics(c, v, r);
    AddSleeperProminenceMetrics(c, v, r);
    AddGroundPanels(f9, f10, v, r);
  }
  c.Note("In Fig. 10 the moving axle loads and the perfect-track multibody coincide below about 10 Hz (the linear "
         "model on a perfect track adds only the sleeper-passage lines to the quasi-static response); above, the "
         "quasi-static ground response falls below the screening's kernel tolerance (1e-5 of its maximum) and is "
         "dropped, so those curves have gaps (no level) rather than a value.");
  c.Csv(th, "fig9_time_histories.csv", "vertical ground velocity histories, three excitation models");
  c.Csv(bt, "fig10_bands.csv", "one-third octave band rms and level, three excitation models");
  c.Plot(f9, "fig9_time_histories.png", "vertical velocity against time per train: multibody with unevenness and moving axle loads");
  c.Plot(f10, "fig10_third_octaves.png", "one-third octave band levels per train, three excitation models");
}

// ---------------------------------------------------------------- Figs. 11-12
namespace {

// One run's PPV and PPV/N per distance (results[0] the full model, results[1] the axle
// loads; k the run), its CSV rows and metrics: the axle loads' share of the full PPV (k =
// 0), whether PPV decreases, PPV/N at d_ref.
void AddPpvDistanceRows(CaseContext& c, const std::string& vehicle, int k, Excitation e,
                        const screening::ScreeningResult (&results)[2],
                        const std::vector<screening::ReceiverLevels>& levels, const std::vector<double>& dist,
                        double d_ref, io::CsvTable& csv, std::vector<double>& ppv, std::vector<double>& ppvn) {
  const auto& r = results[k];
  bool monotone = true;
  const std::string key = vehicle + "." + Key(e);
  for (std::size_t i = 0; i < dist.size(); ++i) {
    ppv.push_back(r.receivers[i].indicators.ppv);
    ppvn.push_back(r.receivers[i].ppv_per_axle_load);
    const double qs_share = results[1].receivers[i].indicators.ppv / results[0].receivers[i].indicators.ppv;
    csv.AddRow({vehicle, Key(e), dist[i], ppv.back(), ppvn.back(), qs_share, levels[i].dynamic_fraction});
    if (i > 0 && ppv[i] >= ppv[i - 1]) monotone = false;
    if (k == 0)
      c.AddMetric(vehicle + ".axle_load_ppv_share_at_" + FormatNumber("%g", dist[i]) + "m", qs_share, "-",
                  "PPV of the moving axle loads over the full model's PPV");
  }
  c.AddMetric(key + ".ppv_decreasing", monotone ? 1.0 : 0.0, "-", "1 if PPV decreases at every distance step");
  for (std::size_t i = 0; i < dist.size(); ++i)
    if (std::abs(dist[i] - d_ref) < 1e-9)
      c.AddMetric(key + ".ppv_per_N_at_" + FormatNumber("%g", d_ref) + "m", ppvn[i] * 1e9, "um/s/kN", "PPV/N");
}

// The power-law fits of one run over the distance ranges (a range of fewer than 3 distances is skipped).
void AddRangeFits(CaseContext& c, io::CsvTable& fits, const std::string& vehicle, Excitation e,
                  const std::vector<double>& dist, const std::vector<double>& ppv, const std::vector<double>& ranges) {
  const std::string key = vehicle + "." + Key(e);
  for (std::size_t g = 0; g + 1 < ranges.size(); g += 2) {
    std::vector<double> dr, pr;
    for (std::size_t i = 0; i < dist.size(); ++i)
      if (dist[i] >= ranges[g] - 1e-9 && dist[i] <= ranges[g + 1] + 1e-9) {
        dr.push_back(dist[i]);
        pr.push_back(ppv[i]);
      }
    if (dr.size() < 3) continue;
    optimisation::AttenuationFitSettings fr;
    fr.reference_distance = dr.front();
    const auto rf = optimisation::FitAttenuation(dr, pr, fr);
    const auto& rn = rf.Parameter("n");
    const std::string span = FormatNumber("%g", ranges[g]) + "_" + FormatNumber("%g", ranges[g + 1]) + "m";
    c.AddMetric(key + ".n_" + span, rf.exponent, "-",
                "attenuation exponent fitted over " + FormatNumber("%g", ranges[g]) + "-" + FormatNumber("%g", ranges[g + 1]) + " m");
    fits.AddRow({vehicle, Key(e), ranges[g], ranges[g + 1], rf.amplitude, rf.exponent, rn.ci_lower, rn.ci_upper,
                 rf.r_squared});
  }
}

// One run's series of Figs. 11 (PPV and its fit) and 12 (PPV/N).
void AddPpvDistanceSeries(io::PlotPanel& p11, io::PlotPanel& p12, const std::string& vehicle,
                          const std::vector<double>& dist, const std::vector<double>& ppv,
                          const std::vector<double>& ppvn, const optimisation::AttenuationFitResult& fit) {
  io::PlotSeries s{vehicle, {}, {}, io::PlotStyle::kPoints}, sf{vehicle + " fit n = " + FormatNumber("%.2f", fit.exponent), {}, {}},
      sn{vehicle, {}, {}, io::PlotStyle::kLinesPoints};
  for (std::size_t i = 0; i < dist.size(); ++i) {
    s.x.push_back(dist[i]);
    s.y.push_back(units::MpsToMmps(ppv[i]));
    sf.x.push_back(dist[i]);
    sf.y.push_back(units::MpsToMmps(fit.fitted[i]));
    sn.x.push_back(dist[i]);
    sn.y.push_back(ppvn[i] * 1e9);
  }
  p11.series.push_back(s);
  p11.series.push_back(sf);
  p12.series.push_back(sn);
}

}  // namespace

void RunPpvDistance(CaseContext& c) {
  Study st(c);
  const double kmh = c.Number("speed_kmh", 150.0);
  const auto dist = c.Numbers("distances_m", {5, 7.5, 10, 15, 20, 30, 40, 50, 70, 100});
  const double d_ref = c.Number("fit_reference_distance_m", 10.0);
  // Fits over distance ranges (the decay steepens or flattens as the quasi-static and
  // the dynamic fields trade places): [lo, hi] pairs, flattened; a range with fewer than
  // 3 distances is skipped.
  const auto ranges = c.Numbers("fit_ranges_m", {5, 20, 20, 50, 50, 100});
  io::Figure f11, f12;
  f11.title = "Fig. 11 (railvib): PPV against distance, " + FormatNumber("%g", kmh) + " km/h (lines: power-law fits)";
  f12.title = "Fig. 12 (railvib): PPV/N against distance, " + FormatNumber("%g", kmh) + " km/h";
  io::PlotPanel p11[2], p12[2];
  io::CsvTable csv({"vehicle", "excitation", "distance_m", "ppv_m_per_s", "ppv_per_axle_load_m_per_s_per_N",
                    "axle_load_ppv_share", "dynamic_energy_fraction"});
  io::CsvTable fits({"vehicle", "excitation", "distance_from_m", "distance_to_m", "A_m_per_s", "n", "n_ci_lower",
                     "n_ci_upper", "r_squared"});
  std::map<std::string, std::vector<std::pair<double, std::string>>> rank;  // excitation -> (PPV/N at ref, vehicle)
  const Excitation ex[2] = {Excitation::kFull, Excitation::kAxleLoads};
  for (int k = 0; k < 2; ++k) {
    p11[k].title = Legend(ex[k]);
    p11[k].x_axis = {"distance from the track [m]", true, 0.8 * dist.front(), 1.25 * dist.back()};
    p11[k].y_axis = {"PPV [mm/s]", true, {}, {}};
    p12[k] = p11[k];
    p12[k].y_axis = {"PPV/N [um/s per kN]", true, {}, {}};
  }
  for (const auto& name : c.Strings("vehicles", kTrains)) {
    const auto v = c.Vehicle(name);
    const screening::ScreeningResult results[2] = {st.Run(v, kmh, ex[0], dist), st.Run(v, kmh, ex[1], dist)};
    // The dynamic loads' energy share per receiver (the full run against the axle loads).
    const auto levels = screening::ComputeReceiverLevels(results[0], &results[1], screening::PassageTime(v, units::KmhToMps(kmh)),
                                                         screening::BandRange{});
    for (int k = 0; k < 2; ++k) {
      const auto& r = results[k];
      std::vector<double> ppv, ppvn;
      const std::string key = v.name + "." + Key(ex[k]);
      AddPpvDistanceRows(c, v.name, k, ex[k], results, levels, dist, d_ref, csv, ppv, ppvn);
      optimisation::AttenuationFitSettings fo;
      fo.reference_distance = d_ref;
      const auto fit = optimisation::FitAttenuation(dist, ppv, fo);
      const auto& np = fit.Parameter("n");
      c.AddMetric(key + ".n", fit.exponent, "-", "power-law attenuation exponent, PPV = A (d/d_ref)^-n (log-space fit)");
      c.AddMetric(key + ".fit_r_squared", fit.r_squared, "-", "R^2 of ln PPV");
      fits.AddRow({v.name, Key(ex[k]), dist.front(), dist.back(), fit.amplitude, fit.exponent, np.ci_lower, np.ci_upper,
                   fit.r_squared});
      AddRangeFits(c, fits, v.name, ex[k], dist, ppv, ranges);
      double at_ref = fit.Evaluate(d_ref) / r.axle_load;
      rank[Key(ex[k])].emplace_back(at_ref, v.name);
      AddPpvDistanceSeries(p11[k], p12[k], v.name, dist, ppv, ppvn, fit);
    }
  }
  // Ranking by PPV/N (fitted value at d_ref) under the two models.
  std::string order[2];
  for (int k = 0; k < 2; ++k) {
    auto& rk = rank[Key(ex[k])];
    std::sort(rk.begin(), rk.end(), [](auto& a, auto& b) { return a.first > b.first; });
    for (const auto& [val, n] : rk) order[k] += (order[k].empty() ? "" : " > ") + n;
  }
  c.AddMetric("ranking_by_ppv_per_N_differs", order[0] != order[1] ? 1.0 : 0.0, "-",
              "1 if the ranking of the trains by PPV/N differs between multibody (" + order[0] +
                  ") and moving loads (" + order[1] + ")");
  c.Note("Ranking by PPV/N at " + FormatNumber("%g", d_ref) + " m (fitted): multibody with unevenness: " + order[0] +
         "; moving axle loads: " + order[1] + ".");
  f11.panels = {p11[0], p11[1]};
  f12.panels = {p12[0], p12[1]};
  c.Csv(csv, "fig11_12_ppv.csv", "PPV and PPV/N against distance, multibody and moving axle loads");
  c.Csv(fits, "fig11_attenuation_fits.csv", "power-law fits PPV = A (d/d_ref)^-n with 95 % intervals (railvib fit's library API)");
  c.Plot(f11, "fig11_ppv_distance.png", "PPV against distance, log-log, with the fitted power laws");
  c.Plot(f12, "fig12_ppv_per_N_distance.png", "PPV/N against distance, log-log");
}

// ---------------------------------------------------------------- Fig. 13
void RunPpvSpeed(CaseContext& c) {
  Study st(c);
  const auto speeds = c.Numbers("speeds_kmh", {100.0, 150.0});
  const double d = c.Number("distance_m", 10.0);
  const auto trains = c.Strings("vehicles", kTrains);
  io::Figure fig;
  fig.title = "Fig. 13 (railvib): PPV/N at " + FormatNumber("%g", d) + " m (x: 1 Thalys, 2 Eurostar, 3 ICE, 4 freight)";
  io::PlotPanel p[2];
  const Excitation ex[2] = {Excitation::kFull, Excitation::kAxleLoads};
  io::CsvTable csv({"vehicle", "excitation", "speed_kmh", "ppv_m_per_s", "ppv_per_axle_load_m_per_s_per_N"});
  std::vector<double> ratios;
  for (int k = 0; k < 2; ++k) {
    p[k].title = Legend(ex[k]);
    p[k].x_axis = {"train [-]", false, 0.5, trains.size() + 0.5};
    p[k].y_axis = {"PPV/N [um/s per kN]", false, 0.0, {}};
    for (double s : speeds) {
      io::PlotSeries ser{FormatNumber("%g km/h", s), {}, {}, io::PlotStyle::kLinesPoints};
      for (std::size_t t = 0; t < trains.size(); ++t) {
        const auto v = c.Vehicle(trains[t]);
        const auto r = st.Run(v, s, ex[k], {d});
        const double pn = r.receivers[0].ppv_per_axle_load;
        csv.AddRow({v.name, Key(ex[k]), s, r.receivers[0].indicators.ppv, pn});
        c.AddMetric(v.name + "." + Key(ex[k]) + ".ppv_per_N_" + FormatNumber("%g", s) + "kmh", pn * 1e9, "um/s/kN",
                    "PPV/N at " + FormatNumber("%g", d) + " m");
        ser.x.push_back(static_cast<double>(t + 1));
        ser.y.push_back(pn * 1e9);
      }
      p[k].series.push_back(ser);
    }
  }
  // Speed effect per train, from the metrics just computed.
  auto metric = [&](const std::string& n) {
    for (const auto& m : c.metrics())
      if (m.name == n) return m.value;
    return std::nan("");
  };
  if (speeds.size() >= 2) {
    const std::string lo = FormatNumber("%g", speeds.front()), hi = FormatNumber("%g", speeds.back());
    for (int k = 0; k < 2; ++k)
      for (const auto& t : trains) {
        const auto v = io::LoadVehicle(t);
        const double ratio = metric(v.name + "." + Key(ex[k]) + ".ppv_per_N_" + hi + "kmh") /
                             metric(v.name + "." + Key(ex[k]) + ".ppv_per_N_" + lo + "kmh");
        c.AddMetric(v.name + "." + Key(ex[k]) + ".speed_ratio", ratio, "-",
                    "PPV/N at " + hi + " km/h / at " + lo + " km/h");
        if (k == 0) ratios.push_back(ratio);
      }
    const auto [mn, mx] = std::minmax_element(ratios.begin(), ratios.end());
    c.AddMetric("full.speed_ratio_spread", *mx / *mn, "-",
                "largest / smallest speed ratio over the trains (paper: the variation differs per vehicle)");
  }
  fig.panels = {p[0], p[1]};
  c.Csv(csv, "fig13_ppv_speed.csv", "PPV and PPV/N per train and speed");
  c.Plot(fig, "fig13_ppv_per_N_speed.png", "PPV/N per train at each speed, multibody and moving axle loads");
}

// ---------------------------------------------------------------- verification
namespace {

// Why a receiver misses the verification's target, as a note: loss of contact, and where
// the largest band differences are.
void NoteVerificationMiss(CaseContext& c, const std::string& key, const timedomain::TrainTrackResult& run,
                          double worst, double worst_f, double ratio, double lo_err, double hi_err) {
  std::string why;
  if (run.total_loss_of_contact_events > 0)
    why += " The wheels lost contact " + std::to_string(run.total_loss_of_contact_events) +
           " times: the screening's linearised Hertz contact cannot follow it.";
  if (hi_err >= lo_err)
    why += " The largest differences are at or above 10 Hz, where the dynamic loads dominate: the "
           "screening uses the fixed-point track receptance at midspan for the moving contact and couples "
           "the bogies only through the ground (screening.hpp, APPROXIMATION), and its sleeper-passage "
           "excitation is an equivalent unevenness.";
  else
    why += " The largest differences are below 10 Hz, where the quasi-static response dominates: the time "
           "domain's finite flexible section (" + FormatNumber("%g", run.flexible_length) +
           " m with stiffened transitions) and record length limit the quasi-static field.";
  c.Note("**" + key + "** misses the target (max band difference " + FormatNumber("%.2f", worst) + " dB at " +
         FormatNumber("%.3g", worst_f) + " Hz, PPV ratio " + FormatNumber("%.3f", ratio) + ")." + why);
}

// One receiver r of a verification run: its band rows and series, its metrics and summary
// row, and a note when it misses the target.
void AddVerificationReceiver(CaseContext& c, const std::string& vehicle, double kmh, const std::vector<double>& dist,
                             std::size_t r, const comparison::VerificationResult& ver, double wall,
                             io::CsvTable& bcsv, io::CsvTable& scsv, io::PlotPanel& p) {
  const auto& run = ver.run;
  const auto& rc = ver.receivers[r];
  const double worst = rc.max_abs_level_difference, worst_f = rc.worst_band_frequency;
  double lo_err = 0.0, hi_err = 0.0;
  io::PlotSeries s{FormatNumber("%g km/h, ", kmh) + FormatNumber("%g m", dist[r]), {}, {}, io::PlotStyle::kLinesPoints};
  const auto& cmp = ver.comparison_bands;
  for (std::size_t b = 0; b < cmp.size(); ++b) {
    const double db = rc.level_difference(static_cast<Eigen::Index>(b));
    bcsv.AddRow({vehicle, kmh, dist[r], cmp[b].center, cmp[b].label,
                 std::isfinite(db) ? io::CsvTable::Cell{db} : io::CsvTable::Cell{std::string("")}});
    if (!std::isfinite(db)) continue;
    s.x.push_back(cmp[b].center);
    s.y.push_back(db);
    if (cmp[b].nominal < 10.0) lo_err = std::max(lo_err, std::abs(db));
    else hi_err = std::max(hi_err, std::abs(db));
  }
  p.series.push_back(s);
  const double ratio = rc.ppv_ratio;
  const std::string key = vehicle + "." + FormatNumber("%g", kmh) + "kmh." + FormatNumber("%g", dist[r]) + "m";
  c.AddMetric(key + ".max_abs_band_db", worst, "dB",
              "max |time domain - screening| over the 2-80 Hz bands (worst at " + FormatNumber("%.3g", worst_f) + " Hz)");
  c.AddMetric(key + ".ppv_ratio", ratio, "-", "PPV time domain / screening");
  scsv.AddRow({vehicle, kmh, dist[r], ver.ground.receivers[r].indicators.ppv,
               ver.screening.receivers[r].indicators.ppv, ratio,
               worst, worst_f, static_cast<double>(run.total_loss_of_contact_events), wall});
  if (worst > 1.5 || std::abs(ratio - 1.0) > 0.15) NoteVerificationMiss(c, key, run, worst, worst_f, ratio, lo_err, hi_err);
}

}  // namespace

void RunVerification(CaseContext& c) {
  const auto site = c.Site(c.String("site", "mevergnies"));
  const auto speeds = c.Numbers("speeds_kmh", {100.0, 150.0});
  const auto dist = c.Numbers("distances_m", {10.0, 20.0});
  const auto excitation = screening::ParseExcitation(c.String("excitation", "full"));
  const auto seed = static_cast<std::uint64_t>(c.Number("seed", 1.0));
  const double flex = c.Number("flexible_length_m", 0.0);
  const screening::ScreeningSettings ss{};
  const screening::Screening screen(site, ss);
  io::CsvTable bcsv({"vehicle", "speed_kmh", "distance_m", "band_center_hz", "band_label_hz", "level_difference_db"});
  io::CsvTable scsv({"vehicle", "speed_kmh", "distance_m", "ppv_time_domain_m_per_s", "ppv_screening_m_per_s",
                     "ppv_ratio", "max_abs_band_db", "worst_band_hz", "loss_of_contact_events", "wall_time_s"});
  io::Figure fig;
  fig.title = "Verification: time domain - screening, one-third octave band level differences";
  fig.panel_height_px = 300;
  for (const auto& name : c.Strings("vehicles", kTrains)) {
    const auto v = c.Vehicle(name);
    io::PlotPanel p;
    p.title = v.name + " (band: +-1.5 dB)";
    p.x_axis = {"one-third octave band centre frequency [Hz]", true, 2.0, 80.0};
    p.y_axis = {"time domain - screening [dB]", false, {}, {}};
    for (double kmh : speeds) {
      comparison::VerificationCase vc;
      vc.speed = units::KmhToMps(kmh);
      vc.distances = dist;
      vc.excitation = excitation;
      vc.seed = seed;
      if (flex > 0.0) vc.train_track.flexible_length = flex;
      const auto t0 = std::chrono::steady_clock::now();
      const auto ver = comparison::RunVerification(screen, v, vc);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto& run = ver.run;
      for (const auto& w : run.warnings) c.Note("warning (" + v.name + ", " + FormatNumber("%g", kmh) + " km/h): " + w);
      for (std::size_t r = 0; r < dist.size(); ++r)
        AddVerificationReceiver(c, v.name, kmh, dist, r, ver, wall, bcsv, scsv, p);
      c.AddMetric(v.name + "." + FormatNumber("%g", kmh) + "kmh.loss_of_contact_events", run.total_loss_of_contact_events, "-",
                  "loss-of-contact events in the time domain");
      c.AddMetric(v.name + "." + FormatNumber("%g", kmh) + "kmh.energy_relative_residual", run.energy.relative_residual, "-",
                  "energy balance residual of the time-domain run");
      c.AddMetric(v.name + "." + FormatNumber("%g", kmh) + "kmh.wall_time_s", wall, "s", "time-domain run + ground");
    }
    fig.panels.push_back(p);
  }
  c.Csv(scsv, "verification_summary.csv", "PPV ratio and worst band difference per train, speed and distance");
  c.Csv(bcsv, "verification_bands.csv", "band level differences 2-80 Hz, time domain - screening");
  c.Plot(fig, "verification_bands.png", "time domain - screening band level differences per train");
}

}  // namespace railvib::validation
