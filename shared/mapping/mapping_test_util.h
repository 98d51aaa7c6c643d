// Hand-built worlds and perfect scans for the mapping and SLAM tests.
#ifndef CARTOMATIC_SHARED_MAPPING_MAPPING_TEST_UTIL_H_
#define CARTOMATIC_SHARED_MAPPING_MAPPING_TEST_UTIL_H_

#include <cmath>
#include <numbers>
#include <vector>

#include "shared/core/ray_casting.h"
#include "shared/core/sensor_data.h"

namespace cartomatic::mapping::testing {

// A wall mask at `res` covering [0, w] x [0, h] m with a wall border.
inline Grid2D<uint8_t> EmptyWorld(double w, double h, double res) {
  Grid2D<uint8_t> g(MapLimits(res, Eigen::Vector2d::Zero(), static_cast<int>(std::lround(w / res)),
                              static_cast<int>(std::lround(h / res))),
                    0);
  for (int i = 0; i < g.width(); ++i) g.at(i, 0) = g.at(i, g.height() - 1) = 1;
  for (int j = 0; j < g.height(); ++j) g.at(0, j) = g.at(g.width() - 1, j) = 1;
  return g;
}

// Fills the axis-aligned box [x0, x1] x [y0, y1] (m) with walls.
inline void AddBox(Grid2D<uint8_t>& g, double x0, double y0, double x1, double y1) {
  const CellIndex a = g.limits().WorldToCell({x0, y0}), b = g.limits().WorldToCell({x1, y1});
  for (int j = std::max(0, a.y()); j <= std::min(g.height() - 1, b.y()); ++j)
    for (int i = std::max(0, a.x()); i <= std::min(g.width() - 1, b.x()); ++i) g.at(i, j) = 1;
}

// An 8 x 6 m room with a pillar, a box and a wall stub, so that every
// direction is constrained.
inline Grid2D<uint8_t> Room() {
  Grid2D<uint8_t> g = EmptyWorld(8.0, 6.0, 0.05);
  AddBox(g, 5.0, 4.0, 5.4, 4.4);
  AddBox(g, 1.0, 1.0, 1.6, 1.3);
  AddBox(g, 3.9, 0.0, 4.1, 1.5);
  return g;
}

// A noiseless UTM-30LX-like scan (270°, `beams` beams) from `pose`.
inline LaserScan PerfectScan(const RayCaster& caster, const Pose2& pose, double t, int beams = 541,
                             double range_max = 30.0) {
  LaserScan s;
  s.stamp = TimeFromSeconds(t);
  s.angle_min = -0.75 * std::numbers::pi;
  s.angle_increment = 1.5 * std::numbers::pi / (beams - 1);
  s.range_min = 0.1;
  s.range_max = range_max;
  s.ranges.resize(beams);
  for (int k = 0; k < beams; ++k) {
    const RayHit hit = caster.Cast(pose.translation(), pose.theta() + s.BeamAngle(k), range_max);
    s.ranges[k] = hit.hit ? static_cast<float>(hit.range) : static_cast<float>(range_max);
  }
  return s;
}

// The scan's end points in the sensor frame, every return.
inline std::vector<Eigen::Vector2f> EndPoints(const LaserScan& s) {
  std::vector<Eigen::Vector2f> p;
  for (size_t k = 0; k < s.ranges.size(); ++k) {
    if (!s.IsReturn(k)) continue;
    const double a = s.BeamAngle(k);
    p.emplace_back(s.ranges[k] * std::cos(a), s.ranges[k] * std::sin(a));
  }
  return p;
}

}  // namespace cartomatic::mapping::testing

#endif  // CARTOMATIC_SHARED_MAPPING_MAPPING_TEST_UTIL_H_
