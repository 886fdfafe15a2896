// railvib's exceptions in Python (STYLE.md section 8: ConfigError for input a user can
// fix, NumericalError for a computation that failed, InternalError for a bug):
//
//   railvib.Error(Exception)
//   ├── railvib.ConfigError(Error, ValueError)       bad input: an option, a case, a file
//   │   └── railvib.PresetError(ConfigError)         a preset key: .key .value .allowed ...
//   ├── railvib.NumericalError(Error, RuntimeError)  no trustworthy answer (no convergence, ...)
//   └── railvib.InternalError(Error, RuntimeError)   a broken invariant: a bug in railvib
//
// The C++ library's ConfigError carries only its message (no structured fields), and
// every message about a preset key has the form the library's validation writes,
//   key '<path>' = <value> is outside the allowed range <range>
//   key '<path>' = "<value>" is not one of the accepted values: "a", "b"
//   key '<path>' = <value> <why>          (cross-field checks)
// so PresetError's fields are parsed from it (ParsePresetFields): key, value (a float
// where it is a number, else the text), allowed (the range or the accepted values, as
// written), lower/upper (the range's ends) and accepted (the values). A field the
// message does not give is None. An override error (io::OverrideError, from
// load_vehicle(..., overrides=...)) adds .assignment ("key=value") and .preset.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

namespace railvib::python {

namespace py = pybind11;

/// The fields of a preset error message (see the file comment).
struct PresetFields {
  std::optional<std::string> key;
  std::optional<std::string> value;  ///< as written (quotes removed from text)
  std::optional<std::string> allowed;
  std::optional<double> lower, upper;
  std::vector<std::string> accepted;
};
PresetFields ParsePresetFields(const std::string& message);

/// A preset error raised by the binding itself (a key set from Python, an unknown key):
/// translated into railvib.PresetError with the fields of its message.
class PresetErrorEx : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Creates the exception classes in `m` and registers the translator of the C++
/// exceptions (ConfigError, io::OverrideError, NumericalError, InternalError).
void RegisterErrors(py::module_& m);

}  // namespace railvib::python
