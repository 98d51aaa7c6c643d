// The config JSON of minirex-node --config (robot/node/robot_node_options_json.h,
// with its "slam" object through slam::ParseSlamOptions) and of cartomatic slam
// --config's "loop_closure" object (robot/slam/graph_slam_options_json.h, what
// robot/apps/slam_command.cpp reads; fuzz6): any JSON text gives validated
// options or an error naming the key, never an exception; loop-closure options
// written back (GraphSlamOptionsToJson) parse again to the same options.
#include <nlohmann/json.hpp>

#include "robot/node/robot_node_options_json.h"
#include "robot/slam/graph_slam_options_json.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  const nlohmann::json j =
      nlohmann::json::parse(fuzz::AsText(data, size), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  const Result<node::RobotNodeOptions> options = node::ParseRobotNodeOptions(j);
  if (!options.ok()) FUZZ_CHECK(!options.status().message().empty());
  if (j.is_object() && j.contains("loop_closure")) {
    const Result<slam::GraphSlamOptions> graph = slam::ParseGraphSlamOptions(j["loop_closure"]);
    if (!graph.ok()) {
      FUZZ_CHECK(!graph.status().message().empty());
    } else {
      const nlohmann::json written = slam::GraphSlamOptionsToJson(*graph);
      const Result<slam::GraphSlamOptions> again = slam::ParseGraphSlamOptions(written);
      FUZZ_CHECK(again.ok());
      FUZZ_CHECK(slam::GraphSlamOptionsToJson(*again) == written);
    }
  }
  return 0;
}
