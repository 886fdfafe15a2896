// railvib profile: a measured rail profile analysed as a site's unevenness (issue 14):
// its PSD by Welch's method (unevenness/profile_psd.hpp) in the units of the site's
// Eq. (3) PSD (rad/m and m²/(rad/m), unevenness_params.hpp), its rms per
// one-third-octave wavelength band beside the site preset's, a plot against the preset's
// PSD, and a fit of the preset's PSD law (optimisation/unevenness_fit.hpp) written as an
// [unevenness] table and as a whole site preset, so that a measured track becomes a site.
//
//   railvib profile measured.csv                              # against the paper's site
//   railvib profile measured.csv --site my_site.toml --band 0.5:20 --out prof --plot
//   railvib profile measured.csv --segment-length 100 --json
//
// The record (x_m,z_m or x_m,z_left_m,z_right_m, the rails averaged; io/profile_csv.hpp)
// is resampled at its median spacing dx (linear interpolation; a uniform record is
// unchanged). The band is the site's unless --band is given; it is narrowed to what the
// record resolves: wavelengths from 2 dx (Nyquist) to a quarter of a Welch segment
// (segments of 16 λ_max by default: the Hann main lobe keeps steep long-wave content
// out of the longest band), with a note. The estimate's error model is that of
// profile_psd.hpp: ν degrees of freedom per band, printed beside each band.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <iostream>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/study/run_output.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/io/plot.hpp"
#include "railvib/io/profile_csv.hpp"
#include "railvib/io/toml_archive.hpp"
#include "railvib/optimisation/unevenness_fit.hpp"
#include "railvib/unevenness/profile_psd.hpp"
#include "railvib/unevenness/rail_psd.hpp"

namespace railvib::cli {
namespace {

// Welch segments hold this many of the band's longest wavelength by default.
constexpr double kSegmentsPerMaxWavelength = 16.0;
// The longest band wavelength is at most this fraction of a segment (4 bins of Δφ).
constexpr double kMaxWavelengthPerSegment = 0.25;
// Roughness level reference of ISO 3095 [m].
constexpr double kRoughnessReference = 1e-6;

struct ProfileCmdOptions {
  std::string file;
  std::string site{"mevergnies"};
  std::vector<std::string> set_site;
  std::string band;
  double segment_length = 0.0;
  const CLI::Option* segment_opt = nullptr;
  std::string out;
  bool force = false;
  bool plot = false;
  bool json = false;
};

// The [unevenness] table of a site preset's TOML text (up to the next table).
std::string UnevennessTable(const std::string& toml) {
  std::istringstream in(toml);
  std::string line, out, pending;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind("[", 0) == 0) {
      if (inside && line.rfind("[unevenness.", 0) != 0) break;
      inside = line == "[unevenness]";
    }
    if (!inside) continue;
    if (line.empty() || line.rfind("#", 0) == 0) {  // comments before the next table belong to it
      pending += line + "\n";
      continue;
    }
    out += pending + line + "\n";
    pending.clear();
  }
  return out;
}

// The inputs of a run, all checked before anything is computed: the site, the band, the
// record and its Welch segments (a band the record cannot resolve is narrowed, with a note).
struct ProfilePlan {
  io::SiteParams site;
  std::optional<io::ProfileFile> file;  // the record (set by PlanProfile)
  double lambda_min = 0.0, lambda_max = 0.0;  // [m]
  double dx = 0.0, length = 0.0, seg_m = 0.0;  // [m]
  std::size_t n = 0, seg_samples = 0;
  std::vector<std::string> notes;
};

ProfilePlan PlanProfile(const ProfileCmdOptions& o) {
  ProfilePlan p;
  if (o.plot && o.out.empty()) throw ConfigError("--plot writes its figure into --out DIR: give --out");
  p.site = io::LoadSite(o.site, o.set_site);
  double& lambda_min = p.lambda_min;
  double& lambda_max = p.lambda_max;
  lambda_min = p.site.unevenness.min_wavelength;
  lambda_max = p.site.unevenness.max_wavelength;
  if (!o.band.empty()) {
    const auto colon = o.band.find(':');
    const auto a = colon == std::string::npos ? std::nullopt : io::ParseFiniteDouble(o.band.substr(0, colon));
    const auto b = colon == std::string::npos ? std::nullopt : io::ParseFiniteDouble(o.band.substr(colon + 1));
    if (!a || !b || !(*a > 0.0) || !(*b > *a))
      throw ConfigError("--band '" + o.band + "': expected MIN:MAX wavelengths in metres with 0 < MIN < MAX, e.g. 0.1:10");
    lambda_min = *a;
    lambda_max = *b;
  }
  if (o.segment_opt != nullptr && o.segment_opt->count() > 0 && !(o.segment_length > 0.0))
    throw ConfigError("--segment-length " + GeneralNumber(o.segment_length) + " m is outside the allowed range (0, inf) m");
  p.file.emplace(io::ReadProfileCsv(o.file));
  const io::ProfileFile& f = *p.file;
  const auto& rec = f.profile;
  std::vector<double> spacing;
  for (std::size_t i = 1; i < rec.x().size(); ++i) spacing.push_back(rec.x()[i] - rec.x()[i - 1]);
  std::nth_element(spacing.begin(), spacing.begin() + static_cast<std::ptrdiff_t>(spacing.size() / 2), spacing.end());
  p.dx = spacing[spacing.size() / 2];
  p.length = rec.x_max() - rec.x_min();
  p.n = static_cast<std::size_t>(std::floor(p.length / p.dx + 1e-9)) + 1;
  const double dx = p.dx, length = p.length;
  const std::size_t n = p.n;
  const double segment = o.segment_opt != nullptr && o.segment_opt->count() > 0
                             ? o.segment_length
                             : std::min(kSegmentsPerMaxWavelength * lambda_max, static_cast<double>(n) * dx);
  // A Welch segment needs this many samples at least (a few bins above the mean).
  constexpr std::size_t kMinSegmentSamples = 16;
  if (n < kMinSegmentSamples)
    throw ConfigError(f.source + ": the record holds " + std::to_string(n) + " samples (" + GeneralNumber(length) +
                      " m every " + GeneralNumber(dx) + " m); its PSD needs at least " + std::to_string(kMinSegmentSamples));
  std::size_t& seg_samples = p.seg_samples;
  seg_samples = static_cast<std::size_t>(std::lround(segment / dx));
  seg_samples -= seg_samples % 2;
  if (seg_samples < kMinSegmentSamples || seg_samples > n)
    throw ConfigError(f.source + ": a Welch segment of " + GeneralNumber(segment) + " m holds " + std::to_string(seg_samples) +
                      " samples of " + GeneralNumber(dx) + " m; it needs " + std::to_string(kMinSegmentSamples) + " to " +
                      std::to_string(n) +
                      " (the record's samples): " + (seg_samples > n ? "give a shorter --segment-length" : "give a longer --segment-length"));
  p.seg_m = static_cast<double>(seg_samples) * dx;
  const double seg_m = p.seg_m;
  std::vector<std::string>& notes = p.notes;
  if (2.0 * dx > lambda_min * (1.0 + 1e-9)) {
    notes.push_back("the record's median spacing " + GeneralNumber(dx) + " m resolves wavelengths down to " + GeneralNumber(2.0 * dx) +
                    " m, not " + GeneralNumber(lambda_min) + " m: the band starts there");
    lambda_min = 2.0 * dx;
  }
  if (lambda_max > kMaxWavelengthPerSegment * seg_m) {
    notes.push_back("Welch segments of " + GeneralNumber(seg_m) + " m resolve wavelengths up to " +
                    GeneralNumber(kMaxWavelengthPerSegment * seg_m) + " m, not " + GeneralNumber(lambda_max) +
                    " m: the band ends there (a longer record or --segment-length reaches further)");
    lambda_max = kMaxWavelengthPerSegment * seg_m;
  }
  if (!(lambda_max > lambda_min))
    throw ConfigError(f.source + ": the record resolves no wavelength of the band (" + GeneralNumber(lambda_min) + " .. " +
                      GeneralNumber(lambda_max) + " m): it is too short or too coarse");
  return p;
}

// The PSD, the one-third octave wavelength bands against the site's law, and the fitted law.
struct ProfileAnalysis {
  unevenness::ProfilePsdEstimate psd;
  optimisation::UnevennessFitResult fit;
  struct BandRow {
    unevenness::WavelengthBand band;
    double rms, preset_rms, fitted_rms, dof;
  };
  std::vector<BandRow> rows;
  double total = 0.0, total_preset = 0.0, total_fit = 0.0;  // variances [m^2]
  std::string site_toml, table;
};

ProfileAnalysis AnalyseProfile(const ProfilePlan& p) {
  const io::SiteParams& site = p.site;
  const io::ProfileFile& f = *p.file;
  const auto& rec = f.profile;
  const double dx = p.dx, lambda_min = p.lambda_min, lambda_max = p.lambda_max;
  const std::size_t n = p.n, seg_samples = p.seg_samples;
  ProfileAnalysis an;
  Vec h(static_cast<Eigen::Index>(n));
  for (std::size_t j = 0; j < n; ++j)
    h[static_cast<Eigen::Index>(j)] = rec.Evaluate(std::min(rec.x_min() + static_cast<double>(j) * dx, rec.x_max()));
  an.psd = unevenness::WelchPsd(h, dx, {seg_samples, 0.5});
  an.fit = optimisation::FitUnevennessPsd(an.psd, site.unevenness, lambda_min, lambda_max);
  for (const auto& note : p.notes) std::cerr << "note: " << f.source << ": " << note << "\n";
  const auto bands = unevenness::ThirdOctaveWavelengthBands(lambda_min, lambda_max);
  for (const auto& b : bands) {
    const double lo = b.min_wavenumber(), hi = b.max_wavenumber();
    const double v = unevenness::BandVariance(an.psd, lo, hi);
    const double vp = site.unevenness.psd_model == "none" ? 0.0 : unevenness::UnevennessVariance(site.unevenness, lo, hi);
    const double vf = unevenness::UnevennessVariance(an.fit.params, lo, hi);
    an.rows.push_back({b, std::sqrt(v), std::sqrt(vp), std::sqrt(vf), unevenness::BandDegreesOfFreedom(an.psd, lo, hi)});
    an.total += v;
    an.total_preset += vp;
    an.total_fit += vf;
  }
  io::SiteParams fitted_site = site;
  fitted_site.unevenness = an.fit.params;
  fitted_site.name = site.name + " (fitted)";
  fitted_site.description = "the site '" + site.name + "' with its unevenness law fitted to the measured profile " +
                            f.source + " by railvib profile";
  an.site_toml = io::ToToml(fitted_site, "site preset written by railvib profile: '" + site.name +
                                                            "' with the [unevenness] law fitted to " + f.source);
  an.table = UnevennessTable(an.site_toml);

  return an;
}

// profile_psd.png: the measured PSD against the site's law and the fitted one.
void PlotProfile(const ProfilePlan& pl, const ProfileAnalysis& an, const std::filesystem::path& dir) {
  const io::SiteParams& site = pl.site;
  const io::ProfileFile& f = *pl.file;
  const auto& psd = an.psd;
  const auto& fit = an.fit;
  const double lambda_min = pl.lambda_min, lambda_max = pl.lambda_max, seg_m = pl.seg_m;
  io::Figure fig;
  fig.title = "rail profile PSD: " + f.source + " against site '" + site.name + "'";
  io::PlotPanel p;
  p.title = "one-sided PSD, Welch (Hann, 50 % overlap, " + GeneralNumber(seg_m) + " m segments, " +
            std::to_string(psd.num_segments) + " of them)";
  p.x_axis = {"wavenumber [rad/m]", true, units::kTwoPi / lambda_max / 1.5, units::kTwoPi / lambda_min * 1.5};
  p.y_axis = {"PSD [m^2/(rad/m)]", true, {}, {}};
  io::PlotSeries m{"measured", {}, {}, io::PlotStyle::kLines, 1.0}, pr{"site preset", {}, {}, io::PlotStyle::kLines, 2.0},
      fi{"fitted law", {}, {}, io::PlotStyle::kLines, 2.0};
  for (std::size_t k = 0; k < psd.psd.size(); ++k) {
    const double phi = psd.wavenumber[k];
    if (phi < units::kTwoPi / lambda_max / 1.5 || phi > units::kTwoPi / lambda_min * 1.5) continue;
    m.x.push_back(phi);
    m.y.push_back(psd.psd[k] > 0.0 ? psd.psd[k] : std::nan(""));
    if (site.unevenness.psd_model != "none") {
      pr.x.push_back(phi);
      pr.y.push_back(unevenness::RailPsd(site.unevenness, phi));
    }
    fi.x.push_back(phi);
    fi.y.push_back(unevenness::RailPsd(fit.params, phi));
  }
  p.series = {m, fi};
  if (!pr.x.empty()) p.series.push_back(pr);
  p.markers = {{units::kTwoPi / lambda_max, GeneralNumber(lambda_max) + " m"}, {units::kTwoPi / lambda_min, GeneralNumber(lambda_min) + " m"}};
  fig.panels = {p};
  io::RenderFigure(fig, dir / "profile_psd.png");
}

// psd.csv, bands.csv, unevenness_fit.toml, site_fitted.toml and the figure.
void WriteProfileFiles(const ProfileCmdOptions& o, const ProfilePlan& pl, const ProfileAnalysis& an) {
  namespace fs = std::filesystem;
  const io::SiteParams& site = pl.site;
  const io::ProfileFile& f = *pl.file;
  const auto& psd = an.psd;
  const auto& fit = an.fit;
  const auto& rows = an.rows;
  const fs::path dir(o.out);
  io::CsvTable pt({"wavenumber_rad_per_m", "wavelength_m", "psd_m2_per_rad_per_m", "preset_psd_m2_per_rad_per_m",
                   "fitted_psd_m2_per_rad_per_m"});
  for (std::size_t k = 0; k < psd.psd.size(); ++k) {
    const double phi = psd.wavenumber[k];
    pt.AddRow({phi, units::kTwoPi / phi, psd.psd[k], unevenness::RailPsd(site.unevenness, phi),
               unevenness::RailPsd(fit.params, phi)});
  }
  pt.Write(dir / "psd.csv");
  io::CsvTable bt({"band_nominal_wavelength_m", "band_shortest_wavelength_m", "band_longest_wavelength_m", "rms_m",
                   "level_db_re_1e-6_m", "preset_rms_m", "fitted_rms_m", "degrees_of_freedom"});
  for (const auto& r : rows)
    bt.AddRow({r.band.nominal, r.band.shortest, r.band.longest, r.rms,
               r.rms > 0.0 ? io::CsvTable::Cell{units::Decibel(r.rms, kRoughnessReference)}
                           : io::CsvTable::Cell{std::string()},
               r.preset_rms, r.fitted_rms, r.dof});
  bt.Write(dir / "bands.csv");
  io::WriteFileAtomic(dir / "unevenness_fit.toml",
                      "# the [unevenness] table fitted by railvib profile to " + f.source + "\n" + an.table);
  io::WriteFileAtomic(dir / "site_fitted.toml", an.site_toml);
  if (o.plot) PlotProfile(pl, an, dir);
}

void PrintProfileJson(const ProfilePlan& pl, const ProfileAnalysis& an) {
  const io::ProfileFile& f = *pl.file;
  const auto& psd = an.psd;
  const auto& fit = an.fit;
  io::JsonWriter j;
  j.BeginObject().Key("schema_version").Integer(kSchemaVersion).Field("command", "profile");
  j.Field("profile", f.source).FieldBool("two_rails_averaged", f.two_rails).Field("site", pl.site.name);
  j.Field("length_m", pl.length).Field("sample_spacing_m", pl.dx).Field("min_wavelength_m", pl.lambda_min);
  j.Field("max_wavelength_m", pl.lambda_max).Field("segment_length_m", pl.seg_m);
  j.Key("num_segments").Integer(static_cast<long long>(psd.num_segments));
  j.Field("degrees_of_freedom_per_bin", psd.degrees_of_freedom);
  j.Field("rms_m", std::sqrt(an.total)).Field("preset_rms_m", std::sqrt(an.total_preset)).Field("fitted_rms_m", std::sqrt(an.total_fit));
  j.Key("bands").BeginArray();
  for (const auto& r : an.rows)
    j.BeginObject()
        .Field("nominal_wavelength_m", r.band.nominal)
        .Field("shortest_wavelength_m", r.band.shortest)
        .Field("longest_wavelength_m", r.band.longest)
        .Field("rms_m", r.rms)
        .Field("preset_rms_m", r.preset_rms)
        .Field("fitted_rms_m", r.fitted_rms)
        .Field("degrees_of_freedom", r.dof)
        .EndObject();
  j.EndArray();
  j.Key("fit").BeginObject().Field("psd_model", fit.params.psd_model);
  if (fit.params.psd_model == "fra")
    j.Field("fra_roughness_m2_rad_per_m", fit.params.fra_roughness)
        .Field("fra_cutoff_rad_per_m", fit.params.fra_cutoff)
        .Field("fra_scale", fit.params.fra_scale);
  else
    j.Field("roughness_constant_m", fit.params.roughness_constant)
        .Field("cutoff_1_rad_per_m", fit.params.cutoff_1)
        .Field("cutoff_2_rad_per_m", fit.params.cutoff_2);
  j.Field("rms_weighted_residual", fit.rms_weighted_residual).Field("unevenness_table", an.table).EndObject();
  j.EndObject();
  std::cout << j.str();
}

void PrintProfileReport(const ProfileCmdOptions& o, const ProfilePlan& pl, const ProfileAnalysis& an) {
  const io::SiteParams& site = pl.site;
  const io::ProfileFile& f = *pl.file;
  const auto& psd = an.psd;
  const auto& fit = an.fit;
  const double lambda_min = pl.lambda_min, lambda_max = pl.lambda_max, seg_m = pl.seg_m, length = pl.length, dx = pl.dx;
  const std::size_t n = pl.n;
  std::printf("railvib profile: %s (%s), %.1f m, %zu samples every %g m\n", f.source.c_str(),
              f.two_rails ? "mean of the two rails" : "one rail", length, n, dx);
  std::printf("Welch PSD: Hann segments of %g m, 50 %% overlap, %zu segments, %.1f degrees of freedom per bin\n\n",
              seg_m, psd.num_segments, psd.degrees_of_freedom);
  std::printf("%12s %12s %14s %16s %14s %8s\n", "band [m]", "rms [um]", "level [dB]", "site rms [um]",
              "fitted [um]", "nu");
  for (const auto& r : an.rows)
    std::printf("%12s %12.2f %14s %16.2f %14.2f %8.0f\n", r.band.label.c_str(), units::MToUm(r.rms),
                r.rms > 0.0 ? GeneralNumber(std::round(10.0 * units::Decibel(r.rms, kRoughnessReference)) / 10.0).c_str() : "-",
                units::MToUm(r.preset_rms), units::MToUm(r.fitted_rms), r.dof);
  std::printf("%12s %12.2f %14s %16.2f %14.2f\n", "total", units::MToUm(std::sqrt(an.total)), "",
              units::MToUm(std::sqrt(an.total_preset)), units::MToUm(std::sqrt(an.total_fit)));
  std::printf("(level: 20 log10(rms / 1 um), as ISO 3095; site: '%s'; nu: degrees of freedom of the band's estimate)\n\n",
              site.name.c_str());
  std::cout << "fitted " << fit.params.psd_model << " law over " << GeneralNumber(lambda_min) << " .. " << GeneralNumber(lambda_max)
            << " m (log-space least squares, weighted residual rms " << GeneralNumber(fit.rms_weighted_residual)
            << "), as the site's [unevenness] table:\n\n"
            << an.table;
  if (!o.out.empty())
    std::cout << "\nwrote " << o.out << "/ (psd.csv, bands.csv, unevenness_fit.toml, site_fitted.toml"
              << (o.plot ? ", profile_psd.png" : "") << ", manifest.json)\n";
}

void RunProfile(const ProfileCmdOptions& o) {
  const ProfilePlan plan = PlanProfile(o);
  OutputDir out_dir(o.out, o.force, "profile");
  const ProfileAnalysis an = AnalyseProfile(plan);
  if (!out_dir.empty()) {
    out_dir.Create();
    WriteProfileFiles(o, plan, an);
  }
  out_dir.Commit();
  if (o.json) {
    PrintProfileJson(plan, an);
    return;
  }
  PrintProfileReport(o, plan, an);
}

}  // namespace

void RegisterProfile(CLI::App& app) {
  static ProfileCmdOptions o;
  auto* cmd = app.add_subcommand(
      "profile",
      "a measured rail profile as a site's unevenness: Welch PSD in the units of Eq. (3), rms per\n"
      "one-third-octave wavelength band against the site preset, and the preset's PSD law fitted to it");
  cmd->add_option("file", o.file, "profile CSV: x_m,z_m or x_m,z_left_m,z_right_m (the two rails averaged)")->required();
  cmd->add_option("--site,-s", o.site, "site preset whose PSD law is compared and fitted (name or .toml path)")
      ->capture_default_str();
  cmd->add_option("--set-site", o.set_site, "override a site key (repeatable)");
  cmd->add_option("--band", o.band, "wavelength band MIN:MAX [m] (default: the site's unevenness band)");
  o.segment_opt = cmd->add_option("--segment-length", o.segment_length,
                                  "Welch segment length [m] > 0 (default: 16 x the longest wavelength, at most the "
                                  "record)");
  cmd->add_option("--out,-o", o.out, "output directory: psd.csv, bands.csv, unevenness_fit.toml, site_fitted.toml");
  cmd->add_flag("--force", o.force,
                "replace the contents of an existing --out directory that railvib wrote (it holds manifest.json)");
  cmd->add_flag("--plot", o.plot, "write profile_psd.png (the PSD against the site's and the fitted law) into --out");
  cmd->add_flag("--json", o.json, "print a JSON summary on stdout instead of the table");
  cmd->callback([] { RunProfile(o); });
}

}  // namespace railvib::cli
