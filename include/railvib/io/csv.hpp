// Tidy CSV tables: one header row whose column names carry their SI unit
// (e.g. freq_hz, receptance_abs_m_per_N), one row per observation, numbers in
// shortest round-trip form. Files are written atomically (io/atomic_file.hpp).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace railvib::io {

/// A number as CsvTable writes it: shortest round-trip form, integers without ".0".
std::string CsvNumber(double v);
/// A text cell as CsvTable writes it: quoted (with "" for ") if it holds , " or a newline.
std::string CsvText(const std::string& s);

class CsvTable {
 public:
  using Cell = std::variant<double, std::string>;
  explicit CsvTable(std::vector<std::string> columns);

  void AddRow(std::vector<Cell> row);
  std::size_t num_rows() const { return rows_.size(); }
  const std::vector<std::string>& columns() const { return columns_; }

  std::string ToString() const;
  /// @throws std::runtime_error naming the path; NumericalError on a NaN cell.
  void Write(const std::filesystem::path& path) const;

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<Cell>> rows_;
};

/// A numeric table of `num_rows` rows written straight from value(row, column), for
/// large outputs (e.g. the ballast force at every sleeper and every record) that a
/// CsvTable of variant cells would hold twice. Same format and atomic write as
/// CsvTable::Write. @throws NumericalError on a non-finite value (naming its column),
/// std::runtime_error naming the path.
void WriteNumericCsv(const std::filesystem::path& path, const std::vector<std::string>& columns,
                     std::size_t num_rows, const std::function<double(std::size_t, std::size_t)>& value);

/// A CSV file read as text cells: a header row and data rows. Quoted cells
/// ("a,b", "say ""hi""") are unquoted; blank lines and lines starting with '#'
/// are skipped (provenance headers).
struct CsvData {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  std::string source;  ///< file name, for messages

  /// Index of a column. @throws ConfigError naming the file and listing the columns.
  std::size_t Column(const std::string& name) const;
  bool HasColumn(const std::string& name) const;
  /// The cell as a number. @throws ConfigError naming file, line, column and text.
  double Number(std::size_t row, std::size_t column) const;
};

/// @throws ConfigError naming the file and line for malformed input (unbalanced
/// quotes, a row whose width differs from the header).
CsvData ParseCsv(std::string_view text, const std::string& source);
CsvData ReadCsv(const std::filesystem::path& path);

}  // namespace railvib::io
