// Subcommand registration. Each cmd_<name>.cpp defines Register<Name>(app),
// which adds its subcommand, its options and its callback.
#pragma once

#include <CLI/CLI.hpp>

namespace railvib::cli {

void RegisterScreen(CLI::App& app);
void RegisterPreset(CLI::App& app);
void RegisterModes(CLI::App& app);
void RegisterReceptance(CLI::App& app);
void RegisterTrack(CLI::App& app);
void RegisterGreens(CLI::App& app);
void RegisterVerify(CLI::App& app);
void RegisterFit(CLI::App& app);
void RegisterTune(CLI::App& app);
void RegisterSensitivity(CLI::App& app);
void RegisterValidate(CLI::App& app);
void RegisterProfile(CLI::App& app);
void RegisterAssess(CLI::App& app);

}  // namespace railvib::cli
