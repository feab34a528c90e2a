// Subcommands of the forsense3d command line; one file each.
#pragma once

#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace forsense3d::tools {

void AddInfoCommand(CLI::App& app);
void AddSynthCommand(CLI::App& app);
void AddMeasureCommand(CLI::App& app);
void AddLutCommand(CLI::App& app);
void AddCompareCommand(CLI::App& app);

/// Prints "forsense3d: error: MESSAGE" to stderr.
void PrintError(const std::string& message);

/// Makes `cmd` run `run` when chosen; a non-zero return becomes the process's exit code.
void OnRun(CLI::App* cmd, std::function<int()> run);

}  // namespace forsense3d::tools
