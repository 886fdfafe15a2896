// Rail profile files: CSV with the columns x_m,z_m (one profile) or
// x_m,z_left_m,z_right_m (both rails; the 2-D model of one rail line takes their mean).
// x_m: position along the track [m], strictly increasing; z: the rail profile [m]
// positive DOWNWARD (a dip of the rail head), the sense of Eq. (2): the contact's
// compression is delta = z_wheel - w_rail - z. Lines starting with '#' are comments
// (provenance). Written files (--profile-out) hold one whole period in track
// coordinates (x = 0 the receivers' foot point): x_j = -L_p/2 + j L_p/M, j = 0 .. M
// (the last row closes the period: it repeats the first value), on the grid
// unevenness::ProfileGridSize, with a comment header naming what was written.
#pragma once

#include <filesystem>
#include <string>

#include "railvib/unevenness/measured_profile.hpp"
#include "railvib/unevenness/periodic_profile.hpp"

namespace railvib::io {

struct ProfileFile {
  unevenness::MeasuredProfile profile;
  bool two_rails{false};  ///< the file had z_left_m,z_right_m (averaged)
  std::string source;     ///< the path, for messages
};

/// @throws ConfigError naming the file, the row and the column for a bad header, a
/// non-numeric or non-finite cell, or positions that do not increase.
ProfileFile ReadProfileCsv(const std::filesystem::path& path);

/// The profile file text of one period of `profile` (file comment) on M samples,
/// `comment` lines first (each prefixed with "# ").
/// @throws ConfigError for a perfect rail (no period) or M <= 2 k_max.
std::string ProfileCsvText(const unevenness::PeriodicProfile& profile, std::size_t num_samples,
                           const std::vector<std::string>& comment);

}  // namespace railvib::io
