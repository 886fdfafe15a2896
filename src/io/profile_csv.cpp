#include "railvib/io/profile_csv.hpp"

#include <vector>

#include "railvib/core/error.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/toml_archive.hpp"

namespace railvib::io {

ProfileFile ReadProfileCsv(const std::filesystem::path& path) {
  const CsvData csv = ReadCsv(path);
  const std::string src = path.string();
  const bool one = csv.columns == std::vector<std::string>{"x_m", "z_m"};
  const bool two = csv.columns == std::vector<std::string>{"x_m", "z_left_m", "z_right_m"};
  if (!one && !two) {
    std::string got;
    for (const auto& c : csv.columns) got += (got.empty() ? "" : ",") + c;
    throw ConfigError(src + ": header '" + got +
                      "': a profile file has the columns x_m,z_m or x_m,z_left_m,z_right_m (metres)");
  }
  if (csv.rows.size() < 2) throw ConfigError(src + ": a profile needs at least 2 data rows, got " +
                                             std::to_string(csv.rows.size()));
  std::vector<double> x, z;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    x.push_back(csv.Number(r, 0));
    z.push_back(one ? csv.Number(r, 1) : 0.5 * (csv.Number(r, 1) + csv.Number(r, 2)));
    if (r > 0 && !(x[r] > x[r - 1]))
      throw ConfigError(src + ": data row " + std::to_string(r + 1) + ", column 'x_m': " + FormatDouble(x[r]) +
                        " m does not exceed the previous row's " + FormatDouble(x[r - 1]) +
                        " m (positions must increase strictly)");
  }
  return ProfileFile{unevenness::MeasuredProfile(std::move(x), std::move(z)), two, src};
}

std::string ProfileCsvText(const unevenness::PeriodicProfile& profile, std::size_t num_samples,
                           const std::vector<std::string>& comment) {
  if (!(profile.period() > 0.0)) throw ConfigError("profile file: a perfect rail has no profile to write");
  if (num_samples % 2 != 0) throw ConfigError("profile file: the samples per period must be even");
  // x_j = -L/2 + j dx = (j - M/2) dx: the period sampled from x = 0, rotated by M/2.
  const Vec h = profile.SamplePeriod(num_samples);
  const double lp = profile.period(), dx = lp / static_cast<double>(num_samples);
  const std::size_t half = num_samples / 2;
  std::string out;
  for (const auto& c : comment) out += "# " + c + "\n";
  out += "x_m,z_m\n";
  out.reserve(out.size() + (num_samples + 1) * 36);
  for (std::size_t j = 0; j <= num_samples; ++j) {
    const double x = -0.5 * lp + static_cast<double>(j) * dx;
    const double z = h[static_cast<Eigen::Index>((j + half) % num_samples)];
    out += FormatDouble(x);
    out += ',';
    out += FormatDouble(z);
    out += '\n';
  }
  return out;
}

}  // namespace railvib::io
