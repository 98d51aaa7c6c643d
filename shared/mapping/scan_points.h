// A scan's end points in the robot frame, thinned, for matching: what the
// SLAM front end matches (paper §II, Eq. 1) and what the station's graph
// searches closures with.
//
// Pure.
#ifndef CARTOMATIC_SHARED_MAPPING_SCAN_POINTS_H_
#define CARTOMATIC_SHARED_MAPPING_SCAN_POINTS_H_

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"

namespace cartomatic::mapping {

// The returns of `scan` up to `max_range` (m), seen from the LIDAR mount
// `sensor_in_robot`, skipping a point closer than `min_spacing` (m) to the
// last point kept.
inline std::vector<Eigen::Vector2f> ScanEndPoints(const LaserScan& scan,
                                                  const Pose2& sensor_in_robot, double max_range,
                                                  double min_spacing) {
  std::vector<Eigen::Vector2f> points;
  points.reserve(scan.ranges.size());
  const double spacing2 = min_spacing * min_spacing;
  Eigen::Vector2d last(1e9, 1e9);
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    if (!scan.IsReturn(k) || scan.ranges[k] > max_range) continue;
    const double a = scan.BeamAngle(k);
    const Eigen::Vector2d p = sensor_in_robot * Eigen::Vector2d(scan.ranges[k] * std::cos(a),
                                                                scan.ranges[k] * std::sin(a));
    if ((p - last).squaredNorm() < spacing2) continue;
    last = p;
    points.push_back(p.cast<float>());
  }
  return points;
}

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_SCAN_POINTS_H_
