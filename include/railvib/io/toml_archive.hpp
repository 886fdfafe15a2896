// TOML archives for the Serialize() visitors of the parameter structs.
//
//  - TomlReader: strict reading. A missing key, an unknown key (with a "did you
//    mean" hint), a wrong type or an empty choice is a ConfigError that names
//    the file, the line, the key path, the value and what is expected.
//  - TomlWriter: writes the resolved parameters back as TOML, each key with
//    its doc as a comment (the resolved preset in reports; `tune` output).
//  - DumpArchive: one row per key with its unit (from the key's suffix), its
//    allowed range, its value and its meaning (`railvib preset dump`).
// toml++ stays inside src/io: this header only forward-declares its nodes.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "railvib/core/archive.hpp"

namespace railvib::io {

/// The parsed TOML document, opaque outside src/io.
class TomlDocument {
 public:
  /// Parses text; `source` names it in errors (a path or "built-in preset 'x'").
  /// @throws ConfigError with the parser's line and column.
  TomlDocument(std::string_view text, std::string source);
  ~TomlDocument();
  TomlDocument(TomlDocument&&) noexcept;
  TomlDocument& operator=(TomlDocument&&) noexcept;

  /// Applies an override "a.b[2].c=value" (value in TOML syntax; a bare word is
  /// taken as a string). The key path must already exist in the document, so a
  /// typo fails here. @throws ConfigError with the reason only (the key, the value,
  /// the allowed range); the caller names the override and the preset.
  void Set(std::string_view assignment);

  const std::string& source() const;
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

class TomlReader {
 public:
  explicit TomlReader(TomlDocument& doc);
  ~TomlReader();

  void Value(std::string_view key, double& v, const Bound& b, std::string_view doc);
  void Value(std::string_view key, int& v, const Bound& b, std::string_view doc);
  void Value(std::string_view key, bool& v, std::string_view doc);
  void Text(std::string_view key, std::string& v, std::string_view doc);
  void Choice(std::string_view key, std::string& v, const std::vector<std::string>& allowed,
              std::string_view doc);
  void Values(std::string_view key, std::vector<double>& v, const Bound& b, std::string_view doc);
  void OptionalValue(std::string_view key, double& v, const Bound& b, std::string_view doc,
                     double default_value);

  template <class T>
  void Table(std::string_view key, T& sub, std::string_view doc) {
    PushTable(key, doc);
    Serialize(*this, sub);
    PopTable();
  }
  template <class T>
  void TableArray(std::string_view key, std::vector<T>& subs, std::string_view /*doc*/) {
    const std::size_t n = BeginArray(key);
    subs.assign(n, T{});
    for (std::size_t i = 0; i < n; ++i) {
      PushArrayElement(key, i);
      Serialize(*this, subs[i]);
      PopTable();
    }
  }

  /// Reports keys of the root table that no Serialize() consumed. Call last.
  void Finish();

 private:
  void PushTable(std::string_view key, std::string_view doc);
  void PushArrayElement(std::string_view key, std::size_t index);
  void PopTable();
  std::size_t BeginArray(std::string_view key);

  struct State;
  std::unique_ptr<State> s_;
};

class TomlWriter {
 public:
  TomlWriter();
  ~TomlWriter();

  void Value(std::string_view key, const double& v, const Bound& b, std::string_view doc);
  void Value(std::string_view key, const int& v, const Bound& b, std::string_view doc);
  void Value(std::string_view key, const bool& v, std::string_view doc);
  void Text(std::string_view key, const std::string& v, std::string_view doc);
  void Choice(std::string_view key, const std::string& v, const std::vector<std::string>& allowed,
              std::string_view doc);
  void Values(std::string_view key, const std::vector<double>& v, const Bound& b,
              std::string_view doc);
  void OptionalValue(std::string_view key, const double& v, const Bound& b, std::string_view doc,
                     double default_value);

  template <class T>
  void Table(std::string_view key, T& sub, std::string_view doc) {
    PushTable(key, doc, false);
    Serialize(*this, sub);
    PopTable();
  }
  template <class T>
  void TableArray(std::string_view key, std::vector<T>& subs, std::string_view doc) {
    if (subs.empty()) EmptyArray(key, doc);
    for (auto& s : subs) {
      PushTable(key, doc, true);
      Serialize(*this, s);
      PopTable();
    }
  }

  /// The TOML text written so far. Pass a header comment to prepend.
  std::string str(std::string_view header_comment = {}) const;

 private:
  void PushTable(std::string_view key, std::string_view doc, bool array_element);
  void PopTable();
  void EmptyArray(std::string_view key, std::string_view doc);
  void Line(std::string_view key, const std::string& value, std::string_view doc);

  struct State;
  std::unique_ptr<State> s_;
};

/// One key of a preset, for `preset dump`.
struct KeyInfo {
  std::string key;     ///< full path, e.g. track.support.railpad_stiffness_N_per_m
  std::string unit;    ///< SI unit read from the key's suffix, "-" if dimensionless
  std::string range;   ///< allowed range or accepted values
  std::string value;   ///< current value
  std::string doc;     ///< meaning, with the paper's symbol
};

class DumpArchive {
 public:
  void Value(std::string_view key, const double& v, const Bound& b, std::string_view doc);
  void Value(std::string_view key, const int& v, const Bound& b, std::string_view doc);
  void Value(std::string_view key, const bool& v, std::string_view doc);
  void Text(std::string_view key, const std::string& v, std::string_view doc);
  void Choice(std::string_view key, const std::string& v, const std::vector<std::string>& allowed,
              std::string_view doc);
  void Values(std::string_view key, const std::vector<double>& v, const Bound& b,
              std::string_view doc);
  void OptionalValue(std::string_view key, const double& v, const Bound& b, std::string_view doc,
                     double default_value);
  template <class T>
  void Table(std::string_view key, T& sub, std::string_view /*doc*/) {
    const std::string saved = prefix_;
    prefix_ = JoinKey(prefix_, key);
    Serialize(*this, sub);
    prefix_ = saved;
  }
  template <class T>
  void TableArray(std::string_view key, std::vector<T>& subs, std::string_view /*doc*/) {
    const std::string saved = prefix_;
    for (std::size_t i = 0; i < subs.size(); ++i) {
      prefix_ = JoinKey(saved, key) + "[" + std::to_string(i) + "]";
      Serialize(*this, subs[i]);
    }
    prefix_ = saved;
  }
  const std::vector<KeyInfo>& rows() const { return rows_; }

 private:
  std::string prefix_;
  std::vector<KeyInfo> rows_;
};

/// The SI unit a preset key's suffix names ("_N_per_m" -> "N/m"), or "-".
std::string UnitFromKey(std::string_view key);

/// Formats a double so that it reads back exactly (shortest round-trip form).
std::string FormatDouble(double v);

/// Reads a whole string as one finite number (std::stod syntax, nothing left over);
/// nullopt otherwise. For command-line values and CSV cells, whose callers name the
/// option, file, row or column in their error.
std::optional<double> ParseFiniteDouble(const std::string& text);

}  // namespace railvib::io
