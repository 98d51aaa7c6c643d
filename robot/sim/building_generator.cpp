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

BuildingOptions HospitalFloorOptions(uint64_t seed) {
  BuildingOptions o;
  o.seed = seed;
  o.wings = 5;
  o.rooms = 24;
  o.length = 120.0;
  o.resolution = 0.05;
  o.wall_cells = 3;
  o.min_room_depth = 5.0;
  o.max_room_depth = 7.0;
  return o;
}

Building GenerateBuilding(const BuildingOptions& o) {
  CARTO_CHECK(o.rooms >= 1 && o.wings >= 1 && o.resolution > 0.0 && o.wall_cells >= 1);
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
  // With a yard the building sits inside free ground and a perimeter wall;
  // `off` is where the building's bounding box starts.
  const int yard = o.yard > 0.0 ? cells(o.yard) : 0;
  const int fence = yard > 0 ? t : 0;
  const int off = margin + fence + yard;
  // Several wings: a spine (corridor wide, behind its own wall) at each end.
  const bool spines = o.wings > 1;
  const int spine = spines ? corridor + t : 0;
  // One wing's strip: the corridor between two rows of rooms of max depth.
  const int strip = corridor + 2 * (max_depth + 2 * t);

  const int width = length + 2 * t + 2 * spine + 2 * off;
  const int height = o.wings * strip + 2 * off;
  Building building;
  building.occupancy =
      Grid2D<uint8_t>(MapLimits(o.resolution, Eigen::Vector2d::Zero(), width, height), kOutside);
  Grid2D<uint8_t>& grid = building.occupancy;
  if (yard > 0) {
    const CellBox site{margin + fence, margin + fence, width - margin - fence,
                       height - margin - fence};
    Paint(grid, Grow(site, fence), kWall);
    Paint(grid, site, kFree);
  }

  // Per wing: the corridor interior, then rooms south (below) and north
  // (above) of it.
  const int x0 = off + t + spine;
  std::vector<CellBox> interiors;
  std::vector<CellBox> doors;
  std::vector<CellBox> halls;
  const int north_rooms = (o.rooms + 1) / 2;
  const int south_rooms = o.rooms - north_rooms;
  std::uniform_int_distribution<int> depth_cells(cells(o.min_room_depth), max_depth);
  for (int wing = 0; wing < o.wings; ++wing) {
    const int base = off + wing * strip + max_depth + 2 * t;
    const CellBox hall{x0, base, x0 + length, base + corridor};
    halls.push_back(hall);
    // Through the corridor's end walls into the spines.
    interiors.push_back(spines ? CellBox{hall.i0 - t, hall.j0, hall.i1 + t, hall.j1} : hall);
    building.corridors.push_back(ToWorld(grid.limits(), hall));
    for (int side = 0; side < 2; ++side) {
      const int n = side == 0 ? south_rooms : north_rooms;
      if (n == 0) continue;
      const std::vector<int> widths = SplitLength(length, n, cells(o.min_room_width), t, rng);
      int i = x0;
      for (int k = 0; k < n; ++k) {
        const int depth = depth_cells(rng);
        const CellBox room = side == 0
                                 ? CellBox{i, hall.j0 - t - depth, i + widths[k], hall.j0 - t}
                                 : CellBox{i, hall.j1 + t, i + widths[k], hall.j1 + t + depth};
        std::uniform_int_distribution<int> door_at(
            room.i0 + inset, std::max(room.i0 + inset, room.i1 - inset - door));
        const int d = door_at(rng);
        doors.push_back(side == 0 ? CellBox{d, hall.j0 - t, d + door, hall.j0}
                                  : CellBox{d, hall.j1, d + door, hall.j1 + t});
        interiors.push_back(room);
        building.rooms.push_back(ToWorld(grid.limits(), room));
        building.doors.push_back(ToWorld(grid.limits(), doors.back()));
        building.room_centres.push_back(
            grid.limits().CellCenter(CellIndex((room.i0 + room.i1) / 2, (room.j0 + room.j1) / 2)));
        building.room_wing.push_back(wing);
        i += widths[k] + t;
      }
    }
  }
  if (spines) {
    const int j0 = halls.front().j0;
    const int j1 = halls.back().j1;
    for (const CellBox& s : {CellBox{off + t, j0, off + t + corridor, j1},
                             CellBox{x0 + length + t, j0, x0 + length + t + corridor, j1}}) {
      interiors.push_back(s);
      building.spines.push_back(ToWorld(grid.limits(), s));
    }
  }
  const CellBox& hall = halls.front();
  building.corridor = building.corridors.front();
  // Walls around every space, then the spaces and doors carved out of them.
  for (const CellBox& b : interiors) Paint(grid, Grow(b, t), kWall);
  for (const CellBox& b : interiors) Paint(grid, b, kFree);
  for (const CellBox& b : doors) Paint(grid, b, kFree);

  const int middle = (hall.j0 + hall.j1) / 2;
  if (yard > 0) {
    // The entrance: a door through the west end wall of the first corridor
    // (of the west spine with several wings).
    const int west = spines ? off + t : hall.i0;
    Paint(grid, CellBox{west - t, middle - door / 2, west, middle - door / 2 + door}, kFree);
    building.start = grid.limits().CellCenter(CellIndex(margin + fence + yard / 2, middle));
  } else if (spines) {
    // Several wings: the middle of the middle wing's corridor, the point
    // closest to the farthest room.
    const CellBox& centre = halls[halls.size() / 2];
    building.start = grid.limits().CellCenter(
        CellIndex((centre.i0 + centre.i1) / 2, (centre.j0 + centre.j1) / 2));
  } else {
    building.start = grid.limits().CellCenter(CellIndex(hall.i0 + cells(1.5), middle));
  }
  return building;
}

}  // namespace cartomatic::sim
