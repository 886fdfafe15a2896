// railvib.Screening's C++ object, for the functions that take a site or a Screening
// (tune, verify): a Screening argument shares its caches with them.
#pragma once

#include <memory>

#include <pybind11/pybind11.h>

#include "presets.hpp"
#include "railvib/screening/screening.hpp"

namespace railvib::python {

namespace py = pybind11;

/// What railvib.Screening holds.
struct PyScreening {
  std::unique_ptr<screening::Screening> screen;
  std::shared_ptr<SitePreset> site;  ///< the copy it was built from (validated)
};

/// A site argument: a railvib.Screening (its caches are used and kept), or a railvib.Site
/// or a preset name or path (a new Screening with the default settings, as the CLI's).
class ScreeningRef {
 public:
  explicit ScreeningRef(py::handle site_or_screening);
  const screening::Screening& operator*() const { return *screen_; }
  const screening::Screening* operator->() const { return screen_; }
  const std::shared_ptr<SitePreset>& site_object() const { return site_; }

 private:
  py::object keep_;  ///< the Python Screening, kept alive while this refers to it
  std::unique_ptr<screening::Screening> own_;
  const screening::Screening* screen_ = nullptr;
  std::shared_ptr<SitePreset> site_;
};

inline ScreeningRef ScreeningOf(py::handle site_or_screening) { return ScreeningRef(site_or_screening); }

}  // namespace railvib::python
