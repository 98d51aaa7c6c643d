// The footprint rectangle of an object candidate's floor-projected points
// (objects11, docs/objects.md "The footprint's orientation"). Pure geometry.
//
// The minimum-area rectangle (rotating calipers; Freeman & Shapira 1975) is
// the right box for a filled footprint, but a box-shaped object seen at a
// corner below its top shows only its two near faces: their projection is an
// L, whose convex hull is a right triangle, and a right triangle has two
// minimum-area rectangles of equal area — one on its legs (the object's
// sides) and one on its hypotenuse (the object's diagonal, ~30° off for a
// table, reaching into the free space in front of the faces). Which one
// rotating calipers returns is a coin toss. FaceAlignedFootprint picks the
// orientation by the closeness criterion of L-shape fitting (Zhang, Xu, Zhao,
// Dolan, "Efficient L-Shape Fitting for Vehicle Detection Using Laser
// Scanners", IEEE IV 2017, §III-B): among orientations 1° apart, the one whose
// bounding rectangle has the points nearest its edges — the faces lie on two
// of its sides.
#ifndef CARTOMATIC_ROBOT_PERCEPTION_FOOTPRINT_FIT_H_
#define CARTOMATIC_ROBOT_PERCEPTION_FOOTPRINT_FIT_H_

#include <Eigen/Core>
#include <span>

namespace cartomatic::perception {

struct FootprintRectangle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d half = Eigen::Vector2d::Zero();  // Half extents along yaw and across it.
  double yaw = 0.0;                                // rad, in [0, pi/2).
  double area() const { return 4.0 * half.x() * half.y(); }
};

// The bounding rectangle of `points` at orientation `yaw`.
FootprintRectangle BoundingRectangleAt(std::span<const Eigen::Vector2d> points, double yaw);

// The rectangle of the closeness criterion (above) over orientations
// 1° apart, using at most max_points of the points (evenly strided) for the
// search and all of them for the final extents; `min_distance` (m) is the
// criterion's floor on a point's distance to the nearest edge (the points'
// noise). Returns `min_area` unchanged when the criterion's rectangle is
// more than max_area_ratio times its area (a footprint no orientation fits
// better than the smallest), or when there are fewer than 3 points.
FootprintRectangle FaceAlignedFootprint(std::span<const Eigen::Vector2d> points,
                                        const FootprintRectangle& min_area,
                                        double min_distance = 0.01, double max_area_ratio = 1.2,
                                        int max_points = 400);

}  // namespace cartomatic::perception

#endif  // CARTOMATIC_ROBOT_PERCEPTION_FOOTPRINT_FIT_H_
