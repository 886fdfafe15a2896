#include "plot_receptance.hpp"

#include <cmath>

#include "railvib/io/plot.hpp"

namespace railvib::cli {

namespace {
io::PlotSeries Magnitude(const std::string& title, const std::vector<double>& f, const CVec& h) {
  io::PlotSeries s;
  s.title = title;
  for (std::size_t k = 0; k < f.size(); ++k) {
    if (f[k] <= 0.0) continue;  // log axis: skip 0 Hz
    s.x.push_back(f[k]);
    s.y.push_back(std::abs(h(static_cast<Eigen::Index>(k))));
  }
  return s;
}
}  // namespace

void PlotReceptance(const screening::ReceptanceCurves& c, const std::string& vehicle_name,
                    const std::string& path) {
  io::Figure fig;
  fig.title = "railvib receptance: " + vehicle_name + " (unit force on the front wheel, wheel at midspan)";
  io::PlotPanel vehicle;
  vehicle.title = "vehicle FRFs (cf. Kouroussis 2015 Figs. 5-6)";
  vehicle.x_axis.label = "frequency [Hz]";
  vehicle.y_axis.label = "receptance [m/N]";
  vehicle.y_axis.log_scale = true;
  vehicle.series = {Magnitude("front wheel, with track", c.freq, c.wheel),
                    Magnitude("car body", c.freq, c.car_body), Magnitude("bogie", c.freq, c.bogie)};
  io::PlotPanel track;
  track.title = "track alone: rail point receptance";
  track.x_axis.label = "frequency [Hz]";
  track.y_axis.label = "receptance [m/N]";
  track.y_axis.log_scale = true;
  track.series = {Magnitude("above a sleeper", c.freq, c.track_above_sleeper),
                  Magnitude("at midspan", c.freq, c.track_midspan)};
  fig.panels = {vehicle, track};
  io::RenderFigure(fig, path);
}

}  // namespace railvib::cli
