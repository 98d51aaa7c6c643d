#include "robot/sim/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cartomatic::sim {
namespace {

// Half-extent of a square (half side h, rotated by (c, s)) projected on a unit axis.
double ProjectedHalfExtent(double h, double c, double s, const Eigen::Vector2d& axis) {
  const Eigen::Vector2d u(c, s);
  const Eigen::Vector2d v(-s, c);
  return h * (std::abs(u.dot(axis)) + std::abs(v.dot(axis)));
}

}  // namespace

bool SquaresOverlap(const Pose2& a, double side_a, const Pose2& b, double side_b) {
  const Eigen::Vector2d d = b.translation() - a.translation();
  const double reach = CircumscribedRadius(side_a) + CircumscribedRadius(side_b);
  if (d.squaredNorm() >= reach * reach) return false;
  const double ha = 0.5 * side_a;
  const double hb = 0.5 * side_b;
  const Eigen::Vector2d axes[4] = {
      {a.cos_theta(), a.sin_theta()},
      {-a.sin_theta(), a.cos_theta()},
      {b.cos_theta(), b.sin_theta()},
      {-b.sin_theta(), b.cos_theta()},
  };
  for (const Eigen::Vector2d& axis : axes) {
    const double ra = ProjectedHalfExtent(ha, a.cos_theta(), a.sin_theta(), axis);
    const double rb = ProjectedHalfExtent(hb, b.cos_theta(), b.sin_theta(), axis);
    if (std::abs(d.dot(axis)) >= ra + rb) return false;
  }
  return true;
}

bool SquareOverlapsBox(const Pose2& body, double side, const Eigen::Vector2d& lo,
                       const Eigen::Vector2d& hi) {
  const double h = 0.5 * side;
  const Eigen::Vector2d box_centre = 0.5 * (lo + hi);
  const Eigen::Vector2d box_half = 0.5 * (hi - lo);
  const Eigen::Vector2d d = box_centre - body.translation();
  const double c = body.cos_theta();
  const double s = body.sin_theta();
  // Box axes (world x and y).
  const double ext_x = h * (std::abs(c) + std::abs(s));
  if (std::abs(d.x()) >= ext_x + box_half.x()) return false;
  if (std::abs(d.y()) >= ext_x + box_half.y()) return false;
  // Body axes.
  const Eigen::Vector2d u(c, s);
  const Eigen::Vector2d v(-s, c);
  for (const Eigen::Vector2d& axis : {u, v}) {
    const double box_ext = box_half.x() * std::abs(axis.x()) + box_half.y() * std::abs(axis.y());
    if (std::abs(d.dot(axis)) >= h + box_ext) return false;
  }
  return true;
}

std::optional<double> RaySquareDistance(const Eigen::Vector2d& origin,
                                        const Eigen::Vector2d& direction, const Pose2& body,
                                        double side) {
  // Cheap rejection: the ray's closest approach to the centre.
  const Eigen::Vector2d to_centre = body.translation() - origin;
  const double along = to_centre.dot(direction);
  const double radius = CircumscribedRadius(side);
  const double miss2 = to_centre.squaredNorm() - along * along;
  if (miss2 > radius * radius) return std::nullopt;
  if (along < -radius) return std::nullopt;
  // Slab test in the body frame.
  const double c = body.cos_theta();
  const double s = body.sin_theta();
  const Eigen::Vector2d o(c * -to_centre.x() + s * -to_centre.y(),
                          -s * -to_centre.x() + c * -to_centre.y());
  const Eigen::Vector2d dir(c * direction.x() + s * direction.y(),
                            -s * direction.x() + c * direction.y());
  const double h = 0.5 * side;
  double t_enter = -std::numeric_limits<double>::infinity();
  double t_exit = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 2; ++k) {
    if (dir[k] == 0.0) {
      if (std::abs(o[k]) >= h) return std::nullopt;
      continue;
    }
    double t0 = (-h - o[k]) / dir[k];
    double t1 = (h - o[k]) / dir[k];
    if (t0 > t1) std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
  }
  if (t_exit < t_enter || t_exit < 0.0) return std::nullopt;
  return std::max(0.0, t_enter);
}

}  // namespace cartomatic::sim
