#include "railvib/io/toml_archive.hpp"

#include "toml_document_impl.hpp"

#include <algorithm>
#include <charconv>
#include <functional>
#include <cmath>
#include <set>
#include <sstream>

#include "railvib/core/error.hpp"
#include "railvib/core/format.hpp"

namespace railvib::io {

// ------------------------------------------------------------------ helpers
namespace {

std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string Suggest(std::string_view key, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(3, key.size() / 3) + 1;
  for (const auto& k : known) {
    const std::size_t d = EditDistance(key, k);
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

std::string TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}

std::string LineOf(const toml::node& n) {
  const auto& src = n.source();
  if (src.begin.line == 0) return {};
  return ":" + std::to_string(src.begin.line);
}

}  // namespace

std::optional<double> ParseFiniteDouble(const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string FormatDouble(double v) { return ShortestFloatNumber(v); }

std::string UnitFromKey(std::string_view key) {
  // Longest suffix first.
  static const std::vector<std::pair<std::string, std::string>> kSuffixes = {
      {"_N_per_m1p5", "N/m^1.5"}, {"_N_s_per_m", "N s/m"},   {"_kg_per_m3", "kg/m^3"},
      {"_m_per_s", "m/s"},        {"_rad_per_m", "rad/m"},   {"_m2_rad_per_m", "m^2/(rad/m)"},
      {"_N_per_m", "N/m"},        {"_kg_m2", "kg m^2"},      {"_Pa", "Pa"},
      {"_kg", "kg"},              {"_m4", "m^4"},            {"_m3", "m^3"},
      {"_m2", "m^2"},             {"_Hz", "Hz"},             {"_s", "s"},
      {"_N", "N"},                {"_m", "m"},
  };
  std::string best = "-";
  std::size_t best_len = 0;
  for (const auto& [suf, unit] : kSuffixes) {
    if (key.size() > suf.size() && key.substr(key.size() - suf.size()) == suf && suf.size() > best_len) {
      best = unit;
      best_len = suf.size();
    }
  }
  return best;
}

// ---------------------------------------------------------------- document

namespace {

// toml++ 3.3.0 (Debian 12) reaches __builtin_unreachable in its
// is_non_ascii_horizontal_whitespace() for many non-ASCII code points (e.g.
// U+00E9) when one stands where the parser looks for whitespace, i.e. outside a
// string or comment (marzer/tomlplusplus#190 and #295, fixed upstream by PR 305
// in 2026, after Debian 12's 3.3.0); found by fuzz/fuzz_preset_loader. Such text
// is never valid TOML (bare keys are ASCII), so it is refused here, before
// toml++ sees it. Non-ASCII text inside strings and comments is fine.
//
// The scan must see strings where toml++ does: a quote opens a string only where
// TOML lets a string stand (a key at the start of a line or after '.', a value
// after '=', '[', ',' or '{'). A quote inside another token (the fuzzer's
// "a=197'-05-27T14:3~2''/:\u020C") is part of that token, which toml++ scans up
// to its terminator with the faulty whitespace test. A single-line string ends
// at the end of its line (toml++ stops there with an error).
void RejectNonAsciiOutsideStrings(std::string_view t, const std::string& source) {
  enum class State { kCode, kComment, kBasic, kLiteral, kMultiBasic, kMultiLiteral } st = State::kCode;
  int line = 1;
  std::size_t line_start = 0;
  constexpr int kLineStart = -1;  // no code yet on this line (a NUL byte is code)
  int prev = kLineStart;          // the last character of code on this line that is not blank
  const auto where = [&](std::size_t i) {
    return source + ":" + std::to_string(line) + ":" + std::to_string(i - line_start + 1);
  };
  const auto opens_string = [&] {
    return prev == kLineStart || prev == '=' || prev == '[' || prev == ',' || prev == '{' || prev == '.';
  };
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '\n') {
      ++line;
      line_start = i + 1;
      prev = kLineStart;
      if (st == State::kComment || st == State::kBasic || st == State::kLiteral) st = State::kCode;
      continue;
    }
    switch (st) {
      case State::kCode:
        if (static_cast<unsigned char>(c) >= 0x80)
          throw ConfigError(where(i) +
                            ": TOML syntax error: a non-ASCII character outside a quoted string or a comment"
                            " (TOML allows them only there; quote the key or the value)");
        if (c == '#') {
          st = State::kComment;
        } else if ((c == '"' || c == '\'') && opens_string()) {
          const bool multi = t.compare(i, 3, std::string(3, c)) == 0;
          st = c == '"' ? (multi ? State::kMultiBasic : State::kBasic)
                        : (multi ? State::kMultiLiteral : State::kLiteral);
          if (multi) i += 2;
        } else if (c != ' ' && c != '\t' && c != '\r') {
          prev = c;
        }
        break;
      case State::kComment: break;
      case State::kBasic:
        if (c == '\\') ++i;
        else if (c == '"') { st = State::kCode; prev = c; }
        break;
      case State::kLiteral:
        if (c == '\'') { st = State::kCode; prev = c; }
        break;
      case State::kMultiBasic:
        // A line-ending backslash makes toml++ skip whitespace (with the same
        // faulty test), so non-ASCII text is refused in multi-line basic strings.
        if (static_cast<unsigned char>(c) >= 0x80)
          throw ConfigError(where(i) +
                            ": non-ASCII characters are not supported in multi-line \"\"\" strings; use \'\'\'");
        if (c == '\\') ++i;
        else if (t.compare(i, 3, "\"\"\"") == 0) { st = State::kCode; prev = c; i += 2; }
        break;
      case State::kMultiLiteral:
        if (t.compare(i, 3, "\'\'\'") == 0) { st = State::kCode; prev = c; i += 2; }
        break;
    }
  }
}

}  // namespace

TomlDocument::TomlDocument(std::string_view text, std::string source)
    : impl_(std::make_unique<Impl>()) {
  impl_->source = std::move(source);
  RejectNonAsciiOutsideStrings(text, impl_->source);
  try {
    impl_->root = toml::parse(text, impl_->source);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << impl_->source << ":" << e.source().begin.line << ":" << e.source().begin.column
      << ": TOML syntax error: " << e.description();
    throw ConfigError(s.str());
  }
}
TomlDocument::~TomlDocument() = default;
TomlDocument::TomlDocument(TomlDocument&&) noexcept = default;
TomlDocument& TomlDocument::operator=(TomlDocument&&) noexcept = default;
const std::string& TomlDocument::source() const { return impl_->source; }

void TomlDocument::Set(std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw ConfigError("expected key=value, e.g. bogie_types[0].primary_stiffness_N_per_m=1.5e6");
  auto trim = [](std::string_view s) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    return s;
  };
  const std::string path(trim(assignment.substr(0, eq)));
  const std::string value_text(trim(assignment.substr(eq + 1)));

  // Walk the path: segments separated by '.', each optionally indexed [i].
  toml::node* node = &impl_->root;
  toml::table* parent = nullptr;
  std::string last_key;
  std::size_t pos = 0;
  while (pos <= path.size()) {
    std::size_t dot = path.find('.', pos);
    if (dot == std::string::npos) dot = path.size();
    std::string seg = path.substr(pos, dot - pos);
    int index = -1;
    if (auto br = seg.find('['); br != std::string::npos) {
      const auto close = seg.find(']', br);
      if (close == std::string::npos)
        throw ConfigError("unbalanced '[' in the key '" + path + "'");
      const std::string digits = seg.substr(br + 1, close - br - 1);
      const auto [end, err] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
      if (digits.empty() || err != std::errc() || end != digits.data() + digits.size() || index < 0)
        throw ConfigError("index [" + digits + "] of '" + seg.substr(0, br) + "' is not a non-negative integer");
      seg = seg.substr(0, br);
    }
    toml::table* t = node->as_table();
    if (!t || !t->contains(seg))
      throw ConfigError("key '" + seg + "' does not exist in " + impl_->source +
                        " (see `railvib preset dump` for the keys)");
    parent = t;
    last_key = seg;
    node = t->get(seg);
    if (index >= 0) {
      toml::array* arr = node->as_array();
      if (!arr || index >= static_cast<int>(arr->size()))
        throw ConfigError("index [" + std::to_string(index) + "] is outside the allowed range [0, " +
                          std::to_string(arr ? static_cast<int>(arr->size()) - 1 : -1) + "] of '" + seg + "'");
      if (dot == path.size())
        throw ConfigError("cannot replace a whole array element; name one of its keys");
      node = arr->get(static_cast<std::size_t>(index));
      parent = nullptr;
    }
    pos = dot + 1;
  }
  if (!parent) throw ConfigError("'" + path + "' is not a value key");

  toml::table parsed;
  bool is_toml = true;
  try {
    parsed = toml::parse("v = " + value_text);
  } catch (const toml::parse_error&) {
    is_toml = false;
  }
  toml::node* old = parent->get(last_key);
  if (!is_toml) {
    parent->insert_or_assign(last_key, value_text);  // bare word: a string
  } else {
    toml::node* nv = parsed.get("v");
    if (old->is_floating_point() && nv->is_integer()) {
      parent->insert_or_assign(last_key, static_cast<double>(nv->as_integer()->get()));
    } else if (old->is_integer() && nv->is_floating_point()) {
      // A number written without a decimal point in the preset may hold a real
      // quantity (mass_kg = 150): take the float; an integer-only key still
      // rejects it when the parameters are read, naming the key.
      parent->insert_or_assign(last_key, nv->as_floating_point()->get());
    } else {
      if (old->type() != nv->type())
        throw ConfigError("value '" + value_text + "' is " + TypeName(*nv) + " but the key expects " +
                          TypeName(*old));
      parent->insert_or_assign(last_key, *nv);
    }
  }
}

// ------------------------------------------------------------------ reader
struct TomlReader::State {
  struct Frame {
    const toml::table* table;
    std::string path;
    std::set<std::string> used;
    std::vector<std::string> known;
  };
  TomlDocument* doc;
  std::vector<Frame> stack;

  Frame& top() { return stack.back(); }
  std::string Where(const toml::node* n) const {
    return doc->source() + (n ? LineOf(*n) : std::string());
  }
  std::string KeyPath(std::string_view key) const { return JoinKey(stack.back().path, key); }

  const toml::node& Get(std::string_view key, std::string_view expected, std::string_view doc_text) {
    Frame& f = top();
    f.known.emplace_back(key);
    f.used.emplace(key);
    const toml::node* n = f.table->get(key);
    if (!n) {
      throw ConfigError(Where(nullptr) + ": missing key '" + KeyPath(key) + "' (" +
                        std::string(expected) + ": " + std::string(doc_text) + ")");
    }
    return *n;
  }
  [[noreturn]] void WrongType(const toml::node& n, std::string_view key, std::string_view expected) {
    throw ConfigError(Where(&n) + ": key '" + KeyPath(key) + "' is " + TypeName(n) + ", expected " +
                      std::string(expected));
  }
  void CheckUnknown(const Frame& f) {
    for (const auto& [k, node] : *f.table) {
      const std::string key(k.str());
      if (!f.used.count(key)) {
        const std::string hint = Suggest(key, f.known);
        throw ConfigError(Where(&node) + ": unknown key '" + JoinKey(f.path, key) + "'" +
                          (hint.empty() ? std::string(" (see `railvib preset dump` for the keys)")
                                        : " (did you mean '" + hint + "'?)"));
      }
    }
  }
};

TomlReader::TomlReader(TomlDocument& doc) : s_(std::make_unique<State>()) {
  s_->doc = &doc;
  s_->stack.push_back({&doc.impl().root, "", {}, {}});
}
TomlReader::~TomlReader() = default;

namespace {
std::string RangeText(const Bound& b, std::string_view key) {
  return "a number in " + UnitFromKey(key) + " within " + b.Describe();
}
}  // namespace

void TomlReader::Value(std::string_view key, double& v, const Bound& b, std::string_view doc) {
  const toml::node& n = s_->Get(key, RangeText(b, key), doc);
  if (auto f = n.as_floating_point()) v = f->get();
  else if (auto i = n.as_integer()) v = static_cast<double>(i->get());
  else s_->WrongType(n, key, RangeText(b, key));
  if (!b.Contains(v)) {
    std::ostringstream s;
    s.precision(10);
    s << s_->Where(&n) << ": key '" << s_->KeyPath(key) << "' = " << v
      << " is outside the allowed range " << b.Describe() << " " << UnitFromKey(key) << " ("
      << doc << ")";
    throw ConfigError(s.str());
  }
}

void TomlReader::Value(std::string_view key, int& v, const Bound& b, std::string_view doc) {
  const toml::node& n = s_->Get(key, "an integer within " + b.Describe(), doc);
  auto i = n.as_integer();
  if (!i) s_->WrongType(n, key, "an integer within " + b.Describe());
  v = static_cast<int>(i->get());
  if (!b.Contains(v)) {
    std::ostringstream s;
    s << s_->Where(&n) << ": key '" << s_->KeyPath(key) << "' = " << i->get()
      << " is outside the allowed range " << b.Describe() << " (" << doc << ")";
    throw ConfigError(s.str());
  }
}

void TomlReader::Value(std::string_view key, bool& v, std::string_view doc) {
  const toml::node& n = s_->Get(key, "true or false", doc);
  auto bv = n.as_boolean();
  if (!bv) s_->WrongType(n, key, "true or false");
  v = bv->get();
}

void TomlReader::Text(std::string_view key, std::string& v, std::string_view doc) {
  const toml::node& n = s_->Get(key, "a string", doc);
  auto sv = n.as_string();
  if (!sv) s_->WrongType(n, key, "a string");
  v = sv->get();
}

void TomlReader::Choice(std::string_view key, std::string& v, const std::vector<std::string>& allowed,
                        std::string_view doc) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + ("\"" + a + "\"");
  const toml::node& n = s_->Get(key, "one of " + list, doc);
  auto sv = n.as_string();
  if (!sv) s_->WrongType(n, key, "one of " + list);
  v = sv->get();
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
    throw ConfigError(s_->Where(&n) + ": key '" + s_->KeyPath(key) + "' = \"" + v +
                      "\" is not one of the accepted values: " + list);
}

void TomlReader::Values(std::string_view key, std::vector<double>& v, const Bound& b,
                        std::string_view doc) {
  const toml::node& n = s_->Get(key, "an array of numbers", doc);
  auto arr = n.as_array();
  if (!arr) s_->WrongType(n, key, "an array of numbers");
  v.clear();
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& e = *arr->get(i);
    double x = 0.0;
    if (auto f = e.as_floating_point()) x = f->get();
    else if (auto in = e.as_integer()) x = static_cast<double>(in->get());
    else s_->WrongType(e, std::string(key) + "[" + std::to_string(i) + "]", "a number");
    if (!b.Contains(x)) {
      std::ostringstream s;
      s.precision(10);
      s << s_->Where(&e) << ": key '" << s_->KeyPath(key) << "[" << i << "]' = " << x
        << " is outside the allowed range " << b.Describe();
      throw ConfigError(s.str());
    }
    v.push_back(x);
  }
}

void TomlReader::OptionalValue(std::string_view key, double& v, const Bound& b, std::string_view doc,
                               double default_value) {
  if (!s_->top().table->contains(key)) {
    s_->top().known.emplace_back(key);
    v = default_value;
    return;
  }
  Value(key, v, b, doc);
}

void TomlReader::PushTable(std::string_view key, std::string_view doc) {
  const toml::node& n = s_->Get(key, "a table", doc);
  auto t = n.as_table();
  if (!t) s_->WrongType(n, key, "a table [" + s_->KeyPath(key) + "]");
  s_->stack.push_back({t, s_->KeyPath(key), {}, {}});
}

std::size_t TomlReader::BeginArray(std::string_view key) {
  const toml::node& n = s_->Get(key, "an array of tables [[" + s_->KeyPath(key) + "]]", "");
  auto arr = n.as_array();
  if (!arr) s_->WrongType(n, key, "an array of tables [[" + s_->KeyPath(key) + "]]");
  for (std::size_t i = 0; i < arr->size(); ++i)
    if (!arr->get(i)->is_table())
      s_->WrongType(*arr->get(i), std::string(key) + "[" + std::to_string(i) + "]", "a table");
  return arr->size();
}

void TomlReader::PushArrayElement(std::string_view key, std::size_t index) {
  const toml::array* arr = s_->top().table->get(key)->as_array();
  const toml::table* t = arr->get(index)->as_table();
  s_->stack.push_back({t, s_->KeyPath(key) + "[" + std::to_string(index) + "]", {}, {}});
}

void TomlReader::PopTable() {
  s_->CheckUnknown(s_->top());
  s_->stack.pop_back();
}

void TomlReader::Finish() { s_->CheckUnknown(s_->stack.front()); }

// ------------------------------------------------------------------ writer
struct TomlWriter::State {
  struct Node {
    std::string path;
    bool array_element = false;
    std::string doc;
    std::vector<std::string> lines;
    std::vector<Node> children;
  };
  Node root;
  std::vector<Node*> stack{&root};
};

TomlWriter::TomlWriter() : s_(std::make_unique<State>()) { s_->stack = {&s_->root}; }
TomlWriter::~TomlWriter() = default;

namespace {
std::string Quote(const std::string& v) {
  std::string out = "\"";
  for (char c : v) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}
}  // namespace

void TomlWriter::Line(std::string_view key, const std::string& value, std::string_view doc) {
  std::string l = std::string(key) + " = " + value;
  if (!doc.empty()) l += "  # " + std::string(doc);
  s_->stack.back()->lines.push_back(std::move(l));
}
void TomlWriter::Value(std::string_view key, const double& v, const Bound&, std::string_view doc) {
  Line(key, FormatDouble(v), doc);
}
void TomlWriter::Value(std::string_view key, const int& v, const Bound&, std::string_view doc) {
  Line(key, std::to_string(v), doc);
}
void TomlWriter::Value(std::string_view key, const bool& v, std::string_view doc) {
  Line(key, v ? "true" : "false", doc);
}
void TomlWriter::Text(std::string_view key, const std::string& v, std::string_view doc) {
  Line(key, Quote(v), doc);
}
void TomlWriter::Choice(std::string_view key, const std::string& v, const std::vector<std::string>&,
                        std::string_view doc) {
  Line(key, Quote(v), doc);
}
void TomlWriter::Values(std::string_view key, const std::vector<double>& v, const Bound&,
                        std::string_view doc) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + FormatDouble(v[i]);
  Line(key, s + "]", doc);
}
void TomlWriter::OptionalValue(std::string_view key, const double& v, const Bound& b,
                               std::string_view doc, double) {
  Value(key, v, b, doc);
}
void TomlWriter::PushTable(std::string_view key, std::string_view doc, bool array_element) {
  State::Node* parent = s_->stack.back();
  parent->children.push_back({JoinKey(parent->path, key), array_element, std::string(doc), {}, {}});
  s_->stack.push_back(&parent->children.back());
}
void TomlWriter::PopTable() { s_->stack.pop_back(); }
void TomlWriter::EmptyArray(std::string_view key, std::string_view doc) {
  Line(key, "[]", doc);
}

std::string TomlWriter::str(std::string_view header_comment) const {
  std::ostringstream out;
  if (!header_comment.empty()) {
    std::istringstream in{std::string(header_comment)};
    std::string l;
    while (std::getline(in, l)) out << "# " << l << "\n";
    out << "\n";
  }
  std::function<void(const State::Node&)> emit = [&](const State::Node& n) {
    if (!n.path.empty()) {
      out << "\n";
      if (!n.doc.empty() && !n.array_element) out << "# " << n.doc << "\n";
      out << (n.array_element ? "[[" : "[") << n.path << (n.array_element ? "]]" : "]") << "\n";
    }
    for (const auto& l : n.lines) out << l << "\n";
    for (const auto& c : n.children) emit(c);
  };
  emit(s_->root);
  return out.str();
}

// -------------------------------------------------------------------- dump
void DumpArchive::Value(std::string_view key, const double& v, const Bound& b, std::string_view doc) {
  rows_.push_back({JoinKey(prefix_, key), UnitFromKey(key), b.Describe(), FormatDouble(v), std::string(doc)});
}
void DumpArchive::Value(std::string_view key, const int& v, const Bound& b, std::string_view doc) {
  rows_.push_back({JoinKey(prefix_, key), "-", b.Describe(), std::to_string(v), std::string(doc)});
}
void DumpArchive::Value(std::string_view key, const bool& v, std::string_view doc) {
  rows_.push_back({JoinKey(prefix_, key), "-", "true|false", v ? "true" : "false", std::string(doc)});
}
void DumpArchive::Text(std::string_view key, const std::string& v, std::string_view doc) {
  rows_.push_back({JoinKey(prefix_, key), "-", "text", "\"" + v + "\"", std::string(doc)});
}
void DumpArchive::Choice(std::string_view key, const std::string& v, const std::vector<std::string>& allowed,
                         std::string_view doc) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : "|") + a;
  rows_.push_back({JoinKey(prefix_, key), "-", list, "\"" + v + "\"", std::string(doc)});
}
void DumpArchive::Values(std::string_view key, const std::vector<double>& v, const Bound& b,
                         std::string_view doc) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + FormatDouble(v[i]);
  rows_.push_back({JoinKey(prefix_, key), UnitFromKey(key), b.Describe(), s + "]", std::string(doc)});
}
void DumpArchive::OptionalValue(std::string_view key, const double& v, const Bound& b,
                                std::string_view doc, double) {
  Value(key, v, b, doc);
}

}  // namespace railvib::io
