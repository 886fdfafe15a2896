// The parts of the module railvib._core, one Register function per file.
#pragma once

#include <pybind11/pybind11.h>

#include "railvib/optimisation/attenuation_fit.hpp"
#include "railvib/screening/receiver_levels.hpp"

namespace railvib::python {

namespace py = pybind11;

void RegisterScreening(py::module_& m);  // screening.cpp: Screening, ScreenResult, write_screen
void RegisterCommands(py::module_& m);   // commands.cpp: modes, receptance, greens, fit_attenuation
void RegisterTune(py::module_& m);       // tune.cpp: tune
void RegisterVerify(py::module_& m);     // verify.cpp: verify, TrainTrackSettings
void RegisterSensitivity(py::module_& m);  // sensitivity.cpp: sensitivity, SensitivityResult
void RegisterAssess(py::module_& m);       // assess.cpp: assess, AssessResult

/// An attenuation fit as a dict with the keys of `railvib fit --json` (one group).
py::dict FitResultDict(const optimisation::AttenuationFitResult& f);

/// A band range: "LOWEST:HIGHEST" as the CLI's --bands, or (lowest_hz, highest_hz) [Hz]
/// (tune.cpp). The nominal-centre check is the library's, at run time.
screening::BandRange BandRangeArg(const std::string& what, py::handle v);

}  // namespace railvib::python
