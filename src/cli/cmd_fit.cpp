// railvib fit: attenuation law PPV(d) fitted to a CSV table of (distance, PPV),
// one fit per group (optimisation/attenuation_fit.hpp; Ceres, in log space).
//
//   railvib fit --in study/summary.csv                      # railvib screen output
//   railvib fit --in measured.csv --group-column train --model bornitz --loss huber --out fit.csv --plot
//   railvib fit --in study/summary.csv --y-column ppv_per_axle_load_m_per_s_per_N --json
//
// Input: one row per (group, receiver); `railvib screen` summary.csv and `railvib
// verify` tables read directly (distance_m, ppv_m_per_s). Groups: by default the
// rows are grouped by the 'vehicle' column and, if the file has them, by
// 'speed_m_per_s', 'case_index' and 'path' too (one attenuation curve per case, train,
// speed and solution path: the tidy tables of docs/output-formats.md); a file without
// a 'vehicle' column is one group. --group-column names other columns (comma-separated;
// each must exist) or "" for no grouping.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/json.hpp"
#include "railvib/io/plot.hpp"
#include "railvib/io/toml_archive.hpp"
#include "railvib/optimisation/attenuation_fit.hpp"

namespace railvib::cli {
namespace {

constexpr const char* kDefaultGroupColumn = "vehicle";

struct FitOptions {
  std::string in;
  std::string model{"power"};
  double n_fixed = std::nan("");
  double d_ref = 10.0;
  std::string loss{"none"};
  double loss_scale = optimisation::kDefaultLossScale;
  double confidence = 0.95;
  std::string x_column{"distance_m"};
  std::string y_column{"ppv_m_per_s"};
  std::string group_column{kDefaultGroupColumn};
  bool group_given = false;
  PlotOption plot;
  bool json = false;
  std::string out;
};

struct Group {
  std::string label;
  std::vector<double> d, y;
  std::vector<std::size_t> rows;  // data rows (1-based in messages)
};


std::string GroupValue(const io::CsvData& csv, std::size_t row, std::size_t col) {
  const std::string& text = csv.rows[row][col];
  if (csv.columns[col] == "speed_m_per_s") {  // print speeds as in the screen table
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.0f km/h", csv.Number(row, col) * 3.6);
    return buf;
  }
  if (csv.columns[col] == "case_index") return "#" + text;
  return text;
}

std::vector<Group> ReadGroups(const FitOptions& o) {
  const io::CsvData csv = io::ReadCsv(o.in);
  const std::size_t cx = csv.Column(o.x_column), cy = csv.Column(o.y_column);
  std::vector<std::size_t> group_cols;
  if (o.group_given) {
    for (const auto& g : SplitNonEmpty(o.group_column, ',')) group_cols.push_back(csv.Column(g));
  } else if (csv.HasColumn(kDefaultGroupColumn)) {
    group_cols.push_back(csv.Column(kDefaultGroupColumn));
    for (const char* c : {"speed_m_per_s", "case_index", "path"})
      if (csv.HasColumn(c)) group_cols.push_back(csv.Column(c));
  }
  std::vector<Group> groups;
  std::map<std::string, std::size_t> index;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    std::string label;
    for (std::size_t c : group_cols) label += (label.empty() ? "" : " ") + GroupValue(csv, r, c);
    if (label.empty()) label = "all";
    const double d = csv.Number(r, cx), y = csv.Number(r, cy);
    auto check = [&](double v, std::size_t col) {
      if (!(v > 0.0) || !std::isfinite(v))
        throw ConfigError(o.in + ": data row " + std::to_string(r + 1) + ", column '" + csv.columns[col] +
                          "': value '" + csv.rows[r][col] + "' must be > 0 (the fit is in log space)");
    };
    check(d, cx);
    check(y, cy);
    auto [it, inserted] = index.emplace(label, groups.size());
    if (inserted) groups.push_back({label, {}, {}, {}});
    auto& g = groups[it->second];
    g.d.push_back(d);
    g.y.push_back(y);
    g.rows.push_back(r + 1);
  }
  if (groups.empty()) throw ConfigError(o.in + ": no data rows");
  return groups;
}

// The fit settings of the options (--n-fixed only with the Bornitz model).
optimisation::AttenuationFitSettings FitSettingsOf(const FitOptions& o) {
  optimisation::AttenuationFitSettings fo;
  fo.model = optimisation::ParseAttenuationModel(o.model);
  fo.reference_distance = o.d_ref;
  fo.loss = optimisation::ParseFitLoss(o.loss);
  fo.loss_scale = o.loss_scale;
  fo.confidence = o.confidence;
  if (!std::isnan(o.n_fixed)) {
    if (fo.model != optimisation::AttenuationModel::kBornitz)
      throw ConfigError("--n-fixed applies to --model bornitz (the power model with n fixed has nothing to fit "
                        "but A)");
    fo.fixed_exponent = o.n_fixed;
  }
  return fo;
}

// One fit per group; a failed fit names its group, rows and columns.
std::vector<optimisation::AttenuationFitResult> FitGroups(const FitOptions& o, const std::vector<Group>& groups,
                                                          const optimisation::AttenuationFitSettings& fo) {
  std::vector<optimisation::AttenuationFitResult> fits;
  for (const auto& g : groups) {
    try {
      fits.push_back(optimisation::FitAttenuation(g.d, g.y, fo));
    } catch (const ConfigError& e) {
      throw ConfigError(o.in + ": group '" + g.label + "' (data rows " + std::to_string(g.rows.front()) + "-" +
                        std::to_string(g.rows.back()) + ", column '" + o.y_column + "' against '" + o.x_column +
                        "'): " + e.what());
    }
  }
  return fits;
}

// --out: the parameters to FILE and the residuals to FILE_residuals.csv.
void WriteFitCsv(const FitOptions& o, const std::vector<Group>& groups,
                 const std::vector<optimisation::AttenuationFitResult>& fits) {
  io::CsvTable params({"group", "model", "parameter", "unit", "value", "std_error", "ci_lower", "ci_upper",
                       "fixed", "confidence", "reference_distance_m", "num_points", "dof", "r_squared",
                       "residual_std_ln", "loss"});
  io::CsvTable resid({"group", o.x_column, o.y_column, "fitted", "residual_ln", "weight"});
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const auto& f = fits[k];
    for (const auto& p : f.parameters)
      params.AddRow({groups[k].label, optimisation::AttenuationModelName(f.model), p.name, p.unit, p.value,
                     p.std_error, p.ci_lower, p.ci_upper, p.fixed ? 1.0 : 0.0, f.confidence, f.reference_distance,
                     static_cast<double>(f.num_points), static_cast<double>(f.dof), f.r_squared, f.residual_std,
                     o.loss});
    for (std::size_t i = 0; i < groups[k].d.size(); ++i)
      resid.AddRow({groups[k].label, groups[k].d[i], groups[k].y[i], f.fitted[i], f.residuals[i], f.weights[i]});
  }
  params.Write(o.out);
  const std::filesystem::path out(o.out);
  resid.Write(out.parent_path() / (out.stem().string() + "_residuals.csv"));
}

// --plot: the data and fits (log-log) above their residuals.
void PlotFits(const FitOptions& o, const optimisation::AttenuationFitSettings& fo, const std::vector<Group>& groups,
              const std::vector<optimisation::AttenuationFitResult>& fits, const std::string& figure) {
  io::Figure fig;
  fig.title = "attenuation fit (" + std::string(optimisation::AttenuationModelName(fo.model)) + ", log space): " +
              std::filesystem::path(o.in).filename().string();
  io::PlotPanel top, bottom;
  top.x_axis = {"distance [m] (" + o.x_column + ")", true, {}, {}};
  top.y_axis = {o.y_column, true, {}, {}};
  bottom.title = "residuals ln(y) - ln(fit)";
  bottom.x_axis = top.x_axis;
  bottom.y_axis = {"residual [-]", false, {}, {}};
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const auto& g = groups[k];
    const auto& f = fits[k];
    top.series.push_back({g.label + " data", g.d, g.y, io::PlotStyle::kPoints, 1.5});
    io::PlotSeries curve{g.label + " fit: n = " + io::FormatDouble(std::round(f.exponent * 1000) / 1000), {}, {},
                         io::PlotStyle::kLines, 1.5};
    const auto [lo, hi] = std::minmax_element(g.d.begin(), g.d.end());
    const int num = 100;
    for (int i = 0; i <= num; ++i) {
      const double d = *lo * std::pow(*hi / *lo, static_cast<double>(i) / num);
      curve.x.push_back(d);
      curve.y.push_back(f.Evaluate(d));
    }
    top.series.push_back(curve);
    bottom.series.push_back({g.label, g.d, f.residuals, io::PlotStyle::kPoints, 1.5});
  }
  fig.panels = {top, bottom};
  io::RenderFigure(fig, figure);
}

// --json: the fits on stdout.
void PrintFitJson(const FitOptions& o, const optimisation::AttenuationFitSettings& fo,
                  const std::vector<Group>& groups, const std::vector<optimisation::AttenuationFitResult>& fits) {
  io::JsonWriter j;
  j.BeginObject().Field("input", o.in).Field("x_column", o.x_column).Field("y_column", o.y_column);
  j.Field("model", optimisation::AttenuationModelName(fo.model)).Field("loss", o.loss);
  j.Field("fit_space", "log: residual ln(y) - ln(model)");
  j.Key("groups").BeginArray();
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const auto& f = fits[k];
    j.BeginObject().Field("group", groups[k].label).Field("reference_distance_m", f.reference_distance);
    j.Key("num_points").Integer(f.num_points).Key("dof").Integer(f.dof);
    j.Field("confidence", f.confidence).Field("t_quantile", f.t_quantile);
    j.Field("r_squared", f.r_squared).Field("residual_std_ln", f.residual_std);
    j.Key("parameters").BeginArray();
    for (const auto& p : f.parameters)
      j.BeginObject()
          .Field("name", p.name)
          .Field("unit", p.unit)
          .Field("value", p.value)
          .Field("std_error", p.std_error)
          .Field("ci_lower", p.ci_lower)
          .Field("ci_upper", p.ci_upper)
          .FieldBool("fixed", p.fixed)
          .EndObject();
    j.EndArray();
    j.Field("distances", groups[k].d).Field("values", groups[k].y).Field("fitted", f.fitted);
    j.Field("residuals_ln", f.residuals).Field("weights", f.weights);
    j.Field("solver", f.solver_report).EndObject();
  }
  j.EndArray().EndObject();
  std::cout << j.str();
}

// The table of parameters and residuals per group, and the files written.
void PrintFitTable(const FitOptions& o, const optimisation::AttenuationFitSettings& fo,
                   const std::vector<Group>& groups, const std::vector<optimisation::AttenuationFitResult>& fits,
                   const std::string& figure) {
  std::printf("railvib fit: %s, %s model, fit in log space (residual ln y - ln model), loss %s\n", o.in.c_str(),
              optimisation::AttenuationModelName(fo.model), o.loss.c_str());
  std::printf("  %s = A (d/d_ref)^-n%s, d_ref = %g m; %g%% confidence intervals (Student t)\n", o.y_column.c_str(),
              fo.model == optimisation::AttenuationModel::kBornitz ? " exp(-alpha (d - d_ref))" : "", o.d_ref,
              100 * o.confidence);
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const auto& f = fits[k];
    std::printf("\n%s: %d points, dof %d, R^2 (ln y) = %.4f, s = %.4f (ln units)\n", groups[k].label.c_str(),
                f.num_points, f.dof, f.r_squared, f.residual_std);
    std::printf("  %-6s %14s %12s %27s\n", "param", "value", "std error", "confidence interval");
    for (const auto& p : f.parameters)
      std::printf("  %-6s %14.6g %12.4g   [%11.5g, %11.5g]%s  %s\n", p.name.c_str(), p.value, p.std_error,
                  p.ci_lower, p.ci_upper, p.fixed ? " (fixed)" : "", p.unit == "unit of y" ? "" : p.unit.c_str());
    std::printf("  %10s %14s %14s %12s %8s\n", "d [m]", "y", "fit", "residual", "weight");
    for (std::size_t i = 0; i < groups[k].d.size(); ++i)
      std::printf("  %10.3f %14.6g %14.6g %12.4f %8.3f\n", groups[k].d[i], groups[k].y[i], f.fitted[i],
                  f.residuals[i], f.weights[i]);
  }
  if (!o.out.empty()) std::printf("\nwrote %s (parameters) and its _residuals.csv\n", o.out.c_str());
  if (!figure.empty()) std::printf("wrote %s\n", figure.c_str());
}

void RunFit(FitOptions o) {
  const optimisation::AttenuationFitSettings fo = FitSettingsOf(o);
  if (!o.out.empty()) CheckOutputFile("--out", o.out, false);
  const std::string figure = o.plot.FigurePath(o.out);
  const std::vector<Group> groups = ReadGroups(o);
  const std::vector<optimisation::AttenuationFitResult> fits = FitGroups(o, groups, fo);

  if (!o.out.empty()) WriteFitCsv(o, groups, fits);
  if (!figure.empty()) PlotFits(o, fo, groups, fits, figure);
  if (o.json) {
    PrintFitJson(o, fo, groups, fits);
    return;
  }
  PrintFitTable(o, fo, groups, fits, figure);
}

}  // namespace

void RegisterFit(CLI::App& app) {
  static FitOptions o;
  auto* cmd = app.add_subcommand(
      "fit",
      "attenuation law fitted to PPV against distance (Ceres, in log space: residual ln y - ln model):\n"
      "power A (d/d_ref)^-n or Bornitz A (d/d_ref)^-n exp(-alpha (d - d_ref)); parameters with standard\n"
      "errors and confidence intervals, residuals, R^2; one fit per group (train) of the CSV");
  cmd->add_option("--in", o.in, "CSV table: railvib screen summary.csv, railvib verify output, or measured data")
      ->required();
  cmd->add_option("--model", o.model, "power | bornitz")->check(CLI::IsMember({"power", "bornitz"}))->capture_default_str();
  cmd->add_option("--n-fixed", o.n_fixed, "Bornitz: hold the geometric exponent n at this value");
  cmd->add_option("--d-ref", o.d_ref, "reference distance d_ref [m]: A is the level there")->capture_default_str();
  cmd->add_option("--loss", o.loss, "robust loss: none | huber | cauchy")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}))
      ->capture_default_str();
  cmd->add_option("--loss-scale", o.loss_scale, "robust loss scale in ln units (0.25: a factor 1.28)")
      ->capture_default_str();
  cmd->add_option("--confidence", o.confidence, "confidence level of the intervals")->capture_default_str();
  cmd->add_option("--x-column", o.x_column, "distance column [m]")->capture_default_str();
  cmd->add_option("--y-column", o.y_column, "level column (PPV or PPV/N, > 0)")->capture_default_str();
  cmd->add_option("--group-column", o.group_column,
                  "column(s) telling groups (trains) apart, comma-separated, \"\" for none; default: vehicle and, "
                  "if present, speed_m_per_s, case_index and path")
      ->each([](const std::string&) { o.group_given = true; });
  AddPlotOption(cmd, o.plot, "a log-log plot of the data and fits");
  cmd->add_flag("--json", o.json, "print JSON instead of the table");
  cmd->add_option("--out", o.out, "write the parameters to FILE.csv and the residuals to FILE_residuals.csv");
  cmd->callback([] { RunFit(o); });
}

}  // namespace railvib::cli
