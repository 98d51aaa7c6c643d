#include "robot/slam/nelder_mead_scan_matcher.h"

#include <algorithm>
#include <cmath>

namespace cartomatic::slam {

double MeanPointDistance(const DistanceMap& map, std::span<const Eigen::Vector2f> points,
                         const Pose2& pose, double truncation) {
  if (points.empty()) return 0.0;
  const MapLimits& l = map.limits();
  const float trunc = static_cast<float>(std::min(truncation, map.max_distance()));
  // Affine map from robot frame to continuous grid coordinates of cell centres:
  // g = R p / res + (t - origin) / res - 0.5.
  const float inv_res = static_cast<float>(1.0 / l.resolution());
  const float c = static_cast<float>(pose.cos_theta()) * inv_res;
  const float s = static_cast<float>(pose.sin_theta()) * inv_res;
  const float bx = static_cast<float>((pose.x() - l.origin().x()) / l.resolution() - 0.5);
  const float by = static_cast<float>((pose.y() - l.origin().y()) / l.resolution() - 0.5);
  const int w = l.width(), h = l.height();
  const float* d = map.distances().data().data();
  // The hot loop of the whole SLAM (about 60 % of its instructions): no libm
  // floor (truncation is floor for the non-negative coordinates that can be
  // inside the grid), one bounds test, float arithmetic.
  const float max_gx = static_cast<float>(w - 1), max_gy = static_cast<float>(h - 1);
  float sum_f = 0.0f;
  for (const Eigen::Vector2f& p : points) {
    const float gx = c * p.x() - s * p.y() + bx;
    const float gy = s * p.x() + c * p.y() + by;
    if (!(gx >= 0.0f && gy >= 0.0f && gx < max_gx && gy < max_gy)) {
      sum_f += trunc;
      continue;
    }
    const int i = static_cast<int>(gx), j = static_cast<int>(gy);
    const float ax = gx - static_cast<float>(i), ay = gy - static_cast<float>(j);
    const float* r0 = d + static_cast<size_t>(j) * w + i;
    const float* r1 = r0 + w;
    const float top = r0[0] + ax * (r0[1] - r0[0]);
    const float bottom = r1[0] + ax * (r1[1] - r1[0]);
    sum_f += std::min(top + ay * (bottom - top), trunc);
  }
  const double sum = sum_f;
  return sum / static_cast<double>(points.size());
}

ScanMatchResult MatchScan(const DistanceMap& map, std::span<const Eigen::Vector2f> points,
                          const Pose2& initial, const ScanMatcherOptions& options) {
  ScanMatchResult result;
  result.pose = initial;
  if (points.empty()) {
    result.low_confidence = true;
    return result;
  }
  auto cost = [&](const Eigen::Vector3d& v) {
    return MeanPointDistance(map, points, Pose2(v.x(), v.y(), v.z()), options.truncation);
  };
  const Eigen::Vector3d step(options.initial_step_xy, options.initial_step_xy,
                             options.initial_step_theta);
  Eigen::Vector3d best(initial.x(), initial.y(), initial.theta());
  double best_value = cost(best);
  result.evaluations = 1;
  // The predicted pose first; the other heading seeds only when that match is
  // poor (most scans match well from the prediction, so this saves two thirds
  // of the work). The best end point then gets the restarts.
  const Eigen::Vector3d predicted = best;
  auto run_from = [&](const Eigen::Vector3d& seed) {
    const NelderMeadResult<3> nm = MinimizeNelderMead<3>(cost, seed, step, options.nelder_mead);
    result.iterations += nm.iterations;
    result.evaluations += nm.evaluations;
    if (nm.value < best_value) best_value = nm.value, best = nm.x;
  };
  run_from(predicted);
  if (best_value > options.seed_score_threshold) {
    for (int k = -options.heading_seeds; k <= options.heading_seeds; ++k) {
      if (k != 0) run_from(predicted + Eigen::Vector3d(0, 0, k * options.heading_seed_step));
    }
  }
  for (int run = 0; run < options.restarts; ++run) {
    const NelderMeadResult<3> nm = MinimizeNelderMead<3>(cost, best, step, options.nelder_mead);
    result.iterations += nm.iterations;
    result.evaluations += nm.evaluations;
    if (!(nm.value < best_value)) break;  // A restart that finds nothing better ends the search.
    best_value = nm.value;
    best = nm.x;
  }
  result.pose = Pose2(best.x(), best.y(), best.z());
  result.score = best_value;

  // Confidence: symmetric slopes of the cost around the optimum in 4 translation
  // directions (0°, 45°, 90°, 135°) and in rotation. A featureless corridor is flat
  // along its axis, so its weakest slope is near zero.
  const double h = options.probe_step;
  double weakest = INFINITY;
  for (int k = 0; k < 4; ++k) {
    const double a = k * M_PI / 4;
    const Eigen::Vector3d u(h * std::cos(a), h * std::sin(a), 0.0);
    const double slope = (cost(best + u) + cost(best - u) - 2 * best_value) / (2 * h);
    weakest = std::min(weakest, slope);
  }
  const Eigen::Vector3d r(0, 0, options.probe_step_theta);
  result.rotation_slope =
      (cost(best + r) + cost(best - r) - 2 * best_value) / (2 * options.probe_step_theta);
  result.evaluations += 10;
  result.translation_slope = weakest;
  result.low_confidence = weakest < options.min_translation_slope;
  return result;
}

}  // namespace cartomatic::slam
