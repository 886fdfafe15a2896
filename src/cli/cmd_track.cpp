// railvib track: the track alone: static deflection under a wheel load, the
// stiffness the wheel sees, and the resonances visible in its receptance.
//
//   railvib track                                # Mevergnies, 70 kN wheel load
//   railvib track --site my_site.toml --wheel-load 100e3 --json
#include <cmath>
#include <cstdio>
#include <iostream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/io/json.hpp"
#include "railvib/screening/track_characteristics.hpp"

namespace railvib::cli {

void RegisterTrack(CLI::App& app) {
  struct Options {
    CaseOptions c;
    double wheel_load = 70e3;
    std::string freq = "1:2000:1";
    bool json = false;
  };
  static Options o;
  auto* cmd = app.add_subcommand(
      "track",
      "the track alone: static rail deflection under a wheel load, the track stiffness the wheel\n"
      "sees, and the resonances visible in its receptance (including the pinned-pinned frequency)");
  AddSiteOption(cmd, o.c);
  cmd->add_option("--wheel-load", o.wheel_load, "static wheel load on the rail [N] (Thalys: about 70e3)")
      ->capture_default_str();
  cmd->add_option("--f", o.freq, "frequencies searched for resonances, min:max:step [Hz]")->capture_default_str();
  cmd->add_flag("--json", o.json, "print JSON");
  cmd->callback([] {
    if (!(o.wheel_load > 0.0) || !(o.wheel_load < 1e7))
      throw ConfigError("--wheel-load " + std::to_string(o.wheel_load) + ": must be in (0, 1e7) N");
    const FrequencyGrid grid = ParseFrequencyGrid("--f", o.freq);
    if (grid.min_hz <= 0.0) throw ConfigError("--f '" + o.freq + "': resonance search needs min > 0 Hz");
    const auto site = io::LoadSite(o.c.site, o.c.set_site);
    const screening::TrackReceptance track(site.track);
    const auto st = screening::ComputeTrackStatics(track, o.wheel_load);
    const double f_pp = screening::PinnedPinnedFrequency(site.track);
    const auto features = screening::FindReceptanceFeatures(track, grid.Values());
    if (o.json) {
      io::JsonWriter j;
      j.BeginObject()
          .Field("site", site.name)
          .Field("wheel_load_N", st.wheel_load)
          .Field("deflection_midspan_m", st.deflection_midspan)
          .Field("deflection_above_sleeper_m", st.deflection_above_sleeper)
          .Field("stiffness_midspan_N_per_m", st.stiffness_midspan)
          .Field("stiffness_above_sleeper_N_per_m", st.stiffness_above_sleeper)
          .Field("max_ballast_force_share", st.max_ballast_force_share)
          .Field("pinned_pinned_analytic_hz", f_pp);
      j.Key("features").BeginArray();
      for (const auto& f : features)
        j.BeginObject()
            .Field("where", f.where)
            .Field("kind", f.kind)
            .Field("freq_hz", f.freq)
            .Field("abs_m_per_N", f.magnitude)
            .EndObject();
      j.EndArray().EndObject();
      std::cout << j.str();
      return;
    }
    std::cout << "site '" << site.name << "' (" << site.description << ")\n\n";
    std::printf("static wheel load                 %10.1f N\n", st.wheel_load);
    std::printf("rail deflection, load at midspan  %10.3f mm   -> track stiffness %8.1f MN/m\n",
                st.deflection_midspan * 1e3, st.stiffness_midspan / 1e6);
    std::printf("rail deflection, load on sleeper  %10.3f mm   -> track stiffness %8.1f MN/m\n",
                st.deflection_above_sleeper * 1e3, st.stiffness_above_sleeper / 1e6);
    std::printf("largest ballast force             %10.1f %% of the wheel load\n", 100.0 * st.max_ballast_force_share);
    std::printf("pinned-pinned frequency (E-B)     %10.1f Hz  (pi/L)^2 sqrt(EI/m) / 2pi\n\n", f_pp);
    // The numerical pinned-pinned resonance: the midspan peak nearest the formula.
    const screening::ReceptanceFeature* pp = nullptr;
    for (const auto& f : features)
      if (f.where == "midspan" && f.kind == "peak" &&
          (!pp || std::abs(f.freq - f_pp) < std::abs(pp->freq - f_pp)))
        pp = &f;
    if (pp && std::abs(pp->freq - f_pp) < 0.15 * f_pp)
      std::printf("pinned-pinned frequency (FE)      %10.1f Hz  midspan receptance peak\n\n", pp->freq);
    std::printf("receptance features %g-%g Hz:\n", grid.min_hz, grid.max_hz);
    for (const auto& f : features)
      std::printf("  %-14s %-7s %9.1f Hz   |H| = %.3e m/N\n", f.where.c_str(), f.kind.c_str(), f.freq,
                  f.magnitude);
  });
}

}  // namespace railvib::cli
