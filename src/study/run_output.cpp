#include "railvib/study/run_output.hpp"

#include <cmath>
#include <cstdio>

#include "railvib/core/error.hpp"
#include "railvib/core/units.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/csv.hpp"

namespace railvib::study {

namespace {

std::string Cell(double v, const char* column) {
  if (!std::isfinite(v)) throw NumericalError(std::string("non-finite value in output column '") + column + "'");
  return io::CsvNumber(v);
}

std::string Header(const std::vector<std::string>& columns) {
  std::string s;
  for (const auto& c : columns) (s += s.empty() ? "" : ",") += c;
  return s + "\n";
}

const std::vector<std::string> kSummaryColumns{
    "path", "distance_m", "axle_load_N", "ppv_m_per_s", "ppv_per_axle_load_m_per_s_per_N", "rms_m_per_s",
    "max_running_rms_m_per_s", "vdb", "kb_fmax_m_per_s", "realisations", "ppv_mean_m_per_s", "ppv_std_m_per_s",
    "ppv_p95_m_per_s", "band_range_lowest_hz", "band_range_highest_hz", "band_max_pass_by_rms_m_per_s",
    "band_max_level_db_re_1e-9_m_per_s", "band_max_centre_hz", "dynamic_share_fraction",
    "dynamic_to_axle_load_rms_ratio"};
const std::vector<std::string> kBandColumns{"path", "distance_m", "band_nominal_hz", "band_lower_hz", "band_upper_hz",
                                            "rms_m_per_s", "level_db_re_1e-9_m_per_s", "pass_by_rms_m_per_s",
                                            "pass_by_level_db_re_1e-9_m_per_s"};
const std::vector<std::string> kHistoryColumns{"path", "distance_m", "time_s", "velocity_m_per_s"};
const std::vector<std::string> kSpectrumColumns{"path", "distance_m", "freq_hz", "velocity_spectrum_abs_m_per_s_per_hz"};

// The band max and dynamic share cells of summary.csv: empty without levels, the
// level empty for a range without energy, the share empty for the axle-loads excitation.
std::string LevelCells(const ReceiverOutput& r) {
  if (r.levels == nullptr) return ",,,,,,";
  const auto& lv = *r.levels;
  const auto level = BandMaxLevelDb(lv);
  std::string s = Cell(r.band_range.lowest, "band_range_lowest_hz") + "," +
                  Cell(r.band_range.highest, "band_range_highest_hz") + "," +
                  (level ? Cell(lv.band_max, "band_max_pass_by_rms_m_per_s") : std::string()) + "," +
                  (level ? Cell(*level, "band_max_level_db_re_1e-9_m_per_s") : std::string()) + "," +
                  (level ? Cell(lv.band_max_frequency, "band_max_centre_hz") : std::string()) + ",";
  if (lv.has_dynamic_share)
    s += Cell(lv.dynamic_fraction, "dynamic_share_fraction") + "," +
         Cell(lv.dynamic_rms_ratio, "dynamic_to_axle_load_rms_ratio");
  else
    s += ",";
  return s;
}

}  // namespace

std::string OverridesText(const std::vector<std::string>& set_vehicle, const std::vector<std::string>& set_site) {
  std::string s;
  for (const auto& v : set_vehicle) (s += s.empty() ? "" : ";") += "vehicle:" + v;
  for (const auto& v : set_site) (s += s.empty() ? "" : ";") += "site:" + v;
  return s;
}

std::vector<std::string> KeyColumns(const std::vector<std::string>& more) {
  std::vector<std::string> c{"case_index", "vehicle",       "site",         "overrides", "excitation",
                             "seed",       "profile",       "speed_m_per_s", "speed_kmh"};
  c.insert(c.end(), more.begin(), more.end());
  return c;
}

std::string KeyPrefix(const CaseKey& k) {
  std::string s = std::to_string(k.case_index) + "," + io::CsvText(k.vehicle) + "," + io::CsvText(k.site) + "," +
                  io::CsvText(k.overrides) + "," + io::CsvText(k.excitation) + ",";
  s += k.seed ? std::to_string(*k.seed) : std::string();
  s += "," + io::CsvText(k.profile) + "," + Cell(k.speed, "speed_m_per_s") + "," +
       Cell(units::MpsToKmh(k.speed), "speed_kmh") + ",";
  return s;
}

void KeyJson(io::JsonWriter& j, const CaseKey& k) {
  j.Key("case_index").Integer(k.case_index).Field("vehicle", k.vehicle).Field("site", k.site);
  j.Field("overrides", k.overrides).Field("excitation", k.excitation);
  if (k.seed) j.Key("seed").Integer(static_cast<long long>(*k.seed));
  else j.Key("seed").Null();
  if (k.profile.empty()) j.Key("profile").Null();
  else j.Field("profile", k.profile);
  j.Field("speed_m_per_s", k.speed).Field("speed_kmh", units::MpsToKmh(k.speed));
}

RunTables::RunTables()
    : summary_(Header(KeyColumns(kSummaryColumns))),
      bands_(Header(KeyColumns(kBandColumns))),
      histories_(Header(KeyColumns(kHistoryColumns))),
      spectra_(Header(KeyColumns(kSpectrumColumns))) {}

std::optional<double> BandMaxLevelDb(const screening::ReceiverLevels& lv) {
  if (!lv.band_max_resolved) return std::nullopt;
  return units::Decibel(lv.band_max, units::kVelocityRefIso1683);
}

namespace {
// Band b's pass-by rms sqrt(E_b / T_p) (screening/receiver_levels.hpp), where the receiver
// has levels (screen). Unlike the record rms it does not fall as a farther receiver
// lengthens the record, but for the approach and departure the longer record also holds
// (docs/output-formats.md, bands.csv).
std::optional<double> PassByRms(const ReceiverOutput& r, std::size_t band) {
  if (r.levels == nullptr || static_cast<Eigen::Index>(band) >= r.levels->band_pass_by_rms.size()) return std::nullopt;
  return r.levels->band_pass_by_rms(static_cast<Eigen::Index>(band));
}

// Its level [dB re 1e-9 m/s], where the band is resolved (`level`, the record's, is given).
std::optional<double> PassByLevelDb(const std::optional<double>& pass_by, const std::optional<double>& level) {
  if (!pass_by || !level) return std::nullopt;
  return units::Decibel(*pass_by, units::kVelocityRefIso1683);
}
}  // namespace

std::optional<double> BandLevelDb(double rms, double ppv) {
  if (!screening::BandResolved(rms, ppv)) return std::nullopt;
  return units::Decibel(rms, units::kVelocityRefIso1683);
}

void RunTables::Add(const CaseKey& key, const ReceiverOutput& r, bool records) {
  const std::string prefix = KeyPrefix(key) + io::CsvText(r.path) + "," + Cell(r.distance, "distance_m") + ",";
  const auto& in = r.indicators;
  summary_ += prefix + Cell(r.axle_load, "axle_load_N") + "," + Cell(in.ppv, "ppv_m_per_s") + "," +
              Cell(r.ppv_per_axle_load, "ppv_per_axle_load_m_per_s_per_N") + "," + Cell(in.rms, "rms_m_per_s") + "," +
              Cell(in.max_running_rms, "max_running_rms_m_per_s") + "," + Cell(in.vdb, "vdb") + "," +
              Cell(in.kb_fmax, "kb_fmax_m_per_s") + "," + std::to_string(r.realisations) + "," +
              Cell(r.ppv_mean, "ppv_mean_m_per_s") + "," + Cell(r.ppv_std, "ppv_std_m_per_s") + "," +
              Cell(r.ppv_p95, "ppv_p95_m_per_s") + "," + LevelCells(r) + "\n";
  if (r.bands != nullptr)
    for (std::size_t b = 0; b < r.bands->size(); ++b) {
      const auto& band = (*r.bands)[b];
      const double rms = r.band_rms(static_cast<Eigen::Index>(b));
      const auto level = BandLevelDb(rms, in.ppv);
      const auto pass_by = PassByRms(r, b);
      const auto pass_by_level = PassByLevelDb(pass_by, level);
      bands_ += prefix + Cell(band.nominal, "band_nominal_hz") + "," + Cell(band.lower, "band_lower_hz") + "," +
                Cell(band.upper, "band_upper_hz") + "," + Cell(rms, "rms_m_per_s") + "," +
                (level ? Cell(*level, "level_db_re_1e-9_m_per_s") : std::string()) + "," +
                (pass_by ? Cell(*pass_by, "pass_by_rms_m_per_s") : std::string()) + "," +
                (pass_by_level ? Cell(*pass_by_level, "pass_by_level_db_re_1e-9_m_per_s") : std::string()) + "\n";
    }
  if (!records) return;
  if (r.velocity != nullptr)
    for (Eigen::Index i = 0; i < r.velocity->size(); ++i)
      histories_ += prefix + Cell(r.t0 + static_cast<double>(i) * r.dt, "time_s") + "," +
                    Cell((*r.velocity)(i), "velocity_m_per_s") + "\n";
  if (r.spectrum != nullptr)
    for (Eigen::Index k = 0; k < r.spectrum->size(); ++k)
      spectra_ += prefix + Cell(static_cast<double>(k) * r.df, "freq_hz") + "," +
                  Cell(std::abs((*r.spectrum)(k)), "velocity_spectrum_abs_m_per_s_per_hz") + "\n";
}

std::vector<std::pair<std::string, std::string>> RunTables::Files() const {
  return {{"summary.csv", summary_},
          {"bands.csv", bands_},
          {"time_histories.csv", histories_},
          {"ground_spectra.csv", spectra_}};
}

void RunTables::Write(const std::filesystem::path& dir) const {
  for (const auto& [name, text] : Files()) io::WriteFileAtomic(dir / name, text);
}

void ReceiverJson(io::JsonWriter& j, const ReceiverOutput& r) {
  j.BeginObject()
      .Field("path", r.path)
      .Field("distance_m", r.distance)
      .Field("axle_load_N", r.axle_load)
      .Field("ppv_m_per_s", r.indicators.ppv)
      .Field("ppv_per_axle_load_m_per_s_per_N", r.ppv_per_axle_load)
      .Field("rms_m_per_s", r.indicators.rms)
      .Field("max_running_rms_m_per_s", r.indicators.max_running_rms)
      .Field("vdb", r.indicators.vdb)
      .Field("kb_fmax_m_per_s", r.indicators.kb_fmax);
  j.Key("realisations").Integer(r.realisations);
  if (r.realisations > 1)
    j.Field("ppv_mean_m_per_s", r.ppv_mean).Field("ppv_std_m_per_s", r.ppv_std).Field("ppv_p95_m_per_s", r.ppv_p95);
  if (r.levels != nullptr) {
    const auto& lv = *r.levels;
    j.Field("band_range_lowest_hz", r.band_range.lowest).Field("band_range_highest_hz", r.band_range.highest);
    // Null where the band maximum is below the screening's resolution (receiver_levels.hpp).
    if (const auto level = BandMaxLevelDb(lv))
      j.Field("band_max_pass_by_rms_m_per_s", lv.band_max)
          .Field("band_max_level_db_re_1e-9_m_per_s", *level)
          .Field("band_max_centre_hz", lv.band_max_frequency);
    else
      j.Key("band_max_pass_by_rms_m_per_s").Null().Key("band_max_level_db_re_1e-9_m_per_s").Null()
          .Key("band_max_centre_hz").Null();
    j.Field("passage_time_s", lv.passage_time).FieldBool("has_dynamic_share", lv.has_dynamic_share);
    if (lv.has_dynamic_share)
      j.Field("dynamic_share_fraction", lv.dynamic_fraction)
          .Field("dynamic_to_axle_load_rms_ratio", lv.dynamic_rms_ratio);
    else
      j.Key("dynamic_share_fraction").Null().Key("dynamic_to_axle_load_rms_ratio").Null();
  }
  j.Key("third_octave_bands").BeginArray();
  if (r.bands != nullptr)
    for (std::size_t b = 0; b < r.bands->size(); ++b) {
      const auto& band = (*r.bands)[b];
      const double rms = r.band_rms(static_cast<Eigen::Index>(b));
      j.BeginObject()
          .Field("nominal_hz", band.nominal)
          .Field("lower_hz", band.lower)
          .Field("upper_hz", band.upper)
          .Field("rms_m_per_s", rms);
      const auto level = BandLevelDb(rms, r.indicators.ppv);
      if (level) j.Field("level_db_re_1e-9_m_per_s", *level);
      else j.Key("level_db_re_1e-9_m_per_s").Null();
      const auto pass_by = PassByRms(r, b);
      if (pass_by) j.Field("pass_by_rms_m_per_s", *pass_by);
      else j.Key("pass_by_rms_m_per_s").Null();
      if (const auto pass_by_level = PassByLevelDb(pass_by, level))
        j.Field("pass_by_level_db_re_1e-9_m_per_s", *pass_by_level);
      else j.Key("pass_by_level_db_re_1e-9_m_per_s").Null();
      j.EndObject();
    }
  j.EndArray().EndObject();
}

namespace {
template <class P>
void WritePreset(const std::filesystem::path& dir, const std::string& command, const char* kind, int case_index,
                 P preset, const std::vector<std::string>& overrides, std::set<std::string>& written) {
  std::string key = std::string(kind) + ":" + preset.name;
  for (const auto& o : overrides) key += "|" + o;
  if (!written.insert(key).second) return;
  std::string file = std::string(kind) + "_" + preset.name;
  std::string header = "resolved " + std::string(kind) + " preset used by railvib " + command;
  if (!overrides.empty()) {
    file += "_case" + std::to_string(case_index);
    header += " for case " + std::to_string(case_index) + ": '" + preset.name + "' with the overrides";
    for (const auto& o : overrides) header += "\n  " + o;
    preset.name += " (modified)";
  }
  io::WriteFileAtomic(dir / (file + ".toml"), io::ToToml(preset, header));
}
}  // namespace

void WriteResolvedPresets(const std::filesystem::path& dir, const std::string& command, int case_index,
                          const io::VehicleParams& vehicle, const std::vector<std::string>& set_vehicle,
                          const io::SiteParams& site, const std::vector<std::string>& set_site,
                          std::set<std::string>& written) {
  WritePreset(dir, command, "vehicle", case_index, vehicle, set_vehicle, written);
  WritePreset(dir, command, "site", case_index, site, set_site, written);
}

void WriteResolvedSettings(const std::filesystem::path& dir, const std::string& command,
                           const screening::ScreeningSettings& screening,
                           const comparison::VerificationSettings* verification) {
  const std::string run = "numerical settings of this railvib " + command + " run";
  io::WriteFileAtomic(dir / "screening_settings.toml",
                      io::ToToml(screening, "The screening's " + run + " (read back with --screening FILE)"));
  if (verification)
    io::WriteFileAtomic(dir / "verification_settings.toml",
                        io::ToToml(*verification, "The time domain's " + run + " (read back with --verification FILE)"));
}

double PpvPerNPrinted(double m_per_s_per_n) { return m_per_s_per_n * 1e6 * 1e3; }  // (um/s) / kN

std::string IndicatorHeader(const std::string& label) {
  char head[320];
  std::snprintf(head, sizeof head, "%-22s %8s %11s %15s %10s %9s %13s %17s %10s", label.c_str(), "d [m]",
                "PPV [mm/s]", "PPV/N [um/s/kN]", "rms [mm/s]", "L_v [VdB]", "KB_Fmax [mm/s]", "band max [dB] @Hz",
                "dyn. share");
  return head;
}

std::string IndicatorRow(const std::string& label, const ReceiverOutput& r) {
  char line[256];
  std::snprintf(line, sizeof line, "%-22s %8.1f %11.4f %15.4f %10.4f %9.1f %13.4f", label.c_str(), r.distance,
                units::MpsToMmps(r.indicators.ppv), PpvPerNPrinted(r.ppv_per_axle_load),
                units::MpsToMmps(r.indicators.rms), r.indicators.vdb, units::MpsToMmps(r.indicators.kb_fmax));
  std::string row = line;
  const auto level = r.levels ? BandMaxLevelDb(*r.levels) : std::nullopt;
  if (level) std::snprintf(line, sizeof line, " %11.1f @%-4g", *level, r.levels->band_max_frequency);
  else std::snprintf(line, sizeof line, " %17s", "-");
  row += line;
  const std::string share = r.levels && r.levels->has_dynamic_share
                                ? std::to_string(static_cast<int>(std::lround(100.0 * r.levels->dynamic_fraction))) + "%"
                                : "-";
  std::snprintf(line, sizeof line, " %10s", share.c_str());
  return row + line;
}

}  // namespace railvib::study
