// Reports of `railvib screen`: the printed table, the JSON summary, the tidy
// CSV files and the plots.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "railvib/io/preset_loader.hpp"
#include "railvib/optimisation/attenuation_fit.hpp"
#include "railvib/screening/receiver_levels.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/study/case_list.hpp"
#include "railvib/study/run_output.hpp"
#include "railvib/study/screen_assessment.hpp"

namespace railvib::study {


struct PpvStats {
  double mean = 0.0, std_dev = 0.0, p95 = 0.0;  ///< [m/s]
};

struct CaseOutcome {
  CaseSpec spec;
  CaseKey key;        ///< the key columns of its rows (run_output.hpp)
  std::string label;  ///< unique among the run's cases: "thalys 150 km/h", "#<case_index>" added if needed
  io::VehicleParams vehicle;
  io::SiteParams site;
  screening::ScreeningResult result;
  std::vector<std::vector<double>> ppv_samples;  ///< per receiver, per realisation
  std::vector<PpvStats> ppv_stats;               ///< per receiver
  std::optional<optimisation::AttenuationFitResult> attenuation_fit;  ///< --fit: power law of PPV (mean) vs d
  std::vector<screening::ReceiverLevels> levels;  ///< per receiver: band-max, dynamic share (issue 13)
  std::vector<std::vector<double>> v_w_samples;   ///< --assess: per receiver, NS 8176 v_w,max per realisation [m/s]
  std::vector<ReceiverAssessment> assessment;     ///< --assess: per receiver (issue 19)
};

struct ReportSettings {
  std::string excitation;
  std::uint64_t seed = 1;
  std::string profile;  ///< --profile FILE, or empty (the site's random profile of `seed`)
  int realisations = 1;
  bool fit = false;  ///< --fit: report the attenuation exponent n per case
  double estimated_memory = 0.0;        ///< the run's estimate before it started (upper bound) [B]
  double estimated_cpu_time = 0.0;      ///< [s]
  screening::BandRange band_range{};  ///< of the band-max columns (--bands)
  const AssessmentPlan* assessment = nullptr;  ///< --assess, or nullptr
  /// The run's numerical settings, written as screening_settings.toml (a preset of kind
  /// "screening" that --screening reads back); nullptr: not written.
  const screening::ScreeningSettings* screening_settings = nullptr;
};

void PrintScreenTable(const std::vector<CaseOutcome>& cases, const ReportSettings& rs, std::ostream& out);
std::string ScreenJson(const std::vector<CaseOutcome>& cases, const ReportSettings& rs);
/// Unique labels for the cases: "<vehicle> <speed> km/h", with " #<case_index>" where two
/// cases would otherwise share one (e.g. rows that differ only in overrides).
void LabelCases(std::vector<CaseOutcome>& cases);

/// summary.csv, bands.csv, time_histories.csv, ground_spectra.csv (run_output.hpp),
/// track_spectra.csv, contact_forces.csv, attenuation_fit.csv (--fit), the resolved
/// presets (overrides applied, the name marked as modified), and with `plot` the PNG
/// figures.
void WriteScreenFiles(const std::vector<CaseOutcome>& cases, const ReportSettings& rs, const std::string& dir,
                      bool plot);
/// The CSV files of WriteScreenFiles as (file name, text), in the order written:
/// summary.csv, bands.csv, time_histories.csv, ground_spectra.csv, track_spectra.csv,
/// contact_forces.csv, with rs.fit attenuation_fit.csv and with --assess assessment.csv (the Python module's
/// ScreenResult.to_records() reads these, so its rows are the CLI's).
std::vector<std::pair<std::string, std::string>> ScreenCsvFiles(const std::vector<CaseOutcome>& cases,
                                                                const ReportSettings& rs);

}  // namespace railvib::study
