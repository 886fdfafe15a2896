// Helpers shared by the bindings: numpy arrays from Eigen vectors, long-format tables
// (to_records / to_dataframe), argument checks with the CLI's messages, and Ctrl-C.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "railvib/core/format.hpp"
#include "railvib/core/types.hpp"
#include "railvib/soil/greens_table.hpp"

namespace railvib::python {

namespace py = pybind11;

// ------------------------------------------------------------------ arrays (copies)
py::array_t<double> Array(const Vec& v);
py::array_t<double> Array(const std::vector<double>& v);
py::array_t<std::complex<double>> Array(const CVec& v);
/// Rows stacked into a 2-D array (rows of equal length; an empty list gives shape (0, 0)).
py::array_t<double> Stack(const std::vector<const Vec*>& rows);
py::array_t<std::complex<double>> Stack(const std::vector<const CVec*>& rows);
py::array_t<double> Array(const Mat& m);  ///< row-major copy of an Eigen matrix

// ------------------------------------------------------------------ long tables
/// A table of named columns (numbers or text), the in-memory form of a CSV file of the CLI.
struct Table {
  std::vector<std::string> names;
  std::vector<std::variant<std::vector<double>, std::vector<std::string>>> columns;
  std::vector<bool> integer;  ///< per column: numbers that are whole (seed, realisations)

  std::size_t AddNumbers(std::string name, bool is_integer = false);
  std::size_t AddText(std::string name);
  std::vector<double>& Numbers(std::size_t c) { return std::get<std::vector<double>>(columns[c]); }
  std::vector<std::string>& Texts(std::size_t c) { return std::get<std::vector<std::string>>(columns[c]); }

  /// The table of a CSV text as the CLI writes it (header line, RFC 4180 quoting):
  /// the columns in `text_columns` as str, the others as numbers, an empty number cell
  /// NaN; a column in `integer_columns` gives ints unless it has an empty cell.
  /// @throws InternalError on a cell that is not a number.
  static Table FromCsv(const std::string& text, const std::vector<std::string>& text_columns,
                       const std::vector<std::string>& integer_columns);

  /// list of dicts, one per row (Python floats, ints and strs).
  py::list Records() const;
  /// {column: numpy array or list of str}, in column order.
  py::dict Columns() const;
  /// pandas.DataFrame(Columns()); ImportError naming pandas if it is not installed.
  py::object DataFrame() const;
};

// ------------------------------------------------------------------ arguments
/// Largest seed (the CLI's kMaxSeed, src/cli/cli_common.hpp: seeds go into JSON as
/// signed 64-bit integers).
inline constexpr std::uint64_t kMaxSeed = 9223372036854775807ULL;
/// A seed in [0, kMaxSeed]. @throws ConfigError naming `what`, the value and the range.
std::uint64_t SeedArg(const std::string& what, py::handle seed);
/// A list of numbers (a scalar is a list of one). @throws py::type_error.
std::vector<double> NumbersArg(const std::string& what, py::handle v);
/// Each value > 0 and finite. @throws ConfigError naming `what`.
void CheckPositive(const std::string& what, const std::vector<double>& v);
/// "min:max:step" [Hz] as the CLI's --f, or a list of frequencies [Hz].
std::vector<double> FrequencyArg(const std::string& what, py::handle f);

// ------------------------------------------------------------------ Ctrl-C
/// Ctrl-C for long runs that release the GIL. Poll() may be called from any thread;
/// only the Python main thread can see a signal (PyErr_CheckSignals there), and it
/// raises the flag for all the others. A run that polls throws Interrupted when the
/// flag is up; the binding then restores the Python exception (KeyboardInterrupt) with
/// Rethrow(). `progress` (a Python callable, optional) gets the fraction done on the
/// main thread.
class Interrupt {
 public:
  explicit Interrupt(py::object progress = py::none());
  ~Interrupt();
  /// true if the run must stop. Takes the GIL on the main thread only.
  bool Poll(double fraction = -1.0);
  /// Poll(), throwing Interrupted when it says stop.
  void Check(double fraction = -1.0);
  /// If Poll() stopped the run, raise its Python exception (the caller holds the GIL).
  void Rethrow();
  bool stopped() const { return stopped_.load(); }

  struct Interrupted : std::exception {
    const char* what() const noexcept override { return "interrupted"; }
  };

 private:
  std::atomic<bool> stopped_{false};
  std::optional<py::error_already_set> error_;
  py::object progress_;
  unsigned long main_thread_;
};

/// The module's Green's tables in memory (soil/greens_table.hpp), shared by every
/// Screening it makes (railvib.clear_table_cache() empties it).
std::shared_ptr<soil::GreensTableCache> ModuleTables();

/// A RuntimeWarning if RAILVIB_CACHE_MAX_GB is set but not a size (io/directory_store.hpp
/// CacheSizeLimit: the store then keeps the default limit, where the CLI refuses to run).
/// The variable is read again at every cache write, so the module checks it at import and
/// at each new Screening.
void WarnIfCacheLimitBad();

}  // namespace railvib::python
