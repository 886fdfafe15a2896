// The before/after report of a suspension tuning, as `railvib tune` prints and writes it
// and the Python module's tune() returns it: the table's rows (parameters, modes, static
// deflection, levels, objective terms and, with --verify, the time domain's levels) and
// the reasons the run fails (no convergence, ride constraints violated at the optimum).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "railvib/optimisation/vehicle_tuning.hpp"
#include "railvib/study/tuning_confirmation.hpp"

namespace railvib::study {

/// One row of the before/after table.
struct TuneRow {
  std::string section, quantity, unit;  ///< section: parameter | mode | static | level | objective | verify
  double before = 0.0, after = 0.0;     ///< [unit]
  double before_se = 0.0, after_se = 0.0;  ///< standard errors over the seeds [unit]
  bool db = false;         ///< before/after are levels in dB: the change is their difference
  bool no_change = false;  ///< a label-like value (a band centre): no change column
  /// 100 (after - before) / before [%]; 0 for dB levels, labels and before = 0.
  double change_percent() const {
    return !db && !no_change && before != 0.0 ? 100.0 * (after - before) / before : 0.0;
  }
  /// after - before for dB levels [dB]; 0 otherwise.
  double change_db() const { return db ? after - before : 0.0; }
};

/// The label of objective term i: "<speed> km/h, <distance> m" (terms run over speeds,
/// then distances).
std::string TuneTerm(const optimisation::TuningSetup& setup, std::size_t i);

/// The table's rows of `result` (setup with its weights filled in), and those of the
/// time-domain confirmation if given.
std::vector<TuneRow> TuneRows(const optimisation::TuningSetup& setup, const optimisation::TuningResult& result,
                              const Confirmation* confirmation = nullptr);

/// Why the tuning fails, one sentence each; empty: it succeeded.
std::vector<std::string> TuneFailures(const optimisation::TuningResult& result);

}  // namespace railvib::study
