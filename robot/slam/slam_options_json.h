// Reads SlamOptions from a JSON object (the `--config` file of `cartomatic
// slam`; later a section of the node's config). The one parse function next to
// the options struct (style guide §2): unknown keys and wrong types are errors
// that name the key.
#ifndef CARTOMATIC_ROBOT_SLAM_SLAM_OPTIONS_JSON_H_
#define CARTOMATIC_ROBOT_SLAM_SLAM_OPTIONS_JSON_H_

#include <nlohmann/json.hpp>

#include "robot/slam/slam_o_matic.h"
#include "shared/core/status.h"

namespace cartomatic::slam {

// Starts from `defaults` and overrides what `j` sets. Keys are the option
// names; "matcher" and "matcher.nelder_mead" and "occupancy" are nested objects.
Result<SlamOptions> ParseSlamOptions(const nlohmann::json& j, const SlamOptions& defaults = {});

// All options with their values (for stats.json and for writing a template).
nlohmann::json SlamOptionsToJson(const SlamOptions& options);

}  // namespace cartomatic::slam

#endif  // CARTOMATIC_ROBOT_SLAM_SLAM_OPTIONS_JSON_H_
