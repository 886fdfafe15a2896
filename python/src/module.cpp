// railvib._core: the Python binding of the railvib library (issue 16). A thin layer:
// presets through the Serialize() visitors, the screening with its caches, and the
// commands of the CLI; no physics is computed here. python/railvib/__init__.py is the
// package that users import.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "errors.hpp"
#include "common.hpp"
#include "presets.hpp"
#include "railvib/io/directory_store.hpp"
#include "railvib/optimisation/attenuation_fit.hpp"

#ifndef RAILVIB_VERSION
#define RAILVIB_VERSION "unknown"
#endif

PYBIND11_MODULE(_core, m) {
  namespace rp = railvib::python;
  m.doc() = "railvib's C++ library (railway ground vibration, Kouroussis et al. 2015); import railvib instead.";
  m.attr("__version__") = RAILVIB_VERSION;
  // Ceres' internal log would reach stderr before any failure is reported as an
  // exception (optimisation/attenuation_fit.hpp), as in the CLI.
  railvib::optimisation::SilenceCeresLogging();
  // The physics' reusable tables go to the cache directory ($RAILVIB_CACHE_DIR, ...), as
  // in the CLI.
  railvib::io::InstallDefaultStore();
  rp::WarnIfCacheLimitBad();
  rp::RegisterErrors(m);
  rp::RegisterPresets(m);
  rp::RegisterScreening(m);
  rp::RegisterCommands(m);
  rp::RegisterTune(m);
  rp::RegisterSensitivity(m);
  rp::RegisterAssess(m);
  rp::RegisterVerify(m);
  m.def("clear_table_cache", [] { rp::ModuleTables()->Clear(); },
        "Drops the Green's tables that this module keeps in memory (up to 2 GiB; the disk cache stays).");
}
