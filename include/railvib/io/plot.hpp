// A thin gnuplot driver: a Figure (panels of (x, y) series with titles, axis labels
// with units, log or linear axes, vertical marker lines) rendered by gnuplot
// (gnuplot-nox: pngcairo and svg terminals) to PNG or SVG, chosen by the output
// file's extension (.png, .svg, either case).
//
// RenderFigure writes one data file per series and the script into a fresh temp
// directory, runs `gnuplot <script>` (no shell; stdout discarded, stderr captured),
// lets gnuplot write the image to a temporary name next to the output, and renames
// it over the output only on success, so a reader never sees a partial image and a
// failed run leaves the previous file untouched. The temp directory is removed.
// Text is printed literally (the terminal is `noenhanced`: no ^, _ or {} markup).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace railvib::io {

/// How a series is drawn.
/// kHorizontalBars: each point (x, y) is a filled bar from 0 to x at height y,
/// 0.7 high (a tornado or ranked bar chart; y one unit per bar).
enum class PlotStyle { kLines, kPoints, kLinesPoints, kImpulses, kHorizontalBars };

/// One curve: points (x_i, y_i) in the axes' units.
struct PlotSeries {
  std::string title{};               ///< legend entry ("" for none)
  std::vector<double> x{};           ///< abscissae (non-finite values are gaps)
  std::vector<double> y{};           ///< ordinates, same length as x
  PlotStyle style{PlotStyle::kLines};
  double line_width{1.5};            ///< gnuplot lw [-]
};

/// A vertical line at x across the panel, with an optional label beside it
/// (e.g. a passage frequency); also a named tick of an axis (PlotAxis::ticks).
struct PlotMarker {
  double x{};
  std::string label{};
};

/// One axis of a panel.
struct PlotAxis {
  std::string label{};               ///< with its unit, e.g. "frequency [Hz]"
  bool log_scale{false};
  std::optional<double> min{};       ///< range limits; autoscale when absent
  std::optional<double> max{};
  /// Named ticks (value, text) instead of the automatic ones, e.g. parameter names
  /// on the bars of a tornado plot; empty: automatic ticks.
  std::vector<PlotMarker> ticks{};
};

/// One panel (one graph) of a figure.
struct PlotPanel {
  std::string title{};
  PlotAxis x_axis{};
  PlotAxis y_axis{};
  std::vector<PlotSeries> series{};
  std::vector<PlotMarker> markers{};
  bool legend{true};
};

/// A figure: panels stacked vertically (gnuplot multiplot, layout N,1).
struct Figure {
  std::string title{};
  std::vector<PlotPanel> panels{};
  int width_px{1000};                ///< image width [px] (SVG: same numbers, in user units)
  int panel_height_px{420};          ///< height of each panel [px]
};

/// Where gnuplot is; tests use this to simulate a missing or failing gnuplot.
struct PlotSettings {
  std::string gnuplot_executable{"gnuplot"};  ///< looked up on PATH unless it has a '/'
};

enum class ImageFormat { kPng, kSvg };

/// The image format of an output path from its extension: .png or .svg (any case).
/// @throws ConfigError naming the path and the accepted extensions otherwise.
ImageFormat ImageFormatOf(const std::filesystem::path& output);

/// The gnuplot script for `figure`, writing `image_path`, reading the data files
/// `data_dir`/p<panel>_s<series>.dat. Exposed for tests and for debugging.
/// @throws ConfigError for an empty figure or a series with x.size() != y.size() or
/// no points.
std::string GnuplotScript(const Figure& figure, ImageFormat format,
                          const std::filesystem::path& image_path,
                          const std::filesystem::path& data_dir);

/// Renders `figure` to `output` (.png or .svg), atomically (file comment); creates
/// the output's directory if needed.
/// @throws ConfigError for an unknown extension, a malformed figure, or if gnuplot is
/// not found ("install gnuplot-nox"); std::runtime_error if gnuplot fails (with its
/// exit status and stderr) or produces no image.
void RenderFigure(const Figure& figure, const std::filesystem::path& output,
                  const PlotSettings& options = {});

}  // namespace railvib::io
