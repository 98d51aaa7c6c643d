#include "robot/sim/world.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <optional>
#include <string>

#include "robot/sim/geometry.h"
#include "shared/core/distance_map.h"

namespace cartomatic::sim {
namespace {

Grid2D<float> ComputeClearanceCells(const Grid2D<uint8_t>& walls) {
  Grid2D<float> clearance = SquaredDistanceTransform(walls);
  const int w = walls.width();
  const int h = walls.height();
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      // Cells just outside the grid are walls too (the world is closed).
      const float border = static_cast<float>(std::min({i + 1, j + 1, w - i, h - j}));
      float& c = clearance.at(i, j);
      c = std::min(std::sqrt(c), border);
    }
  }
  return clearance;
}

// Visits free cells breadth-first (4-connected) from the cell of `start`, in a
// deterministic order, until `visit` returns true or the radius is exhausted.
// Returns the accepted cell.
template <typename Visit>
std::optional<CellIndex> BreadthFirst(const World& world, const Eigen::Vector2d& start,
                                      double radius, Visit&& visit) {
  const MapLimits& limits = world.limits();
  const CellIndex first = limits.WorldToCell(start);
  if (!limits.Contains(first)) return std::nullopt;
  const double radius_cells = radius / limits.resolution();
  std::vector<uint8_t> seen(static_cast<size_t>(limits.num_cells()), 0);
  std::deque<CellIndex> queue{first};
  seen[limits.Index(first)] = 1;
  constexpr int kDx[4] = {1, -1, 0, 0};
  constexpr int kDy[4] = {0, 0, 1, -1};
  while (!queue.empty()) {
    const CellIndex c = queue.front();
    queue.pop_front();
    if (visit(c)) return c;
    for (int k = 0; k < 4; ++k) {
      const CellIndex n(c.x() + kDx[k], c.y() + kDy[k]);
      if (!limits.Contains(n) || seen[limits.Index(n)] || world.IsWall(n)) continue;
      if ((n - first).cast<double>().matrix().norm() > radius_cells) continue;
      seen[limits.Index(n)] = 1;
      queue.push_back(n);
    }
  }
  return std::nullopt;
}

// Poses of a grid layout of n robots with `cols` columns centred on `centre`.
std::vector<Pose2> GridLayout(int n, int cols, const Eigen::Vector2d& centre,
                              const StartAreaOptions& options) {
  const int rows = (n + cols - 1) / cols;
  const Pose2 frame(centre, options.heading);
  std::vector<Pose2> poses;
  poses.reserve(n);
  for (int i = 0; i < n; ++i) {
    const int row = i / cols;
    const int col = i % cols;
    const double forward = (0.5 * (rows - 1) - row) * options.spacing;
    const double left = (0.5 * (cols - 1) - col) * options.spacing;
    poses.emplace_back(frame * Eigen::Vector2d(forward, left), options.heading);
  }
  return poses;
}

}  // namespace

Grid2D<uint8_t> WallMask(const Grid2D<uint8_t>& occupancy) {
  Grid2D<uint8_t> walls(occupancy.limits(), 0);
  std::transform(occupancy.data().begin(), occupancy.data().end(), walls.data().begin(),
                 [](uint8_t v) { return static_cast<uint8_t>(IsWallValue(v) ? 1 : 0); });
  return walls;
}

World::World(Grid2D<uint8_t> occupancy)
    : occupancy_(std::move(occupancy)),
      ray_caster_(WallMask(occupancy_)),
      clearance_cells_(ComputeClearanceCells(ray_caster_.walls())) {
  CARTO_CHECK(occupancy_.limits().num_cells() > 0);
}

double World::Clearance(const Eigen::Vector2d& p) const {
  const CellIndex c = limits().WorldToCell(p);
  if (IsWall(c)) return 0.0;
  // p and the nearest wall point are each within half a cell diagonal of their
  // cell centres.
  const double cells = clearance_cells_.at(c) - std::numbers::sqrt2;
  return std::max(0.0, cells * limits().resolution());
}

bool World::SquareHitsWall(const Pose2& pose, double side) const {
  if (Clearance(pose.translation()) > CircumscribedRadius(side)) return false;
  const MapLimits& l = limits();
  const double r = l.resolution();
  const double ext = 0.5 * side * (std::abs(pose.cos_theta()) + std::abs(pose.sin_theta()));
  const Eigen::Vector2d extent(ext, ext);
  const CellIndex lo = l.WorldToCell(pose.translation() - extent);
  const CellIndex hi = l.WorldToCell(pose.translation() + extent);
  for (int j = lo.y(); j <= hi.y(); ++j) {
    for (int i = lo.x(); i <= hi.x(); ++i) {
      if (!IsWall(CellIndex(i, j))) continue;
      const Eigen::Vector2d cell_lo = l.origin() + Eigen::Vector2d(i * r, j * r);
      if (SquareOverlapsBox(pose, side, cell_lo, cell_lo + Eigen::Vector2d(r, r))) return true;
    }
  }
  return false;
}

Result<Eigen::Vector2d> World::NearestClearPoint(const Eigen::Vector2d& near, double clearance,
                                                 double search_radius) const {
  const auto cell = BreadthFirst(*this, near, search_radius, [&](const CellIndex& c) {
    return Clearance(limits().CellCenter(c)) >= clearance;
  });
  if (!cell) {
    return NotFoundError("no point with " + std::to_string(clearance) + " m clearance within " +
                         std::to_string(search_radius) + " m of (" + std::to_string(near.x()) +
                         ", " + std::to_string(near.y()) + ")");
  }
  return limits().CellCenter(*cell);
}

bool World::FitsLayout(const std::vector<Pose2>& poses, double needed_clearance) const {
  for (const Pose2& p : poses) {
    if (Clearance(p.translation()) < needed_clearance) return false;
  }
  return true;
}

Result<std::vector<Pose2>> World::StartArea(int n, const Eigen::Vector2d& near,
                                            const StartAreaOptions& options) const {
  CARTO_CHECK(n > 0);
  const double needed = CircumscribedRadius(options.body_side) + options.margin;
  std::vector<Pose2> found;
  BreadthFirst(*this, near, options.search_radius, [&](const CellIndex& c) {
    const Eigen::Vector2d centre = limits().CellCenter(c);
    for (int cols = n; cols >= 1; --cols) {
      std::vector<Pose2> poses = GridLayout(n, cols, centre, options);
      if (!FitsLayout(poses, needed)) continue;
      // All in the same room as the layout centre.
      const bool visible = std::all_of(poses.begin(), poses.end(), [&](const Pose2& p) {
        const Eigen::Vector2d d = p.translation() - centre;
        const double dist = d.norm();
        if (dist == 0.0) return true;
        return ray_caster_.Cast(centre, std::atan2(d.y(), d.x()), dist).hit == false;
      });
      if (!visible) continue;
      found = std::move(poses);
      return true;
    }
    return false;
  });
  if (found.empty()) {
    return NotFoundError("no start area for " + std::to_string(n) + " robots within " +
                         std::to_string(options.search_radius) + " m of (" +
                         std::to_string(near.x()) + ", " + std::to_string(near.y()) + ")");
  }
  return found;
}

Result<std::vector<Pose2>> World::StartArea(int n, const StartAreaOptions& options) const {
  return StartArea(n, DefaultStartPoint(options.surroundings_gap), options);
}

Grid2D<uint8_t> World::Surroundings(double gap) const {
  const MapLimits& l = limits();
  const int w = l.width();
  const int h = l.height();
  // Distances to walls only (the grid's edge is where the surroundings go on).
  const Grid2D<float> d2 = SquaredDistanceTransform(ray_caster_.walls());
  const double half = 0.5 * gap / l.resolution();  // Cells.
  const float open2 = static_cast<float>(half * half);
  Grid2D<uint8_t> outside(l, 0);
  std::deque<CellIndex> queue;
  const auto push = [&](int i, int j) {
    if (i < 0 || j < 0 || i >= w || j >= h) return;
    uint8_t& o = outside.at(i, j);
    if (o != 0 || d2.at(i, j) <= open2) return;
    o = 1;
    queue.emplace_back(i, j);
  };
  for (int i = 0; i < w; ++i) {
    push(i, 0);
    push(i, h - 1);
  }
  for (int j = 0; j < h; ++j) {
    push(0, j);
    push(w - 1, j);
  }
  while (!queue.empty()) {
    const CellIndex c = queue.front();
    queue.pop_front();
    push(c.x() + 1, c.y());
    push(c.x() - 1, c.y());
    push(c.x(), c.y() + 1);
    push(c.x(), c.y() - 1);
  }
  // Grow by gap / 2 over free cells: the strip along the outer walls (and at
  // the image border) that the flood kept away from.
  const Grid2D<float> to_outside2 = SquaredDistanceTransform(outside);
  Grid2D<uint8_t> result(l, 0);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      if (IsWall(CellIndex(i, j))) continue;
      if (to_outside2.at(i, j) <= open2 + 1.0f) result.at(i, j) = 1;
    }
  }
  return result;
}

Eigen::Vector2d World::DefaultStartPoint(double gap) const {
  const MapLimits& l = limits();
  Grid2D<uint8_t> taken = Surroundings(gap);  // 1 = outside or already labelled.
  int64_t free_cells = 0;
  for (size_t k = 0; k < occupancy_.data().size(); ++k) {
    if (!IsWallValue(occupancy_.data()[k])) ++free_cells;
  }
  // The largest 4-connected region of free cells not in the surroundings
  // (in cell-index order of its first cell on ties), and its most open cell.
  int64_t best_size = 0;
  int64_t best_cell = -1;
  std::vector<CellIndex> stack;
  for (int64_t k = 0; k < l.num_cells(); ++k) {
    if (taken.data()[k] != 0 || IsWallValue(occupancy_.data()[k])) continue;
    int64_t size = 0;
    int64_t open = k;
    taken.data()[k] = 1;
    stack.push_back(l.IndexToCell(k));
    while (!stack.empty()) {
      const CellIndex c = stack.back();
      stack.pop_back();
      ++size;
      const int64_t ck = l.Index(c);
      const float cc = clearance_cells_.data()[ck];
      const float co = clearance_cells_.data()[open];
      if (cc > co || (cc == co && ck < open)) open = ck;
      for (const CellIndex& n : {CellIndex(c.x() + 1, c.y()), CellIndex(c.x() - 1, c.y()),
                                 CellIndex(c.x(), c.y() + 1), CellIndex(c.x(), c.y() - 1)}) {
        if (!l.Contains(n) || taken.at(n) != 0 || IsWall(n)) continue;
        taken.at(n) = 1;
        stack.push_back(n);
      }
    }
    if (size > best_size) {
      best_size = size;
      best_cell = open;
    }
  }
  // Pockets (the inside of an obstacle drawn as an outline) are no building.
  if (best_cell < 0 || static_cast<double>(best_size) < kMinInsideFraction * free_cells) {
    return MostClearPoint();
  }
  return l.CellCenter(l.IndexToCell(best_cell));
}

Eigen::Vector2d World::MostClearPoint() const {
  const std::vector<float>& c = clearance_cells_.data();
  const auto best = std::max_element(c.begin(), c.end());
  return limits().CellCenter(limits().IndexToCell(best - c.begin()));
}

}  // namespace cartomatic::sim
