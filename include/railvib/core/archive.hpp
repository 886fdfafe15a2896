// Parameter archives: one Serialize(Archive&, Params&) visitor per parameter
// struct lists each field once, with its preset key (SI unit in the name), its
// bound and its doc. The same visitor serves TOML reading and writing (io/),
// `preset dump`, `--set` overrides and validation (STYLE.md section 2).
//
// An archive provides:
//   Value(key, double&|int&|bool&, Bound, doc)
//   Text(key, std::string&, doc)
//   Choice(key, std::string&, std::vector<std::string> allowed, doc)
//   Values(key, std::vector<double>&, Bound, doc)
//   Table(key, T&, doc)                 -> Serialize(archive, T&) under key
//   TableArray(key, std::vector<T>&, doc) -> one Serialize per element
//   OptionalValue(key, double&, Bound, doc, default) -> key may be absent
//
// This header is I/O-free: physics headers include it to declare Serialize.
#pragma once

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "railvib/core/error.hpp"

namespace railvib {

/// Allowed range of a scalar parameter.
struct Bound {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_inclusive = true;
  bool max_inclusive = true;

  static Bound Any() { return {}; }
  static Bound Positive() { return {0.0, std::numeric_limits<double>::infinity(), false, true}; }
  static Bound NonNegative() { return {0.0, std::numeric_limits<double>::infinity(), true, true}; }
  static Bound Range(double lo, double hi) { return {lo, hi, true, true}; }
  static Bound Above(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, true}; }
  /// (lo, hi]
  static Bound OpenClosed(double lo, double hi) { return {lo, hi, false, true}; }
  /// [lo, hi)
  static Bound ClosedOpen(double lo, double hi) { return {lo, hi, true, false}; }

  bool Contains(double x) const {
    if (!std::isfinite(x)) return false;
    const bool lo_ok = min_inclusive ? x >= min : x > min;
    const bool hi_ok = max_inclusive ? x <= max : x < max;
    return lo_ok && hi_ok;
  }

  /// Human-readable interval, e.g. "(0, inf)" or "[0.2, 0.5]".
  std::string Describe() const {
    std::ostringstream s;
    s.precision(6);
    if (std::isinf(min)) s << "(-inf"; else s << (min_inclusive ? "[" : "(") << min;
    s << ", ";
    if (std::isinf(max)) s << "inf)"; else s << max << (max_inclusive ? "]" : ")");
    return s.str();
  }
};

/// Joins a key path: "track" + "rail_area_m2" -> "track.rail_area_m2".
inline std::string JoinKey(std::string_view prefix, std::string_view key) {
  if (prefix.empty()) return std::string(key);
  return std::string(prefix) + "." + std::string(key);
}

/// Checks every field against its declared bound and every choice against its
/// allowed values; throws ConfigError naming the key path, value and range.
class ValidateArchive {
 public:
  explicit ValidateArchive(std::string prefix = {}) : prefix_(std::move(prefix)) {}

  void Value(std::string_view key, const double& v, const Bound& b, std::string_view /*doc*/) {
    if (!b.Contains(v)) {
      std::ostringstream s;
      s.precision(10);
      s << "key '" << JoinKey(prefix_, key) << "' = " << v << " is outside the allowed range "
        << b.Describe();
      throw ConfigError(s.str());
    }
  }
  void Value(std::string_view key, const int& v, const Bound& b, std::string_view doc) {
    Value(key, static_cast<double>(v), b, doc);
  }
  void Value(std::string_view, const bool&, std::string_view) {}
  void Text(std::string_view, const std::string&, std::string_view) {}
  void Choice(std::string_view key, const std::string& v, const std::vector<std::string>& allowed,
              std::string_view /*doc*/) {
    for (const auto& a : allowed)
      if (a == v) return;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + ("\"" + a + "\"");
    throw ConfigError("key '" + JoinKey(prefix_, key) + "' = \"" + v +
                      "\" is not one of the accepted values: " + list);
  }
  void Values(std::string_view key, const std::vector<double>& v, const Bound& b,
              std::string_view doc) {
    for (std::size_t i = 0; i < v.size(); ++i)
      Value(std::string(key) + "[" + std::to_string(i) + "]", v[i], b, doc);
  }
  void OptionalValue(std::string_view key, const double& v, const Bound& b, std::string_view doc,
                     double /*default_value*/) {
    Value(key, v, b, doc);
  }
  template <class T>
  void Table(std::string_view key, T& sub, std::string_view /*doc*/) {
    ValidateArchive inner(JoinKey(prefix_, key));
    Serialize(inner, sub);
  }
  template <class T>
  void TableArray(std::string_view key, std::vector<T>& subs, std::string_view /*doc*/) {
    for (std::size_t i = 0; i < subs.size(); ++i) {
      ValidateArchive inner(JoinKey(prefix_, key) + "[" + std::to_string(i) + "]");
      Serialize(inner, subs[i]);
    }
  }

 private:
  std::string prefix_;
};

/// Writes every field as `key=value;` with doubles in hexfloat (exact): the canonical
/// text of a parameter set, for cache keys (two sets give the same text exactly when
/// every field is bit-identical).
class KeyTextArchive {
 public:
  explicit KeyTextArchive(std::ostringstream& out, std::string prefix = {}) : out_(out), prefix_(std::move(prefix)) {}

  void Value(std::string_view key, const double& v, const Bound&, std::string_view) {
    out_ << JoinKey(prefix_, key) << '=' << std::hexfloat << v << std::defaultfloat << ';';
  }
  void Value(std::string_view key, const int& v, const Bound&, std::string_view) {
    out_ << JoinKey(prefix_, key) << '=' << v << ';';
  }
  void Value(std::string_view key, const bool& v, std::string_view) {
    out_ << JoinKey(prefix_, key) << '=' << (v ? 1 : 0) << ';';
  }
  void Text(std::string_view key, const std::string& v, std::string_view) {
    out_ << JoinKey(prefix_, key) << "=\"" << v << "\";";
  }
  void Choice(std::string_view key, const std::string& v, const std::vector<std::string>&, std::string_view) {
    Text(key, v, {});
  }
  void Values(std::string_view key, const std::vector<double>& v, const Bound& b, std::string_view doc) {
    out_ << JoinKey(prefix_, key) << "#=" << v.size() << ';';
    for (std::size_t i = 0; i < v.size(); ++i) Value(std::string(key) + "[" + std::to_string(i) + "]", v[i], b, doc);
  }
  void OptionalValue(std::string_view key, const double& v, const Bound& b, std::string_view doc, double) {
    Value(key, v, b, doc);
  }
  template <class T>
  void Table(std::string_view key, T& sub, std::string_view) {
    KeyTextArchive inner(out_, JoinKey(prefix_, key));
    Serialize(inner, sub);
  }
  template <class T>
  void TableArray(std::string_view key, std::vector<T>& subs, std::string_view) {
    out_ << JoinKey(prefix_, key) << "#=" << subs.size() << ';';
    for (std::size_t i = 0; i < subs.size(); ++i) {
      KeyTextArchive inner(out_, JoinKey(prefix_, key) + "[" + std::to_string(i) + "]");
      Serialize(inner, subs[i]);
    }
  }

 private:
  std::ostringstream& out_;
  std::string prefix_;
};

/// The canonical text of `params` (KeyTextArchive).
template <class T>
std::string CanonicalText(const T& params) {
  std::ostringstream out;
  KeyTextArchive a(out);
  Serialize(a, const_cast<T&>(params));  // KeyTextArchive never writes.
  return out.str();
}

/// Runs the bound checks declared in Serialize(). Cross-field checks live in
/// each struct's Validate() function, which calls this first.
template <class T>
void ValidateBounds(const T& params, const std::string& prefix = {}) {
  ValidateArchive a(prefix);
  Serialize(a, const_cast<T&>(params));  // ValidateArchive never writes.
}

}  // namespace railvib
