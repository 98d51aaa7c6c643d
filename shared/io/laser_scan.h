// A planar laser scan as read from a log: the core LaserScan plus what logs
// carry beside it. The common output of the CARMEN and Paris Mines readers.
// Angles follow the core convention: 0 = straight ahead (laser x axis),
// counter-clockwise positive, radians.
#ifndef CARTOMATIC_SHARED_IO_LASER_SCAN_H_
#define CARTOMATIC_SHARED_IO_LASER_SCAN_H_

#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"

namespace cartomatic::io {

// Logs write 0 (Mines) or a value at or above the maximum range (CARMEN's
// 81.91) for "nothing within range"; readers set laser.range_min to this, so
// LaserScan::IsReturn() is false for a 0.
inline constexpr double kLogRangeMin = 1e-3;

// Physical plausibility of logged values (issue 18): anything beyond these is
// corrupt data, refused with an error naming the field, not carried into the
// SLAM as a 1e300 that fails later. Timestamps: seconds since 1970 up to the
// year 2286, far inside Time's int64 microseconds (+-2.9e5 years).
struct LogLimits {
  double max_abs_timestamp = 1e10;  // Seconds.
  double max_range = 1e4;           // Metres (CARMEN no-return codes are ~82 m).
  double max_abs_coordinate = 1e6;  // Metres, for logged poses.
  double max_abs_angle = 1e3;       // Radians, for logged headings and scan angles.
  double max_abs_velocity = 1e3;    // m/s and rad/s (CARMEN ODOM tv, rv, accel).
};

struct LogScan {
  double timestamp = 0.0;  // Seconds as logged (CARMEN ipc_timestamp; Mines us / 1e6).
  LaserScan laser;         // Ranges in metres (no-return codes kept), laser.stamp = timestamp.
  Pose2 pose;              // Laser pose in the log's world frame (see each reader).
  Pose2 odometry;          // Robot odometry pose, valid if has_odometry.
  bool has_odometry = false;
};

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_LASER_SCAN_H_
