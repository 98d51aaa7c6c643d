// `cartomatic`: the offline command-line tool (maps, simulator benchmarks;
// SLAM on logs, evaluation, benchmarks and whole missions: `cartomatic mission`).
#include <cstdio>

#include "robot/apps/commands.h"
#include "shared/core/exit_codes.h"

namespace cartomatic::apps {

int ReportError(const Status& status) {
  std::fprintf(stderr, "error: %s\n", status.ToString().c_str());
  return ExitCodeFor(status);
}

}  // namespace cartomatic::apps

int main(int argc, char** argv) {
  using namespace cartomatic::apps;
  using cartomatic::kExitBadInput;
  using cartomatic::kExitOk;
  CLI::App app{"Cart-O-matic offline tools"};
  app.require_subcommand(1);
  CommandRunner runner;
  AddMapInfoCommand(app, runner);
  AddGenBuildingCommand(app, runner);
  AddSimBenchCommand(app, runner);
  AddEvalCommand(app, runner);
  AddSlamCommand(app, runner);
  AddBenchPlanCommand(app, runner);
  AddBenchExploreCommand(app, runner);
  AddMissionCommand(app, runner);
  AddCalibrateCommand(app, runner);
  AddObjectsTrainCommand(app, runner);
  AddWallsCommand(app, runner);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints and exits 0; a bad or missing flag is bad input.
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  return runner.has_command() ? runner.Run() : kExitOk;
}
