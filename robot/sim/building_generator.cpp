#include "robot/sim/building_generator.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "shared/core/status.h"

namespace cartomatic::sim {
namespace {

constexpr uint8_t kFree = 0;
constexpr uint8_t kWall = 100;
constexpr uint8_t kOutside = 255;

// Cell rectangle [i0, i1) x [j0, j1).
struct CellBox {
  int i0, j0, i1, j1;
};

void Paint(Grid2D<uint8_t>& grid, const CellBox& b, uint8_t value) {
  for (int j = std::max(0, b.j0); j < std::min(grid.height(), b.j1); ++j) {
    for (int i = std::max(0, b.i0); i < std::min(grid.width(), b.i1); ++i) grid.at(i, j) = value;
  }
}

Eigen::AlignedBox2d ToWorld(const MapLimits& limits, const CellBox& b) {
  const double r = limits.resolution();
  return {limits.origin() + Eigen::Vector2d(b.i0 * r, b.j0 * r),
          limits.origin() + Eigen::Vector2d(b.i1 * r, b.j1 * r)};
}

CellBox Grow(const CellBox& b, int by) { return {b.i0 - by, b.j0 - by, b.i1 + by, b.j1 + by}; }

// Splits `total` cells into n widths of at least `min_width` (walls of `wall`
// cells between them), proportional to random weights.
std::vector<int> SplitLength(int total, int n, int min_width, int wall, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> weight(1.0, 2.0);
  std::vector<double> w(static_cast<size_t>(n));
  double sum = 0.0;
  for (double& x : w) sum += (x = weight(rng));
  const int spare = total - (n - 1) * wall - n * min_width;
  CARTO_CHECK(spare >= 0);
  std::vector<int> widths(static_cast<size_t>(n));
  int used = 0;
  for (int k = 0; k < n; ++k) {
    widths[k] = min_width + static_cast<int>(std::floor(spare * w[k] / sum));
    used += widths[k];
  }
  widths.back() += total - (n - 1) * wall - used;  // Rounding goes to the last room.
  return widths;
}

}  // namespace

Building GenerateBuilding(const BuildingOptions& o) {
  CARTO_CHECK(o.rooms >= 1 && o.resolution > 0.0 && o.wall_cells >= 1);
  CARTO_CHECK(o.min_room_depth <= o.max_room_depth);
  std::mt19937_64 rng(o.seed);
  const auto cells = [&](double metres) {
    return static_cast<int>(std::lround(metres / o.resolution));
  };
  const int t = o.wall_cells;
  const int margin = cells(o.margin);
  const int length = cells(o.length);
  const int corridor = cells(o.corridor_width);
  const int max_depth = cells(o.max_room_depth);
  const int door = cells(o.door_width);
  const int inset = cells(o.door_inset);

  const int width = length + 2 * t + 2 * margin;
  const int height = corridor + 2 * (max_depth + 2 * t) + 2 * margin;
  Building building;
  building.occupancy =
      Grid2D<uint8_t>(MapLimits(o.resolution, Eigen::Vector2d::Zero(), width, height), kOutside);
  Grid2D<uint8_t>& grid = building.occupancy;

  // Corridor interior, then rooms south (below) and north (above) of it.
  const int x0 = margin + t;
  const CellBox hall{x0, margin + max_depth + 2 * t, x0 + length,
                     margin + max_depth + 2 * t + corridor};
  std::vector<CellBox> interiors{hall};
  std::vector<CellBox> doors;
  const int north_rooms = (o.rooms + 1) / 2;
  const int south_rooms = o.rooms - north_rooms;
  std::uniform_int_distribution<int> depth_cells(cells(o.min_room_depth), max_depth);
  for (int side = 0; side < 2; ++side) {
    const int n = side == 0 ? south_rooms : north_rooms;
    if (n == 0) continue;
    const std::vector<int> widths = SplitLength(length, n, cells(o.min_room_width), t, rng);
    int i = x0;
    for (int k = 0; k < n; ++k) {
      const int depth = depth_cells(rng);
      const CellBox room = side == 0 ? CellBox{i, hall.j0 - t - depth, i + widths[k], hall.j0 - t}
                                     : CellBox{i, hall.j1 + t, i + widths[k], hall.j1 + t + depth};
      std::uniform_int_distribution<int> door_at(room.i0 + inset,
                                                 std::max(room.i0 + inset, room.i1 - inset - door));
      const int d = door_at(rng);
      doors.push_back(side == 0 ? CellBox{d, hall.j0 - t, d + door, hall.j0}
                                : CellBox{d, hall.j1, d + door, hall.j1 + t});
      interiors.push_back(room);
      building.rooms.push_back(ToWorld(grid.limits(), room));
      building.doors.push_back(ToWorld(grid.limits(), doors.back()));
      building.room_centres.push_back(
          grid.limits().CellCenter(CellIndex((room.i0 + room.i1) / 2, (room.j0 + room.j1) / 2)));
      i += widths[k] + t;
    }
  }
  building.corridor = ToWorld(grid.limits(), hall);
  // Walls around every space, then the spaces and doors carved out of them.
  for (const CellBox& b : interiors) Paint(grid, Grow(b, t), kWall);
  for (const CellBox& b : interiors) Paint(grid, b, kFree);
  for (const CellBox& b : doors) Paint(grid, b, kFree);

  building.start =
      grid.limits().CellCenter(CellIndex(hall.i0 + cells(1.5), (hall.j0 + hall.j1) / 2));
  return building;
}

}  // namespace cartomatic::sim
