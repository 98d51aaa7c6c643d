#include "shared/dds/sample_checks.h"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace cartomatic::dds {

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

Status CheckRobot(std::string_view topic, int robot_id, const MessageLimits& limits) {
  if (robot_id < 0 || (limits.max_robots > 0 && robot_id >= limits.max_robots)) {
    std::string m = std::string(topic) + ": unknown robot id " + std::to_string(robot_id);
    if (limits.max_robots > 0) m += " (fleet of " + std::to_string(limits.max_robots) + ")";
    return OutOfRangeError(std::move(m));
  }
  return Status::Ok();
}

Status CheckFinite(const std::string& ctx, std::string_view field, double v) {
  if (std::isnan(v)) return DataLossError(ctx + ": " + std::string(field) + " is NaN");
  if (!std::isfinite(v)) return DataLossError(ctx + ": " + std::string(field) + " is infinite");
  return Status::Ok();
}

Status CheckRange(const std::string& ctx, std::string_view field, double v, double lo, double hi) {
  CARTO_RETURN_IF_ERROR(CheckFinite(ctx, field, v));
  if (v < lo || v > hi) {
    return OutOfRangeError(ctx + ": " + std::string(field) + " = " + FormatNumber(v) +
                           " is outside [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]");
  }
  return Status::Ok();
}

Status CheckPose(const std::string& ctx, double x, double y, double theta,
                 const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(
      CheckRange(ctx, "pose x", x, -limits.max_coordinate, limits.max_coordinate));
  CARTO_RETURN_IF_ERROR(
      CheckRange(ctx, "pose y", y, -limits.max_coordinate, limits.max_coordinate));
  return CheckRange(ctx, "pose theta", theta, -4.0 * std::numbers::pi, 4.0 * std::numbers::pi);
}

}  // namespace cartomatic::dds
