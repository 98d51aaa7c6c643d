// Geometry of square robot bodies: overlap tests against grid cells and other
// bodies, and ray intersection (what a LIDAR or sonar beam sees of a robot).
// A body is a square of side `side` centred on its pose, sides parallel to the
// pose's axes.
#ifndef CARTOMATIC_ROBOT_SIM_GEOMETRY_H_
#define CARTOMATIC_ROBOT_SIM_GEOMETRY_H_

#include <Eigen/Core>
#include <numbers>
#include <optional>

#include "shared/core/pose2.h"

namespace cartomatic::sim {

// Radius of the circle that circumscribes a square of side `side`.
inline double CircumscribedRadius(double side) { return side * 0.5 * std::numbers::sqrt2; }

// True when the interiors of two squares intersect (separating axis theorem);
// touching edges do not count.
bool SquaresOverlap(const Pose2& a, double side_a, const Pose2& b, double side_b);

// True when the square body intersects the axis-aligned box [lo, hi] (a grid cell).
bool SquareOverlapsBox(const Pose2& body, double side, const Eigen::Vector2d& lo,
                       const Eigen::Vector2d& hi);

// Distance along the ray origin + t * direction (unit vector) to where it enters
// the square body, or nullopt when it misses. A ray starting inside returns 0.
std::optional<double> RaySquareDistance(const Eigen::Vector2d& origin,
                                        const Eigen::Vector2d& direction, const Pose2& body,
                                        double side);

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_GEOMETRY_H_
