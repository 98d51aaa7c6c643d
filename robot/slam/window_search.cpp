#include "robot/slam/window_search.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace cartomatic::slam {
namespace {

struct Candidate {
  Pose2 pose;
  double score = 0.0;
};

// Keeps the `n` lowest-scoring poses that are pairwise at least one grid step
// apart in translation or heading (neighbours of one basin count once).
void Offer(std::vector<Candidate>& best, const Candidate& c, size_t n, double xy_step,
           double theta_step) {
  for (Candidate& b : best) {
    const bool same_basin =
        (b.pose.translation() - c.pose.translation()).norm() < 2.5 * xy_step &&
        std::abs(NormalizeAngle(b.pose.theta() - c.pose.theta())) < 2.5 * theta_step;
    if (!same_basin) continue;
    if (c.score < b.score) b = c;
    return;
  }
  if (best.size() < n) {
    best.push_back(c);
  } else if (c.score < best.back().score) {
    best.back() = c;
  } else {
    return;
  }
  std::sort(best.begin(), best.end(),
            [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
}

}  // namespace

WindowSearchResult SearchWindow(const DistanceMap& map, std::span<const Eigen::Vector2f> points,
                                const Pose2& center, const mapping::ScanMatchResult& local,
                                const WindowSearchOptions& options,
                                const mapping::ScanMatcherOptions& matcher) {
  WindowSearchResult result;
  result.match = local;
  if (points.empty() || options.xy_step <= 0 || options.theta_step <= 0) return result;
  // Evenly thinned points for the grid.
  std::vector<Eigen::Vector2f> thin;
  const size_t stride =
      std::max<size_t>(1, points.size() / static_cast<size_t>(std::max(1, options.grid_points)));
  for (size_t k = 0; k < points.size(); k += stride) thin.push_back(points[k]);

  const int nxy = static_cast<int>(std::floor(options.xy_radius / options.xy_step));
  const int nth = static_cast<int>(std::floor(options.theta_radius / options.theta_step));
  std::vector<Candidate> best;
  const size_t keep = static_cast<size_t>(std::max(1, options.candidates));
  for (int a = -nth; a <= nth; ++a) {
    const double theta = center.theta() + a * options.theta_step;
    for (int j = -nxy; j <= nxy; ++j) {
      for (int i = -nxy; i <= nxy; ++i) {
        const Pose2 pose(center.x() + i * options.xy_step, center.y() + j * options.xy_step, theta);
        Offer(best, {pose, mapping::MeanPointDistance(map, thin, pose, matcher.truncation)}, keep,
              options.xy_step, options.theta_step);
        ++result.grid_poses;
      }
    }
  }
  // Refine each candidate with every point; the grid step is a third of the
  // truncation radius, so the true basin holds a grid pose.
  mapping::ScanMatcherOptions refine = matcher;
  refine.heading_seeds = 0;
  for (const Candidate& c : best) {
    const mapping::ScanMatchResult m = mapping::MatchScan(map, points, c.pose, refine);
    result.match.iterations += m.iterations;
    result.match.evaluations += m.evaluations;
    if (m.score < result.match.score) {
      const int iterations = result.match.iterations, evaluations = result.match.evaluations;
      result.match = m;
      result.match.iterations = iterations;
      result.match.evaluations = evaluations;
    }
  }
  result.improved = result.match.score < local.score - options.min_gain;
  if (!result.improved) {
    const int iterations = result.match.iterations, evaluations = result.match.evaluations;
    result.match = local;
    result.match.iterations = iterations;
    result.match.evaluations = evaluations;
  }
  return result;
}

}  // namespace cartomatic::slam
