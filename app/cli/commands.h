// The headless subcommands of `focal`. Each add*Command registers its CLI11 subcommand, whose
// callback runs the command and stores its exit code. Errors are reported by main (cli_common).
// METHOD: none (command-line surface); docs/CLI.md lists every command and option.
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;  // CLI11's; only commands.cpp and main.cpp compile CLI11 (header-only, ~8 s a file)
}

namespace focal::cli {

void addInfoCommand(CLI::App& app, int& exitCode);
void addFeaturesCommand(CLI::App& app, int& exitCode);
void addConvertCommand(CLI::App& app, int& exitCode);
void addRenderCommand(CLI::App& app, int& exitCode);
void addCompareCommand(CLI::App& app, int& exitCode);
void addStressCommand(CLI::App& app, int& exitCode);
void addBenchCommand(CLI::App& app, int& exitCode);
// All of the above, in the order `focal --help` lists them.
void addHeadlessCommands(CLI::App& app, int& exitCode);

// `focal ARGS` in process with the headless subcommands only (what the binary runs when ARGS
// name one): the subcommand's exit code (-1: none ran). CLI11's parse errors are thrown, as
// CLI::ParseError (a std::runtime_error).
int runHeadless(const std::vector<std::string>& args);

}  // namespace focal::cli
