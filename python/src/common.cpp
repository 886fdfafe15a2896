#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include <pybind11/stl.h>

#include "railvib/core/error.hpp"
#include "railvib/io/directory_store.hpp"
#include "railvib/io/toml_archive.hpp"

namespace railvib::python {

py::array_t<double> Array(const Vec& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

py::array_t<double> Array(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array_t<std::complex<double>> Array(const CVec& v) {
  py::array_t<std::complex<double>> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

namespace {
template <class T, class V>
py::array_t<T> StackRows(const std::vector<const V*>& rows) {
  const py::ssize_t n = rows.empty() ? 0 : static_cast<py::ssize_t>(rows.front()->size());
  py::array_t<T> a({static_cast<py::ssize_t>(rows.size()), n});
  T* out = a.mutable_data();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (static_cast<py::ssize_t>(rows[r]->size()) != n) throw InternalError("Stack: rows of different lengths");
    std::copy(rows[r]->data(), rows[r]->data() + n, out + static_cast<py::ssize_t>(r) * n);
  }
  return a;
}
}  // namespace

py::array_t<double> Stack(const std::vector<const Vec*>& rows) { return StackRows<double>(rows); }
py::array_t<std::complex<double>> Stack(const std::vector<const CVec*>& rows) {
  return StackRows<std::complex<double>>(rows);
}

py::array_t<double> Array(const Mat& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) r(i, j) = m(i, j);
  return a;
}

// ------------------------------------------------------------------ Table

std::size_t Table::AddNumbers(std::string name, bool is_integer) {
  names.push_back(std::move(name));
  columns.emplace_back(std::vector<double>{});
  integer.push_back(is_integer);
  return names.size() - 1;
}

std::size_t Table::AddText(std::string name) {
  names.push_back(std::move(name));
  columns.emplace_back(std::vector<std::string>{});
  integer.push_back(false);
  return names.size() - 1;
}

Table Table::FromCsv(const std::string& text, const std::vector<std::string>& text_columns,
                     const std::vector<std::string>& integer_columns) {
  // Rows of cells, with "..." quoting ("" inside a quoted cell is one quote).
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          cell += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cell += ch;
      }
      continue;
    }
    any = true;
    if (ch == '"') quoted = true;
    else if (ch == ',') row.push_back(std::move(cell)), cell.clear();
    else if (ch == '\r') continue;
    else if (ch == '\n') {
      row.push_back(std::move(cell));
      cell.clear();
      rows.push_back(std::move(row));
      row.clear();
      any = false;
    } else {
      cell += ch;
    }
  }
  if (any || !cell.empty() || !row.empty()) {
    row.push_back(std::move(cell));
    rows.push_back(std::move(row));
  }
  Table t;
  if (rows.empty()) return t;
  const auto& header = rows.front();
  auto in = [](const std::vector<std::string>& v, const std::string& x) {
    return std::find(v.begin(), v.end(), x) != v.end();
  };
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (in(text_columns, header[c])) {
      const auto k = t.AddText(header[c]);
      for (std::size_t r = 1; r < rows.size(); ++r) t.Texts(k).push_back(c < rows[r].size() ? rows[r][c] : "");
      continue;
    }
    bool is_integer = in(integer_columns, header[c]);
    const auto k = t.AddNumbers(header[c]);
    auto& col = t.Numbers(k);
    for (std::size_t r = 1; r < rows.size(); ++r) {
      const std::string x = c < rows[r].size() ? rows[r][c] : "";
      if (x.empty()) {
        col.push_back(std::numeric_limits<double>::quiet_NaN());
        is_integer = false;
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(x.c_str(), &end);
      if (end != x.c_str() + x.size())
        throw InternalError("CSV column '" + header[c] + "': '" + x + "' is not a number");
      col.push_back(v);
    }
    t.integer[k] = is_integer;
  }
  return t;
}

py::list Table::Records() const {
  const std::size_t n =
      columns.empty() ? 0 : std::visit([](const auto& c) { return c.size(); }, columns.front());
  std::vector<py::str> keys(names.begin(), names.end());
  py::list out;
  for (std::size_t i = 0; i < n; ++i) {
    py::dict row;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (const auto* num = std::get_if<std::vector<double>>(&columns[c])) {
        if (integer[c]) row[keys[c]] = py::int_(static_cast<long long>((*num)[i]));
        else row[keys[c]] = py::float_((*num)[i]);
      } else {
        row[keys[c]] = py::str(std::get<std::vector<std::string>>(columns[c])[i]);
      }
    }
    out.append(row);
  }
  return out;
}

py::dict Table::Columns() const {
  py::dict out;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (const auto* num = std::get_if<std::vector<double>>(&columns[c])) {
      if (integer[c]) {
        py::array_t<long long> a(static_cast<py::ssize_t>(num->size()));
        for (std::size_t i = 0; i < num->size(); ++i) a.mutable_data()[i] = static_cast<long long>((*num)[i]);
        out[py::str(names[c])] = a;
      } else {
        out[py::str(names[c])] = Array(*num);
      }
    } else {
      out[py::str(names[c])] = py::cast(std::get<std::vector<std::string>>(columns[c]));
    }
  }
  return out;
}

py::object Table::DataFrame() const {
  py::module_ pd;
  try {
    pd = py::module_::import("pandas");
  } catch (const py::error_already_set& e) {
    if (!e.matches(PyExc_ImportError)) throw;
    throw py::import_error(
        "to_dataframe needs pandas (Debian: apt-get install python3-pandas); to_records() gives the same rows "
        "as a list of dicts");
  }
  return pd.attr("DataFrame")(Columns(), py::arg("columns") = py::cast(names));
}

// ------------------------------------------------------------------ arguments

std::uint64_t SeedArg(const std::string& what, py::handle seed) {
  const std::string range = "[0, " + std::to_string(kMaxSeed) + "]";
  if (PyBool_Check(seed.ptr()) || !PyIndex_Check(seed.ptr()))
    throw ConfigError(what + " " + std::string(py::repr(seed)) + ": expected a whole number in " + range);
  const py::int_ i = py::reinterpret_steal<py::int_>(PyNumber_Index(seed.ptr()));
  if (i < py::int_(0) || i > py::int_(kMaxSeed))
    throw ConfigError(what + " " + std::string(py::repr(i)) + " is outside the allowed range " + range);
  return i.cast<std::uint64_t>();
}

std::vector<double> NumbersArg(const std::string& what, py::handle v) {
  std::vector<double> out;
  auto one = [&](py::handle x) {
    if (PyBool_Check(x.ptr()) || PyUnicode_Check(x.ptr()) ||
        !(PyFloat_Check(x.ptr()) || PyLong_Check(x.ptr()) || PyObject_HasAttrString(x.ptr(), "__float__")))
      throw py::type_error(what + ": expected numbers, got " +
                           std::string(py::str(py::type::handle_of(x).attr("__name__"))));
    out.push_back(x.cast<double>());
  };
  if (PyUnicode_Check(v.ptr())) throw py::type_error(what + ": expected a number or a list of numbers, not a string");
  if (PySequence_Check(v.ptr()) || py::hasattr(v, "__iter__")) {
    for (py::handle x : py::iter(v)) one(x);
  } else {
    one(v);
  }
  return out;
}

void CheckPositive(const std::string& what, const std::vector<double>& v) {
  if (v.empty()) throw ConfigError(what + ": expected at least one positive number");
  for (double x : v)
    if (!(x > 0.0) || !std::isfinite(x))
      throw ConfigError(what + " = " + GeneralNumber(x) + " is outside the allowed range (0, inf)");
}

std::vector<double> FrequencyArg(const std::string& what, py::handle f) {
  if (PyUnicode_Check(f.ptr())) {
    // The CLI's --f min:max:step (src/cli/cli_common.cpp ParseFrequencyGrid, FrequencyGrid::Values).
    const std::string text = f.cast<std::string>();
    double lo = 0.0, hi = 0.0, step = 0.0;
    char c1 = 0, c2 = 0;
    std::istringstream in(text);
    if (!(in >> lo >> c1 >> hi >> c2 >> step) || c1 != ':' || c2 != ':' || !in.eof())
      throw ConfigError(what + " '" + text + "': expected min:max:step in Hz, e.g. 0:100:0.2");
    if (!(lo >= 0.0) || !(hi > lo) || !(step > 0.0))
      throw ConfigError(what + " '" + text + "': need 0 <= min < max and step > 0 (Hz)");
    if ((hi - lo) / step > 1e6) throw ConfigError(what + " '" + text + "': more than 1e6 frequencies; use a larger step");
    std::vector<double> out;
    const long n = std::lround(std::floor((hi - lo) / step + 1e-9));
    for (long i = 0; i <= n; ++i) out.push_back(lo + static_cast<double>(i) * step);
    return out;
  }
  std::vector<double> out = NumbersArg(what, f);
  if (out.empty()) throw ConfigError(what + ": give at least one frequency");
  for (double x : out)
    if (!(x >= 0.0) || !std::isfinite(x))
      throw ConfigError(what + " = " + GeneralNumber(x) + " Hz is outside the allowed range [0, inf) Hz");
  return out;
}

// ------------------------------------------------------------------ Interrupt

Interrupt::Interrupt(py::object progress) : progress_(std::move(progress)) {
  main_thread_ = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
}

Interrupt::~Interrupt() = default;

bool Interrupt::Poll(double fraction) {
  if (stopped_.load()) return true;
  if (PyThread_get_thread_ident() != main_thread_) return false;  // signals reach the main thread only
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) {
    error_.emplace();
    stopped_ = true;
    return true;
  }
  if (fraction >= 0.0 && !progress_.is_none()) {
    try {
      progress_(fraction);
    } catch (py::error_already_set& e) {
      e.restore();
      error_.emplace();
      stopped_ = true;
      return true;
    }
  }
  return false;
}

void Interrupt::Check(double fraction) {
  if (Poll(fraction)) throw Interrupted();
}

void Interrupt::Rethrow() {
  if (error_) {
    py::error_already_set e = std::move(*error_);
    error_.reset();
    throw e;
  }
}

void WarnIfCacheLimitBad() {
  try {
    (void)io::CacheSizeLimit();
  } catch (const ConfigError& e) {
    const std::string text = std::string(e.what()) + "; the cache keeps its default limit of " +
                             GeneralNumber(io::kDefaultCacheLimitGiB) + " GiB";
    py::module_::import("warnings").attr("warn")(text, py::handle(PyExc_RuntimeWarning), 2);
  }
}

std::shared_ptr<soil::GreensTableCache> ModuleTables() {
  static const auto tables = std::make_shared<soil::GreensTableCache>();
  return tables;
}

}  // namespace railvib::python
