// railvib.Screening's C++ object, for the functions that take a site or a Screening
// (tune, verify): a Screening argument shares its caches with them.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include <pybind11/pybind11.h>

#include "presets.hpp"
#include "railvib/screening/screening.hpp"
#include "railvib/study/screen_assessment.hpp"

namespace railvib::python {

namespace py = pybind11;

/// railvib.Screening's progress callback (its `progress` argument): the Python
/// callable(stage, fraction), called during first runs (the Green's table, each receiver's
/// transfers) on the thread that called run() only, with the GIL taken (the worker threads'
/// calls are skipped). An exception it raises is kept and the callable not called again
/// until run() re-raises it after the run (the screening has no cancel hook).
struct ScreeningProgress {
  py::object callable;
  std::atomic<unsigned long> caller{0};  ///< PyThread_get_thread_ident() of the running call
  std::optional<py::error_already_set> error;  ///< guarded by the GIL
  ~ScreeningProgress();
  void operator()(const std::string& stage, double fraction);
  /// Before a run: the caller's thread, no kept error.
  void Begin();
  /// After a run: re-raises the kept error, if any (the run's scope guard resets `caller`).
  void End();
};

/// What railvib.Screening holds.
struct PyScreening {
  std::unique_ptr<screening::Screening> screen;
  std::shared_ptr<SitePreset> site;  ///< the copy it was built from (validated)
  std::shared_ptr<ScreeningProgress> progress;  ///< nullptr: none
};

/// The numerical settings of a new Screening: `settings` (a railvib.ScreeningSettings),
/// or the settings preset `preset` (a built-in name such as "default", or a path to a
/// .toml file of kind = "screening"; None: "default") with `overrides` (a dict {key:
/// value} or a list of "key=value", keys under [screening], the prefix optional), as the
/// CLI's --screening and --set-screening. Neither given: the defaults. @throws ConfigError
/// for both given, io::OverrideError / ConfigError for a bad preset or override.
screening::ScreeningSettings SettingsOf(py::handle settings, py::handle preset, py::handle overrides);

/// A site argument: a railvib.Screening (its caches and settings are used and kept), or a
/// railvib.Site or a preset name or path (a new Screening with the settings of the
/// settings preset `preset` and its `overrides`, as SettingsOf; a Screening with either
/// given is a ConfigError: it has its settings).
class ScreeningRef {
 public:
  explicit ScreeningRef(py::handle site_or_screening, py::handle preset = py::none(),
                        py::handle overrides = py::none());
  const screening::Screening& operator*() const { return *screen_; }
  const screening::Screening* operator->() const { return screen_; }
  const std::shared_ptr<SitePreset>& site_object() const { return site_; }

 private:
  py::object keep_;  ///< the Python Screening, kept alive while this refers to it
  std::unique_ptr<screening::Screening> own_;
  const screening::Screening* screen_ = nullptr;
  std::shared_ptr<SitePreset> site_;
};

/// The CLI's --assess, --criteria and --passages from the keywords assess (criteria specs,
/// a list or comma-separated), criteria (files) and passages (screening.cpp).
study::AssessSettings AssessOptionsOf(py::handle assess, py::handle criteria, py::handle passages);
/// The CLI's plan of the criteria, its messages naming the keywords, not the CLI's flags.
study::AssessmentPlan PlanOf(const study::AssessSettings& o);

inline ScreeningRef ScreeningOf(py::handle site_or_screening, py::handle preset = py::none(),
                                py::handle overrides = py::none()) {
  return ScreeningRef(site_or_screening, preset, overrides);
}

}  // namespace railvib::python
