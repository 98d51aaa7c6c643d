#include "robot/slam/weak_direction.h"

#include <Eigen/Eigenvalues>

#include "shared/mapping/nelder_mead_scan_matcher.h"

namespace cartomatic::slam {

TranslationCurvature MeasureTranslationCurvature(const DistanceMap& map,
                                                 std::span<const Eigen::Vector2f> points,
                                                 const Pose2& pose, double truncation,
                                                 double step) {
  auto cost = [&](double dx, double dy) {
    return mapping::MeanPointDistance(
        map, points, Pose2(pose.x() + dx, pose.y() + dy, pose.theta()), truncation);
  };
  const double c0 = cost(0, 0);
  // Second differences along x, y and the diagonal (x + y) / sqrt(2).
  const double h2 = step * step;
  const double dxx = (cost(step, 0) + cost(-step, 0) - 2 * c0) / h2;
  const double dyy = (cost(0, step) + cost(0, -step) - 2 * c0) / h2;
  const double d = step / std::sqrt(2.0);
  const double ddiag = (cost(d, d) + cost(-d, -d) - 2 * c0) / h2;  // (hxx + 2 hxy + hyy) / 2.
  TranslationCurvature c;
  c.hessian << dxx, ddiag - 0.5 * (dxx + dyy), ddiag - 0.5 * (dxx + dyy), dyy;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(c.hessian);
  c.weak = eig.eigenvalues()(0);
  c.strong = eig.eigenvalues()(1);
  c.weak_axis = eig.eigenvectors().col(0).normalized();
  return c;
}

Pose2 HoldPredictionAlongWeakAxis(const Pose2& matched, const Pose2& predicted,
                                  const TranslationCurvature& curvature) {
  const Eigen::Vector2d& e = curvature.weak_axis;
  const Eigen::Vector2d t =
      matched.translation() + e * e.dot(predicted.translation() - matched.translation());
  return Pose2(t, matched.theta());
}

}  // namespace cartomatic::slam
