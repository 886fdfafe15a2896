#include "errors.hpp"

#include <limits>
#include <regex>

#include <pybind11/stl.h>

#include "railvib/core/error.hpp"
#include "railvib/io/preset_loader.hpp"
#include "railvib/io/toml_archive.hpp"

namespace railvib::python {

namespace {

// The exception classes, created once in RegisterErrors. Leaked on purpose: they live as
// long as the interpreter, and a static py::object would be destroyed after it.
PyObject* g_error = nullptr;
PyObject* g_config_error = nullptr;
PyObject* g_preset_error = nullptr;
PyObject* g_numerical_error = nullptr;
PyObject* g_internal_error = nullptr;

PyObject* NewException(py::module_& m, const char* name, const char* doc, py::tuple bases, py::dict attrs) {
  const std::string qualified = std::string("railvib.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), attrs.ptr());
  if (type == nullptr) throw py::error_already_set();
  m.attr(name) = py::handle(type);
  return type;
}

py::object OptionalStr(const std::optional<std::string>& s) { return s ? py::object(py::str(*s)) : py::none(); }
py::object OptionalFloat(const std::optional<double>& x) { return x ? py::object(py::float_(*x)) : py::none(); }

// value: a float where the message wrote a number, else the text.
py::object ValueObject(const std::optional<std::string>& s) {
  if (!s) return py::none();
  if (const auto v = io::ParseFiniteDouble(*s)) return py::float_(*v);
  return py::str(*s);
}

void RaisePresetError(const std::string& message, const io::OverrideError* override_error) {
  const PresetFields f = ParsePresetFields(override_error ? override_error->reason : message);
  py::object exc = py::reinterpret_borrow<py::object>(g_preset_error)(message);
  exc.attr("key") = OptionalStr(f.key);
  exc.attr("value") = ValueObject(f.value);
  exc.attr("allowed") = OptionalStr(f.allowed);
  exc.attr("lower") = OptionalFloat(f.lower);
  exc.attr("upper") = OptionalFloat(f.upper);
  exc.attr("accepted") = f.accepted.empty() ? py::object(py::none()) : py::object(py::cast(f.accepted));
  if (override_error) {
    exc.attr("assignment") = override_error->assignment;
    exc.attr("preset") = override_error->preset;
    exc.attr("reason") = override_error->reason;
  }
  PyErr_SetObject(g_preset_error, exc.ptr());
}

}  // namespace

PresetFields ParsePresetFields(const std::string& message) {
  PresetFields f;
  static const std::regex key_re(R"re(key '([^']+)')re");
  static const std::regex value_re(R"re(key '[^']+' = ("([^"]*)"|[^\s:;,]+))re");
  static const std::regex range_re(R"re(allowed range ([\[(][^\])]*[\])]))re");
  static const std::regex accepted_re(R"re(accepted values: (.*)$)re");
  static const std::regex quoted_re(R"re("([^"]*)")re");
  std::smatch m;
  if (std::regex_search(message, m, key_re)) f.key = m[1].str();
  if (std::regex_search(message, m, value_re)) f.value = m[2].matched ? m[2].str() : m[1].str();
  if (std::regex_search(message, m, range_re)) {
    f.allowed = m[1].str();
    // "(lo, hi]": the ends, "inf" and "-inf" as infinities.
    const std::string inner = f.allowed->substr(1, f.allowed->size() - 2);
    const auto comma = inner.find(',');
    if (comma != std::string::npos) {
      auto end = [](std::string s) -> std::optional<double> {
        while (!s.empty() && s.front() == ' ') s.erase(0, 1);
        if (s == "inf") return std::numeric_limits<double>::infinity();
        if (s == "-inf") return -std::numeric_limits<double>::infinity();
        return io::ParseFiniteDouble(s);
      };
      f.lower = end(inner.substr(0, comma));
      f.upper = end(inner.substr(comma + 1));
    }
  } else if (std::regex_search(message, m, accepted_re)) {
    f.allowed = m[1].str();
    const std::string list = m[1].str();
    for (auto it = std::sregex_iterator(list.begin(), list.end(), quoted_re); it != std::sregex_iterator(); ++it)
      f.accepted.push_back((*it)[1].str());
  }
  return f;
}

void RegisterErrors(py::module_& m) {
  auto attrs = [](bool preset) {
    py::dict d;
    if (preset)
      for (const char* a : {"key", "value", "allowed", "lower", "upper", "accepted", "assignment", "preset", "reason"})
        d[a] = py::none();
    return d;
  };
  g_error = NewException(m, "Error", "Base class of railvib's errors.", py::make_tuple(py::handle(PyExc_Exception)),
                         attrs(false));
  g_config_error = NewException(
      m, "ConfigError",
      "Bad input a user can fix: an option, a case, a file (the CLI's exit code 2). The message names the "
      "option or key, the value and the allowed range.",
      py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError)), attrs(false));
  g_preset_error = NewException(
      m, "PresetError",
      "A preset key with a bad value (a ConfigError, so a ValueError). Attributes (None where the message does "
      "not give them): key (the key path, as `railvib preset dump` lists it), value (float, or the text), allowed "
      "(the allowed range or accepted values, as written in the message), lower and upper (the range's ends), "
      "accepted (list of the accepted values); for an override given to load_vehicle/load_site: assignment "
      "('key=value'), preset (its source) and reason (the message without them).",
      py::make_tuple(py::handle(g_config_error)), attrs(true));
  g_numerical_error = NewException(
      m, "NumericalError",
      "A computation that could not give a trustworthy answer (no convergence, an energy-balance violation, "
      "...; the CLI's exit code 1).",
      py::make_tuple(py::handle(g_error), py::handle(PyExc_RuntimeError)), attrs(false));
  g_internal_error = NewException(m, "InternalError", "A broken internal invariant: a bug in railvib.",
                                  py::make_tuple(py::handle(g_error), py::handle(PyExc_RuntimeError)), attrs(false));

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const io::OverrideError& e) {
      RaisePresetError(e.what(), &e);
    } catch (const PresetErrorEx& e) {
      RaisePresetError(e.what(), nullptr);
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      if (ParsePresetFields(what).key) RaisePresetError(what, nullptr);
      else PyErr_SetString(g_config_error, what.c_str());
    } catch (const NumericalError& e) {
      PyErr_SetString(g_numerical_error, e.what());
    } catch (const InternalError& e) {
      PyErr_SetString(g_internal_error, e.what());
    }
  });
}

}  // namespace railvib::python
