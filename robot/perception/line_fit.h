// Robust 2D line fit for LIDAR points: RANSAC (Fischler & Bolles 1981) on
// two-point samples, then a total least-squares refit of the inliers (the
// line through the centroid along the scatter's major eigenvector), repeated
// with the refined line's inliers. Lines are extracted sequentially from a
// LaserScan's points: the wall the LIDAR sees in the LIDAR–Kinect calibration
// (paper §IV: "A line and a plane are extracted respectively from the scan
// and 3D data").
//
// Pure functions: deterministic for a given options.seed, no I/O.
#ifndef CARTOMATIC_ROBOT_PERCEPTION_LINE_FIT_H_
#define CARTOMATIC_ROBOT_PERCEPTION_LINE_FIT_H_

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"
#include "shared/core/status.h"

namespace cartomatic::perception {

// The line {p : normal . p + offset = 0}, |normal| = 1.
struct Line2 {
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
  double offset = 0.0;

  double SignedDistance(const Eigen::Vector2d& p) const { return normal.dot(p) + offset; }
  Eigen::Vector2d Direction() const { return {-normal.y(), normal.x()}; }
  // The same line with the normal pointing to the side of `p`.
  Line2 FacingPoint(const Eigen::Vector2d& p) const;
};

struct LineFitOptions {
  double inlier_distance = 0.03;  // A point within this of the line is an inlier (m).
  int iterations = 200;           // RANSAC samples.
  int min_inliers = 30;           // Fewer inliers than this: no line.
  double min_length = 0.4;        // Inliers must span at least this along the line (m).
  int refinements = 2;            // Least-squares refits after RANSAC.
  uint64_t seed = 1;              // RANSAC's sample stream.
};

struct LineFit {
  Line2 line;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  std::vector<int> inlier_indices;  // Into the input points, ascending.
  int inliers = 0;
  double rms = 0.0;  // RMS point-to-line distance of the inliers (m).
  // Extent of the inliers along line.Direction(), relative to the centroid (m).
  double extent_min = 0.0;
  double extent_max = 0.0;
  double angle_variance = 0.0;   // Of the normal's direction (rad^2).
  double offset_variance = 0.0;  // Of the offset at the centroid (m^2).

  double Length() const { return extent_max - extent_min; }
};

// The returns of `scan` as points in the robot frame through the LIDAR mount
// `sensor_in_robot`.
std::vector<Eigen::Vector2d> ScanPointsInRobot(const LaserScan& scan, const Pose2& sensor_in_robot);

// Total least squares through all `points`. REQUIRES: at least 2 points.
LineFit FitLineLeastSquares(std::span<const Eigen::Vector2d> points);

// NOT_FOUND when no line reaches options.min_inliers and min_length;
// INVALID_ARGUMENT on bad options.
Result<LineFit> FitLine(std::span<const Eigen::Vector2d> points, const LineFitOptions& options);

// Sequential RANSAC: up to max_lines lines, each one's inliers removed before
// the next. Inlier indices refer to `points`.
std::vector<LineFit> ExtractLines(std::span<const Eigen::Vector2d> points,
                                  const LineFitOptions& options, int max_lines);

}  // namespace cartomatic::perception

#endif  // CARTOMATIC_ROBOT_PERCEPTION_LINE_FIT_H_
