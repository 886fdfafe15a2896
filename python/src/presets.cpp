#include "presets.hpp"

#include <climits>
#include <cmath>
#include <limits>

#include <pybind11/stl.h>

#include "errors.hpp"
#include "railvib/core/error.hpp"
#include "railvib/io/atomic_file.hpp"
#include "railvib/vehicle/vehicle_params.hpp"

namespace railvib::python {

// ------------------------------------------------------------------ key paths

std::vector<Segment> ParsePath(std::string_view path) {
  std::vector<Segment> out;
  if (path.empty()) return out;
  std::size_t pos = 0;
  while (pos <= path.size()) {
    std::size_t dot = path.find('.', pos);
    if (dot == std::string_view::npos) dot = path.size();
    std::string seg(path.substr(pos, dot - pos));
    Segment s;
    if (const auto br = seg.find('['); br != std::string::npos) {
      const auto close = seg.find(']', br);
      const std::string digits = close == std::string::npos ? std::string() : seg.substr(br + 1, close - br - 1);
      const bool ok = close == seg.size() - 1 && !digits.empty() &&
                      digits.find_first_not_of("0123456789") == std::string::npos && digits.size() < 10;
      if (!ok)
        throw py::key_error("key path '" + std::string(path) + "': '" + seg +
                            "' is not name or name[index] with a non-negative integer index");
      s.index = std::stol(digits);
      seg = seg.substr(0, br);
    }
    if (seg.empty()) throw py::key_error("key path '" + std::string(path) + "' has an empty segment");
    s.name = seg;
    out.push_back(s);
    pos = dot + 1;
  }
  return out;
}

std::string JoinPath(const std::vector<Segment>& segments) {
  std::string s;
  for (const auto& g : segments) {
    if (!s.empty()) s += '.';
    s += g.name;
    if (g.index >= 0) s += "[" + std::to_string(g.index) + "]";
  }
  return s;
}

namespace {

// ------------------------------------------------------------------ actions

// Reads the node: a leaf's value, or what kind of node it is.
struct GetAction {
  py::object value;
  NodeKind kind{};
  std::size_t size = 0;
  void Leaf(const std::string&, double& v, const Bound&, std::string_view) {
    value = py::float_(v);
    kind = NodeKind::kDouble;
  }
  void Leaf(const std::string&, int& v, const Bound&, std::string_view) {
    value = py::int_(v);
    kind = NodeKind::kInt;
  }
  void Bool(const std::string&, bool& v, std::string_view) {
    value = py::bool_(v);
    kind = NodeKind::kBool;
  }
  void Text(const std::string&, std::string& v, std::string_view) {
    value = py::str(v);
    kind = NodeKind::kText;
  }
  void Choice(const std::string&, std::string& v, const std::vector<std::string>&, std::string_view) {
    value = py::str(v);
    kind = NodeKind::kChoice;
  }
  void Values(const std::string&, std::vector<double>& v, const Bound&, std::string_view) {
    value = py::cast(v);
    kind = NodeKind::kValues;
  }
  template <class T>
  void Table(const std::string&, T&) {
    kind = NodeKind::kTable;
  }
  template <class T>
  void Array(const std::string&, std::vector<T>& subs) {
    kind = NodeKind::kArray;
    size = subs.size();
  }
};

// A real number from Python: float, int or anything with __float__ (numpy scalars), but
// not a bool or a string (a TOML file would not take them for a number either).
double ToDouble(const std::string& key, py::handle v) {
  if (PyBool_Check(v.ptr()) || PyUnicode_Check(v.ptr()) || PyBytes_Check(v.ptr()) ||
      !(PyFloat_Check(v.ptr()) || PyLong_Check(v.ptr()) || PyObject_HasAttrString(v.ptr(), "__float__")))
    throw py::type_error("key '" + key + "' expects a number, got " +
                         std::string(py::str(py::type::handle_of(v).attr("__name__"))));
  return v.cast<double>();
}

// Checks `x` against the key's bound with the message of the preset's validation.
template <class T>
void CheckBound(const std::string& key, const T& x, const Bound& b) {
  try {
    ValidateArchive().Value(key, x, b, {});
  } catch (const ConfigError& e) {
    throw PresetErrorEx(e.what());
  }
}

// Writes a value into the node, checking its type and bound first.
struct SetAction {
  py::handle value;
  void Leaf(const std::string& key, double& v, const Bound& b, std::string_view) {
    const double x = ToDouble(key, value);
    CheckBound(key, x, b);
    v = x;
  }
  void Leaf(const std::string& key, int& v, const Bound& b, std::string_view) {
    if (PyBool_Check(value.ptr()) || !PyIndex_Check(value.ptr()))
      throw py::type_error("key '" + key + "' expects a whole number, got " +
                           std::string(py::str(py::type::handle_of(value).attr("__name__"))));
    const long long x = py::reinterpret_steal<py::int_>(PyNumber_Index(value.ptr())).cast<long long>();
    CheckBound(key, static_cast<double>(x), b);  // also refuses what does not fit an int
    v = static_cast<int>(x);
  }
  void Bool(const std::string& key, bool& v, std::string_view) {
    if (!PyBool_Check(value.ptr()))
      throw py::type_error("key '" + key + "' expects True or False, got " +
                           std::string(py::str(py::type::handle_of(value).attr("__name__"))));
    v = value.cast<bool>();
  }
  void Text(const std::string& key, std::string& v, std::string_view) { v = Str(key); }
  void Choice(const std::string& key, std::string& v, const std::vector<std::string>& allowed, std::string_view) {
    const std::string s = Str(key);
    try {
      ValidateArchive().Choice(key, s, allowed, {});
    } catch (const ConfigError& e) {
      throw PresetErrorEx(e.what());
    }
    v = s;
  }
  void Values(const std::string& key, std::vector<double>& v, const Bound& b, std::string_view) {
    if (PyUnicode_Check(value.ptr()) || !PySequence_Check(value.ptr()))
      throw py::type_error("key '" + key + "' expects a list of numbers");
    std::vector<double> x;
    for (py::handle item : py::reinterpret_borrow<py::sequence>(value)) x.push_back(ToDouble(key, item));
    try {
      ValidateArchive().Values(key, x, b, {});
    } catch (const ConfigError& e) {
      throw PresetErrorEx(e.what());
    }
    v = std::move(x);
  }
  template <class T>
  void Table(const std::string& key, T&) {
    throw py::type_error("'" + key + "' is a table: set its keys one by one (see .keys())");
  }
  template <class T>
  void Array(const std::string& key, std::vector<T>&) {
    throw py::type_error("'" + key + "' is a table array: set the keys of its elements, e.g. " + key + "[0]");
  }

 private:
  std::string Str(const std::string& key) const {
    if (!PyUnicode_Check(value.ptr()))
      throw py::type_error("key '" + key + "' expects a string, got " +
                           std::string(py::str(py::type::handle_of(value).attr("__name__"))));
    return value.cast<std::string>();
  }
};

// Lists the children of a table.
struct ChildrenAction {
  std::vector<ChildInfo> children;
  bool is_table = false;
  template <class L>
  void Leaf(const std::string&, L&, const Bound&, std::string_view) {}
  void Bool(const std::string&, bool&, std::string_view) {}
  void Text(const std::string&, std::string&, std::string_view) {}
  void Choice(const std::string&, std::string&, const std::vector<std::string>&, std::string_view) {}
  void Values(const std::string&, std::vector<double>&, const Bound&, std::string_view) {}
  template <class T>
  void Table(const std::string&, T& sub) {
    ChildLister l;
    Serialize(l, sub);
    children = std::move(l.children);
    is_table = true;
  }
  template <class T>
  void Array(const std::string&, std::vector<T>&) {}
};

// The table as nested dicts: an archive that writes every key.
class DictArchive {
 public:
  void Value(std::string_view key, const double& v, const Bound&, std::string_view) { Put(key, py::float_(v)); }
  void Value(std::string_view key, const int& v, const Bound&, std::string_view) { Put(key, py::int_(v)); }
  void Value(std::string_view key, const bool& v, std::string_view) { Put(key, py::bool_(v)); }
  void Text(std::string_view key, const std::string& v, std::string_view) { Put(key, py::str(v)); }
  void Choice(std::string_view key, const std::string& v, const std::vector<std::string>&, std::string_view) {
    Put(key, py::str(v));
  }
  void Values(std::string_view key, const std::vector<double>& v, const Bound&, std::string_view) {
    Put(key, py::cast(v));
  }
  void OptionalValue(std::string_view key, const double& v, const Bound& b, std::string_view doc, double) {
    Value(key, v, b, doc);
  }
  template <class T>
  void Table(std::string_view key, T& sub, std::string_view) {
    DictArchive inner;
    Serialize(inner, sub);
    Put(key, inner.dict);
  }
  template <class T>
  void TableArray(std::string_view key, std::vector<T>& subs, std::string_view) {
    py::list l;
    for (auto& s : subs) {
      DictArchive inner;
      Serialize(inner, s);
      l.append(inner.dict);
    }
    Put(key, l);
  }
  py::dict dict;

 private:
  void Put(std::string_view key, py::object v) { dict[py::str(std::string(key))] = std::move(v); }
};

struct DictAction {
  py::dict dict;
  template <class L>
  void Leaf(const std::string&, L&, const Bound&, std::string_view) {}
  void Bool(const std::string&, bool&, std::string_view) {}
  void Text(const std::string&, std::string&, std::string_view) {}
  void Choice(const std::string&, std::string&, const std::vector<std::string>&, std::string_view) {}
  void Values(const std::string&, std::vector<double>&, const Bound&, std::string_view) {}
  template <class T>
  void Table(const std::string&, T& sub) {
    DictArchive a;
    Serialize(a, sub);
    dict = a.dict;
  }
  template <class T>
  void Array(const std::string&, std::vector<T>&) {}
};

// Walks `root` to `path` and runs the action; a path that names nothing raises KeyError
// (or IndexError) naming the key and listing the keys that do exist there.
template <class Params, class Action>
void Visit(const Preset& preset, Params& root, const std::vector<Segment>& path, Action& action) {
  PathVisitor<Action> v(path, action);
  v.Root(root);
  if (v.found()) return;
  const std::size_t at = v.missing_at();
  const std::vector<Segment> parent(path.begin(), path.begin() + static_cast<long>(at));
  const std::string where = io::KindWord(preset.kind()) + std::string(" '") + preset.name() + "'";
  if (v.bad_index()) {
    const std::string array = JoinPath(parent) + (parent.empty() ? "" : ".") + path[at].name;
    throw py::index_error("index [" + std::to_string(path[at].index) + "] is outside the allowed range [0, " +
                          std::to_string(static_cast<long>(v.array_size()) - 1) + "] of '" + array + "' in " + where);
  }
  // The keys that do exist under the parent (a table array asks for an index first).
  ChildrenAction c;
  PathVisitor<ChildrenAction> pv(parent, c);
  pv.Root(root);
  std::string list;
  for (const auto& ch : c.children) list += (list.empty() ? "" : ", ") + ch.name + (ch.kind == NodeKind::kArray ? "[i]" : "");
  const std::string full = JoinPath(path);
  if (!c.is_table)
    throw py::key_error("key '" + full + "' does not exist in " + where + ": '" + JoinPath(parent) +
                        "' is a table array; index it, e.g. " + JoinPath(parent) + "[0]");
  throw py::key_error("key '" + full + "' does not exist in " + where + " (keys of " +
                      (parent.empty() ? std::string("the preset") : "'" + JoinPath(parent) + "'") + ": " + list +
                      "; see `railvib preset dump`)");
}

}  // namespace

// ------------------------------------------------------------------ PresetOf

template <>
io::PresetKind VehiclePreset::kind() const {
  return io::PresetKind::kVehicle;
}
template <>
io::PresetKind SitePreset::kind() const {
  return io::PresetKind::kSite;
}

template <class Params>
py::object PresetOf<Params>::Get(const std::vector<Segment>& path) {
  GetAction a;
  Visit(*this, params, path, a);
  if (a.kind == NodeKind::kTable) return py::cast(Node{shared_from_this(), path});
  if (a.kind == NodeKind::kArray) return py::cast(NodeList{shared_from_this(), path});
  return a.value;
}

template <class Params>
void PresetOf<Params>::Set(const std::vector<Segment>& path, py::handle value) {
  SetAction a{value};
  Visit(*this, params, path, a);
}

template <class Params>
NodeKind PresetOf<Params>::KindAt(const std::vector<Segment>& path) {
  GetAction a;
  Visit(*this, params, path, a);
  return a.kind;
}

template <class Params>
std::vector<ChildInfo> PresetOf<Params>::Children(const std::vector<Segment>& path) {
  ChildrenAction a;
  Visit(*this, params, path, a);
  return a.children;
}

template <class Params>
std::size_t PresetOf<Params>::ArraySize(const std::vector<Segment>& path) {
  GetAction a;
  Visit(*this, params, path, a);
  return a.size;
}

template <class Params>
py::dict PresetOf<Params>::ToDict(const std::vector<Segment>& path) {
  DictAction a;
  Visit(*this, params, path, a);
  return a.dict;
}

template <class Params>
std::vector<io::KeyInfo> PresetOf<Params>::Dump() {
  io::DumpArchive a;
  Serialize(a, params);
  return a.rows();
}

template <class Params>
void PresetOf<Params>::Validate() const {
  try {
    if constexpr (std::is_same_v<Params, vehicle::VehicleParams>) vehicle::Validate(params);
    else site::Validate(params);
  } catch (const ConfigError& e) {
    throw ConfigError(source + ": " + e.what());
  }
}

template class PresetOf<vehicle::VehicleParams>;
template class PresetOf<site::SiteParams>;

// ------------------------------------------------------------------ arguments

namespace {

std::string TomlValue(const std::string& key, py::handle v) {
  if (PyBool_Check(v.ptr())) return v.cast<bool>() ? "true" : "false";
  if (PyUnicode_Check(v.ptr())) {
    std::string s = "\"";
    for (char c : v.cast<std::string>()) {
      if (c == '"' || c == '\\') s += '\\';
      s += c;
    }
    return s + "\"";
  }
  if (PyLong_Check(v.ptr())) return std::string(py::str(v));
  if (PyFloat_Check(v.ptr()) || PyObject_HasAttrString(v.ptr(), "__float__")) {
    const double x = v.cast<double>();
    if (!std::isfinite(x))
      throw py::value_error("override '" + key + "': " + std::string(py::str(v)) + " is not a finite number");
    return io::FormatDouble(x);
  }
  if (PySequence_Check(v.ptr())) {
    std::string s = "[";
    bool first = true;
    for (py::handle item : py::reinterpret_borrow<py::sequence>(v)) {
      s += (first ? "" : ", ") + TomlValue(key, item);
      first = false;
    }
    return s + "]";
  }
  throw py::type_error("override '" + key + "': cannot write a " +
                       std::string(py::str(py::type::handle_of(v).attr("__name__"))) + " as a preset value");
}

template <class P, class Load>
std::shared_ptr<PresetOf<P>> LoadPreset(io::PresetKind kind, const std::string& name_or_path, py::handle overrides,
                                        Load load) {
  const std::vector<std::string> assignments = OverrideAssignments(overrides);
  const io::PresetSource src = io::ResolvePreset(kind, name_or_path);
  return std::make_shared<PresetOf<P>>(load(src.text, src.display, assignments), src.display);
}

std::shared_ptr<VehiclePreset> LoadVehicleObject(const std::string& name, py::handle overrides) {
  return LoadPreset<vehicle::VehicleParams>(io::PresetKind::kVehicle, name, overrides, [](auto&&... a) {
    return io::ParseVehicle(a...);
  });
}
std::shared_ptr<SitePreset> LoadSiteObject(const std::string& name, py::handle overrides) {
  return LoadPreset<site::SiteParams>(io::PresetKind::kSite, name, overrides, [](auto&&... a) {
    return io::ParseSite(a...);
  });
}

bool IsPathLike(py::handle v) {
  return PyUnicode_Check(v.ptr()) || py::isinstance(v, py::module_::import("os").attr("PathLike"));
}
std::string FsPath(py::handle v) { return py::str(py::module_::import("os").attr("fspath")(v)); }

}  // namespace

std::vector<std::string> OverrideAssignments(py::handle overrides) {
  std::vector<std::string> out;
  if (overrides.is_none()) return out;
  if (PyDict_Check(overrides.ptr())) {
    for (auto item : py::reinterpret_borrow<py::dict>(overrides)) {
      if (!PyUnicode_Check(item.first.ptr())) throw py::type_error("override keys must be strings (key paths)");
      const std::string key = item.first.cast<std::string>();
      out.push_back(key + "=" + TomlValue(key, item.second));
    }
    return out;
  }
  if (PyUnicode_Check(overrides.ptr()))
    throw py::type_error("overrides: give a dict {key: value} or a list of 'key=value' strings, not one string");
  for (py::handle item : py::iter(overrides)) {
    if (!PyUnicode_Check(item.ptr())) throw py::type_error("overrides: a list of 'key=value' strings");
    out.push_back(item.cast<std::string>());
  }
  return out;
}

std::shared_ptr<VehiclePreset> VehicleObject(py::handle v) {
  if (IsPathLike(v)) return LoadVehicleObject(FsPath(v), py::none());
  try {
    return v.cast<std::shared_ptr<VehiclePreset>>();
  } catch (const py::cast_error&) {
    throw py::type_error("vehicle: give a railvib.Vehicle, a built-in preset name or a path to a .toml file");
  }
}

std::shared_ptr<SitePreset> SiteObject(py::handle s) {
  if (IsPathLike(s)) return LoadSiteObject(FsPath(s), py::none());
  try {
    return s.cast<std::shared_ptr<SitePreset>>();
  } catch (const py::cast_error&) {
    throw py::type_error("site: give a railvib.Site, a built-in preset name or a path to a .toml file");
  }
}

vehicle::VehicleParams VehicleArg(py::handle v) {
  const auto p = VehicleObject(v);
  p->Validate();
  return p->params;
}

site::SiteParams SiteArg(py::handle s) {
  const auto p = SiteObject(s);
  p->Validate();
  return p->params;
}

// ------------------------------------------------------------------ bindings

namespace {

std::vector<Segment> Concat(const std::vector<Segment>& a, std::string_view rel) {
  std::vector<Segment> out = a;
  const auto b = ParsePath(rel);
  out.insert(out.end(), b.begin(), b.end());
  return out;
}

// Attribute access maps names onto keys; private and dunder names never do (Python and
// its tools probe them: copy, pickle, IPython's _repr_*_).
bool IsKeyName(const std::string& name) { return !name.empty() && name[0] != '_'; }

py::object GetAttr(Preset& p, const std::vector<Segment>& base, const std::string& name) {
  if (!IsKeyName(name)) throw py::attribute_error(name);
  try {
    return p.Get(Concat(base, name));
  } catch (const py::key_error& e) {
    throw py::attribute_error(e.what());
  }
}

void SetAttr(Preset& p, const std::vector<Segment>& base, const std::string& name, py::handle value) {
  if (!IsKeyName(name)) throw py::attribute_error("cannot set '" + name + "'");
  try {
    p.Set(Concat(base, name), value);
  } catch (const py::key_error& e) {
    throw py::attribute_error(e.what());
  }
}

py::list ChildNames(Preset& p, const std::vector<Segment>& path) {
  py::list names;
  for (const auto& c : p.Children(path)) names.append(c.name);
  return names;
}

// Every leaf key under `path`, as `preset dump` lists them.
std::vector<std::string> LeafKeys(Preset& p, const std::vector<Segment>& path) {
  const std::string prefix = JoinPath(path);
  std::vector<std::string> out;
  for (const auto& row : p.Dump())
    if (prefix.empty() || row.key.rfind(prefix + ".", 0) == 0) out.push_back(row.key);
  return out;
}

py::list DumpRows(Preset& p, const std::vector<Segment>& path) {
  const std::string prefix = JoinPath(path);
  py::list rows;
  for (const auto& r : p.Dump()) {
    if (!prefix.empty() && r.key.rfind(prefix + ".", 0) != 0) continue;
    py::dict d;
    d["key"] = r.key;
    d["unit"] = r.unit;
    d["range"] = r.range;
    d["value"] = r.value;
    d["doc"] = r.doc;
    rows.append(d);
  }
  return rows;
}

std::string LeafSummary(Preset& p, const std::vector<Segment>& path) {
  std::string s;
  int shown = 0;
  for (const auto& c : p.Children(path)) {
    if (shown++ == 8) {
      s += ", ...";
      break;
    }
    s += s.empty() ? "" : ", ";
    if (c.kind == NodeKind::kTable) s += c.name + "={...}";
    else if (c.kind == NodeKind::kArray) s += c.name + "=[" + std::to_string(c.size) + " tables]";
    else s += c.name + "=" + std::string(py::repr(p.Get(Concat(path, c.name))));
  }
  return s;
}

template <class Cls>
void AddKeyAccess(Cls& cls) {
  // Shared by Preset (path = root) and PresetTable: the methods' path argument is
  // relative to the object.
  using T = typename Cls::type;
  auto root = [](T& self) -> Preset& {
    if constexpr (std::is_same_v<T, Node>) return *self.root;
    else return self;
  };
  auto base = [](T& self) -> std::vector<Segment> {
    if constexpr (std::is_same_v<T, Node>) return self.path;
    else return {};
  };
  cls.def("__getattr__", [=](T& self, const std::string& name) { return GetAttr(root(self), base(self), name); })
      .def("__setattr__",
           [=](T& self, const std::string& name, py::handle v) { SetAttr(root(self), base(self), name, v); })
      .def("__getitem__", [=](T& self, const std::string& key) { return root(self).Get(Concat(base(self), key)); })
      .def("__setitem__",
           [=](T& self, const std::string& key, py::handle v) { root(self).Set(Concat(base(self), key), v); })
      .def("__contains__",
           [=](T& self, const std::string& key) {
             try {
               root(self).KindAt(Concat(base(self), key));
               return true;
             } catch (const py::key_error&) {
               return false;
             } catch (const py::index_error&) {
               return false;
             }
           })
      .def(
          "get",
          [=](T& self, const std::string& key, py::object default_value) {
            try {
              return root(self).Get(Concat(base(self), key));
            } catch (const py::key_error&) {
              return default_value;
            } catch (const py::index_error&) {
              return default_value;
            }
          },
          py::arg("key"), py::arg("default") = py::none(),
          "The value at a key path relative to this table (e.g. 'bogie_types[0].primary_stiffness_N_per_m'), or "
          "`default` if there is no such key.")
      .def(
          "set", [=](T& self, const std::string& key, py::handle v) { root(self).Set(Concat(base(self), key), v); },
          py::arg("key"), py::arg("value"),
          "Sets the key path to value, checking its type and bound (railvib.PresetError naming the key, the value "
          "and the allowed range).")
      .def(
          "keys", [=](T& self) { return LeafKeys(root(self), base(self)); },
          "Every value key under this table, as full key paths (the keys of `railvib preset dump`).")
      .def(
          "children", [=](T& self) { return ChildNames(root(self), base(self)); },
          "The names of this table's own keys and sub-tables.")
      .def(
          "dump", [=](T& self) { return DumpRows(root(self), base(self)); },
          "`railvib preset dump` for this table: a list of {key, unit, range, value, doc}.")
      .def(
          "to_dict", [=](T& self) { return root(self).ToDict(base(self)); },
          "This table as nested dicts and lists (keys as in the preset file).")
      .def("__dir__", [=](py::object self) {
        py::list names = py::module_::import("builtins").attr("object").attr("__dir__")(self);
        T& t = self.cast<T&>();
        for (auto n : ChildNames(root(t), base(t))) names.append(n);
        return names;
      });
}

template <class P>
std::shared_ptr<PresetOf<P>> FromToml(io::PresetKind kind, const std::string& text, const std::string& source) {
  if constexpr (std::is_same_v<P, vehicle::VehicleParams>)
    return std::make_shared<PresetOf<P>>(io::ParseVehicle(text, source), source);
  else
    return std::make_shared<PresetOf<P>>(io::ParseSite(text, source), source);
  (void)kind;
}

template <class P>
void BindPresetClass(py::class_<PresetOf<P>, Preset, std::shared_ptr<PresetOf<P>>>& cls, io::PresetKind kind) {
  using Obj = PresetOf<P>;
  cls.def_static(
         "from_toml", [kind](const std::string& text, const std::string& source) { return FromToml<P>(kind, text, source); },
         py::arg("text"), py::arg("source") = "<string>",
         "Parses preset text (as `railvib preset show` prints it; `kind` must match). Strict, like a preset file: "
         "unknown and missing keys are errors.")
      .def("copy", [](const Obj& self) { return std::static_pointer_cast<Obj>(self.Clone()); },
           "An independent copy (what-if studies change the copy).")
      .def("__copy__", [](const Obj& self) { return std::static_pointer_cast<Obj>(self.Clone()); })
      .def("__deepcopy__", [](const Obj& self, py::dict) { return std::static_pointer_cast<Obj>(self.Clone()); })
      .def(py::pickle(
          [](const Obj& self) { return py::make_tuple(self.ToToml({}), self.source); },
          [kind](py::tuple t) {
            auto p = FromToml<P>(kind, t[0].cast<std::string>(), t[1].cast<std::string>());
            return p;
          }));
}

// railvib.Preset: the base of Vehicle and Site (key access, validate, TOML, save).
void BindPresetBase(py::module_& m) {
  auto preset = py::class_<Preset, std::shared_ptr<Preset>>(
      m, "Preset",
      "A vehicle or site preset (base of railvib.Vehicle and railvib.Site). Keys are those of `railvib preset "
      "dump`, with the SI unit in the name; read and change them as attributes (veh.bogie_types[0]."
      "primary_stiffness_N_per_m = 1.5e6) or by key path (veh['bogie_types[0].primary_stiffness_N_per_m']). "
      "Setting a key checks its type and bound at once; validate() adds the cross-field checks.");
  AddKeyAccess(preset);
  preset
      .def_property_readonly("kind", [](const Preset& p) { return std::string(io::KindWord(p.kind())); },
                             "'vehicle' or 'site'.")
      .def_property_readonly(
          "source", [](const Preset& p) { return p.source; },
          "Where the preset was loaded from (the name that error messages give it).")
      .def(
          "validate", [](const Preset& p) { p.Validate(); },
          "The preset's validation (bounds and cross-field checks), with the messages of `railvib preset check`. "
          "Raises railvib.PresetError naming the key, the value and the allowed range.")
      .def(
          "to_toml", [](const Preset& p, const std::string& header) { return p.ToToml(header); },
          py::arg("header") = "",
          "The preset as TOML text with each key's doc as a comment (loads back with load_vehicle/load_site or "
          "`railvib preset check`).")
      .def(
          "save",
          [](const Preset& p, const std::string& path, const std::string& header) {
            io::WriteFileAtomic(path, p.ToToml(header));
          },
          py::arg("path"), py::arg("header") = "", "Writes to_toml() to a file (atomically).")
      .def("__eq__",
           [](const Preset& a, py::handle b) {
             if (!py::isinstance<Preset>(b)) return false;
             const Preset& pb = b.cast<const Preset&>();
             return a.kind() == pb.kind() && a.ToToml({}) == pb.ToToml({});
           })
      .def("__repr__", [](Preset& p) {
        return "<railvib." + std::string(p.kind() == io::PresetKind::kVehicle ? "Vehicle" : "Site") + " '" + p.name() +
               "' from " + p.source + ">";
      });
  preset.attr("__hash__") = py::none();
}

// railvib.Vehicle and railvib.Site.
void BindVehicleAndSite(py::module_& m) {
  auto vehicle_cls = py::class_<VehiclePreset, Preset, std::shared_ptr<VehiclePreset>>(
      m, "Vehicle",
      "A vehicle preset ([Kouroussis2015] Table 1 per bogie type, and every bogie of the train). Load with "
      "railvib.load_vehicle(name_or_path, overrides={...}).");
  BindPresetClass(vehicle_cls, io::PresetKind::kVehicle);
  vehicle_cls
      .def(py::init([](const std::string& name, py::object overrides) { return LoadVehicleObject(name, overrides); }),
           py::arg("name_or_path") = "thalys", py::arg("overrides") = py::none(), "Same as railvib.load_vehicle.")
      .def(
          "axles",
          [](const VehiclePreset& v) {
            v.Validate();
            py::dict d;
            std::vector<double> x, n;
            std::vector<int> b, w;
            for (const auto& a : vehicle::Axles(v.params)) {
              x.push_back(a.position);
              n.push_back(a.static_load);
              b.push_back(a.bogie_index);
              w.push_back(a.wheelset_in_bogie);
            }
            d["position_m"] = py::cast(x);
            d["static_load_N"] = py::cast(n);
            d["bogie_index"] = py::cast(b);
            d["wheelset_in_bogie"] = py::cast(w);
            return d;
          },
          "Every axle, front to rear: position_m (from the nose), static_load_N (N = g (m_c + m_b + 2 m_w) / 2, "
          "whole axle), bogie_index, wheelset_in_bogie (0 front, 1 rear).");

  auto site_cls = py::class_<SitePreset, Preset, std::shared_ptr<SitePreset>>(
      m, "Site",
      "A site preset: track ([Kouroussis2015] Table 3), foundation and soil (Table 4), rail unevenness (Eq. 3). "
      "Load with railvib.load_site(name_or_path, overrides={...}).");
  BindPresetClass(site_cls, io::PresetKind::kSite);
  site_cls.def(py::init([](const std::string& name, py::object overrides) { return LoadSiteObject(name, overrides); }),
               py::arg("name_or_path") = "mevergnies", py::arg("overrides") = py::none(),
               "Same as railvib.load_site.");
}

// railvib.PresetTable and railvib.PresetTableArray: views of a preset's tables.
void BindPresetTables(py::module_& m) {
  auto node = py::class_<Node>(m, "PresetTable",
                               "A table of a preset (e.g. veh.contact, veh.bogie_types[0]): a view, so setting its "
                               "keys changes the preset. Same key access as railvib.Preset, relative to the table.");
  AddKeyAccess(node);
  node.def_property_readonly("path", [](const Node& n) { return JoinPath(n.path); }, "The table's key path.")
      .def("__repr__", [](Node& n) {
        return "<railvib.PresetTable '" + JoinPath(n.path) + "' of " + io::KindWord(n.root->kind()) + " '" +
               n.root->name() + "': " + LeafSummary(*n.root, n.path) + ">";
      });

  py::class_<NodeList>(m, "PresetTableArray",
                       "A table array of a preset (e.g. veh.bogie_types, veh.bogies): index it for its tables.")
      .def("__len__", [](const NodeList& l) { return l.root->ArraySize(l.path); })
      .def("__getitem__",
           [](const NodeList& l, long i) {
             const auto n = static_cast<long>(l.root->ArraySize(l.path));
             if (i < 0) i += n;
             auto path = l.path;
             path.back().index = i < 0 ? n : i;  // out of range -> IndexError naming the range
             return l.root->Get(path);
           })
      .def("__iter__",
           [](const NodeList& l) {
             py::list items;
             for (std::size_t i = 0; i < l.root->ArraySize(l.path); ++i) {
               auto path = l.path;
               path.back().index = static_cast<long>(i);
               items.append(l.root->Get(path));
             }
             return py::iter(items);
           })
      .def_property_readonly("path", [](const NodeList& l) { return JoinPath(l.path); })
      .def(
          "to_list",
          [](const NodeList& l) {
            py::list out;
            for (std::size_t i = 0; i < l.root->ArraySize(l.path); ++i) {
              auto path = l.path;
              path.back().index = static_cast<long>(i);
              out.append(l.root->ToDict(path));
            }
            return out;
          },
          "The tables as a list of dicts.")
      .def("__repr__", [](const NodeList& l) {
        return "<railvib.PresetTableArray '" + JoinPath(l.path) + "' of " + io::KindWord(l.root->kind()) + " '" +
               l.root->name() + "': " + std::to_string(l.root->ArraySize(l.path)) + " tables>";
      });
}

// load_vehicle, load_site, builtin_presets, preset_text.
void BindPresetFunctions(py::module_& m) {
  m.def("load_vehicle", &LoadVehicleObject, py::arg("name_or_path") = "thalys", py::arg("overrides") = py::none(),
        "Loads a vehicle preset: a built-in name (thalys, eurostar, ice, freight) or a path to a .toml file.\n\n"
        "overrides: {key: value} (keys of `railvib preset dump`, e.g. {'bogie_types[0].primary_stiffness_N_per_m': "
        "1.5e6}) or a list of 'key=value' strings, applied before reading, as the CLI's --set-vehicle. Reading is "
        "strict and is followed by the preset's validation; errors are railvib.PresetError (a ValueError) with the "
        "CLI's message and the fields key, value, allowed (and assignment for an override).");
  m.def("load_site", &LoadSiteObject, py::arg("name_or_path") = "mevergnies", py::arg("overrides") = py::none(),
        "Loads a site preset (built-in: mevergnies) or a .toml file; overrides as load_vehicle's (the CLI's "
        "--set-site).");
  m.def(
      "builtin_presets",
      [] {
        py::dict d;
        d["vehicle"] = io::BuiltinNames(io::PresetKind::kVehicle);
        d["site"] = io::BuiltinNames(io::PresetKind::kSite);
        return d;
      },
      "The built-in preset names by kind (`railvib preset list`).");
  m.def(
      "preset_text",
      [](const std::string& name_or_path, const std::string& kind) {
        if (kind != "vehicle" && kind != "site")
          throw ConfigError("kind '" + kind + "' is not one of the accepted values: \"vehicle\", \"site\"");
        return io::ResolvePreset(kind == "vehicle" ? io::PresetKind::kVehicle : io::PresetKind::kSite, name_or_path)
            .text;
      },
      py::arg("name_or_path"), py::arg("kind") = "vehicle",
      "A preset's TOML text, to copy and edit (`railvib preset show`).");
}

}  // namespace

void RegisterPresets(py::module_& m) {
  BindPresetBase(m);
  BindVehicleAndSite(m);
  BindPresetTables(m);
  BindPresetFunctions(m);
}

}  // namespace railvib::python
