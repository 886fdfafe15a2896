#include "railvib/io/csv.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/io/toml_archive.hpp"

namespace railvib::io {

CsvTable::CsvTable(std::vector<std::string> columns) : columns_(std::move(columns)) {}

void CsvTable::AddRow(std::vector<Cell> row) {
  RAILVIB_DEMAND(row.size() == columns_.size(), "CSV row width differs from its header");
  for (std::size_t i = 0; i < row.size(); ++i)
    if (const double* d = std::get_if<double>(&row[i]); d && !std::isfinite(*d))
      throw NumericalError("non-finite value in output column '" + columns_[i] + "'");
  rows_.push_back(std::move(row));
}

// Shortest round-trip form, integers without a trailing ".0".
std::string CsvNumber(double v) { return ShortestNumber(v); }

std::string CsvText(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string CsvTable::ToString() const {
  std::ostringstream out;
  for (std::size_t i = 0; i < columns_.size(); ++i) out << (i ? "," : "") << columns_[i];
  out << "\n";
  for (const auto& row : rows_) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) out << ",";
      if (const double* d = std::get_if<double>(&row[i])) {
        out << CsvNumber(*d);
      } else {
        out << CsvText(std::get<std::string>(row[i]));
      }
    }
    out << "\n";
  }
  return out.str();
}

void CsvTable::Write(const std::filesystem::path& path) const { WriteFileAtomic(path, ToString()); }

void WriteNumericCsv(const std::filesystem::path& path, const std::vector<std::string>& columns,
                     std::size_t num_rows, const std::function<double(std::size_t, std::size_t)>& value) {
  std::string out;
  for (std::size_t j = 0; j < columns.size(); ++j) (out += j ? "," : "") += columns[j];
  out += "\n";
  out.reserve(out.size() + num_rows * columns.size() * 14);
  for (std::size_t i = 0; i < num_rows; ++i) {
    for (std::size_t j = 0; j < columns.size(); ++j) {
      const double v = value(i, j);
      if (!std::isfinite(v)) throw NumericalError("non-finite value in output column '" + columns[j] + "'");
      (out += j ? "," : "") += CsvNumber(v);
    }
    out += '\n';
  }
  WriteFileAtomic(path, out);
}

std::size_t CsvData::Column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  std::string list;
  for (const auto& c : columns) list += (list.empty() ? "" : ", ") + c;
  throw ConfigError(source + ": no column '" + name + "' (columns: " + list + ")");
}

bool CsvData::HasColumn(const std::string& name) const {
  return std::find(columns.begin(), columns.end(), name) != columns.end();
}

double CsvData::Number(std::size_t row, std::size_t column) const {
  const std::string& text = rows.at(row).at(column);
  const std::optional<double> v = ParseFiniteDouble(text);
  if (!v)
    throw ConfigError(source + ": data row " + std::to_string(row + 1) + ", column '" + columns.at(column) +
                      "': '" + text + "' is not a finite number");
  return *v;
}

CsvData ParseCsv(std::string_view text, const std::string& source) {
  CsvData out;
  out.source = source;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  bool header_done = false;
  while (pos < text.size()) {
    // Read one logical record (quoted fields may hold newlines).
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false, any = false;
    const std::size_t start_line = line_no + 1;
    for (; pos < text.size(); ++pos) {
      const char ch = text[pos];
      if (quoted) {
        if (ch == '"') {
          if (pos + 1 < text.size() && text[pos + 1] == '"') {
            cell += '"';
            ++pos;
          } else {
            quoted = false;
          }
        } else {
          if (ch == '\n') ++line_no;
          cell += ch;
        }
        continue;
      }
      if (ch == '"' && cell.empty()) {
        quoted = true;
        any = true;
      } else if (ch == ',') {
        cells.push_back(cell);
        cell.clear();
        any = true;
      } else if (ch == '\n') {
        ++line_no;
        ++pos;
        break;
      } else if (ch != '\r') {
        cell += ch;
        any = true;
      }
    }
    if (quoted) throw ConfigError(source + ":" + std::to_string(start_line) + ": unbalanced quote");
    if (!any && cell.empty()) continue;  // blank line
    cells.push_back(cell);
    if (!cells.empty() && !cells[0].empty() && cells[0][0] == '#' && cells.size() >= 1) continue;
    for (auto& c : cells) {  // trim spaces
      while (!c.empty() && c.front() == ' ') c.erase(c.begin());
      while (!c.empty() && c.back() == ' ') c.pop_back();
    }
    if (!header_done) {
      out.columns = cells;
      header_done = true;
      continue;
    }
    if (cells.size() != out.columns.size())
      throw ConfigError(source + ":" + std::to_string(start_line) + ": " + std::to_string(cells.size()) +
                        " cells but the header has " + std::to_string(out.columns.size()) + " columns");
    out.rows.push_back(std::move(cells));
  }
  if (!header_done) throw ConfigError(source + ": empty CSV file (no header row)");
  return out;
}

CsvData ReadCsv(const std::filesystem::path& path) { return ParseCsv(ReadTextFile(path), path.string()); }

}  // namespace railvib::io
