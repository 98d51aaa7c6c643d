// Subcommands of the `cartomatic` CLI. Each Add*Command registers its flags on
// the app and, when chosen, hands the runner the function to run: flags ->
// options -> wire -> run (style guide §12).
#ifndef CARTOMATIC_ROBOT_APPS_COMMANDS_H_
#define CARTOMATIC_ROBOT_APPS_COMMANDS_H_

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>

#include "shared/core/status.h"

namespace cartomatic::apps {

// Holds the chosen subcommand's body until parsing is over.
class CommandRunner {
 public:
  void Set(std::function<int()> run) { run_ = std::move(run); }
  bool has_command() const { return static_cast<bool>(run_); }
  int Run() { return run_(); }

 private:
  std::function<int()> run_;
};

// Prints "error: <status>" to stderr; returns the exit code for that status
// (ExitCodeFor, shared/core/exit_codes.h: 2 for bad input, 1 otherwise).
int ReportError(const Status& status);

void AddMapInfoCommand(CLI::App& app, CommandRunner& runner);
void AddGenBuildingCommand(CLI::App& app, CommandRunner& runner);
void AddSimBenchCommand(CLI::App& app, CommandRunner& runner);
void AddEvalCommand(CLI::App& app, CommandRunner& runner);
void AddSlamCommand(CLI::App& app, CommandRunner& runner);
void AddBenchPlanCommand(CLI::App& app, CommandRunner& runner);
void AddBenchExploreCommand(CLI::App& app, CommandRunner& runner);
void AddMissionCommand(CLI::App& app, CommandRunner& runner);
void AddCalibrateCommand(CLI::App& app, CommandRunner& runner);
// Objects (issue 16).
void AddObjectsTrainCommand(CLI::App& app, CommandRunner& runner);
// Walls and rooms of a map file (issue 15 §5).
void AddWallsCommand(CLI::App& app, CommandRunner& runner);

}  // namespace cartomatic::apps

#endif  // CARTOMATIC_ROBOT_APPS_COMMANDS_H_
