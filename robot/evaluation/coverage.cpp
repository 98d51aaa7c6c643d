#include "robot/evaluation/coverage.h"

#include <algorithm>
#include <vector>

#include "shared/core/distance_map.h"
#include "shared/core/map_tiles.h"
#include "shared/core/wavefront.h"

namespace cartomatic::evaluation {
namespace {

constexpr uint8_t kWallPercent = 65;

// The map column / row containing the centre of each column / row of `from`:
// the grids are axis-aligned, so WorldToCell separates into x and y.
std::vector<int> MapColumns(const MapLimits& from, const MapLimits& to) {
  std::vector<int> cols(static_cast<size_t>(from.width()));
  for (int i = 0; i < from.width(); ++i) cols[i] = to.WorldToCell(from.CellCenter({i, 0})).x();
  return cols;
}
std::vector<int> MapRows(const MapLimits& from, const MapLimits& to) {
  std::vector<int> rows(static_cast<size_t>(from.height()));
  for (int j = 0; j < from.height(); ++j) rows[j] = to.WorldToCell(from.CellCenter({0, j})).y();
  return rows;
}

}  // namespace

Grid2D<uint8_t> ReachableArea(const Grid2D<uint8_t>& floor_plan,
                              std::span<const CellIndex> start_cells, double robot_radius) {
  const MapLimits& limits = floor_plan.limits();
  const int w = limits.width(), h = limits.height();
  Grid2D<uint8_t> walls(limits, 0);
  for (size_t k = 0; k < walls.data().size(); ++k) {
    const uint8_t v = floor_plan.data()[k];
    walls.data()[k] = v == kUnknownCell || v >= kWallPercent;
  }
  const double r = robot_radius / limits.resolution();
  const float r2 = static_cast<float>(r * r);
  const Grid2D<float> wall_d2 = SquaredDistanceTransform(walls);
  Grid2D<uint8_t> passable(limits, 0);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      // The outside of the grid is wall: its nearest cell centre is this far.
      const int border = std::min({i + 1, j + 1, w - i, h - j});
      passable.at(i, j) = wall_d2.at(i, j) > r2 && double(border) * border > r * r;
    }
  }
  const Wavefront reach = Wavefront::Propagate(passable, start_cells);
  Grid2D<uint8_t> centres(limits, 0);
  for (size_t k = 0; k < centres.data().size(); ++k) {
    centres.data()[k] = reach.distances().data()[k] != Wavefront::kUnreached;
  }
  // The footprint's sweep: within robot_radius of a reachable centre. That
  // disc is wall-free by construction; the wall test is kept for clarity.
  const Grid2D<float> centre_d2 = SquaredDistanceTransform(centres);
  Grid2D<uint8_t> area(limits, 0);
  for (size_t k = 0; k < area.data().size(); ++k) {
    area.data()[k] = centre_d2.data()[k] <= r2 && !walls.data()[k];
  }
  return area;
}

CoverageCount CountCoverage(const Grid2D<uint8_t>& reachable, const Grid2D<uint8_t>& map) {
  const MapLimits& r = reachable.limits();
  const std::vector<int> cols = MapColumns(r, map.limits());
  const std::vector<int> rows = MapRows(r, map.limits());
  CoverageCount count;
  for (int j = 0; j < r.height(); ++j) {
    for (int i = 0; i < r.width(); ++i) {
      if (!reachable.at(i, j)) continue;
      ++count.reachable;
      count.known += map.ValueOr(CellIndex(cols[i], rows[j]), kUnknownCell) != kUnknownCell;
    }
  }
  return count;
}

double Coverage(const Grid2D<uint8_t>& reachable, const Grid2D<uint8_t>& map) {
  return CountCoverage(reachable, map).fraction();
}

Grid2D<int32_t> CoverageWeights(const Grid2D<uint8_t>& reachable, const MapLimits& map_limits) {
  const MapLimits& r = reachable.limits();
  const std::vector<int> cols = MapColumns(r, map_limits);
  const std::vector<int> rows = MapRows(r, map_limits);
  Grid2D<int32_t> weights(map_limits, 0);
  for (int j = 0; j < r.height(); ++j) {
    for (int i = 0; i < r.width(); ++i) {
      const CellIndex c(cols[i], rows[j]);
      if (reachable.at(i, j) && map_limits.Contains(c)) ++weights.at(c);
    }
  }
  return weights;
}

}  // namespace cartomatic::evaluation
