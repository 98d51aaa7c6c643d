#include "robot/perception/footprint_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace cartomatic::perception {

FootprintRectangle BoundingRectangleAt(std::span<const Eigen::Vector2d> points, double yaw) {
  const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector2d ay(-ax.y(), ax.x());
  double lo_x = std::numeric_limits<double>::infinity(), hi_x = -lo_x;
  double lo_y = lo_x, hi_y = -lo_x;
  for (const Eigen::Vector2d& p : points) {
    const double u = p.dot(ax), v = p.dot(ay);
    lo_x = std::min(lo_x, u);
    hi_x = std::max(hi_x, u);
    lo_y = std::min(lo_y, v);
    hi_y = std::max(hi_y, v);
  }
  FootprintRectangle r;
  if (points.empty()) return r;
  r.yaw = yaw;
  r.half = {0.5 * (hi_x - lo_x), 0.5 * (hi_y - lo_y)};
  r.centre = 0.5 * (lo_x + hi_x) * ax + 0.5 * (lo_y + hi_y) * ay;
  return r;
}

FootprintRectangle FaceAlignedFootprint(std::span<const Eigen::Vector2d> points,
                                        const FootprintRectangle& min_area, double min_distance,
                                        double max_area_ratio, int max_points) {
  if (points.size() < 3) return min_area;
  std::vector<Eigen::Vector2d> sample;
  const size_t stride = std::max<size_t>(1, (points.size() + static_cast<size_t>(max_points) - 1) /
                                                static_cast<size_t>(std::max(1, max_points)));
  for (size_t i = 0; i < points.size(); i += stride) sample.push_back(points[i]);
  constexpr int kSteps = 90;  // 1° over a quarter turn (a rectangle's symmetry).
  double best_score = -1.0;
  double best_yaw = 0.0;
  std::vector<double> us(sample.size()), vs(sample.size());
  for (int s = 0; s < kSteps; ++s) {
    const double yaw = 0.5 * std::numbers::pi * s / kSteps;
    const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw));
    const Eigen::Vector2d ay(-ax.y(), ax.x());
    double lo_u = std::numeric_limits<double>::infinity(), hi_u = -lo_u;
    double lo_v = lo_u, hi_v = -lo_u;
    for (size_t i = 0; i < sample.size(); ++i) {
      us[i] = sample[i].dot(ax);
      vs[i] = sample[i].dot(ay);
      lo_u = std::min(lo_u, us[i]);
      hi_u = std::max(hi_u, us[i]);
      lo_v = std::min(lo_v, vs[i]);
      hi_v = std::max(hi_v, vs[i]);
    }
    // Zhang et al.'s closeness: each point's distance to the nearer of the
    // two edges it is nearest along each axis, the nearer of those two, as
    // 1 / max(d, min_distance).
    double score = 0.0;
    for (size_t i = 0; i < sample.size(); ++i) {
      const double du = std::min(hi_u - us[i], us[i] - lo_u);
      const double dv = std::min(hi_v - vs[i], vs[i] - lo_v);
      score += 1.0 / std::max(std::min(du, dv), min_distance);
    }
    if (score > best_score) {
      best_score = score;
      best_yaw = yaw;
    }
  }
  const FootprintRectangle aligned = BoundingRectangleAt(points, best_yaw);
  if (aligned.area() > max_area_ratio * min_area.area() + 1e-12) return min_area;
  return aligned;
}

}  // namespace cartomatic::perception
