// Test fixture: the exact laser scan of a robot standing in an empty
// rectangular room [0, width] x [0, height] (walls on its four sides), so a
// test knows which cells a map built from it must hold as wall and as free.
#ifndef CARTOMATIC_GCS_SERVER_STATION_TESTING_ROOM_SCAN_H_
#define CARTOMATIC_GCS_SERVER_STATION_TESTING_ROOM_SCAN_H_

#include <algorithm>
#include <cmath>

#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"

namespace cartomatic::gcs::testing {

// `beams` beams over the full circle, beam 0 pointing backwards.
// REQUIRES: pose inside the room.
inline LaserScan RoomScan(const Pose2& pose, double width, double height, int beams = 360) {
  LaserScan scan;
  scan.angle_min = -M_PI;
  scan.angle_increment = 2 * M_PI / beams;
  scan.range_min = 0.1;
  scan.range_max = 30;
  for (int k = 0; k < beams; ++k) {
    const double a = pose.theta() + scan.BeamAngle(static_cast<size_t>(k));
    const double dx = std::cos(a), dy = std::sin(a);
    double range = 1e9;
    if (dx > 1e-9) range = std::min(range, (width - pose.x()) / dx);
    if (dx < -1e-9) range = std::min(range, -pose.x() / dx);
    if (dy > 1e-9) range = std::min(range, (height - pose.y()) / dy);
    if (dy < -1e-9) range = std::min(range, -pose.y() / dy);
    scan.ranges.push_back(static_cast<float>(range));
  }
  return scan;
}

}  // namespace cartomatic::gcs::testing

#endif  // CARTOMATIC_GCS_SERVER_STATION_TESTING_ROOM_SCAN_H_
