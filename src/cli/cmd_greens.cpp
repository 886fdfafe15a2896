// railvib greens: the soil's surface-to-surface vertical Green's function G(r, f) (unit
// vertical point load, vertical displacement at distance r; soil/greens_function.hpp) and
// the surface impulse and step responses at those distances (soil/time_response.hpp).
//
//   railvib greens --site mevergnies --r 5,10,20 --f 1:100:0.5
//   railvib greens --r 10 --f 0:50:1 --out g.csv
//   railvib greens --r 10,30 --f 1:10:1 --json
//   railvib greens --r 5,10 --f 1:2:1 --step --impulse --time-out lamb.csv --time-fmax 300
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/soil/greens_function.hpp"
#include "railvib/soil/time_response.hpp"

namespace railvib::cli {
namespace {

std::string SoilSummary(const soil::SoilParams& s) {
  std::ostringstream o;
  o.precision(6);
  auto mat = [&](const soil::SoilLayerParams& m) {
    o << "E = " << m.young_modulus << " Pa, rho = " << m.density << " kg/m^3, nu = " << m.poisson_ratio
      << ", " << (s.damping_model == "viscous" ? "beta = " : "xi = ")
      << (s.damping_model == "viscous" ? m.viscous_damping : m.hysteretic_damping_ratio)
      << (s.damping_model == "viscous" ? " s" : "");
  };
  o << "soil (" << s.damping_model << " damping): ";
  for (std::size_t i = 0; i < s.layers.size(); ++i) {
    o << "layer " << i << " h = " << s.layers[i].thickness << " m: ";
    mat(s.layers[i]);
    o << "; ";
  }
  o << "half-space: ";
  mat(s.half_space);
  return o.str();
}

void CheckPositive(const std::string& option, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    std::ostringstream s;
    s << option << " = " << v << " is outside the allowed range (0, inf)";
    throw ConfigError(s.str());
  }
}

struct GreensOptions {
  CaseOptions c;
  std::string r = "5,10,20";
  std::string freq = "1:100:0.5";
  std::string out;
  bool json = false;
  bool impulse = false;
  bool step = false;
  std::string time_out;
  double time_df = 0.25;
  double time_fmax = 200.0;
  double taper = 0.2;
  bool time() const { return impulse || step; }
};

// Every option checked before the site is read: the distances, the grid, the time grid.
struct GreensGrid {
  std::vector<double> r;  // [m]
  FrequencyGrid freq;
};
GreensGrid CheckGreensOptions(const GreensOptions& o) {
  const std::vector<double> r = ParsePositiveList("--r", o.r);
  // Wavenumber integration is set up for the near and far field of a site,
  // not for arbitrary distances (the panel count grows with r).
  constexpr double kMaxDistance = 2000.0;  // [m]
  for (double x : r)
    if (x > kMaxDistance)
      throw ConfigError("--r " + o.r + ": distance " + std::to_string(x) + " m is outside the allowed range (0, " +
                        std::to_string(kMaxDistance) + "] m");
  const FrequencyGrid freq = ParseFrequencyGrid("--f", o.freq);
  if (o.time()) {
    CheckPositive("--time-df", o.time_df);
    CheckPositive("--time-fmax", o.time_fmax);
    if (!(o.time_fmax >= o.time_df)) {
      std::ostringstream s;
      s << "--time-fmax = " << o.time_fmax << " Hz is outside the allowed range [--time-df = " << o.time_df
        << " Hz, inf)";
      throw ConfigError(s.str());
    }
    if (!(o.taper >= 0.0 && o.taper <= 1.0)) {
      std::ostringstream s;
      s << "--taper = " << o.taper << " is outside the allowed range [0, 1]";
      throw ConfigError(s.str());
    }
  }
  if (!o.time() && !o.time_out.empty()) throw ConfigError("--time-out needs --impulse and/or --step");
  if (!o.out.empty()) CheckOutputFile("--out", o.out);
  if (!o.time_out.empty()) CheckOutputFile("--time-out", o.time_out);
  return {r, freq};
}

// The time responses and their table (--impulse, --step).
soil::SurfaceTimeResponse TimeResponses(const GreensOptions& o, const soil::GreensFunction& g,
                                        const std::vector<double>& r, io::CsvTable& time_csv) {
  constexpr double kMaxTimeFrequencies = 1 << 20;  // memory guard for the time grid [-]
  if (o.time_fmax / o.time_df > kMaxTimeFrequencies)
    throw ConfigError("--time-fmax / --time-df = " + std::to_string(o.time_fmax / o.time_df) +
                      " frequencies is outside the allowed range [1, 1048576]: raise --time-df or lower --time-fmax");
  const auto num_freqs = static_cast<std::size_t>(std::ceil(o.time_fmax / o.time_df - 1e-9)) + 1;
  soil::TimeResponseSettings topt;
  topt.taper_fraction = o.taper;
  soil::SurfaceTimeResponse resp = soil::SurfaceTimeResponses(g, r, o.time_df, num_freqs, topt);
  for (std::size_t j = 0; j < r.size(); ++j)
    for (Eigen::Index i = 0; i < resp.time.size(); ++i) {
      std::vector<io::CsvTable::Cell> cells = {resp.time[i], r[j]};
      if (o.impulse) cells.push_back(resp.impulse(i, static_cast<Eigen::Index>(j)));
      if (o.step) cells.push_back(resp.step(i, static_cast<Eigen::Index>(j)));
      time_csv.AddRow(cells);
    }
  return resp;
}

// --json: the site, G on the grid and the time responses.
void PrintGreensJson(const GreensOptions& o, const io::SiteParams& site, const std::vector<double>& r,
                     const std::vector<double>& freqs, const std::vector<std::vector<Complex>>& values,
                     const soil::SurfaceTimeResponse& resp) {
  io::JsonWriter w;
  w.BeginObject().Field("site", site.name).Field("soil", SoilSummary(site.soil));
  w.Field("time_convention", "exp(+i omega t)");
  w.Key("greens").BeginArray();
  for (std::size_t j = 0; j < r.size(); ++j)
    for (std::size_t k = 0; k < freqs.size(); ++k) {
      const Complex v = values[k][j];
      w.BeginObject().Field("distance_m", r[j]).Field("freq_hz", freqs[k]).Field("re_m_per_N", v.real())
          .Field("im_m_per_N", v.imag()).Field("abs_m_per_N", std::abs(v)).Field("phase_rad", std::arg(v))
          .EndObject();
    }
  w.EndArray();
  if (o.time()) {
    w.Key("time").BeginObject().Field("dt_s", resp.time[1] - resp.time[0]);
    w.Key("responses").BeginArray();
    for (std::size_t j = 0; j < r.size(); ++j) {
      const auto col = static_cast<Eigen::Index>(j);
      w.BeginObject().Field("distance_m", r[j]);
      if (o.impulse)
        w.Field("impulse_m_per_N_s", std::vector<double>(resp.impulse.col(col).begin(),
                                                         resp.impulse.col(col).end()));
      if (o.step)
        w.Field("step_m_per_N",
                std::vector<double>(resp.step.col(col).begin(), resp.step.col(col).end()));
      w.EndObject();
    }
    w.EndArray().EndObject();
  }
  w.EndObject();
  std::cout << w.str();
}

// The printed summary: G (or where it went) and the time responses' peaks.
void PrintGreensSummary(const GreensOptions& o, const io::SiteParams& site, const std::vector<double>& r,
                        const io::CsvTable& csv, const soil::SurfaceTimeResponse& resp) {
  std::cout << "site " << site.name << "; " << SoilSummary(site.soil) << "\n"
            << "G(r, f): unit vertical point load, vertical displacement, exp(+i omega t)\n";
  if (o.out.empty()) std::cout << csv.ToString();
  else std::cout << "wrote " << csv.num_rows() << " rows of G to " << o.out << "\n";
  if (!o.time()) return;
  std::printf("time responses: dt = %.6g s, %lld samples, period %.6g s\n", resp.time[1] - resp.time[0],
              static_cast<long long>(resp.time.size()), 1.0 / o.time_df);
  for (std::size_t j = 0; j < r.size(); ++j) {
    const auto col = static_cast<Eigen::Index>(j);
    if (o.step) {
      Eigen::Index i_max = 0;
      resp.step.col(col).cwiseAbs().maxCoeff(&i_max);
      std::printf("  r = %8.3f m: step peak %11.4e m/N at t = %.4f s\n", r[j], resp.step(i_max, col),
                  resp.time[i_max]);
    }
    if (o.impulse) {
      Eigen::Index i_max = 0;
      resp.impulse.col(col).cwiseAbs().maxCoeff(&i_max);
      std::printf("  r = %8.3f m: impulse peak %11.4e m/(N s) at t = %.4f s\n", r[j],
                  resp.impulse(i_max, col), resp.time[i_max]);
    }
  }
  if (o.time_out.empty()) std::printf("(--time-out FILE.csv writes the time series)\n");
  else std::printf("wrote the time series to %s\n", o.time_out.c_str());
}

void RunGreens(const GreensOptions& o) {
  const GreensGrid checked = CheckGreensOptions(o);
  const std::vector<double>& r = checked.r;
  const FrequencyGrid& grid = checked.freq;
  if (o.time()) WarnIfCacheUnwritable();  // the time responses use the cached Green's tables
  const auto site = io::LoadSite(o.c.site, o.c.set_site);
  const soil::GreensFunction g(site.soil);

  // G(r, f) on the requested grid.
  const std::vector<double> freqs = grid.Values();
  io::CsvTable csv({"distance_m", "freq_hz", "re_m_per_N", "im_m_per_N", "abs_m_per_N", "phase_rad"});
  std::vector<Complex> row(r.size());
  std::vector<std::vector<Complex>> values;
  for (double f : freqs) {
    g.Evaluate(2.0 * std::numbers::pi * f, r, row);
    values.push_back(row);
  }
  for (std::size_t j = 0; j < r.size(); ++j)
    for (std::size_t k = 0; k < freqs.size(); ++k) {
      const Complex v = values[k][j];
      csv.AddRow({r[j], freqs[k], v.real(), v.imag(), std::abs(v), std::arg(v)});
    }
  io::CsvTable time_csv([&] {
    std::vector<std::string> cols = {"time_s", "distance_m"};
    if (o.impulse) cols.push_back("impulse_m_per_N_s");
    if (o.step) cols.push_back("step_m_per_N");
    return cols;
  }());
  soil::SurfaceTimeResponse resp;
  if (o.time()) resp = TimeResponses(o, g, r, time_csv);

  if (!o.out.empty()) WriteOutput(o.out, csv.ToString());
  if (!o.time_out.empty()) WriteOutput(o.time_out, time_csv.ToString());
  if (o.json) {
    PrintGreensJson(o, site, r, freqs, values, resp);
    return;
  }
  if (o.out == "-" || o.time_out == "-") return;
  PrintGreensSummary(o, site, r, csv, resp);
}

}  // namespace

void RegisterGreens(CLI::App& app) {
  static GreensOptions o;
  auto* cmd = app.add_subcommand(
      "greens",
      "Surface Green's function of the site's soil: vertical displacement at distance r per\n"
      "unit vertical harmonic point load on the surface (m/N, time convention exp(+i omega t),\n"
      "positive in the load direction), by wavenumber integration; homogeneous or layered.\n"
      "Output columns: distance_m,freq_hz,re_m_per_N,im_m_per_N,abs_m_per_N,phase_rad.\n"
      "With --impulse and/or --step, also the time-domain responses to a unit impulse (1 N s)\n"
      "and a unit step (1 N from t = 0) at the same distances, by inverse FFT of G on the grid\n"
      "f = 0, --time-df, ..., --time-fmax (period 1/time-df, sampling 1/(2 time-fmax)) with a\n"
      "cosine taper over the top --taper of the band; columns\n"
      "time_s,distance_m[,impulse_m_per_N_s][,step_m_per_N], written to --time-out\n"
      "(or included in --json, or summarised on stdout).");
  AddSiteOption(cmd, o.c);
  cmd->add_option("--r", o.r, "distances r1,r2,... [m], each > 0")->capture_default_str();
  cmd->add_option("--f", o.freq, "frequencies min:max:step [Hz], 0 <= min < max, step > 0")
      ->capture_default_str();
  cmd->add_option("--out,-o", o.out, "write G to this CSV file ('-' for stdout)");
  cmd->add_flag("--json", o.json, "print everything as JSON on stdout");
  cmd->add_flag("--impulse", o.impulse, "also compute the unit-impulse response [m/(N s)]");
  cmd->add_flag("--step", o.step, "also compute the unit-step response [m/N]");
  cmd->add_option("--time-out", o.time_out, "write the time responses to this CSV file ('-' for stdout)");
  cmd->add_option("--time-df", o.time_df, "frequency step of the time-domain grid [Hz] > 0 (period 1/df)")
      ->capture_default_str();
  cmd->add_option("--time-fmax", o.time_fmax, "highest frequency of the time-domain grid [Hz] > time-df")
      ->capture_default_str();
  cmd->add_option("--taper", o.taper, "share of the band with the cosine low-pass taper, in [0, 1]")
      ->capture_default_str();
  cmd->callback([] { RunGreens(o); });
}

}  // namespace railvib::cli
