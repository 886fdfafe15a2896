// railvib: ground vibration from railway rolling stock.
//
//   railvib --help
//   railvib modes --vehicle thalys --site mevergnies
//   railvib preset dump thalys
//
// main() catches everything and prints one line "error: ...": a usage or input
// error exits 2, a run-time failure 1 (cli_common.hpp ExitCode; STYLE.md section 8).
#include <cstdio>
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "railvib/core/error.hpp"
#include "railvib/io/directory_store.hpp"
#include "railvib/optimisation/attenuation_fit.hpp"

int main(int argc, char** argv) {
  // The physics' reusable tables go to the cache directory ($RAILVIB_CACHE_DIR, ...).
  railvib::io::InstallDefaultStore();
  CLI::App app{
      "railvib " RAILVIB_VERSION
      ": ground vibration next to a railway line from the vehicle/track/soil model of\n"
      "Kouroussis et al. (2015). SI units in presets and files; km/h, mm/s and dB in reports."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "railvib " RAILVIB_VERSION);
  app.failure_message(railvib::cli::FailureMessage);

  railvib::cli::RegisterScreen(app);
  railvib::cli::RegisterModes(app);
  railvib::cli::RegisterReceptance(app);
  railvib::cli::RegisterTrack(app);
  railvib::cli::RegisterGreens(app);
  railvib::cli::RegisterVerify(app);
  railvib::cli::RegisterFit(app);
  railvib::cli::RegisterTune(app);
  railvib::cli::RegisterSensitivity(app);
  railvib::cli::RegisterValidate(app);
  railvib::cli::RegisterProfile(app);
  railvib::cli::RegisterAssess(app);
  railvib::cli::RegisterPreset(app);

  using railvib::cli::kExitOk, railvib::cli::kExitRunFailure, railvib::cli::kExitUsage;
  railvib::optimisation::SilenceCeresLogging();  // our own messages report its failures
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  } catch (const railvib::io::OverrideError& e) {
    std::cerr << "error: " << railvib::cli::OverrideMessage(e) << "\n";
    return kExitUsage;
  } catch (const railvib::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const railvib::NumericalError& e) {
    std::cerr << "error: numerical failure: " << e.what() << "\n";
    return kExitRunFailure;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRunFailure;
  }
  return kExitOk;
}
