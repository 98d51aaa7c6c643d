// The checks every DDS sample conversion makes on what it receives (design
// brief: "bad input gets a clear error naming what is wrong and where"): the
// robot id against the fleet, finite values within their ranges, a pose within
// the mission's extent. Each error names the message (`ctx`, e.g.
// "ObjectDetection robot 2 seq 12") and the field. Internal to cartomatic_dds:
// the conversions (conversions.cpp, object_conversions.cpp,
// rgbd_keyframe_conversions.cpp) share them so they refuse alike.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "shared/core/status.h"
#include "shared/dds/conversions.h"
#include "shared/dds/sample_guards.h"  // CheckStamp, for the conversions that include this.

namespace cartomatic::dds {

// "%g" of v: the number as an error message shows it.
std::string FormatNumber(double v);

// kOutOfRange unless 0 <= robot_id < limits.max_robots (any id >= 0 when
// max_robots is 0): "<topic>: unknown robot id N (fleet of M)".
Status CheckRobot(std::string_view topic, int robot_id, const MessageLimits& limits);

// kDataLoss for NaN or an infinity: "<ctx>: <field> is NaN".
Status CheckFinite(const std::string& ctx, std::string_view field, double v);

// Finite (kDataLoss) and within [lo, hi] (kOutOfRange).
Status CheckRange(const std::string& ctx, std::string_view field, double v, double lo, double hi);

// A robot's pose: x, y within limits.max_coordinate, theta within ±4π.
Status CheckPose(const std::string& ctx, double x, double y, double theta,
                 const MessageLimits& limits);

}  // namespace cartomatic::dds
