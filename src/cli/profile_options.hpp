// The rail-profile options that `screen` and `verify` share (issue 14): a measured
// profile instead of the site's random realisation, and the realised profile written
// out. The physics is in unevenness/ (PeriodicProfile, ConditionProfile), the file
// format in io/profile_csv.hpp.
//
//   --profile FILE        x_m,z_m or x_m,z_left_m,z_right_m (the two rails averaged)
//   --profile-band A:B    wavelengths kept [m] (default: the site's band)
//   --profile-origin X    the file's x_m at the receivers' foot point (default: the middle)
//   --profile-repeat      repeat a record shorter than the passage needs
//   --profile-out FILE    the realised profile of the run (same format, one period)
#pragma once

#include <optional>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "railvib/site/site_params.hpp"
#include "railvib/unevenness/measured_profile.hpp"

namespace railvib::cli {

struct ProfileOptions {
  std::string file;
  std::string band;
  std::string origin;
  bool repeat = false;
  std::string out;
  /// Checks the options among themselves and against the excitation ("full" needed for
  /// --profile and --profile-out) and --profile-out as an output file, before anything
  /// is computed. @throws ConfigError naming the option.
  void Check(const std::string& excitation) const;
  bool given() const { return !file.empty(); }
};

void AddProfileOptions(CLI::App* cmd, ProfileOptions& o);

/// The measured profile of --profile, read and conditioned onto the site's profile
/// period (screening::ProfilePeriod) over the track stretch `needed` the passage needs;
/// notes go to stderr. @throws ConfigError naming --profile, the file and what to do.
unevenness::ConditionedProfile LoadRunProfile(const ProfileOptions& o, const site::SiteParams& site,
                                              std::pair<double, double> needed);

/// Writes --profile-out: `profile` over one period on the grid of its band's λ_min, with a
/// comment naming `what` (e.g. "site mevergnies, seed 1"). No-op if o.out is empty.
void WriteRunProfile(const ProfileOptions& o, const unevenness::PeriodicProfile& profile, double min_wavelength,
                     const std::string& what);

/// The union of two track stretches [m].
std::pair<double, double> SpanUnion(std::pair<double, double> a, std::pair<double, double> b);

}  // namespace railvib::cli
