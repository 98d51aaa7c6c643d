// A planar laser scan as read from a log, the common output of the CARMEN and
// Paris Mines readers. Angles follow the core convention: 0 = straight ahead
// (laser x axis), counter-clockwise positive, radians.
#ifndef CARTOMATIC_SHARED_IO_LASER_SCAN_H_
#define CARTOMATIC_SHARED_IO_LASER_SCAN_H_

#include <vector>

#include "shared/core/pose2.h"

namespace cartomatic::io {

struct LaserScan {
  double timestamp = 0.0;        // Seconds (CARMEN ipc_timestamp; Mines µs / 1e6).
  double angle_min = 0.0;        // Bearing of ranges[0].
  double angle_increment = 0.0;  // Bearing step from one beam to the next.
  double range_max = 0.0;        // Readings >= this are "no return" (see IsNoReturn).
  std::vector<float> ranges;     // Metres, as logged (no-return codes kept).
  Pose2 pose;                    // Laser pose in the log's world frame (see each reader).
  Pose2 odometry;                // Robot odometry pose, valid if has_odometry.
  bool has_odometry = false;
};

// True if a reading carries no obstacle: the logs write 0 (Mines) or a value at
// or above the maximum range (CARMEN's 81.91) for "nothing within range".
inline bool IsNoReturn(float range, double range_max) {
  return !(range > 0.0f) || range >= range_max;
}

// Bearing of beam `index` in the laser frame.
inline double BeamAngle(const LaserScan& scan, int index) {
  return scan.angle_min + index * scan.angle_increment;
}

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_LASER_SCAN_H_
