#include "robot/node/path_check.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "shared/core/map_limits.h"

namespace cartomatic::node {
namespace {

bool IsObstacle(uint8_t v, int occupied_percent) {
  return v != kUnknownCell && v >= occupied_percent;
}

// The offsets (in cells) closer than the inflation radius, measured as
// DistanceMap::ComputeExact does (float metres between cell centres).
std::vector<CellIndex> InflationDisc(double resolution, double radius) {
  std::vector<CellIndex> disc;
  const int r = static_cast<int>(std::ceil(radius / resolution)) + 1;
  for (int dj = -r; dj <= r; ++dj) {
    for (int di = -r; di <= r; ++di) {
      const float d =
          static_cast<float>(std::sqrt(static_cast<double>(di * di + dj * dj)) * resolution);
      if (d < radius) disc.emplace_back(di, dj);
    }
  }
  return disc;
}

}  // namespace

std::string_view PathVerdictName(PathVerdict verdict) {
  switch (verdict) {
    case PathVerdict::kClear:
      return "clear";
    case PathVerdict::kBlocked:
      return "blocked";
    case PathVerdict::kOffPath:
      return "off the path";
    case PathVerdict::kNoPath:
      return "no path";
  }
  return "unknown";
}

PathCheck CheckPath(const Grid2D<uint8_t>& view, const planning::Trajectory& trajectory,
                    size_t from, const Eigen::Vector2d& robot, const PathCheckOptions& options) {
  PathCheck check;
  if (from >= trajectory.size()) return check;
  if ((trajectory[from].pose.translation() - robot).norm() > options.off_path_tolerance) {
    check.verdict = PathVerdict::kOffPath;
    return check;
  }
  const MapLimits& limits = view.limits();
  if (limits.num_cells() == 0) {
    check.verdict = PathVerdict::kBlocked;
    check.blocked_at = from;
    return check;
  }
  const std::vector<CellIndex> disc = InflationDisc(limits.resolution(), options.inflation_radius);
  // A cell is tested once per run of points inside it.
  CellIndex last(-1, -1);
  bool have_last = false;
  auto clear = [&](const Eigen::Vector2d& p) {
    const CellIndex c = limits.WorldToCell(p);
    if (have_last && (c == last).all()) return true;
    // Outside the map the planner's distance map has no cell: not clear.
    if (!limits.Contains(c)) return false;
    for (const CellIndex& d : disc) {
      const CellIndex n = c + d;
      if (limits.Contains(n) && IsObstacle(view.at(n), options.occupied_percent)) return false;
    }
    last = c;
    have_last = true;
    return true;
  };
  const double step = 0.5 * limits.resolution();
  for (size_t i = from; i < trajectory.size(); ++i) {
    const Eigen::Vector2d b = trajectory[i].pose.translation();
    const Eigen::Vector2d a = i > from ? trajectory[i - 1].pose.translation() : b;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int k = 1; k <= n; ++k) {
      if (!clear(a + (b - a) * (static_cast<double>(k) / n))) {
        check.verdict = PathVerdict::kBlocked;
        check.blocked_at = i;
        return check;
      }
    }
  }
  check.verdict = PathVerdict::kClear;
  return check;
}

}  // namespace cartomatic::node
