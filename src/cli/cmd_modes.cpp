// railvib modes: eigen-analysis of one bogie coupled with the track through the
// linearised Hertz contact ([Kouroussis2015] Table 2).
//
//   railvib modes                                   # Thalys at Mevergnies
//   railvib modes --vehicle freight --json
//   railvib modes --vehicle eurostar --set-vehicle bogie_types[0].secondary_damping_N_s_per_m=8e3
#include <cstdio>
#include <iostream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/io/json.hpp"
#include "railvib/screening/coupled_bogie.hpp"

namespace railvib::cli {

void RegisterModes(CLI::App& app) {
  struct Options {
    CaseOptions c;
    bool json = false;
  };
  static Options o;
  auto* cmd = app.add_subcommand(
      "modes",
      "vehicle modes of one bogie coupled with the track (linearised Hertz contact): undamped\n"
      "natural frequency and damping ratio of car body bounce, bogie bounce, bogie pitch and the\n"
      "in-phase and anti-phase axle hop, labelled from their kinetic energy");
  AddVehicleOption(cmd, o.c);
  AddSiteOption(cmd, o.c);
  cmd->add_flag("--json", o.json, "print a JSON array of {label, f0_hz, damping_ratio, ...}");
  cmd->callback([] {
    const auto vehicle = io::LoadVehicle(o.c.vehicle, o.c.set_vehicle);
    const auto site = io::LoadSite(o.c.site, o.c.set_site);
    const screening::TrackReceptance track(site.track);
    const auto& placement = vehicle.bogies.front();
    const vehicle::BogieModel bogie(vehicle::TypeOf(vehicle, placement), placement.axle_spacing);
    const double x_front = track.centre() + 0.5 * site.track.support.sleeper_spacing;  // midspan
    const screening::CoupledBogie coupled(
        bogie, vehicle::HertzCoefficient(vehicle.contact, bogie.params()), &track, x_front);
    const auto modes = coupled.Modes();
    // A mode whose nonlinear eigen-iteration did not converge has no trustworthy
    // frequency: a run-time failure (exit 1), not a table with a footnote.
    std::string failed;
    for (const auto& m : modes)
      if (!m.converged) failed += std::string(failed.empty() ? "" : ", ") + screening::ModeLabelName(m.label);
    if (!failed.empty())
      throw NumericalError("the coupled-bogie eigen-solution did not converge for " + failed + " of vehicle '" +
                           vehicle.name + "' (bogie type '" + vehicle::TypeOf(vehicle, placement).name +
                           "'); check the suspension keys (`railvib preset dump " + o.c.vehicle + "`)");

    if (o.json) {
      io::JsonWriter j;
      j.BeginArray();
      for (const auto& m : modes) {
        j.BeginObject()
            .Field("label", screening::ModeLabelName(m.label))
            .Field("f0_hz", m.f0)
            .Field("damping_ratio", m.damping_ratio)
            .FieldBool("overdamped", m.overdamped)
            .Field("kind", screening::ModeKindName(m.kind))
            .Field("label_share", m.label_share)
            .Field("eigenvalue_re_per_s", m.eigenvalue.real())
            .Field("eigenvalue_im_per_s", m.eigenvalue.imag())
            .Field("energy_share", std::vector<double>(m.energy_share.begin(), m.energy_share.end()))
            .FieldBool("converged", m.converged)
            .EndObject();
      }
      j.EndArray();
      std::cout << j.str();
      return;
    }
    std::cout << CaseHeader(vehicle, site) << "\n"
              << "first bogie (" << placement.vehicle << "), front wheel at midspan; linearised contact k_H = "
              << coupled.contact_stiffness() << " N/m at P = " << bogie.static_wheel_load() << " N per wheel\n\n";
    std::printf("%-24s %10s %14s   %s\n", "mode", "f0 [Hz]", "damping ratio", "kinetic energy share (c/b/pitch/hop+/hop-)");
    for (const auto& m : modes) {
      std::printf("%-24s %10.2f %14.3f   %.2f/%.2f/%.2f/%.2f/%.2f%s\n", screening::ModeLabelName(m.label),
                  m.f0, m.damping_ratio, m.energy_share[0], m.energy_share[1], m.energy_share[2],
                  m.energy_share[3], m.energy_share[4],
                  m.kind == screening::ModeKind::kOscillatory ? "" : (std::string("  (") + screening::ModeKindName(m.kind) + ")").c_str());
    }
  });
}

}  // namespace railvib::cli
