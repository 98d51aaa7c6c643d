// A 3D map's points against the true surfaces of the world they were taken in
// (issue 14 §4 "against true surfaces"): the distance of each point to the
// nearest true surface (the simulator's World3D::DistanceToSurface: wall
// faces, floor, objects), summarised as mean, median, 95th percentile and the
// share within a tolerance; and the share of true-surface samples that the
// map covers (a map point within a radius) — the figures of issue 14's
// targets (mean <= 2 cm, p95 <= 5 cm, >= 90 % of the seen wall area covered
// within 5 cm), as map3d_bench measures them in process.
//
// Pure: the world comes in as a distance function, so this library does not
// depend on the simulator (the caller binds World3D). No I/O.
#ifndef CARTOMATIC_ROBOT_EVALUATION_SURFACE_ACCURACY_H_
#define CARTOMATIC_ROBOT_EVALUATION_SURFACE_ACCURACY_H_

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <span>

#include "shared/core/status.h"

namespace cartomatic::evaluation {

// Distance (m) of a mission-frame point to the nearest true surface, capped
// at `cap` (a point further off counts as `cap`).
using SurfaceDistance = std::function<double(const Eigen::Vector3d& point, double cap)>;

struct SurfaceAccuracyOptions {
  double within = 0.05;     // The tolerance of fraction_within (m).
  double cap = 1.0;         // Distances are capped here (m): a stray point weighs at most this.
  Status Validate() const;  // 0 < within <= cap.
};

struct SurfaceAccuracy {
  size_t points = 0;
  double mean = 0.0;             // m
  double median = 0.0;           // m
  double p95 = 0.0;              // m
  double max = 0.0;              // m (<= cap)
  double fraction_within = 0.0;  // Of the points, within options.within of a true surface.
};

// kInvalidArgument for bad options or no points.
Result<SurfaceAccuracy> EvaluateSurfaceAccuracy(std::span<const Eigen::Vector3f> points,
                                                const SurfaceDistance& distance,
                                                const SurfaceAccuracyOptions& options = {});

// The share of `samples` (points on the true surfaces the robots saw) with a
// map point within `radius` (a voxel-hash neighbourhood lookup). kInvalidArgument
// for radius <= 0 or no samples; 0 when the map has no points.
Result<double> CoveredFraction(std::span<const Eigen::Vector3d> samples,
                               std::span<const Eigen::Vector3f> points, double radius = 0.05);

}  // namespace cartomatic::evaluation

#endif  // CARTOMATIC_ROBOT_EVALUATION_SURFACE_ACCURACY_H_
