// What a low-confidence match knows and what it does not (paper §II, Eq. 1).
//
// In a corridor whose ends the LIDAR does not see, Cd is flat along the
// corridor's axis: the matcher fixes the heading and the distance to the side
// walls, and its position along the axis is whatever the simplex drifted to.
// The curvature of Cd in translation (a 2 x 2 Hessian from central
// differences) names that axis; along it the prediction is kept, across it and
// in heading the match. A Kalman update with a flat likelihood would do the same.
//
// Pure functions: no state, no I/O.
#ifndef CARTOMATIC_ROBOT_SLAM_WEAK_DIRECTION_H_
#define CARTOMATIC_ROBOT_SLAM_WEAK_DIRECTION_H_

#include <Eigen/Core>
#include <span>

#include "shared/core/distance_map.h"
#include "shared/core/pose2.h"

namespace cartomatic::slam {

struct TranslationCurvature {
  Eigen::Matrix2d hessian = Eigen::Matrix2d::Zero();     // Of Cd / n (1/m).
  Eigen::Vector2d weak_axis = Eigen::Vector2d::UnitX();  // Unit eigenvector, smallest eigenvalue.
  double weak = 0.0;                                     // Smallest eigenvalue (1/m).
  double strong = 0.0;                                   // Largest eigenvalue (1/m).
};

// Curvature of the mean truncated point distance around `pose`, from 9
// evaluations at +-step along x, y and the diagonal.
TranslationCurvature MeasureTranslationCurvature(const DistanceMap& map,
                                                 std::span<const Eigen::Vector2f> points,
                                                 const Pose2& pose, double truncation, double step);

// `matched` with its translation along curvature.weak_axis replaced by the
// prediction's; heading and the other direction stay matched.
Pose2 HoldPredictionAlongWeakAxis(const Pose2& matched, const Pose2& predicted,
                                  const TranslationCurvature& curvature);

}  // namespace cartomatic::slam

#endif  // CARTOMATIC_ROBOT_SLAM_WEAK_DIRECTION_H_
