// The parts of the module railvib._core, one Register function per file.
#pragma once

#include <pybind11/pybind11.h>

#include "railvib/optimisation/attenuation_fit.hpp"

namespace railvib::python {

namespace py = pybind11;

void RegisterScreening(py::module_& m);  // screening.cpp: Screening, ScreenResult, write_screen
void RegisterCommands(py::module_& m);   // commands.cpp: modes, receptance, greens, fit_attenuation
void RegisterTune(py::module_& m);       // tune.cpp: tune
void RegisterVerify(py::module_& m);     // verify.cpp: verify, TrainTrackSettings
// sensitivity: the `railvib sensitivity` command arrives from another branch; its binding
// goes into sensitivity.cpp with a RegisterSensitivity(m) here (python/railvib/__init__.py
// has the placeholder that says so).

/// An attenuation fit as a dict with the keys of `railvib fit --json` (one group).
py::dict FitResultDict(const optimisation::AttenuationFitResult& f);

}  // namespace railvib::python
