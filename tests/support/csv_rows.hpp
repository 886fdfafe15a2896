// The rows of a CSV file as the CLI tests read them: cells split at commas outside quotes,
// each data row a map from the header's column names to its cells (text as written).
#pragma once

#include <catch2/catch.hpp>

#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace railvib::test {

inline std::vector<std::string> SplitLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) {
      out.push_back(cell);
      cell.clear();
    } else {
      cell += c;
    }
  }
  out.push_back(cell);
  return out;
}

// The rows of a CSV text as maps column -> cell.
inline std::vector<std::map<std::string, std::string>> Rows(const std::string& text) {
  std::stringstream ss(text);
  std::string line;
  std::getline(ss, line);
  const auto header = SplitLine(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(ss, line)) {
    if (line.empty()) continue;
    const auto cells = SplitLine(line);
    REQUIRE(cells.size() == header.size());
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

}  // namespace railvib::test
