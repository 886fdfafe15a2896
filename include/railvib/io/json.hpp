// A small JSON writer for --json output: objects, arrays, numbers, strings, null.
// Non-finite numbers are refused (NumericalError): JSON has no NaN; a value that is
// undefined by design is written as null explicitly (FieldOrNull).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace railvib::io {

class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(std::string_view key);
  JsonWriter& Number(double v);
  JsonWriter& Integer(long long v);
  JsonWriter& String(std::string_view s);
  JsonWriter& Bool(bool b);
  JsonWriter& Null();
  /// Key(k) then the value.
  JsonWriter& Field(std::string_view k, double v) { return Key(k).Number(v); }
  JsonWriter& Field(std::string_view k, std::string_view v) { return Key(k).String(v); }
  JsonWriter& Field(std::string_view k, const char* v) { return Key(k).String(v); }
  JsonWriter& FieldBool(std::string_view k, bool v) { return Key(k).Bool(v); }
  JsonWriter& Field(std::string_view k, const std::vector<double>& v);
  /// An array whose non-finite entries (e.g. an undefined level difference) are null.
  JsonWriter& FieldOrNull(std::string_view k, const std::vector<double>& v);

  std::string str() const { return out_ + "\n"; }

 private:
  void Separator();
  void NewLine();
  static std::string Quoted(std::string_view s);
  std::string out_;
  std::vector<bool> first_{true};
  bool after_key_ = false;
  int depth_ = 0;
};

}  // namespace railvib::io
