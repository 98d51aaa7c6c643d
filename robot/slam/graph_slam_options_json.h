// Reads GraphSlamOptions from the `loop_closure` object of `cartomatic slam`'s
// --config file (next to slam_options_json.h, which reads the front end's):
// unknown keys and wrong types are errors that name the key.
#ifndef CARTOMATIC_ROBOT_SLAM_GRAPH_SLAM_OPTIONS_JSON_H_
#define CARTOMATIC_ROBOT_SLAM_GRAPH_SLAM_OPTIONS_JSON_H_

#include <nlohmann/json.hpp>

#include "robot/slam/graph_slam.h"
#include "shared/core/status.h"

namespace cartomatic::slam {

// Starts from `defaults` and overrides what `j` (the loop_closure object) sets;
// then checks the result (ValidateLoopClosureOptions).
Result<GraphSlamOptions> ParseGraphSlamOptions(const nlohmann::json& j,
                                               const GraphSlamOptions& defaults = {});

// Every option with its value (stats.json).
nlohmann::json GraphSlamOptionsToJson(const GraphSlamOptions& options);

}  // namespace cartomatic::slam

#endif  // CARTOMATIC_ROBOT_SLAM_GRAPH_SLAM_OPTIONS_JSON_H_
