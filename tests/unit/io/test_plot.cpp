// Tests of io/plot.hpp: the gnuplot driver produces PNG and SVG files atomically,
// rejects unknown extensions and malformed figures, and reports a missing or failing
// gnuplot with a clear message.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <unistd.h>

#include "railvib/core/error.hpp"
#include "railvib/io/plot.hpp"

namespace fs = std::filesystem;
namespace io = railvib::io;

namespace {

bool GnuplotAvailable() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("railvib-test-plot-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Two panels: a log-log spectrum with a passage-frequency marker, and impulses.
io::Figure SampleFigure() {
  io::Figure fig;
  fig.title = "railvib plot test: it's a 'quoted' title";
  io::PlotPanel spec;
  spec.title = "spectrum";
  spec.x_axis = {"frequency [Hz]", true, 1.0, 100.0};
  spec.y_axis = {"|S| [N]", true, {}, {}};
  io::PlotSeries s;
  s.title = "axle comb";
  for (int i = 1; i <= 200; ++i) {
    s.x.push_back(0.5 * i);
    s.y.push_back(1.0 + std::abs(std::sin(0.3 * i)) * 100.0);
  }
  spec.series.push_back(s);
  spec.markers.push_back({1.682, "f_c = 1.68 Hz"});
  spec.markers.push_back({16.67, ""});
  io::PlotPanel bars;
  bars.title = "band levels";
  bars.x_axis = {"band centre [Hz]", true, {}, {}};
  bars.y_axis = {"level [dB]", false, {}, {}};
  bars.legend = false;
  io::PlotSeries b;
  b.style = io::PlotStyle::kImpulses;
  b.x = {1.0, 1.25, 1.6, 2.0};
  b.y = {60.0, 65.0, NAN, 58.0};  // a gap
  bars.series.push_back(b);
  io::PlotSeries pts;
  pts.title = "points";
  pts.style = io::PlotStyle::kPoints;
  pts.x = {1.0, 2.0};
  pts.y = {50.0, 55.0};
  bars.series.push_back(pts);
  fig.panels = {spec, bars};
  return fig;
}

}  // namespace

TEST_CASE("image format from the extension, unknown ones are rejected", "[plot]") {
  CHECK(io::ImageFormatOf("a/b.png") == io::ImageFormat::kPng);
  CHECK(io::ImageFormatOf("b.SVG") == io::ImageFormat::kSvg);
  CHECK_THROWS_WITH(io::ImageFormatOf("out/fig.jpg"),
                    Catch::Contains("unknown image format '.jpg'") && Catch::Contains(".png or .svg"));
  CHECK_THROWS_AS(io::ImageFormatOf("fig"), railvib::ConfigError);
  // RenderFigure checks it before running anything, and writes nothing.
  const fs::path d = FreshDir("ext");
  CHECK_THROWS_WITH(io::RenderFigure(SampleFigure(), d / "fig.pdf"), Catch::Contains("'.pdf'"));
  CHECK(fs::is_empty(d));
  fs::remove_all(d);
}

TEST_CASE("script: log axes, styles, markers, quoting", "[plot]") {
  const std::string g = io::GnuplotScript(SampleFigure(), io::ImageFormat::kPng, "/tmp/x.png", "/tmp/d");
  CHECK(g.find("set terminal pngcairo") != std::string::npos);
  CHECK(g.find("set multiplot layout 2,1") != std::string::npos);
  CHECK(g.find("set logscale x") != std::string::npos);
  CHECK(g.find("set logscale y") != std::string::npos);
  CHECK(g.find("set xrange [1:100]") != std::string::npos);
  CHECK(g.find("with impulses") != std::string::npos);
  CHECK(g.find("with points") != std::string::npos);
  CHECK(g.find("'f_c = 1.68 Hz'") != std::string::npos);
  CHECK(g.find("it''s a ''quoted'' title") != std::string::npos);  // ' doubled in gnuplot strings
  CHECK(g.find("'/tmp/d/p1_s0.dat'") != std::string::npos);
  CHECK(io::GnuplotScript(SampleFigure(), io::ImageFormat::kSvg, "x.svg", "d").find("set terminal svg") !=
        std::string::npos);
  io::Figure bad = SampleFigure();
  bad.panels[0].series[0].y.pop_back();
  CHECK_THROWS_WITH(io::GnuplotScript(bad, io::ImageFormat::kPng, "x.png", "d"),
                    Catch::Contains("200 x values but 199 y values"));
  io::Figure empty;
  CHECK_THROWS_AS(io::GnuplotScript(empty, io::ImageFormat::kPng, "x.png", "d"), railvib::ConfigError);
}

TEST_CASE("renders a PNG and an SVG with gnuplot", "[plot][gnuplot]") {
  if (!GnuplotAvailable()) {
    WARN("gnuplot not on PATH: rendering not tested (install gnuplot-nox)");
    return;
  }
  const fs::path d = FreshDir("render");
  const fs::path png = d / "sub dir" / "figure.png";  // a space, and a directory to create
  io::RenderFigure(SampleFigure(), png);
  REQUIRE(fs::exists(png));
  const std::string bytes = ReadBytes(png);
  REQUIRE(bytes.size() > 1000);
  CHECK(bytes.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));  // PNG signature
  const fs::path svg = d / "figure.svg";
  io::RenderFigure(SampleFigure(), svg);
  const std::string text = ReadBytes(svg);
  CHECK(text.find("<svg") != std::string::npos);
  CHECK(text.find("axle comb") != std::string::npos);  // the legend, literally
  // No temporary files left next to the outputs.
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(d)) files += e.is_regular_file();
  CHECK(files == 2);
  fs::remove_all(d);
}

TEST_CASE("missing or failing gnuplot: clear errors, no output", "[plot]") {
  const fs::path d = FreshDir("fail");
  const fs::path out = d / "figure.png";
  io::PlotSettings missing;
  missing.gnuplot_executable = "railvib-no-such-gnuplot";
  CHECK_THROWS_AS(io::RenderFigure(SampleFigure(), out, missing), railvib::ConfigError);
  CHECK_THROWS_WITH(io::RenderFigure(SampleFigure(), out, missing),
                    Catch::Contains("install gnuplot-nox"));
  CHECK_FALSE(fs::exists(out));

  // A stand-in gnuplot that complains on stderr and exits 1.
  const fs::path fake = d / "fake-gnuplot";
  {
    std::ofstream f(fake);
    f << "#!/bin/sh\necho 'line 3: undefined variable: boom' >&2\nexit 1\n";
  }
  fs::permissions(fake, fs::perms::owner_all);
  io::PlotSettings failing;
  failing.gnuplot_executable = fake.string();
  // A previous good file must survive a failed run untouched.
  { std::ofstream(out) << "previous"; }
  CHECK_THROWS_WITH(io::RenderFigure(SampleFigure(), out, failing),
                    Catch::Contains("exit status 1") && Catch::Contains("undefined variable: boom"));
  CHECK(ReadBytes(out) == "previous");
  // A gnuplot that succeeds without writing the image is an error too.
  io::PlotSettings silent;
  silent.gnuplot_executable = "true";
  CHECK_THROWS_WITH(io::RenderFigure(SampleFigure(), out, silent), Catch::Contains("no image"));
  int files = 0;
  for (const auto& e : fs::directory_iterator(d)) files += e.is_regular_file();
  CHECK(files == 2);  // fake-gnuplot and the previous figure.png
  fs::remove_all(d);
}

TEST_CASE("a series with no finite point is left out, and a panel left empty says so and renders", "[plot][gnuplot]") {
  // E.g. a far receiver whose one-third octave bands are all below the screening's
  // resolution: every level is NaN (screening::BandResolved).
  io::Figure fig = SampleFigure();
  io::PlotSeries none;
  none.title = "unresolved";
  none.x = {1.0, 2.0};
  none.y = {NAN, NAN};
  fig.panels[1].series.push_back(none);  // beside two series with points
  io::PlotPanel empty;
  empty.title = "d = 300 m";
  empty.x_axis = {"band centre [Hz]", true, {}, {}};
  empty.y_axis = {"level [dB]", false, {}, {}};
  empty.series = {none};
  fig.panels.push_back(empty);
  const std::string g = io::GnuplotScript(fig, io::ImageFormat::kPng, "out.png", "/tmp/d");
  CHECK(g.find("unresolved") == std::string::npos);  // never plotted
  CHECK(g.find("no data to show") != std::string::npos);
  CHECK(g.find("'points'") != std::string::npos);  // the others still are
  if (!GnuplotAvailable()) {
    WARN("gnuplot not on PATH: rendering not tested (install gnuplot-nox)");
    return;
  }
  const fs::path d = FreshDir("empty-panel");
  io::RenderFigure(fig, d / "figure.png");
  CHECK(fs::file_size(d / "figure.png") > 1000);
  fs::remove_all(d);
}
