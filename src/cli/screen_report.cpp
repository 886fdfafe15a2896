#include "screen_report.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "railvib/core/units.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/io/plot.hpp"
#include "railvib/io/toml_archive.hpp"

namespace railvib::cli {

namespace {
std::string CaseLabel(const CaseOutcome& c) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s %.0f km/h", c.vehicle.name.c_str(), units::MpsToKmh(c.spec.speed));
  return buf;
}
}  // namespace

void PrintScreenTable(const std::vector<CaseOutcome>& cases, const ReportSettings& rs, std::ostream& out) {
  if (cases.empty()) {
    out << "no cases (empty shard)\n";
    return;
  }
  const auto& first = cases.front();
  out << "railvib screen: site '" << first.site.name << "', excitation " << rs.excitation << ", seed " << rs.seed;
  if (rs.realisations > 1) out << ", " << rs.realisations << " realisations";
  out << "\n";
  for (const auto& c : cases) {
    const auto& p = c.result.passage;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "  %-16s N = %6.1f kN   f_a %5.2f Hz  f_b %5.2f Hz  f_c %5.2f Hz  f_s %5.1f Hz\n",
                  CaseLabel(c).c_str(), c.result.axle_load / 1e3, p.axle_hz, p.bogie_hz, p.carriage_hz, p.sleeper_hz);
    out << buf;
  }
  out << "\n";
  char head[256];
  std::snprintf(head, sizeof head, "%-18s %8s %11s %15s %10s %8s %11s %17s %10s", "case", "d [m]", "PPV [mm/s]",
                "PPV/N [um/s/kN]", "rms [mm/s]", "L_v [VdB]", "KB_Fmax", "band max [dB] @Hz", "dyn. share");
  out << head;
  if (rs.realisations > 1) out << "   PPV mean / sd / p95 [mm/s]";
  out << "\n";
  for (const auto& c : cases) {
    for (std::size_t r = 0; r < c.result.receivers.size(); ++r) {
      const auto& rr = c.result.receivers[r];
      char line[256];
      std::snprintf(line, sizeof line, "%-18s %8.1f %11.4f %15.4f %10.4f %8.1f %11.4f", CaseLabel(c).c_str(),
                    rr.distance, units::MpsToMmps(rr.indicators.ppv), rr.ppv_per_axle_load * 1e6 * 1e3,
                    units::MpsToMmps(rr.indicators.rms), rr.indicators.vdb, units::MpsToMmps(rr.indicators.kb_fmax));
      out << line;
      if (r < c.levels.size()) {
        const auto& lv = c.levels[r];
        std::snprintf(line, sizeof line, " %11.1f @%-4g %10s", lv.band_max_db, lv.band_max_hz,
                      lv.has_dynamic_share ? (std::to_string(static_cast<int>(std::lround(100.0 * lv.dynamic_fraction))) + "%").c_str()
                                           : "-");
        out << line;
      }
      if (rs.realisations > 1) {
        const auto& s = c.ppv_stats[r];
        std::snprintf(line, sizeof line, "   %.4f / %.4f / %.4f", units::MpsToMmps(s.mean), units::MpsToMmps(s.std_dev),
                      units::MpsToMmps(s.p95));
        out << line;
      }
      out << "\n";
    }
  }
  char note[320];
  std::snprintf(note, sizeof note,
                "(KB_Fmax in mm/s, DIN 4150-2; L_v from the 1-s running rms, FTA; band max: the largest one-third "
                "octave band %g-%g Hz as pass-by rms, dB re 1e-9 m/s; dyn. share: the energy share of the response "
                "to the dynamic wheel loads against the moving axle loads, all bands)\n",
                rs.band_range.lowest_hz, rs.band_range.highest_hz);
  out << note;
  if (rs.fit) {
    out << "\nattenuation fit PPV = A (d / 10 m)^-n (log space, " << (rs.realisations > 1 ? "mean PPV" : "PPV")
        << "; 95% CI, Student t)\n";
    for (const auto& c : cases) {
      if (!c.attenuation_fit) continue;
      const auto& n = c.attenuation_fit->Parameter("n");
      char line[256];
      std::snprintf(line, sizeof line, "%-18s n = %.3f [%.3f, %.3f]   A = %.4f mm/s   R^2 = %.4f\n",
                    CaseLabel(c).c_str(), n.value, n.ci_lower, n.ci_upper,
                    units::MpsToMmps(c.attenuation_fit->amplitude), c.attenuation_fit->r_squared);
      out << line;
    }
  }
}

std::string ScreenJson(const std::vector<CaseOutcome>& cases, const ReportSettings& rs) {
  io::JsonWriter j;
  j.BeginObject().Field("excitation", rs.excitation).Key("seed").Integer(static_cast<long long>(rs.seed));
  j.Key("realisations").Integer(rs.realisations);
  j.Key("estimate")
      .BeginObject()
      .Field("memory_bytes_upper_bound", rs.estimated_memory_bytes)
      .Field("cpu_seconds", rs.estimated_cpu_seconds)
      .EndObject();
  j.Key("cases").BeginArray();
  for (const auto& c : cases) {
    const auto& p = c.result.passage;
    j.BeginObject()
        .Field("vehicle", c.vehicle.name)
        .Field("site", c.site.name)
        .Field("speed_m_per_s", c.spec.speed)
        .Field("axle_load_N", c.result.axle_load);
    j.Key("passage_frequencies_hz")
        .BeginObject()
        .Field("axle", p.axle_hz)
        .Field("bogie", p.bogie_hz)
        .Field("carriage", p.carriage_hz)
        .Field("sleeper", p.sleeper_hz)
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
    for (std::size_t r = 0; r < c.result.receivers.size(); ++r) {
      const auto& rr = c.result.receivers[r];
      j.BeginObject()
          .Field("distance_m", rr.distance)
          .Field("ppv_m_per_s", rr.indicators.ppv)
          .Field("ppv_per_axle_load_m_per_s_per_N", rr.ppv_per_axle_load)
          .Field("rms_m_per_s", rr.indicators.rms)
          .Field("max_running_rms_m_per_s", rr.indicators.max_running_rms)
          .Field("vdb", rr.indicators.vdb)
          .Field("kb_fmax_m_per_s", rr.indicators.kb_fmax);
      if (r < c.levels.size()) {
        const auto& lv = c.levels[r];
        j.Field("band_range_lowest_hz", rs.band_range.lowest_hz)
            .Field("band_range_highest_hz", rs.band_range.highest_hz)
            .Field("band_max_pass_by_rms_m_per_s", lv.band_max)
            .Field("band_max_level_db_re_1e-9_m_per_s", lv.band_max_db)
            .Field("band_max_centre_hz", lv.band_max_hz)
            .Field("passage_time_s", lv.passage_time)
            .FieldBool("has_dynamic_share", lv.has_dynamic_share)
            .Field("dynamic_share_fraction", lv.dynamic_fraction)
            .Field("dynamic_to_axle_load_rms_ratio", lv.dynamic_rms_ratio);
      }
      if (rs.realisations > 1)
        j.Field("ppv_mean_m_per_s", c.ppv_stats[r].mean)
            .Field("ppv_std_m_per_s", c.ppv_stats[r].std_dev)
            .Field("ppv_p95_m_per_s", c.ppv_stats[r].p95);
      j.Key("third_octave_bands").BeginArray();
      for (std::size_t b = 0; b < c.result.bands.size(); ++b)
        j.BeginObject()
            .Field("nominal_hz", c.result.bands[b].nominal_hz)
            .Field("rms_m_per_s", rr.band_rms(static_cast<Eigen::Index>(b)))
            .EndObject();
      j.EndArray().EndObject();
    }
    j.EndArray().EndObject();
  }
  j.EndArray().EndObject();
  return j.str();
}

namespace {

void PlotFigures(const std::vector<CaseOutcome>& cases, const std::string& dir) {
  namespace fs = std::filesystem;
  // PPV and PPV/N against distance (paper Figs. 11-12).
  {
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
  // One-third octave spectra, one panel per distance (paper Fig. 10).
  {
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
          if (rms <= 0.0) continue;
          s.x.push_back(c.result.bands[b].nominal_hz);
          s.y.push_back(units::Decibel(rms, units::kVelocityRefIso1683));
        }
        p.series.push_back(s);
      }
      fig.panels.push_back(p);
    }
    fig.panel_height_px = 320;
    io::RenderFigure(fig, fs::path(dir) / "third_octave_spectra.png");
  }
  // Time histories per case (paper Fig. 9).
  for (const auto& c : cases) {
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
        s.x.push_back(c.result.time_s(static_cast<std::size_t>(i)));
        s.y.push_back(units::MpsToMmps(r.velocity(i)));
      }
      p.series.push_back(s);
      fig.panels.push_back(p);
    }
    fig.panel_height_px = 260;
    char name[128];
    std::snprintf(name, sizeof name, "time_history_%s_%.0fkmh.png", c.vehicle.name.c_str(),
                  units::MpsToKmh(c.spec.speed));
    io::RenderFigure(fig, fs::path(dir) / name);
  }
  // Track deflection spectra with passage frequencies (paper Fig. 8).
  for (const auto& c : cases) {
    if (c.result.rail_deflection.size() == 0) continue;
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
    for (std::size_t k = 1; k < c.result.freq_hz.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      ps.x.push_back(c.result.freq_hz[k]);
      ps.y.push_back(std::abs(c.result.passage_spectrum(i)) / 1e3);
      rd.x.push_back(c.result.freq_hz[k]);
      rd.y.push_back(std::abs(c.result.rail_deflection(i)));
    }
    top.series = {ps};
    bottom.series = {rd};
    const auto& p = c.result.passage;
    top.markers = {{p.axle_hz, "f_a"}, {p.bogie_hz, "f_b"}, {p.carriage_hz, "f_c"}};
    bottom.markers = top.markers;
    fig.panels = {top, bottom};
    char name[128];
    std::snprintf(name, sizeof name, "rail_deflection_%s_%.0fkmh.png", c.vehicle.name.c_str(),
                  units::MpsToKmh(c.spec.speed));
    io::RenderFigure(fig, fs::path(dir) / name);
  }
}

}  // namespace

void WriteScreenFiles(const std::vector<CaseOutcome>& cases, const ReportSettings& rs, const std::string& dir,
                      bool plot) {
  namespace fs = std::filesystem;
  std::vector<std::string> summary_columns{
      "vehicle", "site", "speed_m_per_s", "excitation", "seed", "distance_m", "axle_load_N",
      "ppv_m_per_s", "ppv_per_axle_load_m_per_s_per_N", "rms_m_per_s", "max_running_rms_m_per_s",
      "vdb", "kb_fmax_m_per_s", "ppv_mean_m_per_s", "ppv_std_m_per_s", "ppv_p95_m_per_s",
      "realisations", "band_range_lowest_hz", "band_range_highest_hz", "band_max_pass_by_rms_m_per_s",
      "band_max_level_db_re_1e-9_m_per_s", "band_max_centre_hz", "dynamic_share_fraction",
      "dynamic_to_axle_load_rms_ratio"};
  if (rs.fit)  // --fit: the case's attenuation exponent, repeated on each of its rows
    for (const char* col : {"fit_exponent", "fit_exponent_ci_lower", "fit_exponent_ci_upper"})
      summary_columns.push_back(col);
  io::CsvTable summary(summary_columns);
  io::CsvTable bands({"vehicle", "site", "speed_m_per_s", "distance_m", "band_nominal_hz", "band_lower_hz",
                      "band_upper_hz", "rms_m_per_s", "level_db_re_1e-9_m_per_s"});
  io::CsvTable histories({"vehicle", "site", "speed_m_per_s", "distance_m", "time_s", "velocity_m_per_s"});
  io::CsvTable spectra({"vehicle", "site", "speed_m_per_s", "freq_hz", "passage_abs_N_s", "rail_deflection_abs_m_s",
                        "ballast_force_abs_N_s"});
  io::CsvTable contact({"vehicle", "site", "speed_m_per_s", "freq_hz", "front_wheel_force_amplitude_N"});
  std::set<std::string> written;
  for (const auto& c : cases) {
    const auto& res = c.result;
    for (std::size_t r = 0; r < res.receivers.size(); ++r) {
      const auto& rr = res.receivers[r];
      std::vector<io::CsvTable::Cell> row{
          c.vehicle.name, c.site.name, c.spec.speed, rs.excitation, static_cast<double>(rs.seed),
          rr.distance, res.axle_load, rr.indicators.ppv, rr.ppv_per_axle_load, rr.indicators.rms,
          rr.indicators.max_running_rms, rr.indicators.vdb, rr.indicators.kb_fmax, c.ppv_stats[r].mean,
          c.ppv_stats[r].std_dev, c.ppv_stats[r].p95, static_cast<double>(c.ppv_samples[r].size())};
      {
        const screening::ReceiverLevels lv = r < c.levels.size() ? c.levels[r] : screening::ReceiverLevels{};
        row.insert(row.end(), {rs.band_range.lowest_hz, rs.band_range.highest_hz, lv.band_max, lv.band_max_db,
                               lv.band_max_hz, lv.dynamic_fraction, lv.dynamic_rms_ratio});
      }
      if (rs.fit && c.attenuation_fit) {
        const auto& n = c.attenuation_fit->Parameter("n");
        row.insert(row.end(), {n.value, n.ci_lower, n.ci_upper});
      }
      summary.AddRow(std::move(row));
      for (std::size_t b = 0; b < res.bands.size(); ++b) {
        const double rms = rr.band_rms(static_cast<Eigen::Index>(b));
        bands.AddRow({c.vehicle.name, c.site.name, c.spec.speed, rr.distance, res.bands[b].nominal_hz,
                      res.bands[b].lower_hz, res.bands[b].upper_hz, rms,
                      rms > 0.0 ? units::Decibel(rms, units::kVelocityRefIso1683) : -999.0});
      }
      for (Eigen::Index i = 0; i < rr.velocity.size(); ++i)
        histories.AddRow({c.vehicle.name, c.site.name, c.spec.speed, rr.distance,
                          res.time_s(static_cast<std::size_t>(i)), rr.velocity(i)});
    }
    for (std::size_t k = 0; k < res.freq_hz.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      spectra.AddRow({c.vehicle.name, c.site.name, c.spec.speed, res.freq_hz[k], std::abs(res.passage_spectrum(i)),
                      res.rail_deflection.size() ? std::abs(res.rail_deflection(i)) : 0.0,
                      res.ballast_force.size() ? std::abs(res.ballast_force(i)) : 0.0});
    }
    for (std::size_t k = 0; k < res.contact_line_freq_hz.size(); ++k)
      contact.AddRow({c.vehicle.name, c.site.name, c.spec.speed, res.contact_line_freq_hz[k],
                      res.contact_line_amplitude_N[k]});
    // The resolved presets, so that a result can be reproduced.
    if (written.insert("vehicle_" + c.vehicle.name).second)
      io::WriteFileAtomic(fs::path(dir) / ("vehicle_" + c.vehicle.name + ".toml"),
                          io::ToToml(c.vehicle, "resolved vehicle preset used by railvib screen"));
    if (written.insert("site_" + c.site.name).second)
      io::WriteFileAtomic(fs::path(dir) / ("site_" + c.site.name + ".toml"),
                          io::ToToml(c.site, "resolved site preset used by railvib screen"));
  }
  summary.Write(fs::path(dir) / "summary.csv");
  bands.Write(fs::path(dir) / "bands.csv");
  histories.Write(fs::path(dir) / "time_histories.csv");
  spectra.Write(fs::path(dir) / "spectra.csv");
  contact.Write(fs::path(dir) / "contact_forces.csv");
  if (plot && !cases.empty()) PlotFigures(cases, dir);
}

}  // namespace railvib::cli
