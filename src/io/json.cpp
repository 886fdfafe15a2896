#include "railvib/io/json.hpp"

#include <cmath>
#include <cstdio>

#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"
#include "railvib/io/toml_archive.hpp"

namespace railvib::io {

// Appended piecewise: `"\n" + std::string(n, ' ')` trips GCC 12's -Wrestrict false positive.
void JsonWriter::NewLine() {
  out_ += '\n';
  out_.append(static_cast<std::size_t>(2 * depth_), ' ');
}

void JsonWriter::Separator() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!first_.back()) out_ += ",";
  first_.back() = false;
  if (depth_ > 0) NewLine();
}

JsonWriter& JsonWriter::BeginObject() {
  Separator();
  out_ += "{";
  first_.push_back(true);
  ++depth_;
  return *this;
}
JsonWriter& JsonWriter::EndObject() {
  --depth_;
  const bool empty = first_.back();
  first_.pop_back();
  if (!empty) NewLine();
  out_ += "}";
  return *this;
}
JsonWriter& JsonWriter::BeginArray() {
  Separator();
  out_ += "[";
  first_.push_back(true);
  ++depth_;
  return *this;
}
JsonWriter& JsonWriter::EndArray() {
  --depth_;
  const bool empty = first_.back();
  first_.pop_back();
  if (!empty) NewLine();
  out_ += "]";
  return *this;
}
JsonWriter& JsonWriter::Key(std::string_view key) {
  Separator();
  out_ += Quoted(key) + ": ";
  after_key_ = true;
  return *this;
}
JsonWriter& JsonWriter::Number(double v) {
  if (!std::isfinite(v)) throw NumericalError("non-finite number in JSON output");
  Separator();
  out_ += ShortestNumber(v);
  return *this;
}
JsonWriter& JsonWriter::Integer(long long v) {
  Separator();
  out_ += std::to_string(v);
  return *this;
}
JsonWriter& JsonWriter::Bool(bool b) {
  Separator();
  out_ += b ? "true" : "false";
  return *this;
}
std::string JsonWriter::Quoted(std::string_view s) {
  std::string q = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': q += "\\\""; break;
      case '\\': q += "\\\\"; break;
      case '\n': q += "\\n"; break;
      case '\t': q += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          q += buf;
        } else {
          q += static_cast<char>(c);
        }
    }
  }
  return q + "\"";
}
JsonWriter& JsonWriter::String(std::string_view s) {
  Separator();
  out_ += Quoted(s);
  return *this;
}
JsonWriter& JsonWriter::Null() {
  Separator();
  out_ += "null";
  return *this;
}

JsonWriter& JsonWriter::FieldOrNull(std::string_view k, const std::vector<double>& v) {
  Key(k).BeginArray();
  for (double x : v) std::isfinite(x) ? Number(x) : Null();
  return EndArray();
}

JsonWriter& JsonWriter::Field(std::string_view k, const std::vector<double>& v) {
  Key(k).BeginArray();
  for (double x : v) Number(x);
  return EndArray();
}

}  // namespace railvib::io
