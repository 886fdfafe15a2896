#include "railvib/io/plot.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"
#include "railvib/core/atomic_file.hpp"
#include "railvib/io/atomic_file.hpp"

extern char** environ;

namespace railvib::io {
namespace fs = std::filesystem;
namespace {

// A gnuplot single-quoted string: only ' needs escaping (as ''); newlines become spaces.
std::string Quote(std::string_view text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += "''";
    else if (c == '\n' || c == '\r') out += ' ';
    else out += c;
  }
  return out + "'";
}

std::string Number(double x) { return FormatNumber("%.17g", x); }  // what a precision(17) stream prints

std::string StyleClause(const PlotSeries& s) {
  const std::string lw = " lw " + Number(s.line_width);
  switch (s.style) {
    case PlotStyle::kLines: return "with lines" + lw;
    case PlotStyle::kPoints: return "with points pt 7 ps 0.6";
    case PlotStyle::kLinesPoints: return "with linespoints pt 7 ps 0.6" + lw;
    case PlotStyle::kImpulses: return "with impulses" + lw;
    case PlotStyle::kHorizontalBars: return "with boxxyerror fillstyle solid 0.8 noborder";
  }
  return "with lines";
}

// (Strings are built by appending: GCC 12 warns falsely (-Wrestrict) on "lit" + string.)
std::string RangeClause(const PlotAxis& a) {
  std::string r = "[";
  r += a.min ? Number(*a.min) : std::string("*");
  r += ":";
  r += a.max ? Number(*a.max) : std::string("*");
  r += "]";
  return r;
}

fs::path DataFile(const fs::path& dir, std::size_t panel, std::size_t series) {
  std::string name = "p";
  name += std::to_string(panel);
  name += "_s";
  name += std::to_string(series);
  name += ".dat";
  return dir / name;
}

void CheckFigure(const Figure& figure) {
  if (figure.panels.empty()) throw ConfigError("plot: the figure has no panels");
  if (figure.width_px <= 0 || figure.panel_height_px <= 0)
    throw ConfigError("plot: figure size must be positive");
  for (std::size_t p = 0; p < figure.panels.size(); ++p) {
    const auto& panel = figure.panels[p];
    if (panel.series.empty())
      throw ConfigError("plot: panel " + std::to_string(p) + " ('" + panel.title + "') has no series");
    for (std::size_t s = 0; s < panel.series.size(); ++s) {
      const auto& ser = panel.series[s];
      const std::string name = "plot: panel " + std::to_string(p) + " series " +
                               std::to_string(s) + " ('" + ser.title + "')";
      if (ser.x.size() != ser.y.size())
        throw ConfigError(name + " has " + std::to_string(ser.x.size()) + " x values but " +
                          std::to_string(ser.y.size()) + " y values");
      if (ser.x.empty()) throw ConfigError(name + " has no points");
    }
  }
}

// Removes a directory tree on scope exit.
struct TempDir {
  fs::path path;
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

TempDir MakeTempDir() {
  std::string pattern = (fs::temp_directory_path() / "railvib-plot-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr)
    throw std::runtime_error("plot: cannot create a temporary directory from '" + pattern +
                             "': " + std::strerror(errno));
  return TempDir{fs::path(pattern)};
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `exe script` without a shell; stdout to /dev/null, stderr to err_path.
// Returns the wait status. Throws ConfigError if exe cannot be executed.
int RunGnuplot(const std::string& exe, const fs::path& script, const fs::path& err_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  std::string arg0 = exe, arg1 = script.string();
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, exe.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    if (rc == ENOENT || rc == EACCES || rc == ENOTDIR)
      throw ConfigError("plot: cannot run '" + exe + "' (" + std::strerror(rc) +
                        "): gnuplot is needed for plots; install gnuplot-nox "
                        "(e.g. apt-get install gnuplot-nox)");
    throw std::runtime_error("plot: cannot start '" + exe + "': " + std::strerror(rc));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      throw std::runtime_error(std::string("plot: waitpid failed: ") + std::strerror(errno));
  }
  return status;
}

}  // namespace

ImageFormat ImageFormatOf(const fs::path& output) {
  std::string ext = output.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".png") return ImageFormat::kPng;
  if (ext == ".svg") return ImageFormat::kSvg;
  throw ConfigError("plot output '" + output.string() + "': unknown image format '" +
                    output.extension().string() + "'; use a .png or .svg file name");
}

namespace {

// The plot command of panel p. A series without a finite point (e.g. a receiver's bands,
// none of them resolved) is left out: gnuplot refuses a plot whose points are all
// undefined. A panel left with none says so and draws empty axes.
void PlotCommand(const PlotPanel& panel, std::size_t p, const fs::path& data_dir, std::ostringstream& g) {
  std::vector<std::size_t> drawn;
  for (std::size_t s = 0; s < panel.series.size(); ++s) {
    const PlotSeries& ser = panel.series[s];
    bool any = false;
    for (std::size_t i = 0; i < ser.x.size() && !any; ++i) any = std::isfinite(ser.x[i]) && std::isfinite(ser.y[i]);
    if (any) drawn.push_back(s);
  }
  if (drawn.empty()) {
    g << "unset logscale\nset label 99 'no data to show' at graph 0.5, graph 0.5 center\n";
    g << "plot [0:1] [0:1] 2 notitle\n";
    return;
  }
  g << "plot ";
  for (std::size_t s : drawn) {
    const PlotSeries& ser = panel.series[s];
    if (s != drawn.front()) g << ", \\\n     ";
    // A horizontal bar from x = 0 to x at height y: a box centred on x/2, half
    // widths |x|/2 and 0.35 (y in units of one bar).
    const char* columns = ser.style == PlotStyle::kHorizontalBars ? " using ($1/2):2:(abs($1)/2):(0.35) "
                                                                 : " using 1:2 ";
    g << Quote(DataFile(data_dir, p, s).string()) << columns << StyleClause(ser)
      << (ser.title.empty() ? std::string(" notitle") : " title " + Quote(ser.title));
  }
  g << "\n";
}

}  // namespace

std::string GnuplotScript(const Figure& figure, ImageFormat format, const fs::path& image_path,
                          const fs::path& data_dir) {
  CheckFigure(figure);
  const int height = figure.panel_height_px * static_cast<int>(figure.panels.size()) +
                     (figure.title.empty() ? 0 : 40);
  std::ostringstream g;
  g << "# railvib plot script (gnuplot 5)\n";
  if (format == ImageFormat::kPng)
    g << "set terminal pngcairo size " << figure.width_px << "," << height
      << " noenhanced font 'sans,10'\n";
  else
    g << "set terminal svg size " << figure.width_px << "," << height
      << " noenhanced font 'sans,10' background '#ffffff'\n";
  g << "set encoding utf8\n";
  g << "set output " << Quote(image_path.string()) << "\n";
  g << "set multiplot layout " << figure.panels.size() << ",1";
  if (!figure.title.empty()) g << " title " << Quote(figure.title);
  g << "\n";
  bool any_ticks = false;
  for (const PlotPanel& panel : figure.panels)
    any_ticks = any_ticks || !panel.x_axis.ticks.empty() || !panel.y_axis.ticks.empty();
  for (std::size_t p = 0; p < figure.panels.size(); ++p) {
    const PlotPanel& panel = figure.panels[p];
    g << "\n# panel " << p << "\n";
    g << "unset arrow\nunset label\nunset logscale\nset grid\n";
    g << "set title " << Quote(panel.title) << "\n";
    g << "set xlabel " << Quote(panel.x_axis.label) << "\n";
    g << "set ylabel " << Quote(panel.y_axis.label) << "\n";
    if (panel.x_axis.log_scale) g << "set logscale x\n";
    if (panel.y_axis.log_scale) g << "set logscale y\n";
    g << "set xrange " << RangeClause(panel.x_axis) << "\n";
    g << "set yrange " << RangeClause(panel.y_axis) << "\n";
    if (any_ticks) {  // named ticks persist across panels: reset them in every panel
      for (const auto& [axis, name] : {std::pair{&panel.x_axis, "xtics"}, std::pair{&panel.y_axis, "ytics"}}) {
        if (axis->ticks.empty()) {
          g << "set " << name << " autofreq\n";
          continue;
        }
        g << "set " << name << " (";
        for (std::size_t t = 0; t < axis->ticks.size(); ++t)
          g << (t ? ", " : "") << Quote(axis->ticks[t].label) << " " << Number(axis->ticks[t].x);
        g << ")\n";
      }
    }
    if (panel.legend) g << "set key top right\n";
    else g << "unset key\n";
    for (std::size_t m = 0; m < panel.markers.size(); ++m) {
      const PlotMarker& mk = panel.markers[m];
      g << "set arrow " << m + 1 << " from first " << Number(mk.x) << ", graph 0 to first "
        << Number(mk.x) << ", graph 1 nohead dashtype 2 linecolor rgb '#555555'\n";
      if (!mk.label.empty())
        g << "set label " << m + 1 << " " << Quote(mk.label) << " at first " << Number(mk.x)
          << ", graph 0.97 rotate by 90 right offset character -0.6,0 font ',8' textcolor rgb "
             "'#555555'\n";
    }
    PlotCommand(panel, p, data_dir, g);
  }
  g << "\nunset multiplot\nunset output\n";
  return g.str();
}

void RenderFigure(const Figure& figure, const fs::path& output, const PlotSettings& options) {
  const ImageFormat format = ImageFormatOf(output);
  CheckFigure(figure);
  const TempDir dir = MakeTempDir();
  for (std::size_t p = 0; p < figure.panels.size(); ++p)
    for (std::size_t s = 0; s < figure.panels[p].series.size(); ++s) {
      const PlotSeries& ser = figure.panels[p].series[s];
      std::string data;
      data.reserve(ser.x.size() * 40);
      for (std::size_t i = 0; i < ser.x.size(); ++i) {
        // Non-finite values are written as NaN: gnuplot leaves a gap there.
        data += std::isfinite(ser.x[i]) ? Number(ser.x[i]) : std::string("NaN");
        data += ' ';
        data += std::isfinite(ser.y[i]) ? Number(ser.y[i]) : std::string("NaN");
        data += '\n';
      }
      WriteFileAtomic(DataFile(dir.path, p, s), data);
    }
  const fs::path script = dir.path / "figure.gp";
  const fs::path err = dir.path / "gnuplot.stderr";
  auto fail = [&](const std::string& what) {
    std::string stderr_text = ReadAll(err);
    while (!stderr_text.empty() && std::isspace(static_cast<unsigned char>(stderr_text.back())))
      stderr_text.pop_back();
    throw std::runtime_error("plot '" + output.string() + "': " + what +
                             (stderr_text.empty() ? std::string(" (no stderr output)")
                                                  : "; gnuplot stderr:\n" + stderr_text));
  };
  // gnuplot writes the image to a temporary file beside the target, renamed over it when
  // complete (core/atomic_file.hpp): a failed plot leaves no partial image.
  railvib::ProduceFileAtomic(output, [&](const fs::path& tmp_image) {
    WriteFileAtomic(script, GnuplotScript(figure, format, tmp_image, dir.path));
    const int status = RunGnuplot(options.gnuplot_executable, script, err);
    if (WIFSIGNALED(status)) fail("gnuplot was killed by signal " + std::to_string(WTERMSIG(status)));
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      fail("gnuplot failed with exit status " + std::to_string(WEXITSTATUS(status)));
    std::error_code ec;
    if (!fs::exists(tmp_image, ec) || fs::file_size(tmp_image, ec) == 0) fail("gnuplot produced no image");
  });
}

}  // namespace railvib::io
