#include "shared/dds/conversions.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string_view>

#include "shared/core/range_encoding.h"
#include "shared/core/remission.h"
#include "shared/dds/sample_checks.h"
#include "shared/dds/sample_guards.h"

namespace cartomatic::dds {
namespace {

std::string Context(std::string_view topic, int robot_id) {
  return std::string(topic) + " robot " + std::to_string(robot_id);
}

// A sensor mount on a robot: within a few metres of its centre.
Status CheckSensorMount(const std::string& ctx, double x, double y, double theta) {
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "sensor_x", x, -5.0, 5.0));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "sensor_y", y, -5.0, 5.0));
  return CheckRange(ctx, "sensor_theta", theta, -4.0 * std::numbers::pi, 4.0 * std::numbers::pi);
}

// Scan geometry shared by LaserScan and Keyframe.
Status CheckScanGeometry(const std::string& ctx, double angle_min, double angle_increment,
                         double range_min, double range_max, size_t beams,
                         const MessageLimits& limits) {
  if (beams == 0) return DataLossError(ctx + ": empty scan");
  if (beams > limits.max_scan_beams) {
    return OutOfRangeError(ctx + ": " + std::to_string(beams) + " beams, more than " +
                           std::to_string(limits.max_scan_beams));
  }
  CARTO_RETURN_IF_ERROR(
      CheckRange(ctx, "angle_min", angle_min, -2.0 * std::numbers::pi, 2.0 * std::numbers::pi));
  CARTO_RETURN_IF_ERROR(CheckFinite(ctx, "angle_increment", angle_increment));
  if (angle_increment == 0.0) return DataLossError(ctx + ": angle_increment is 0");
  if (std::abs(angle_increment) * static_cast<double>(beams - 1) > 2.0 * std::numbers::pi + 1e-6) {
    return OutOfRangeError(ctx + ": " + std::to_string(beams) + " beams of " +
                           FormatNumber(angle_increment) + " rad span more than a turn");
  }
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "range_min", range_min, 0.0, limits.max_range));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "range_max", range_max, 0.0, limits.max_range));
  if (range_max <= range_min) {
    return DataLossError(ctx + ": range_max " + FormatNumber(range_max) + " <= range_min " +
                         FormatNumber(range_min));
  }
  return Status::Ok();
}

Status CheckRanges(const std::string& ctx, std::string_view name, const float* ranges, size_t n) {
  for (size_t k = 0; k < n; ++k) {
    const float r = ranges[k];
    if (std::isnan(r) || !std::isfinite(r) || r < 0.0f) {
      const std::string field = std::string(name) + "[" + std::to_string(k) + "]";
      if (std::isnan(r)) return DataLossError(ctx + ": " + field + " is NaN");
      if (!std::isfinite(r)) return DataLossError(ctx + ": " + field + " is infinite");
      return DataLossError(ctx + ": " + field + " = " + FormatNumber(r) + " is negative");
    }
  }
  return Status::Ok();
}

template <typename E, typename Seq>
std::span<const E> View(const Seq& seq) {
  if (seq._length == 0 || seq._buffer == nullptr) return {};
  return std::span<const E>(seq._buffer, seq._length);
}

std::string TileContext(const cartomatic_msgs_MapTile& m) {
  return "MapTile robot " + std::to_string(m.robot_id) + " tile (" + std::to_string(m.tx) + "," +
         std::to_string(m.ty) + ") level " + std::to_string(m.level);
}

}  // namespace

// The core vocabulary's values are the wire's (shared/core/fleet.h).
static_assert(static_cast<uint8_t>(RobotMode::kIdle) == cartomatic_msgs_ROBOT_MODE_IDLE);
static_assert(static_cast<uint8_t>(RobotMode::kExploring) == cartomatic_msgs_ROBOT_MODE_EXPLORING);
static_assert(static_cast<uint8_t>(RobotMode::kReturning) == cartomatic_msgs_ROBOT_MODE_RETURNING);
static_assert(static_cast<uint8_t>(RobotMode::kDone) == cartomatic_msgs_ROBOT_MODE_DONE);
static_assert(static_cast<uint8_t>(RobotMode::kAborted) == cartomatic_msgs_ROBOT_MODE_ABORTED);
static_assert(static_cast<uint8_t>(RobotMode::kStuck) == cartomatic_msgs_ROBOT_MODE_STUCK);
static_assert(static_cast<uint8_t>(RobotMode::kFailed) == cartomatic_msgs_ROBOT_MODE_FAILED);
static_assert(kRobotModeCount == cartomatic_msgs_ROBOT_MODE_FAILED + 1);
static_assert(static_cast<uint8_t>(CalibrationState::kNone) == cartomatic_msgs_CALIBRATION_NONE);
static_assert(static_cast<uint8_t>(CalibrationState::kRunning) ==
              cartomatic_msgs_CALIBRATION_RUNNING);
static_assert(static_cast<uint8_t>(CalibrationState::kOk) == cartomatic_msgs_CALIBRATION_OK);
static_assert(static_cast<uint8_t>(CalibrationState::kRefused) ==
              cartomatic_msgs_CALIBRATION_REFUSED);
static_assert(kCalibrationStateCount == cartomatic_msgs_CALIBRATION_REFUSED + 1);
static_assert(static_cast<uint8_t>(MissionCommandKind::kStart) == cartomatic_msgs_MISSION_START);
static_assert(static_cast<uint8_t>(MissionCommandKind::kAbort) == cartomatic_msgs_MISSION_ABORT);
static_assert(static_cast<uint8_t>(MissionCommandKind::kStopRobot) ==
              cartomatic_msgs_MISSION_STOP_ROBOT);
static_assert(static_cast<uint8_t>(MissionCommandKind::kReturnHome) ==
              cartomatic_msgs_MISSION_RETURN_HOME);
static_assert(static_cast<uint8_t>(MissionCommandKind::kPlace) == cartomatic_msgs_MISSION_PLACE);
static_assert(kMissionCommandKindCount == cartomatic_msgs_MISSION_PLACE + 1);
static_assert(kAllRobots == cartomatic_msgs_ALL_ROBOTS);
static_assert(static_cast<uint8_t>(LocalisationState::kOk) == cartomatic_msgs_LOCALISATION_OK);
static_assert(static_cast<uint8_t>(LocalisationState::kDegraded) ==
              cartomatic_msgs_LOCALISATION_DEGRADED);
static_assert(static_cast<uint8_t>(LocalisationState::kLost) == cartomatic_msgs_LOCALISATION_LOST);
static_assert(kLocalisationStateCount == cartomatic_msgs_LOCALISATION_LOST + 1);

// --- To messages. -------------------------------------------------------------

Sample<cartomatic_msgs_SimClock> ToMessage(const SimClockState& clock) {
  Sample<cartomatic_msgs_SimClock> s;
  s->stamp = ToMicros(clock.stamp);
  s->speed_factor = clock.speed_factor;
  s->paused = clock.paused;
  return s;
}

Sample<cartomatic_msgs_LaserScan> ToMessage(int robot_id, const LaserScan& scan) {
  Sample<cartomatic_msgs_LaserScan> s;
  s->robot_id = robot_id;
  s->stamp = ToMicros(scan.stamp);
  s->angle_min = scan.angle_min;
  s->angle_increment = scan.angle_increment;
  s->range_min = static_cast<float>(scan.range_min);
  s->range_max = static_cast<float>(scan.range_max);
  AssignSequence(&s->ranges, std::span<const float>(scan.ranges));
  AssignSequence(&s->intensities, std::span<const float>(scan.intensities));
  return s;
}

Sample<cartomatic_msgs_TrackOdometry> ToMessage(int robot_id, const TrackOdometry& odometry) {
  Sample<cartomatic_msgs_TrackOdometry> s;
  s->robot_id = robot_id;
  s->stamp = ToMicros(odometry.stamp);
  s->left_ticks = odometry.left_ticks;
  s->right_ticks = odometry.right_ticks;
  s->left_speed = odometry.left_speed;
  s->right_speed = odometry.right_speed;
  return s;
}

Sample<cartomatic_msgs_BatteryState> ToMessage(int robot_id, const BatteryState& battery) {
  Sample<cartomatic_msgs_BatteryState> s;
  s->robot_id = robot_id;
  s->stamp = ToMicros(battery.stamp);
  s->voltage = static_cast<float>(battery.voltage);
  s->state_of_charge = static_cast<float>(battery.state_of_charge);
  s->current = static_cast<float>(battery.current);
  return s;
}

Sample<cartomatic_msgs_Proximity> ToMessage(int robot_id, const ProximityReading& proximity) {
  Sample<cartomatic_msgs_Proximity> s;
  s->robot_id = robot_id;
  s->stamp = ToMicros(proximity.stamp);
  s->range_min = static_cast<float>(proximity.range_min);
  s->range_max = static_cast<float>(proximity.range_max);
  const size_t n = std::min(proximity.sonar_ranges.size(), kMaxSonars);
  AssignSequence(&s->sonar_ranges, std::span<const float>(proximity.sonar_ranges.data(), n));
  s->bumper_pressed = proximity.bumper_pressed;
  return s;
}

Sample<cartomatic_msgs_TrackCommand> ToMessage(int robot_id, const TrackCommand& command) {
  Sample<cartomatic_msgs_TrackCommand> s;
  s->robot_id = robot_id;
  s->stamp = ToMicros(command.stamp);
  s->left_speed = static_cast<float>(command.left_speed);
  s->right_speed = static_cast<float>(command.right_speed);
  return s;
}

Sample<cartomatic_msgs_RobotState> ToMessage(const RobotStatus& status) {
  Sample<cartomatic_msgs_RobotState> s;
  s->robot_id = status.robot;
  s->stamp = ToMicros(status.stamp);
  s->x = status.pose.x();
  s->y = status.pose.y();
  s->theta = status.pose.theta();
  s->linear_velocity = static_cast<float>(status.linear_velocity);
  s->angular_velocity = static_cast<float>(status.angular_velocity);
  s->battery_soc = static_cast<float>(status.state_of_charge);
  s->mode = static_cast<uint8_t>(status.mode);
  s->has_target = status.target.has_value();
  if (status.target) {
    s->target_x = static_cast<float>(status.target->x());
    s->target_y = static_cast<float>(status.target->y());
  }
  // Sub-sample evenly to the bound, keeping the first and last points.
  std::vector<cartomatic_msgs_Point2f> path;
  const size_t n = status.path.size();
  const size_t m = std::min(n, kMaxPathPoints);
  path.reserve(m);
  for (size_t i = 0; i < m; ++i) {
    const size_t k = (m == n || m == 1) ? i : (i * (n - 1) + (m - 1) / 2) / (m - 1);
    path.push_back(
        {static_cast<float>(status.path[k].x()), static_cast<float>(status.path[k].y())});
  }
  AssignSequence(&s->path, std::span<const cartomatic_msgs_Point2f>(path));
  s->distance_travelled = static_cast<float>(status.distance);
  s->frontiers_left = static_cast<uint32_t>(std::max(0, status.frontiers));
  s->keyframes_recorded = status.keyframes_recorded;
  s->dropped_samples = status.dropped_samples;
  CopyString(s->detail, sizeof(s->detail), status.detail);
  s->localisation = static_cast<uint8_t>(status.localisation);
  s->localisation_quality = static_cast<float>(status.localisation_quality);
  s->calibration = static_cast<uint8_t>(status.calibration);
  s->calibration_residual = static_cast<float>(status.calibration_residual);
  return s;
}

Sample<cartomatic_msgs_MapTile> ToMessage(int robot_id, const MapTile& tile,
                                          TileEncoding encoding) {
  Sample<cartomatic_msgs_MapTile> s;
  s->robot_id = robot_id;
  s->level = static_cast<uint8_t>(tile.level);
  s->tx = tile.key.tx;
  s->ty = tile.key.ty;
  s->version = tile.version;
  s->resolution = static_cast<float>(tile.resolution);
  s->stamp = ToMicros(tile.stamp);  // Issue 17 §3.
  s->encoding = cartomatic_msgs_TILE_ENCODING_RAW;
  if (encoding == TileEncoding::kZlib) {
    std::vector<uint8_t> packed(compressBound(kTileCells));
    uLongf packed_size = packed.size();
    if (compress2(packed.data(), &packed_size, tile.cells.data(), kTileCells,
                  Z_DEFAULT_COMPRESSION) == Z_OK &&
        packed_size < static_cast<uLongf>(kTileCells)) {
      s->encoding = cartomatic_msgs_TILE_ENCODING_ZLIB;
      AssignSequence(&s->data, std::span<const uint8_t>(packed.data(), packed_size));
      return s;
    }
  }
  AssignSequence(&s->data, std::span<const uint8_t>(tile.cells));
  return s;
}

Sample<cartomatic_msgs_Keyframe> ToMessage(int robot_id, const Keyframe& keyframe) {
  Sample<cartomatic_msgs_Keyframe> s;
  const LaserScan& scan = keyframe.scan;
  s->robot_id = robot_id;
  s->seq = keyframe.seq;
  s->stamp = ToMicros(keyframe.stamp);
  s->x = keyframe.pose.x();
  s->y = keyframe.pose.y();
  s->theta = keyframe.pose.theta();
  s->sensor_x = keyframe.sensor_in_robot.x();
  s->sensor_y = keyframe.sensor_in_robot.y();
  s->sensor_theta = keyframe.sensor_in_robot.theta();
  s->angle_min = scan.angle_min;
  s->angle_increment = scan.angle_increment;
  // Largest range a Keyframe carries: uint16 millimetres.
  const double range_max = std::min(scan.range_max, kMaxEncodedRange);
  s->range_min = static_cast<float>(scan.range_min);
  s->range_max = static_cast<float>(range_max);
  std::vector<uint16_t> mm(scan.ranges.size());
  for (size_t k = 0; k < mm.size(); ++k) {
    mm[k] = EncodeRangeMm(scan.ranges[k], scan.range_min, range_max);
  }
  AssignSequence(&s->ranges_mm, std::span<const uint16_t>(mm));
  if (scan.has_intensities()) {
    std::vector<uint8_t> codes(scan.intensities.size());
    for (size_t k = 0; k < codes.size(); ++k) codes[k] = EncodeIntensity(scan.intensities[k]);
    AssignSequence(&s->intensities, std::span<const uint8_t>(codes));
  }
  return s;
}

Sample<cartomatic_msgs_MissionCommand> ToMessage(const MissionCommand& command) {
  Sample<cartomatic_msgs_MissionCommand> s;
  s->mission_id = command.mission_id;
  s->command = static_cast<uint8_t>(command.kind);
  s->robot_id = command.robot;
  s->time_limit_s = command.time_limit ? static_cast<float>(ToSeconds(*command.time_limit)) : 0.0f;
  CopyString(s->strategy, sizeof(s->strategy), command.strategy.value_or(""));
  s->stamp = ToMicros(command.stamp);
  if (command.place) {  // Issue 17 §6.
    s->place_id = command.place->id;
    s->place_x = command.place->point.x();
    s->place_y = command.place->point.y();
    s->place_has_heading = command.place->heading.has_value();
    s->place_heading = command.place->heading.value_or(0.0);
  }
  return s;
}

Sample<cartomatic_msgs_GroundTruthPose> ToMessage(int robot_id, const StampedPose& pose) {
  Sample<cartomatic_msgs_GroundTruthPose> s;
  s->robot_id = robot_id;
  s->stamp = ToMicros(pose.stamp);
  s->x = pose.pose.x();
  s->y = pose.pose.y();
  s->theta = pose.pose.theta();
  return s;
}

// --- From messages. -----------------------------------------------------------

Result<SimClockState> FromMessage(const cartomatic_msgs_SimClock& m, const MessageLimits&) {
  CARTO_RETURN_IF_ERROR(CheckStamp("SimClock", m.stamp));
  CARTO_RETURN_IF_ERROR(CheckRange("SimClock", "speed_factor", m.speed_factor, 0.0, 1.0e6));
  return SimClockState{FromMicros(m.stamp), m.speed_factor, m.paused};
}

Result<RobotSample<LaserScan>> FromMessage(const cartomatic_msgs_LaserScan& m,
                                           const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("LaserScan", m.stamp));
  CARTO_RETURN_IF_ERROR(CheckRobot("LaserScan", m.robot_id, limits));
  const std::string ctx = Context("LaserScan", m.robot_id);
  const std::span<const float> ranges = View<float>(m.ranges);
  CARTO_RETURN_IF_ERROR(CheckScanGeometry(ctx, m.angle_min, m.angle_increment, m.range_min,
                                          m.range_max, ranges.size(), limits));
  CARTO_RETURN_IF_ERROR(CheckRanges(ctx, "range", ranges.data(), ranges.size()));
  const std::span<const float> intensities = View<float>(m.intensities);
  if (!intensities.empty() && intensities.size() != ranges.size()) {
    return DataLossError(ctx + ": " + std::to_string(intensities.size()) + " intensities for " +
                         std::to_string(ranges.size()) + " ranges");
  }
  for (size_t k = 0; k < intensities.size(); ++k) {
    if (!(intensities[k] >= 0.0f) || !std::isfinite(intensities[k])) {
      return DataLossError(ctx + ": intensity[" + std::to_string(k) +
                           "] = " + std::to_string(intensities[k]) + ", expected finite and >= 0");
    }
  }
  RobotSample<LaserScan> out;
  out.robot_id = m.robot_id;
  out.data.stamp = FromMicros(m.stamp);
  out.data.angle_min = m.angle_min;
  out.data.angle_increment = m.angle_increment;
  out.data.range_min = m.range_min;
  out.data.range_max = m.range_max;
  out.data.ranges.assign(ranges.begin(), ranges.end());
  out.data.intensities.assign(intensities.begin(), intensities.end());
  return out;
}

Result<RobotSample<TrackOdometry>> FromMessage(const cartomatic_msgs_TrackOdometry& m,
                                               const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("TrackOdometry", m.stamp));
  CARTO_RETURN_IF_ERROR(CheckRobot("TrackOdometry", m.robot_id, limits));
  const std::string ctx = Context("TrackOdometry", m.robot_id);
  CARTO_RETURN_IF_ERROR(
      CheckRange(ctx, "left_speed", m.left_speed, -limits.max_track_speed, limits.max_track_speed));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "right_speed", m.right_speed, -limits.max_track_speed,
                                   limits.max_track_speed));
  RobotSample<TrackOdometry> out;
  out.robot_id = m.robot_id;
  out.data.stamp = FromMicros(m.stamp);
  out.data.left_ticks = m.left_ticks;
  out.data.right_ticks = m.right_ticks;
  out.data.left_speed = m.left_speed;
  out.data.right_speed = m.right_speed;
  return out;
}

Result<RobotSample<BatteryState>> FromMessage(const cartomatic_msgs_BatteryState& m,
                                              const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("BatteryState", m.stamp));
  CARTO_RETURN_IF_ERROR(CheckRobot("BatteryState", m.robot_id, limits));
  const std::string ctx = Context("BatteryState", m.robot_id);
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "voltage", m.voltage, 0.0, 1000.0));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "state_of_charge", m.state_of_charge, 0.0, 1.0));
  CARTO_RETURN_IF_ERROR(CheckFinite(ctx, "current", m.current));
  RobotSample<BatteryState> out;
  out.robot_id = m.robot_id;
  out.data.stamp = FromMicros(m.stamp);
  out.data.voltage = m.voltage;
  out.data.state_of_charge = m.state_of_charge;
  out.data.current = m.current;
  return out;
}

Result<RobotSample<ProximityReading>> FromMessage(const cartomatic_msgs_Proximity& m,
                                                  const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("Proximity", m.stamp));
  CARTO_RETURN_IF_ERROR(CheckRobot("Proximity", m.robot_id, limits));
  const std::string ctx = Context("Proximity", m.robot_id);
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "range_min", m.range_min, 0.0, limits.max_range));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "range_max", m.range_max, m.range_min, limits.max_range));
  const std::span<const float> ranges = View<float>(m.sonar_ranges);
  if (ranges.size() > kMaxSonars) {
    return OutOfRangeError(ctx + ": " + std::to_string(ranges.size()) + " sonars, more than " +
                           std::to_string(kMaxSonars));
  }
  CARTO_RETURN_IF_ERROR(CheckRanges(ctx, "sonar_ranges", ranges.data(), ranges.size()));
  RobotSample<ProximityReading> out;
  out.robot_id = m.robot_id;
  out.data.stamp = FromMicros(m.stamp);
  out.data.range_min = m.range_min;
  out.data.range_max = m.range_max;
  out.data.sonar_ranges.assign(ranges.begin(), ranges.end());
  out.data.bumper_pressed = m.bumper_pressed;
  return out;
}

Result<RobotSample<TrackCommand>> FromMessage(const cartomatic_msgs_TrackCommand& m,
                                              const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("TrackCommand", m.stamp));
  CARTO_RETURN_IF_ERROR(CheckRobot("TrackCommand", m.robot_id, limits));
  const std::string ctx = Context("TrackCommand", m.robot_id);
  CARTO_RETURN_IF_ERROR(
      CheckRange(ctx, "left_speed", m.left_speed, -limits.max_track_speed, limits.max_track_speed));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "right_speed", m.right_speed, -limits.max_track_speed,
                                   limits.max_track_speed));
  return RobotSample<TrackCommand>{m.robot_id,
                                   TrackCommand{FromMicros(m.stamp), m.left_speed, m.right_speed}};
}

Result<RobotStatus> FromMessage(const cartomatic_msgs_RobotState& m, const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("RobotState", m.stamp));
  CARTO_RETURN_IF_ERROR(CheckRobot("RobotState", m.robot_id, limits));
  const std::string ctx = Context("RobotState", m.robot_id);
  CARTO_RETURN_IF_ERROR(CheckPose(ctx, m.x, m.y, m.theta, limits));
  CARTO_RETURN_IF_ERROR(CheckFinite(ctx, "linear_velocity", m.linear_velocity));
  CARTO_RETURN_IF_ERROR(CheckFinite(ctx, "angular_velocity", m.angular_velocity));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "battery_soc", m.battery_soc, 0.0, 1.0));
  if (!RobotModeFromWire(m.mode)) {
    return DataLossError(ctx + ": unknown mode " + std::to_string(m.mode));
  }
  if (m.has_target) {
    CARTO_RETURN_IF_ERROR(
        CheckRange(ctx, "target_x", m.target_x, -limits.max_coordinate, limits.max_coordinate));
    CARTO_RETURN_IF_ERROR(
        CheckRange(ctx, "target_y", m.target_y, -limits.max_coordinate, limits.max_coordinate));
  }
  const std::span<const cartomatic_msgs_Point2f> path = View<cartomatic_msgs_Point2f>(m.path);
  if (path.size() > kMaxPathPoints) {
    return OutOfRangeError(ctx + ": " + std::to_string(path.size()) + " path points, more than " +
                           std::to_string(kMaxPathPoints));
  }
  for (size_t k = 0; k < path.size(); ++k) {
    const std::string field = "path[" + std::to_string(k) + "]";
    CARTO_RETURN_IF_ERROR(
        CheckRange(ctx, field + ".x", path[k].x, -limits.max_coordinate, limits.max_coordinate));
    CARTO_RETURN_IF_ERROR(
        CheckRange(ctx, field + ".y", path[k].y, -limits.max_coordinate, limits.max_coordinate));
  }
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "distance_travelled", m.distance_travelled, 0.0, 1.0e7));
  if (!LocalisationStateFromWire(m.localisation)) {
    return DataLossError(ctx + ": unknown localisation " + std::to_string(m.localisation));
  }
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "localisation_quality", m.localisation_quality, 0.0, 1.0));
  if (!CalibrationStateFromWire(m.calibration)) {
    return DataLossError(ctx + ": unknown calibration " + std::to_string(m.calibration));
  }
  CARTO_RETURN_IF_ERROR(
      CheckRange(ctx, "calibration_residual", m.calibration_residual, 0.0, 1.0e3));
  RobotStatus out;
  out.robot = m.robot_id;
  out.stamp = FromMicros(m.stamp);
  out.pose = Pose2(m.x, m.y, m.theta);
  out.linear_velocity = m.linear_velocity;
  out.angular_velocity = m.angular_velocity;
  out.state_of_charge = m.battery_soc;
  out.mode = *RobotModeFromWire(m.mode);
  if (m.has_target) out.target = Eigen::Vector2d(m.target_x, m.target_y);
  out.path.reserve(path.size());
  for (const auto& p : path) out.path.emplace_back(p.x, p.y);
  out.distance = m.distance_travelled;
  out.frontiers = static_cast<int>(std::min<uint32_t>(m.frontiers_left, INT32_MAX));
  out.dropped_samples = m.dropped_samples;
  out.detail = ReadString(m.detail);
  out.keyframes_recorded = m.keyframes_recorded;
  out.localisation = *LocalisationStateFromWire(m.localisation);
  out.localisation_quality = m.localisation_quality;
  out.calibration = *CalibrationStateFromWire(m.calibration);
  out.calibration_residual = m.calibration_residual;
  return out;
}

Result<RobotSample<MapTile>> FromMessage(const cartomatic_msgs_MapTile& m,
                                         const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("MapTile", m.stamp));
  CARTO_RETURN_IF_ERROR(CheckRobot("MapTile", m.robot_id, limits));
  const std::string ctx = TileContext(m);
  if (m.level > limits.max_tile_level) {
    return OutOfRangeError(ctx + ": level above " + std::to_string(limits.max_tile_level));
  }
  CARTO_RETURN_IF_ERROR(CheckFinite(ctx, "resolution", m.resolution));
  if (m.resolution <= 0.0f || m.resolution > 100.0f) {
    return OutOfRangeError(ctx + ": resolution " + FormatNumber(m.resolution) +
                           " is outside (0, 100]");
  }
  RobotSample<MapTile> out;
  out.robot_id = m.robot_id;
  MapTile& tile = out.data;
  tile.key = TileKey{m.tx, m.ty};
  tile.level = m.level;
  tile.version = m.version;
  tile.resolution = m.resolution;
  tile.stamp = FromMicros(m.stamp);  // Issue 17 §3.
  const std::span<const uint8_t> data = View<uint8_t>(m.data);
  if (m.encoding == cartomatic_msgs_TILE_ENCODING_RAW) {
    if (data.size() != static_cast<size_t>(kTileCells)) {
      return DataLossError(ctx + ": " + std::to_string(data.size()) + " raw cells, expected " +
                           std::to_string(kTileCells));
    }
    std::copy(data.begin(), data.end(), tile.cells.begin());
  } else if (m.encoding == cartomatic_msgs_TILE_ENCODING_ZLIB) {
    // Inflate into one spare byte past the tile to tell "too many" from "exact".
    std::array<uint8_t, kTileCells + 1> cells;
    z_stream zs{};
    if (inflateInit(&zs) != Z_OK) return InternalError(ctx + ": inflateInit failed");
    zs.next_in = const_cast<Bytef*>(data.data());
    zs.avail_in = static_cast<uInt>(data.size());
    zs.next_out = cells.data();
    zs.avail_out = static_cast<uInt>(cells.size());
    const int rc = inflate(&zs, Z_FINISH);
    const size_t produced = cells.size() - zs.avail_out;
    inflateEnd(&zs);
    if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT || rc == Z_MEM_ERROR) {
      return DataLossError(ctx + ": corrupt zlib data (" +
                           (zs.msg != nullptr ? std::string(zs.msg) : std::to_string(rc)) + ")");
    }
    if (rc != Z_STREAM_END) {
      if (produced > static_cast<size_t>(kTileCells)) {
        return DataLossError(ctx + ": more than " + std::to_string(kTileCells) +
                             " cells after inflate");
      }
      return DataLossError(ctx + ": truncated zlib data, " + std::to_string(produced) +
                           " cells after inflate, expected " + std::to_string(kTileCells));
    }
    if (produced != static_cast<size_t>(kTileCells)) {
      return DataLossError(ctx + ": " + std::to_string(produced) +
                           " cells after inflate, expected " + std::to_string(kTileCells));
    }
    std::copy(cells.begin(), cells.begin() + kTileCells, tile.cells.begin());
  } else {
    return DataLossError(ctx + ": unknown encoding " + std::to_string(m.encoding));
  }
  for (int k = 0; k < kTileCells; ++k) {
    const uint8_t c = tile.cells[k];
    if (c > 100 && c != kUnknownCell) {
      return DataLossError(ctx + ": cell[" + std::to_string(k) + "] = " + std::to_string(c) +
                           ", expected 0..100 or 255");
    }
  }
  return out;
}

Result<RobotSample<Keyframe>> FromMessage(const cartomatic_msgs_Keyframe& m,
                                          const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("Keyframe", m.stamp));
  CARTO_RETURN_IF_ERROR(CheckRobot("Keyframe", m.robot_id, limits));
  const std::string ctx = Context("Keyframe", m.robot_id) + " seq " + std::to_string(m.seq);
  CARTO_RETURN_IF_ERROR(CheckPose(ctx, m.x, m.y, m.theta, limits));
  CARTO_RETURN_IF_ERROR(CheckSensorMount(ctx, m.sensor_x, m.sensor_y, m.sensor_theta));
  const std::span<const uint16_t> mm = View<uint16_t>(m.ranges_mm);
  CARTO_RETURN_IF_ERROR(CheckScanGeometry(ctx, m.angle_min, m.angle_increment, m.range_min,
                                          m.range_max, mm.size(), limits));
  RobotSample<Keyframe> out;
  out.robot_id = m.robot_id;
  out.data.seq = m.seq;
  out.data.stamp = FromMicros(m.stamp);
  out.data.pose = Pose2(m.x, m.y, m.theta);
  out.data.sensor_in_robot = Pose2(m.sensor_x, m.sensor_y, m.sensor_theta);
  LaserScan& scan = out.data.scan;
  scan.stamp = FromMicros(m.stamp);
  scan.angle_min = m.angle_min;
  scan.angle_increment = m.angle_increment;
  scan.range_min = m.range_min;
  scan.range_max = m.range_max;
  scan.ranges.resize(mm.size());
  for (size_t k = 0; k < mm.size(); ++k) {
    scan.ranges[k] = DecodeRangeMm(mm[k], m.range_max);
  }
  const std::span<const uint8_t> codes = View<uint8_t>(m.intensities);
  if (!codes.empty() && codes.size() != mm.size()) {
    return DataLossError(ctx + ": " + std::to_string(codes.size()) + " intensities for " +
                         std::to_string(mm.size()) + " ranges");
  }
  scan.intensities.resize(codes.size());
  for (size_t k = 0; k < codes.size(); ++k) scan.intensities[k] = DecodeIntensity(codes[k]);
  return out;
}

Result<MissionCommand> FromMessage(const cartomatic_msgs_MissionCommand& m,
                                   const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("MissionCommand", m.stamp));
  const std::string ctx = "MissionCommand " + std::to_string(m.mission_id);
  if (!MissionCommandKindFromWire(m.command)) {
    return DataLossError(ctx + ": unknown command " + std::to_string(m.command));
  }
  if (m.robot_id != kAllRobots) CARTO_RETURN_IF_ERROR(CheckRobot(ctx, m.robot_id, limits));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "time_limit_s", m.time_limit_s, 0.0, 1.0e6));
  MissionCommand out;
  out.mission_id = m.mission_id;
  out.kind = *MissionCommandKindFromWire(m.command);
  out.robot = m.robot_id;
  if (m.time_limit_s > 0.0f) {
    out.time_limit = FromSeconds(m.time_limit_s);
  }
  std::string strategy = ReadString(m.strategy);
  if (!strategy.empty()) out.strategy = std::move(strategy);
  out.stamp = FromMicros(m.stamp);
  // Issue 17 §6: a placement carries its request number and a point (and a
  // heading) that a launcher can act on; the other commands carry none.
  if (out.kind == MissionCommandKind::kPlace) {
    if (m.mission_id != 0) return DataLossError(ctx + ": a place command must have mission id 0");
    if (m.place_id == 0) return DataLossError(ctx + ": place command without a request number");
    CARTO_RETURN_IF_ERROR(CheckPose(ctx + " place", m.place_x, m.place_y,
                                    m.place_has_heading ? m.place_heading : 0.0, limits));
    StartPlacement place;
    place.id = m.place_id;
    place.point = Eigen::Vector2d(m.place_x, m.place_y);
    if (m.place_has_heading) place.heading = m.place_heading;
    out.place = place;
  } else if (m.place_id != 0 || m.place_has_heading) {
    return DataLossError(ctx + ": " + std::string(MissionCommandKindName(out.kind)) +
                         " command with a placement");
  }
  return out;
}

Result<RobotSample<StampedPose>> FromMessage(const cartomatic_msgs_GroundTruthPose& m,
                                             const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("GroundTruthPose", m.stamp));
  CARTO_RETURN_IF_ERROR(CheckRobot("GroundTruthPose", m.robot_id, limits));
  CARTO_RETURN_IF_ERROR(
      CheckPose(Context("GroundTruthPose", m.robot_id), m.x, m.y, m.theta, limits));
  return RobotSample<StampedPose>{m.robot_id,
                                  StampedPose{FromMicros(m.stamp), Pose2(m.x, m.y, m.theta)}};
}

static_assert(kMaxRequestRanges == cartomatic_msgs_MAX_REQUEST_RANGES);

Sample<cartomatic_msgs_KeyframeRequest> ToMessage(const KeyframeRequest& request, Time stamp) {
  CARTO_CHECK(request.ranges.size() <= kMaxRequestRanges);
  Sample<cartomatic_msgs_KeyframeRequest> s;
  s->robot_id = request.robot;
  s->stamp = ToMicros(stamp);
  std::vector<cartomatic_msgs_SeqRange> ranges;
  ranges.reserve(request.ranges.size());
  for (const SeqRange& r : request.ranges) ranges.push_back({r.first, r.count});
  AssignSequence(&s->ranges, std::span<const cartomatic_msgs_SeqRange>(ranges));
  return s;
}

Result<KeyframeRequest> FromMessage(const cartomatic_msgs_KeyframeRequest& m,
                                    const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckRobot("KeyframeRequest", m.robot_id, limits));
  const std::string ctx = Context("KeyframeRequest", m.robot_id);
  const std::span<const cartomatic_msgs_SeqRange> ranges = View<cartomatic_msgs_SeqRange>(m.ranges);
  if (ranges.size() > kMaxRequestRanges) {
    return OutOfRangeError(ctx + ": " + std::to_string(ranges.size()) + " ranges, more than " +
                           std::to_string(kMaxRequestRanges));
  }
  KeyframeRequest out;
  out.robot = m.robot_id;
  uint64_t previous_end = 0;
  for (size_t k = 0; k < ranges.size(); ++k) {
    const SeqRange r{ranges[k].first, ranges[k].count};
    const std::string field = ctx + ": ranges[" + std::to_string(k) + "]";
    if (r.count == 0) return DataLossError(field + " is empty");
    if (r.end() > (uint64_t{1} << 32)) return OutOfRangeError(field + " ends past seq 2^32");
    if (k > 0 && r.first < previous_end) {
      return DataLossError(field + " overlaps or precedes the range before it");
    }
    previous_end = r.end();
    out.ranges.push_back(r);
  }
  return out;
}

}  // namespace cartomatic::dds
