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

struct LogScan {
  double timestamp = 0.0;  // Seconds as logged (CARMEN ipc_timestamp; Mines us / 1e6).
  LaserScan laser;         // Ranges in metres (no-return codes kept), laser.stamp = timestamp.
  Pose2 pose;              // Laser pose in the log's world frame (see each reader).
  Pose2 odometry;          // Robot odometry pose, valid if has_odometry.
  bool has_odometry = false;
};

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_LASER_SCAN_H_
