// The headless subcommands of `focal`. Each add*Command registers its CLI11 subcommand, whose
// callback runs the command and stores its exit code. Errors are reported by main (cli_common).
// METHOD: none (command-line surface); docs/CLI.md lists every command and option.
#pragma once

#include <CLI/CLI.hpp>

namespace focal::cli {

void addInfoCommand(CLI::App& app, int& exitCode);
void addFeaturesCommand(CLI::App& app, int& exitCode);
void addConvertCommand(CLI::App& app, int& exitCode);
void addRenderCommand(CLI::App& app, int& exitCode);
void addCompareCommand(CLI::App& app, int& exitCode);
void addStressCommand(CLI::App& app, int& exitCode);
void addBenchCommand(CLI::App& app, int& exitCode);

}  // namespace focal::cli
