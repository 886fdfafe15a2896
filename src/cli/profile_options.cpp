#include "profile_options.hpp"

#include <cmath>
#include <iostream>
#include <sstream>

#include "cli_common.hpp"
#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/profile_csv.hpp"
#include "railvib/io/toml_archive.hpp"
#include "railvib/screening/screening.hpp"

namespace railvib::cli {

namespace {

// --profile-band "A:B": wavelengths in metres, 0 < A < B.
std::pair<double, double> ParseBand(const std::string& text) {
  const auto colon = text.find(':');
  const std::optional<double> a = colon == std::string::npos ? std::nullopt : io::ParseFiniteDouble(text.substr(0, colon));
  const std::optional<double> b = colon == std::string::npos ? std::nullopt : io::ParseFiniteDouble(text.substr(colon + 1));
  if (!a || !b) throw ConfigError("--profile-band '" + text + "': expected MIN:MAX wavelengths in metres, e.g. 0.1:10");
  if (!(*a > 0.0) || !(*b > *a))
    throw ConfigError("--profile-band '" + text + "': need 0 < MIN < MAX (metres)");
  return {*a, *b};
}

}  // namespace

void AddProfileOptions(CLI::App* cmd, ProfileOptions& o) {
  cmd->add_option("--profile", o.file,
                  "measured rail profile instead of the site's random one: CSV x_m,z_m or x_m,z_left_m,z_right_m "
                  "(the two rails averaged), z positive downward; resampled, mean and trend removed, band-limited "
                  "(excitation full; no --realisations)");
  cmd->add_option("--profile-band", o.band,
                  "wavelength band MIN:MAX [m] kept of --profile, 0 < MIN < MAX <= half the profile period "
                  "(default: the site's unevenness band, 0.1:10 for the paper's)");
  cmd->add_option("--profile-origin", o.origin,
                  "the --profile file's x_m at the receivers' foot point (track x = 0) [m] (default: the middle of "
                  "its x range)");
  cmd->add_flag("--profile-repeat", o.repeat,
                "repeat a --profile record end to end when it is shorter than the passage needs (else an error)");
  cmd->add_option("--profile-out", o.out,
                  "write the rail profile the run used (the seed's realisation, or the conditioned --profile) to "
                  "FILE: x_m,z_m over one period in track coordinates; --profile of it reproduces the run");
}

void ProfileOptions::Check(const std::string& excitation) const {
  if ((!band.empty() || !origin.empty() || repeat) && file.empty())
    throw ConfigError(std::string(!band.empty() ? "--profile-band" : !origin.empty() ? "--profile-origin" : "--profile-repeat") +
                      " applies to a measured profile: give --profile FILE");
  if ((!file.empty() || !out.empty()) && excitation != "full")
    throw ConfigError(std::string(!file.empty() ? "--profile" : "--profile-out") + " needs --excitation full, not '" +
                      excitation + "' (the other excitations have a perfect rail)");
  if (!band.empty()) ParseBand(band);
  if (!origin.empty() && !io::ParseFiniteDouble(origin))
    throw ConfigError("--profile-origin '" + origin + "': expected a position in metres");
  if (!file.empty() && !std::filesystem::is_regular_file(file))
    throw ConfigError("--profile '" + file + "': no such file");
  if (!out.empty()) CheckOutputFile("--profile-out", out, false);
  if (!out.empty() && !file.empty() &&
      std::filesystem::weakly_canonical(out) == std::filesystem::weakly_canonical(file))
    throw ConfigError("--profile-out '" + out + "' is the --profile file: give another name");
}

std::pair<double, double> SpanUnion(std::pair<double, double> a, std::pair<double, double> b) {
  return {std::min(a.first, b.first), std::max(a.second, b.second)};
}

unevenness::ConditionedProfile LoadRunProfile(const ProfileOptions& o, const site::SiteParams& site,
                                              std::pair<double, double> needed) {
  const io::ProfileFile f = io::ReadProfileCsv(o.file);
  unevenness::ProfileConditioning c;
  c.period = screening::ProfilePeriod(site);
  c.min_wavelength = site.unevenness.min_wavelength;
  c.max_wavelength = site.unevenness.max_wavelength;
  if (!o.band.empty()) std::tie(c.min_wavelength, c.max_wavelength) = ParseBand(o.band);
  if (c.max_wavelength > 0.5 * c.period)
    throw ConfigError("--profile-band: the longest wavelength " + GeneralNumber(c.max_wavelength) +
                      " m is beyond half the site's profile period " + GeneralNumber(c.period) +
                      " m (unevenness.profile_period_m)");
  c.origin = o.origin.empty() ? 0.5 * (f.profile.x_min() + f.profile.x_max()) : *io::ParseFiniteDouble(o.origin);
  c.needed_begin = needed.first;
  c.needed_end = needed.second;
  c.repeat = o.repeat;
  unevenness::ConditionedProfile out;
  try {
    out = unevenness::ConditionProfile(f.profile, c);
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    std::string advice;
    if (what.find("beyond one profile period") != std::string::npos) {
      // The shortest period of whole multiples of 64 bays that holds the span centred on x = 0.
      const double block = 64.0 * site.track.support.sleeper_spacing;
      const double need = 2.0 * std::max(-needed.first, needed.second);
      const double period = std::ceil(need / block) * block;
      advice = "; lengthen the site's profile period to at least " + GeneralNumber(period) +
               " m (--set-site unevenness.profile_period_m=" + GeneralNumber(period) +
               ", a multiple of 64 sleeper bays) or use nearer --distances";
    }
    else if (what.find("covers track x") != std::string::npos)
      advice = "; give a longer record, move it with --profile-origin, or repeat it with --profile-repeat";
    throw ConfigError("--profile " + f.source + ": " + what + advice);
  }
  for (const auto& n : out.notes) std::cerr << "note: --profile " << f.source << ": " << n << "\n";
  return out;
}

void WriteRunProfile(const ProfileOptions& o, const unevenness::PeriodicProfile& profile, double min_wavelength,
                     const std::string& what) {
  if (o.out.empty()) return;
  if (!(profile.period() > 0.0))
    throw ConfigError("--profile-out: the site has no unevenness (psd_model \"none\"): no profile to write");
  const std::size_t m = unevenness::ProfileGridSize(profile.period(), min_wavelength);
  const std::vector<std::string> comment{
      "railvib rail profile: " + what,
      "one period L_p = " + io::FormatDouble(profile.period()) + " m in track coordinates (x = 0: the receivers' "
      "foot point; the train runs towards +x, its nose at x = 0 at t = 0); the last row closes the period",
      "z positive downward (a dip of the rail head), as in Eq. (2); lines k = " +
          std::to_string(profile.first_index()) + " .. " + std::to_string(profile.last_index()) +
          " of 2 pi k / L_p; " + std::to_string(m) + " samples per period (exact by Fourier interpolation)"};
  io::WriteFileAtomic(o.out, io::ProfileCsvText(profile, m, comment));
}

}  // namespace railvib::cli
