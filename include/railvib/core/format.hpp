// Numbers as text: the one place railvib turns a double into characters, for CSV and
// JSON (shortest round trip), TOML (the same, kept a float), messages (six significant
// digits, as an ostream prints) and tables (a printf format). Pure functions, no I/O.
#pragma once

#include <string>
#include <vector>

namespace railvib {

/// The shortest text that reads back to exactly `v` (std::to_chars, round trip):
/// 1 -> "1", 0.1 -> "0.1", 1e300 -> "1e+300", -0 -> "-0"; "inf", "-inf", "nan" as
/// to_chars writes them. CSV cells and JSON numbers.
std::string ShortestNumber(double v);

/// ShortestNumber, with ".0" added where it has neither a point, an exponent nor a
/// letter of inf/nan (1 -> "1.0"), so that TOML reads it back as a float.
std::string ShortestFloatNumber(double v);

/// `v` as an ostream prints it by default: six significant digits, printf's "%g"
/// (0.1 -> "0.1", 1.0/3 -> "0.333333", 1e7 -> "1e+07"). Values in messages.
std::string GeneralNumber(double v);

/// `v` through one printf conversion, e.g. FormatNumber("%.2f", 3.14159) == "3.14"
/// (tables, report text); however long the result. @pre `format` converts one double.
std::string FormatNumber(const char* format, double v);

/// The items of `s` between the separators `sep`, empty items left out ("a,,b" -> a, b).
std::vector<std::string> SplitNonEmpty(const std::string& s, char sep);

}  // namespace railvib
