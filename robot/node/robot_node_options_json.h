// Reads RobotNodeOptions from a JSON value (minirex-node --config FILE). Every
// key is optional; an unknown key or a value of the wrong type is an error that
// names the key ("planner.inflation_radius: expected a number").
#ifndef CARTOMATIC_ROBOT_NODE_ROBOT_NODE_OPTIONS_JSON_H_
#define CARTOMATIC_ROBOT_NODE_ROBOT_NODE_OPTIONS_JSON_H_

#include <nlohmann/json.hpp>

#include "robot/node/robot_node.h"
#include "shared/core/status.h"

namespace cartomatic::node {

// Starts from `defaults`, overrides what `j` gives and validates the result.
Result<RobotNodeOptions> ParseRobotNodeOptions(const nlohmann::json& j,
                                               const RobotNodeOptions& defaults = {});

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_ROBOT_NODE_OPTIONS_JSON_H_
