// The validation suite (issue 7; STYLE.md section 7): the layer `validation`, the
// studies behind `railvib validate`. A case lives in validation/<case_id>/ with
// case.toml (its inputs, and `runner`, the function below that computes it) and
// expected.toml (a [[check]] per quantity: metric, kind, bounds or a pinned value with
// a tolerance, reason). A runner computes named metrics, figures and CSVs into a
// CaseContext; report.hpp compares the metrics with the checks and writes report.md.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "railvib/core/format.hpp"
#include "railvib/io/csv.hpp"
#include "railvib/io/plot.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/io/toml_table.hpp"

namespace railvib::validation {

struct Metric {
  std::string name;
  double value{};
  std::string unit;
  std::string meaning;
};

class CaseContext {
 public:
  CaseContext(std::string id, std::filesystem::path case_dir, std::filesystem::path out_dir,
              io::TomlTable config, bool quick);

  const std::string& id() const { return id_; }
  const io::TomlTable& config() const { return config_; }
  bool quick() const { return quick_; }
  const std::filesystem::path& case_dir() const { return case_dir_; }
  const std::filesystem::path& out_dir() const { return out_dir_; }

  /// A case.toml key, taken from [quick_overrides] when --quick and present there.
  double Number(const std::string& key, double d) const;
  std::vector<double> Numbers(const std::string& key, const std::vector<double>& d) const;
  std::vector<std::string> Strings(const std::string& key, const std::vector<std::string>& d) const;
  std::string String(const std::string& key, const std::string& d) const;

  void AddMetric(const std::string& name, double value, const std::string& unit, const std::string& meaning = {});
  /// A markdown paragraph for the report's "Notes" section.
  void Note(const std::string& text);
  /// Renders a figure to out_dir/<file>; a gnuplot failure becomes a note, not an error.
  void Plot(const io::Figure& figure, const std::string& file, const std::string& caption);
  void Csv(const io::CsvTable& table, const std::string& file, const std::string& caption);
  /// Loads a preset, writes its resolved TOML to out_dir/presets/ and remembers it.
  io::VehicleParams Vehicle(const std::string& name);
  io::SiteParams Site(const std::string& name);

  const std::vector<Metric>& metrics() const { return metrics_; }
  const std::vector<std::string>& notes() const { return notes_; }
  const std::vector<std::pair<std::string, std::string>>& figures() const { return figures_; }
  const std::vector<std::pair<std::string, std::string>>& csvs() const { return csvs_; }
  const std::vector<std::pair<std::string, std::string>>& presets() const { return presets_; }

 private:
  std::string id_;
  std::filesystem::path case_dir_, out_dir_;
  io::TomlTable config_;
  bool quick_;
  std::vector<Metric> metrics_;
  std::vector<std::string> notes_;
  std::vector<std::pair<std::string, std::string>> figures_, csvs_, presets_;
};

using Runner = std::function<void(CaseContext&)>;

/// The runner named by case.toml's `runner`. @throws ConfigError listing the names.
Runner FindRunner(const std::string& name);

// Runners (vehicle_cases.cpp, ground_cases.cpp, oracle_cases.cpp).
void RunModes(CaseContext& c);          // Table 2
void RunReceptance(CaseContext& c);     // Figs. 5-6
void RunDeflection(CaseContext& c);     // Fig. 8
void RunGround(CaseContext& c);         // Figs. 9-10
void RunPpvDistance(CaseContext& c);    // Figs. 11-12
void RunPpvSpeed(CaseContext& c);       // Fig. 13
void RunVerification(CaseContext& c);   // screening vs time domain
void RunOracles(CaseContext& c);        // closed forms

}  // namespace railvib::validation
