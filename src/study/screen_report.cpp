#include "railvib/study/screen_report.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include "railvib/core/units.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/io/plot.hpp"
#include "railvib/io/toml_archive.hpp"
#include "railvib/screening/receiver_levels.hpp"

namespace railvib::study {

namespace {
const std::string& CaseLabel(const CaseOutcome& c) { return c.label; }

// The receiver r of a case as the tidy tables and the JSON take it.
ReceiverOutput Receiver(const CaseOutcome& c, std::size_t r, const screening::BandRange& band_range) {
  const auto& res = c.result;
  const auto& rr = res.receivers[r];
  ReceiverOutput o;
  o.path = kPathScreening;
  o.distance = rr.distance;
  o.axle_load = res.axle_load;
  o.indicators = rr.indicators;
  o.ppv_per_axle_load = rr.ppv_per_axle_load;
  o.bands = &res.bands;
  o.band_rms = rr.band_rms;
  o.realisations = static_cast<int>(c.ppv_samples[r].size());
  o.ppv_mean = c.ppv_stats[r].mean;
  o.ppv_std = c.ppv_stats[r].std_dev;
  o.ppv_p95 = c.ppv_stats[r].p95;
  o.velocity = &rr.velocity;
  o.t0 = res.t0;
  o.dt = res.dt;
  o.spectrum = &rr.spectrum;
  o.df = res.df;
  if (r < c.levels.size()) o.levels = &c.levels[r];
  o.band_range = band_range;
  return o;
}
}  // namespace

void LabelCases(std::vector<CaseOutcome>& cases) {
  std::map<std::string, int> count;
  auto base = [](const CaseOutcome& c) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s %.0f km/h", c.vehicle.name.c_str(), units::MpsToKmh(c.spec.speed));
    return std::string(buf);
  };
  for (const auto& c : cases) ++count[base(c)];
  for (auto& c : cases) c.label = base(c) + (count[base(c)] > 1 ? " #" + std::to_string(c.spec.index) : "");
}

void PrintScreenTable(const std::vector<CaseOutcome>& cases, const ReportSettings& rs, std::ostream& out) {
  if (cases.empty()) {
    out << "no cases (empty shard)\n";
    return;
  }
  const auto& first = cases.front();
  out << "railvib screen: site '" << first.site.name << "', excitation " << rs.excitation;
  if (!rs.profile.empty()) out << ", measured profile " << rs.profile;
  else if (rs.excitation == "full") out << ", seed " << rs.seed;
  if (rs.realisations > 1) out << ", " << rs.realisations << " realisations";
  out << "\n";
  for (const auto& c : cases) {
    const auto& p = c.result.passage;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "  %-22s N = %6.1f kN   f_a %5.2f Hz  f_b %5.2f Hz  f_c %5.2f Hz  f_s %5.1f Hz\n",
                  CaseLabel(c).c_str(), c.result.axle_load / 1e3, p.axle, p.bogie, p.carriage, p.sleeper);
    out << buf;
  }
  bool any_overrides = false;
  for (const auto& c : cases) any_overrides = any_overrides || !c.key.overrides.empty();
  if (any_overrides) {
    out << "overrides:\n";
    for (const auto& c : cases)
      if (!c.key.overrides.empty()) out << "  " << CaseLabel(c) << ": " << c.key.overrides << "\n";
  }
  out << "\n" << IndicatorHeader("case");
  if (rs.realisations > 1) out << "   PPV mean / sd / p95 [mm/s]";
  out << "\n";
  for (const auto& c : cases) {
    for (std::size_t r = 0; r < c.result.receivers.size(); ++r) {
      out << IndicatorRow(CaseLabel(c), Receiver(c, r, rs.band_range));
      if (rs.realisations > 1) {
        const auto& s = c.ppv_stats[r];
        char line[256];
        std::snprintf(line, sizeof line, "   %.4f / %.4f / %.4f", units::MpsToMmps(s.mean), units::MpsToMmps(s.std_dev),
                      units::MpsToMmps(s.p95));
        out << line;
      }
      out << "\n";
    }
  }
  char note[320];
  std::snprintf(note, sizeof note,
                "(KB_Fmax: DIN 4150-2; L_v from the 1-s running rms, FTA; band max: the largest one-third "
                "octave band %g-%g Hz as pass-by rms, dB re 1e-9 m/s; dyn. share: the energy share of the response "
                "to the dynamic wheel loads against the moving axle loads, all bands)\n",
                rs.band_range.lowest, rs.band_range.highest);
  out << note;
  bool unresolved = false;
  for (const auto& c : cases)
    for (const auto& lv : c.levels) unresolved = unresolved || !lv.band_max_resolved;
  if (unresolved)
    out << "(band max '-': every band of the range is below the screening's resolution, "
        << screening::kBandResolutionFraction << " of the receiver's PPV: no level is reported there)\n";
  if (rs.assessment) {
    PrintAssessmentHeader("case", out);
    for (const auto& c : cases)
      for (const auto& a : c.assessment) PrintAssessmentRows(CaseLabel(c), a, out);
    PrintAssessmentNotes(*rs.assessment, out);
  }
  if (rs.fit) {
    out << "\nattenuation fit PPV = A (d / 10 m)^-n (log space, " << (rs.realisations > 1 ? "mean PPV" : "PPV")
        << "; 95% CI, Student t)\n";
    for (const auto& c : cases) {
      if (!c.attenuation_fit) continue;
      const auto& n = c.attenuation_fit->Parameter("n");
      char line[256];
      std::snprintf(line, sizeof line, "%-22s n = %.3f [%.3f, %.3f]   A = %.4f mm/s   R^2 = %.4f\n",
                    CaseLabel(c).c_str(), n.value, n.ci_lower, n.ci_upper,
                    units::MpsToMmps(c.attenuation_fit->amplitude), c.attenuation_fit->r_squared);
      out << line;
    }
  }
}

std::string ScreenJson(const std::vector<CaseOutcome>& cases, const ReportSettings& rs) {
  io::JsonWriter j;
  j.BeginObject().Key("schema_version").Integer(kSchemaVersion).Field("command", "screen");
  j.Field("excitation", rs.excitation);
  if (rs.profile.empty()) j.Key("seed").Integer(static_cast<long long>(rs.seed)).Key("profile").Null();
  else j.Key("seed").Null().Field("profile", rs.profile);
  j.Key("realisations").Integer(rs.realisations);
  j.Key("estimate")
      .BeginObject()
      .Field("memory_bytes_upper_bound", rs.estimated_memory)
      .Field("cpu_seconds", rs.estimated_cpu_time)
      .EndObject();
  j.Key("cases").BeginArray();
  for (const auto& c : cases) {
    const auto& p = c.result.passage;
    j.BeginObject();
    KeyJson(j, c.key);
    j.Field("label", c.label).Field("axle_load_N", c.result.axle_load);
    j.Key("passage_frequencies_hz")
        .BeginObject()
        .Field("axle", p.axle)
        .Field("bogie", p.bogie)
        .Field("carriage", p.carriage)
        .Field("sleeper", p.sleeper)
        .EndObject();
    if (c.attenuation_fit) {
      const auto& n = c.attenuation_fit->Parameter("n");
      j.Key("attenuation_fit")
          .BeginObject()
          .Field("model", "power, log space")
          .Field("reference_distance_m", c.attenuation_fit->reference_distance)
          .Field("amplitude_m_per_s", c.attenuation_fit->amplitude)
          .Field("exponent", n.value)
          .Field("exponent_std_error", n.std_error)
          .Field("exponent_ci_lower", n.ci_lower)
          .Field("exponent_ci_upper", n.ci_upper)
          .Field("confidence", c.attenuation_fit->confidence)
          .Field("r_squared", c.attenuation_fit->r_squared)
          .EndObject();
    }
    j.Key("receivers").BeginArray();
    for (std::size_t r = 0; r < c.result.receivers.size(); ++r) ReceiverJson(j, Receiver(c, r, rs.band_range));
    j.EndArray();
    if (rs.assessment) {
      j.Key("assessment").BeginArray();
      for (const auto& a : c.assessment) AssessmentJson(j, a);
      j.EndArray();
    }
    j.EndObject();
  }
  j.EndArray();
  if (rs.assessment) CriteriaSourcesJson(j, *rs.assessment);
  j.EndObject();
  return j.str();
}

namespace {

// PPV and PPV/N against distance (paper Figs. 11-12): ppv_vs_distance.png.
void PlotPpvAgainstDistance(const std::vector<CaseOutcome>& cases, const std::string& dir) {
  namespace fs = std::filesystem;
  io::Figure fig;
  fig.title = "PPV against distance (railvib screen)";
  io::PlotPanel ppv, ppvn;
  ppv.title = "peak particle velocity";
  ppv.x_axis = {"distance from the track [m]", true, {}, {}};
  ppv.y_axis = {"PPV [mm/s]", true, {}, {}};
  ppvn.title = "PPV per axle load";
  ppvn.x_axis = ppv.x_axis;
  ppvn.y_axis = {"PPV/N [(mm/s)/MN]", true, {}, {}};
  for (const auto& c : cases) {
    io::PlotSeries s{CaseLabel(c), {}, {}, io::PlotStyle::kLinesPoints, 1.5};
    io::PlotSeries sn = s;
    for (const auto& r : c.result.receivers) {
      s.x.push_back(r.distance);
      s.y.push_back(units::MpsToMmps(r.indicators.ppv));
      sn.x.push_back(r.distance);
      sn.y.push_back(units::MpsToMmps(r.ppv_per_axle_load) * 1e6);
    }
    ppv.series.push_back(s);
    ppvn.series.push_back(sn);
  }
  fig.panels = {ppv, ppvn};
  io::RenderFigure(fig, fs::path(dir) / "ppv_vs_distance.png");
}

// One-third octave spectra, one panel per distance (paper Fig. 10): third_octave_spectra.png.
void PlotThirdOctaveSpectra(const std::vector<CaseOutcome>& cases, const std::string& dir) {
  namespace fs = std::filesystem;
  io::Figure fig;
  fig.title = "one-third octave band spectra of the vertical ground velocity";
  const auto& r0 = cases.front().result.receivers;
  for (std::size_t r = 0; r < r0.size(); ++r) {
    io::PlotPanel p;
    p.title = "d = " + io::FormatDouble(r0[r].distance) + " m";
    p.x_axis = {"one-third octave band centre [Hz]", true, {}, {}};
    p.y_axis = {"velocity level [dB re 1e-9 m/s]", false, {}, {}};
    for (const auto& c : cases) {
      io::PlotSeries s{CaseLabel(c), {}, {}, io::PlotStyle::kLinesPoints, 1.5};
      for (std::size_t b = 0; b < c.result.bands.size(); ++b) {
        const double rms = c.result.receivers[r].band_rms(static_cast<Eigen::Index>(b));
        // An unresolved band (screening::BandResolved) is a gap in the line, not a level.
        const bool resolved = screening::BandResolved(rms, c.result.receivers[r].indicators.ppv);
        s.x.push_back(c.result.bands[b].nominal);
        s.y.push_back(resolved ? units::Decibel(rms, units::kVelocityRefIso1683)
                               : std::numeric_limits<double>::quiet_NaN());
      }
      p.series.push_back(s);
    }
    fig.panels.push_back(p);
  }
  fig.panel_height_px = 320;
  io::RenderFigure(fig, fs::path(dir) / "third_octave_spectra.png");
}

// The time histories of one case (paper Fig. 9), a panel per receiver.
void PlotTimeHistories(const CaseOutcome& c, const std::string& dir) {
  namespace fs = std::filesystem;
  io::Figure fig;
  fig.title = "vertical ground velocity: " + CaseLabel(c);
  for (const auto& r : c.result.receivers) {
    io::PlotPanel p;
    p.title = "d = " + io::FormatDouble(r.distance) + " m";
    p.x_axis = {"time [s] (nose passes at t = 0)", false, {}, {}};
    p.y_axis = {"v_z [mm/s]", false, {}, {}};
    p.legend = false;
    io::PlotSeries s{"", {}, {}, io::PlotStyle::kLines, 1.0};
    for (Eigen::Index i = 0; i < r.velocity.size(); ++i) {
      s.x.push_back(c.result.time(static_cast<std::size_t>(i)));
      s.y.push_back(units::MpsToMmps(r.velocity(i)));
    }
    p.series.push_back(s);
    fig.panels.push_back(p);
  }
  fig.panel_height_px = 260;
  char name[128];
  std::snprintf(name, sizeof name, "time_history_case%d_%s_%.0fkmh.png", c.spec.index, c.vehicle.name.c_str(),
                units::MpsToKmh(c.spec.speed));
  io::RenderFigure(fig, fs::path(dir) / name);
}

// The track deflection spectrum of one case with its passage frequencies (paper Fig. 8).
void PlotRailDeflection(const CaseOutcome& c, const std::string& dir) {
  namespace fs = std::filesystem;
  io::Figure fig;
  fig.title = "rail deflection and passage spectrum: " + CaseLabel(c);
  io::PlotPanel top, bottom;
  top.title = "train passage excitation |sum N_k exp(-i 2 pi f a_k / v)|";
  top.x_axis = {"frequency [Hz]", false, 0.0, 40.0};
  top.y_axis = {"[kN/Hz]", false, {}, {}};
  bottom.title = "rail deflection above a sleeper";
  bottom.x_axis = top.x_axis;
  bottom.y_axis = {"|w(f)| [m/Hz]", true, {}, {}};
  io::PlotSeries ps{"passage spectrum", {}, {}, io::PlotStyle::kLines, 1.2};
  io::PlotSeries rd{"rail deflection", {}, {}, io::PlotStyle::kLines, 1.2};
  for (std::size_t k = 1; k < c.result.freq.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    ps.x.push_back(c.result.freq[k]);
    ps.y.push_back(std::abs(c.result.passage_spectrum(i)) / 1e3);
    rd.x.push_back(c.result.freq[k]);
    rd.y.push_back(std::abs(c.result.rail_deflection(i)));
  }
  top.series = {ps};
  bottom.series = {rd};
  const auto& p = c.result.passage;
  top.markers = {{p.axle, "f_a"}, {p.bogie, "f_b"}, {p.carriage, "f_c"}};
  bottom.markers = top.markers;
  fig.panels = {top, bottom};
  char name[128];
  std::snprintf(name, sizeof name, "rail_deflection_case%d_%s_%.0fkmh.png", c.spec.index, c.vehicle.name.c_str(),
                units::MpsToKmh(c.spec.speed));
  io::RenderFigure(fig, fs::path(dir) / name);
}

void PlotFigures(const std::vector<CaseOutcome>& cases, const std::string& dir) {
  PlotPpvAgainstDistance(cases, dir);
  PlotThirdOctaveSpectra(cases, dir);
  for (const auto& c : cases) PlotTimeHistories(c, dir);
  for (const auto& c : cases)
    if (c.result.rail_deflection.size() != 0) PlotRailDeflection(c, dir);
}

}  // namespace

std::vector<std::pair<std::string, std::string>> ScreenCsvFiles(const std::vector<CaseOutcome>& cases,
                                                                const ReportSettings& rs) {
  RunTables tables;
  const std::string key_header = [] {
    std::string h;
    for (const auto& c : KeyColumns()) (h += h.empty() ? "" : ",") += c;
    return h;
  }();
  std::string spectra = key_header + ",freq_hz,passage_abs_N_s,rail_deflection_abs_m_s,ballast_force_abs_N_s\n";
  std::string contact = key_header + ",freq_hz,front_wheel_force_amplitude_N\n";
  io::CsvTable fit(KeyColumns({"model", "reference_distance_m", "amplitude_m_per_s", "exponent", "exponent_std_error",
                               "exponent_ci_lower", "exponent_ci_upper", "confidence", "r_squared"}));
  io::CsvTable assessment(KeyColumns(AssessmentColumns()));
  for (const auto& c : cases) {
    const auto& res = c.result;
    for (std::size_t r = 0; r < res.receivers.size(); ++r) tables.Add(c.key, Receiver(c, r, rs.band_range));
    for (const auto& a : c.assessment) AddAssessmentRows(assessment, c.key, a);
    const std::string prefix = KeyPrefix(c.key);
    for (std::size_t k = 0; k < res.freq.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      spectra += prefix + io::CsvNumber(res.freq[k]) + "," + io::CsvNumber(std::abs(res.passage_spectrum(i))) + "," +
                 io::CsvNumber(res.rail_deflection.size() ? std::abs(res.rail_deflection(i)) : 0.0) + "," +
                 io::CsvNumber(res.ballast_force.size() ? std::abs(res.ballast_force(i)) : 0.0) + "\n";
    }
    for (std::size_t k = 0; k < res.contact_line_freq.size(); ++k)
      contact += prefix + io::CsvNumber(res.contact_line_freq[k]) + "," +
                 io::CsvNumber(res.contact_line_amplitude[k]) + "\n";
    if (c.attenuation_fit) {
      const auto& f = *c.attenuation_fit;
      const auto& n = f.Parameter("n");
      std::vector<io::CsvTable::Cell> row;
      for (const auto& cell : std::vector<io::CsvTable::Cell>{
               std::string("power, log space"), f.reference_distance, f.amplitude, n.value, n.std_error, n.ci_lower,
               n.ci_upper, f.confidence, f.r_squared})
        row.push_back(cell);
      std::vector<io::CsvTable::Cell> full{static_cast<double>(c.key.case_index), c.key.vehicle, c.key.site,
                                           c.key.overrides, c.key.excitation,
                                           c.key.seed ? io::CsvTable::Cell{static_cast<double>(*c.key.seed)}
                                                      : io::CsvTable::Cell{std::string()},
                                           c.key.profile, c.key.speed, units::MpsToKmh(c.key.speed)};
      full.insert(full.end(), row.begin(), row.end());
      fit.AddRow(std::move(full));
    }
  }
  auto files = tables.Files();
  files.emplace_back("track_spectra.csv", std::move(spectra));
  files.emplace_back("contact_forces.csv", std::move(contact));
  if (rs.fit) files.emplace_back("attenuation_fit.csv", fit.ToString());
  if (rs.assessment) files.emplace_back("assessment.csv", assessment.ToString());
  return files;
}

void WriteScreenFiles(const std::vector<CaseOutcome>& cases, const ReportSettings& rs, const std::string& dir,
                      bool plot) {
  namespace fs = std::filesystem;
  for (const auto& [name, text] : ScreenCsvFiles(cases, rs)) io::WriteFileAtomic(fs::path(dir) / name, text);
  // The resolved presets, so that a result can be reproduced: with the case's
  // overrides applied, and then marked as modified in their name and file name.
  std::set<std::string> written;
  for (const auto& c : cases)
    WriteResolvedPresets(dir, "screen", c.spec.index, c.vehicle, c.spec.set_vehicle, c.site, c.spec.set_site, written);
  if (rs.screening_settings) WriteResolvedSettings(dir, "screen", *rs.screening_settings);
  if (plot && !cases.empty()) PlotFigures(cases, dir);
}

}  // namespace railvib::study
