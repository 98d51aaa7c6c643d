// `cartomatic`: the offline command-line tool (maps, simulator benchmarks;
// SLAM on logs, evaluation, benchmarks and whole missions: `cartomatic mission`).
#include <cstdio>

#include "robot/apps/commands.h"

namespace cartomatic::apps {

int ReportError(const Status& status) {
  std::fprintf(stderr, "error: %s\n", status.ToString().c_str());
  switch (status.code()) {
    case StatusCode::kInvalidArgument:
      return 2;
    case StatusCode::kNotFound:
      return 3;
    case StatusCode::kDataLoss:
      return 4;
    default:
      return 1;
  }
}

}  // namespace cartomatic::apps

int main(int argc, char** argv) {
  using namespace cartomatic::apps;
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
  CLI11_PARSE(app, argc, argv);
  return runner.has_command() ? runner.Run() : 0;
}
