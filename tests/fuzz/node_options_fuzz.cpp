// minirex-node --config (robot/node/robot_node_options_json.h): any JSON text
// gives validated options or an error naming the key, never an exception.
#include <nlohmann/json.hpp>

#include "robot/node/robot_node_options_json.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  const nlohmann::json j =
      nlohmann::json::parse(fuzz::AsText(data, size), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  const Result<node::RobotNodeOptions> options = node::ParseRobotNodeOptions(j);
  if (!options.ok()) FUZZ_CHECK(!options.status().message().empty());
  return 0;
}
