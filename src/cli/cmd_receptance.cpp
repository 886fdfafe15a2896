// railvib receptance: FRFs of one bogie coupled with the track and of the track
// alone ([Kouroussis2015] Figs. 5-6).
//
//   railvib receptance                                  # Thalys at Mevergnies, 0-100 Hz
//   railvib receptance --vehicle ice --f 0:200:0.5 --out ice_frf.csv --plot   # and ice_frf.png
#include <cmath>
#include <cstdio>
#include <iostream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/screening/receptance_curves.hpp"
#include "plot_receptance.hpp"

namespace railvib::cli {

void RegisterReceptance(CLI::App& app) {
  struct Options {
    CaseOptions c;
    std::string freq = "0:100:0.2";
    std::string out;
    PlotOption plot;
  };
  static Options o;
  auto* cmd = app.add_subcommand(
      "receptance",
      "FRFs for a vertical unit force on the front wheel of one bogie coupled with the track:\n"
      "wheel receptance including the track (paper Fig. 6), car body and bogie displacement\n"
      "(Fig. 5); and the rail receptance above a sleeper and at midspan (track alone)");
  AddVehicleOption(cmd, o.c);
  AddSiteOption(cmd, o.c);
  cmd->add_option("--f", o.freq, "frequencies min:max:step [Hz]")->capture_default_str();
  cmd->add_option("--out,-o", o.out, "write the curves to this CSV file ('-' for stdout)");
  AddPlotOption(cmd, o.plot, "the curves");
  cmd->callback([] {
    const FrequencyGrid grid = ParseFrequencyGrid("--f", o.freq);
    if (!o.out.empty()) CheckOutputFile("--out", o.out);
    const std::string figure = o.plot.FigurePath(o.out);
    const auto vehicle = io::LoadVehicle(o.c.vehicle, o.c.set_vehicle);
    const auto site = io::LoadSite(o.c.site, o.c.set_site);
    const screening::TrackReceptance track(site.track);
    const auto& placement = vehicle.bogies.front();
    const vehicle::BogieModel bogie(vehicle::TypeOf(vehicle, placement), placement.axle_spacing);
    const double x_front = track.centre() + 0.5 * site.track.support.sleeper_spacing;
    const screening::CoupledBogie coupled(
        bogie, vehicle::HertzCoefficient(vehicle.contact, bogie.params()), &track, x_front);
    const auto curves = screening::ComputeReceptanceCurves(coupled, track, track.centre(), grid.Values());

    io::CsvTable csv({"freq_hz", "wheel_abs_m_per_N", "wheel_phase_rad", "car_body_abs_m_per_N",
                      "car_body_phase_rad", "bogie_abs_m_per_N", "bogie_phase_rad",
                      "track_above_sleeper_abs_m_per_N", "track_above_sleeper_phase_rad",
                      "track_midspan_abs_m_per_N", "track_midspan_phase_rad"});
    for (std::size_t k = 0; k < curves.freq.size(); ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      csv.AddRow({curves.freq[k], std::abs(curves.wheel(i)), std::arg(curves.wheel(i)),
                  std::abs(curves.car_body(i)), std::arg(curves.car_body(i)), std::abs(curves.bogie(i)),
                  std::arg(curves.bogie(i)), std::abs(curves.track_above_sleeper(i)),
                  std::arg(curves.track_above_sleeper(i)), std::abs(curves.track_midspan(i)),
                  std::arg(curves.track_midspan(i))});
    }
    if (!o.out.empty()) WriteOutput(o.out, csv.ToString());
    if (!figure.empty()) PlotReceptance(curves, vehicle.name, figure);
    if (o.out == "-") return;

    std::cout << CaseHeader(vehicle, site) << "\n"
              << "unit force on the front wheel (at midspan) of the first bogie; " << curves.freq.size()
              << " frequencies " << grid.min_hz << "-" << grid.max_hz << " Hz\n\n";
    auto summary = [&](const char* name, const CVec& h) {
      Eigen::Index k_max = 0;
      h.cwiseAbs().maxCoeff(&k_max);
      std::printf("%-22s |H| at %6.2f Hz = %10.4e m/N;  max |H| = %10.4e m/N at %7.2f Hz\n", name,
                  curves.freq.front(), std::abs(h(0)), std::abs(h(k_max)),
                  curves.freq[static_cast<std::size_t>(k_max)]);
    };
    summary("wheel (with track)", curves.wheel);
    summary("car body", curves.car_body);
    summary("bogie", curves.bogie);
    summary("rail above sleeper", curves.track_above_sleeper);
    summary("rail at midspan", curves.track_midspan);
    if (o.out.empty()) std::cout << "\n(--out FILE.csv writes the curves, --plot adds FILE.png)\n";
    else std::cout << "\nwrote " << o.out << "\n";
    if (!figure.empty()) std::cout << "wrote " << figure << "\n";
  });
}

}  // namespace railvib::cli
