// The one output format of `railvib screen` and `railvib verify` (issue 14; the
// schemas are in docs/output-formats.md, version kSchemaVersion):
//  - every CSV row and every JSON case starts with the case key: case_index, vehicle,
//    site, overrides, excitation, seed, profile, speed_m_per_s, speed_kmh (seed empty
//    unless the excitation is full with the site's random profile; profile the file of
//    a measured one, else empty);
//  - then `path` (screening, screening_section, time_domain) and distance_m where they
//    apply: tidy long tables, one observation per row, that concatenate across runs;
//  - summary.csv: the indicators per path and receiver; bands.csv: one-third octave
//    bands with nominal, lower and upper frequency, rms and level in dB re 1e-9 m/s,
//    the level an empty cell where the band is not resolved (no energy, or below
//    screening::kBandResolutionFraction of the receiver's PPV); time_histories.csv and
//    ground_spectra.csv: the records;
//  - SI units in every column (PPV/N in m/s/N); the printed tables of both commands
//    use the same columns and units (mm/s, um/s/kN, VdB), from IndicatorHeader/Row.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "railvib/core/bands.hpp"
#include "railvib/core/indicators.hpp"
#include "railvib/core/types.hpp"
#include "railvib/io/json.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/screening/receiver_levels.hpp"

namespace railvib::study {

/// The version of the output format (docs/output-formats.md); in every JSON document and
/// in manifest.json.
inline constexpr int kSchemaVersion = 1;

inline constexpr const char* kPathScreening = "screening";                 ///< infinite track
inline constexpr const char* kPathScreeningSection = "screening_section";  ///< dynamic loads on verify's section
inline constexpr const char* kPathTimeDomain = "time_domain";              ///< verify's run

/// What identifies a case in every row and JSON case.
struct CaseKey {
  int case_index = 0;
  std::string vehicle, site;
  std::string overrides;   ///< "vehicle:key=value;site:key=value", empty if none
  std::string excitation;  ///< axle-loads | smooth | full
  std::optional<std::uint64_t> seed;  ///< the random profile's seed (excitation full, no --profile)
  std::string profile;     ///< the measured profile's file (excitation full with --profile)
  double speed = 0.0;      ///< [m/s]
};

/// The overrides of a case as the case list writes them: "vehicle:k=v;site:k=v".
std::string OverridesText(const std::vector<std::string>& set_vehicle, const std::vector<std::string>& set_site);

/// The key columns followed by `more`.
std::vector<std::string> KeyColumns(const std::vector<std::string>& more = {});
/// The key's cells as CSV text, comma-terminated (the prefix of a row).
std::string KeyPrefix(const CaseKey& key);
/// The key fields into the JSON object being written.
void KeyJson(io::JsonWriter& j, const CaseKey& key);

/// One receiver of one path, as summary.csv, bands.csv, the records and the JSON take it.
struct ReceiverOutput {
  std::string path;
  double distance = 0.0;                          ///< [m]
  double axle_load = 0.0;                         ///< N [N]
  indicators::VibrationIndicators indicators{};
  double ppv_per_axle_load = 0.0;                 ///< [m/s/N]
  const std::vector<bands::ThirdOctaveBand>* bands = nullptr;
  Vec band_rms;                                   ///< [m/s], one per band
  int realisations = 1;                           ///< PPV statistics over this many seeds
  double ppv_mean = 0.0, ppv_std = 0.0, ppv_p95 = 0.0;  ///< [m/s]
  const Vec* velocity = nullptr;                  ///< v_z(t0 + i dt) [m/s]
  double t0 = 0.0, dt = 0.0;                      ///< [s]
  const CVec* spectrum = nullptr;                 ///< V(k df) [m/s/Hz]
  double df = 0.0;                                ///< [Hz]
  /// Band max and dynamic share (screen; issue 13), or nullptr: empty cells, JSON null.
  const screening::ReceiverLevels* levels = nullptr;
  screening::BandRange band_range{};              ///< of the band max [Hz]
};

/// The tidy tables of a run: rows are added per receiver, files written at the end.
class RunTables {
 public:
  RunTables();
  /// Adds the receiver's rows to summary, bands and, with records, time histories and
  /// ground spectra. @throws NumericalError on a non-finite value.
  void Add(const CaseKey& key, const ReceiverOutput& r, bool records = true);
  /// summary.csv, bands.csv, time_histories.csv, ground_spectra.csv.
  void Write(const std::filesystem::path& dir) const;
  /// The files Write() writes, as (file name, CSV text), in that order (the Python
  /// module's to_records() reads them).
  std::vector<std::pair<std::string, std::string>> Files() const;
  /// Bytes a record row takes in memory and on disk (for the run estimates) [B].
  static constexpr double kBytesPerRecordRow = 160.0;

 private:
  std::string summary_, bands_, histories_, spectra_;
};

/// The receiver object of the JSON reports.
void ReceiverJson(io::JsonWriter& j, const ReceiverOutput& r);

/// The printed table of both commands: header and rows with PPV [mm/s], PPV/N
/// [um/s/kN], rms [mm/s], L_v [VdB], KB_Fmax [mm/s], the band max [dB re 1e-9 m/s] at
/// its centre [Hz] and the dynamic share [%] ("-" where a path has none); `label`
/// heads the first column.
std::string IndicatorHeader(const std::string& label);
std::string IndicatorRow(const std::string& label, const ReceiverOutput& r);
/// PPV/N [m/s/N] in the printed tables' unit, um/s/kN.
double PpvPerNPrinted(double m_per_s_per_n);

/// The resolved presets of a case, written into `dir` once per distinct preset and
/// overrides (`written` remembers them): vehicle_<name>.toml and site_<name>.toml, or for
/// a preset with overrides vehicle_<name>_case<i>.toml (site_...) whose name is marked
/// "<name> (modified)" and whose header lists the overrides. Returns nothing; throws as
/// io::WriteFileAtomic.
void WriteResolvedPresets(const std::filesystem::path& dir, const std::string& command, int case_index,
                          const io::VehicleParams& vehicle, const std::vector<std::string>& set_vehicle,
                          const io::SiteParams& site, const std::vector<std::string>& set_site,
                          std::set<std::string>& written);

/// The run's numerical settings as presets that read back as given: screening_settings.toml
/// (kind "screening", for --screening) and, for `verify`, verification_settings.toml (kind
/// "verification", for --verification), each with a header naming the command.
void WriteResolvedSettings(const std::filesystem::path& dir, const std::string& command,
                           const screening::ScreeningSettings& screening,
                           const comparison::VerificationSettings* verification = nullptr);

/// A band's level in dB re 1e-9 m/s, or nullopt for a band that is not resolved: without
/// energy, or below kBandResolutionFraction of the receiver's PPV (screening::BandResolved).
std::optional<double> BandLevelDb(double rms, double ppv);
/// The receiver's band maximum in dB re 1e-9 m/s, or nullopt where it is below the
/// screening's resolution (screening::ReceiverLevels::band_max_resolved) or zero.
std::optional<double> BandMaxLevelDb(const screening::ReceiverLevels& lv);

}  // namespace railvib::study
