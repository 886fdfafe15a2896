// Reports of `railvib screen`: the printed table, the JSON summary, the tidy
// CSV files and the plots.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "railvib/io/preset_loader.hpp"
#include "railvib/optimisation/attenuation_fit.hpp"
#include "railvib/screening/receiver_levels.hpp"
#include "railvib/screening/screening.hpp"

namespace railvib::cli {

struct CaseSpec {
  int index = 0;       ///< position in the case list (for --shard)
  std::string vehicle, site;
  double speed = 0.0;  ///< [m/s]
  std::vector<std::string> set_vehicle, set_site;
};

struct PpvStats {
  double mean = 0.0, std_dev = 0.0, p95 = 0.0;  ///< [m/s]
};

struct CaseOutcome {
  CaseSpec spec;
  io::VehicleParams vehicle;
  io::SiteParams site;
  screening::ScreeningResult result;
  std::vector<std::vector<double>> ppv_samples;  ///< per receiver, per realisation
  std::vector<PpvStats> ppv_stats;               ///< per receiver
  std::optional<optimisation::AttenuationFitResult> attenuation_fit;  ///< --fit: power law of PPV (mean) vs d
  std::vector<screening::ReceiverLevels> levels;  ///< per receiver: band-max, dynamic share (issue 13)
};

struct ReportSettings {
  std::string excitation;
  std::uint64_t seed = 1;
  int realisations = 1;
  bool fit = false;  ///< --fit: report the attenuation exponent n per case
  double estimated_memory_bytes = 0.0;  ///< the run's estimate before it started (upper bound) [B]
  double estimated_cpu_seconds = 0.0;   ///< [s]
  screening::BandRange band_range{};  ///< of the band-max columns (--bands)
};

void PrintScreenTable(const std::vector<CaseOutcome>& cases, const ReportSettings& rs, std::ostream& out);
std::string ScreenJson(const std::vector<CaseOutcome>& cases, const ReportSettings& rs);
/// summary.csv, bands.csv, time_histories.csv, spectra.csv, contact_forces.csv,
/// resolved presets, and with `plot` the PNG figures.
void WriteScreenFiles(const std::vector<CaseOutcome>& cases, const ReportSettings& rs, const std::string& dir,
                      bool plot);

}  // namespace railvib::cli
