// railvib: ground vibration from railway rolling stock.
//
//   railvib --help
//   railvib modes --vehicle thalys --site mevergnies
//   railvib preset dump thalys
//
// main() catches everything: a user error prints "error: ..." and exits 2,
// a run-time failure exits 1 (STYLE.md section 8).
#include <cstdio>
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "railvib/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "railvib " RAILVIB_VERSION
      ": ground vibration next to a railway line from the vehicle/track/soil model of\n"
      "Kouroussis et al. (2015). SI units in presets and files; km/h, mm/s and dB in reports."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "railvib " RAILVIB_VERSION);
  app.failure_message(CLI::FailureMessage::help);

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
  railvib::cli::RegisterPreset(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const railvib::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const railvib::NumericalError& e) {
    std::cerr << "error: numerical failure: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
