#include "shared/core/ray_casting.h"

#include <gmock/gmock.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "shared/core/grid_traversal.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic {
namespace {

using ::testing::Eq;
using ::testing::Field;

constexpr double kPi = std::numbers::pi;

// Hokuyo UTM-30LX: 270° field of view in 0.25° steps, 30 m.
constexpr int kBeams = 1081;
constexpr double kIncrement = 0.25 * kPi / 180.0;
constexpr double kMaxRange = 30.0;

// RayHits are equal: range within `tolerance` metres, same hit flag and, when
// hit, the same cell.
MATCHER_P2(IsSameHit, expected, tolerance, "") {
  *result_listener << "range " << arg.range << " vs " << expected.range << ", hit " << arg.hit
                   << " vs " << expected.hit << ", cell (" << arg.cell.x() << ", " << arg.cell.y()
                   << ") vs (" << expected.cell.x() << ", " << expected.cell.y() << ")";
  return std::abs(arg.range - expected.range) <= tolerance && arg.hit == expected.hit &&
         (!arg.hit || (arg.cell == expected.cell).all());
}

// The floor plan as walls: black = wall by the map_server rule (occupancy
// (255 - v) / 255 > 0.65), image row 0 at the top (max y), origin (0, 0).
Grid2D<uint8_t> LoadFloorPlan(const std::string& path, double resolution) {
  const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  CARTO_CHECK(!image.empty());
  Grid2D<uint8_t> walls(MapLimits(resolution, Eigen::Vector2d::Zero(), image.cols, image.rows), 0);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      walls.at(c, image.rows - 1 - r) = (255 - image.at<uint8_t>(r, c)) / 255.0 > 0.65;
    }
  }
  return walls;
}

Eigen::Vector2d RandomFreePoint(const RayCaster& caster, std::mt19937& rng) {
  const MapLimits& l = caster.walls().limits();
  std::uniform_real_distribution<double> ux(0.0, l.width() * l.resolution());
  std::uniform_real_distribution<double> uy(0.0, l.height() * l.resolution());
  for (;;) {
    const Eigen::Vector2d p = l.origin() + Eigen::Vector2d(ux(rng), uy(rng));
    if (!caster.IsWall(l.WorldToCell(p))) return p;
  }
}

// An independent reference: the first wall on the core traversal.
RayHit FirstWallOnGridTraversal(const RayCaster& caster, const Eigen::Vector2d& origin,
                                double angle, double max_range) {
  const MapLimits& l = caster.walls().limits();
  const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
  const Eigen::Vector2d g0 = l.WorldToGrid(origin);
  RayHit result{max_range, false, CellIndex(0, 0)};
  TraverseWorldSegment(l, origin, origin + max_range * dir, [&](const CellIndex& c) {
    if (!caster.IsWall(c)) return true;
    double t = 0.0;
    for (int k = 0; k < 2; ++k) {
      if (dir[k] == 0.0) continue;
      t = std::max(t, ((dir[k] > 0 ? c[k] : c[k] + 1.0) - g0[k]) / dir[k]);
    }
    result = RayHit{std::min(max_range, t * l.resolution()), true, c};
    return false;
  });
  return result;
}

// An 8-connected one-pixel line (Bresenham): diagonal runs touch only at corners.
void DrawLine(Grid2D<uint8_t>& g, CellIndex a, const CellIndex& b) {
  const int dx = std::abs(b.x() - a.x()), dy = -std::abs(b.y() - a.y());
  const int sx = a.x() < b.x() ? 1 : -1, sy = a.y() < b.y() ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    if (g.Contains(a)) g.at(a) = 1;
    if ((a == b).all()) return;
    const int e2 = 2 * err;
    if (e2 >= dy) err += dy, a.x() += sx;
    if (e2 <= dx) err += dx, a.y() += sy;
  }
}

Grid2D<uint8_t> RandomGrid(std::mt19937& rng, const MapLimits& limits) {
  Grid2D<uint8_t> g(limits, 0);
  const double density = std::vector<double>{0.0, 0.002, 0.02, 0.2}[rng() % 4];
  std::bernoulli_distribution wall(density);
  for (auto& v : g.data()) v = wall(rng);
  std::uniform_int_distribution<int> ui(-2, limits.width() + 1), uj(-2, limits.height() + 1);
  const int lines = static_cast<int>(rng() % 6);
  for (int k = 0; k < lines; ++k)
    DrawLine(g, CellIndex(ui(rng), uj(rng)), CellIndex(ui(rng), uj(rng)));
  return g;
}

TEST(RayCasterTest, HitsTheWallAheadAtItsEdge) {
  Grid2D<uint8_t> walls(MapLimits(0.1, Eigen::Vector2d(-1.0, 2.0), 20, 10), 0);
  for (int j = 0; j < 10; ++j) walls.at(15, j) = 1;
  const RayCaster caster(std::move(walls));
  const Eigen::Vector2d origin = caster.walls().limits().CellCenter(CellIndex(2, 5));
  for (const RayHit& h : {caster.Cast(origin, 0.0, 10.0), caster.CastExact(origin, 0.0, 10.0)}) {
    EXPECT_TRUE(h.hit);
    EXPECT_TRUE((h.cell == CellIndex(15, 5)).all());
    EXPECT_NEAR(h.range, 1.25, 1e-12);
  }
  // Out of the grid is a wall: leaving through the left edge.
  const RayHit left = caster.Cast(origin, kPi, 10.0);
  EXPECT_TRUE(left.hit);
  EXPECT_TRUE((left.cell == CellIndex(-1, 5)).all());
  EXPECT_NEAR(left.range, 0.25, 1e-12);
  // Short of the wall: no hit, range = max_range.
  const RayHit short_ray = caster.Cast(origin, 0.0, 1.0);
  EXPECT_FALSE(short_ray.hit);
  EXPECT_EQ(short_ray.range, 1.0);
}

TEST(RayCasterTest, OriginInsideAWallOrOutsideTheGridHitsAtZero) {
  Grid2D<uint8_t> walls(MapLimits(0.1, Eigen::Vector2d::Zero(), 10, 10), 0);
  walls.at(4, 4) = 1;
  const RayCaster caster(std::move(walls));
  for (const Eigen::Vector2d& origin : {Eigen::Vector2d(0.45, 0.45), Eigen::Vector2d(-0.5, 0.5)}) {
    const RayHit fast = caster.Cast(origin, 0.3, 5.0);
    EXPECT_TRUE(fast.hit);
    EXPECT_EQ(fast.range, 0.0);
    EXPECT_THAT(fast, IsSameHit(caster.CastExact(origin, 0.3, 5.0), 0.0));
  }
}

TEST(RayCasterTest, ClearanceIsATightLowerBoundOnTheGapToAnyWall) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const MapLimits limits(0.05, Eigen::Vector2d::Zero(), 1 + rng() % 40, 1 + rng() % 40);
    const RayCaster caster(RandomGrid(rng, limits));
    for (int j = 0; j < limits.height(); ++j) {
      for (int i = 0; i < limits.width(); ++i) {
        if (caster.IsWall(CellIndex(i, j))) {
          EXPECT_LT(caster.Clearance(CellIndex(i, j)), 0.0f);
          continue;
        }
        // Gap between closed unit squares; the ring just outside the grid
        // stands for the outside.
        double gap = std::numeric_limits<double>::infinity();
        for (int q = -1; q <= limits.height(); ++q) {
          for (int p = -1; p <= limits.width(); ++p) {
            if (!caster.IsWall(CellIndex(p, q))) continue;
            const double gx = std::max(std::abs(p - i) - 1, 0);
            const double gy = std::max(std::abs(q - j) - 1, 0);
            gap = std::min(gap, std::hypot(gx, gy));
          }
        }
        const float clearance = caster.Clearance(CellIndex(i, j));
        ASSERT_LE(clearance, gap) << "cell (" << i << ", " << j << ") trial " << trial;
        // Quantised to quarter cells.
        ASSERT_GE(clearance, gap - 0.251) << "cell (" << i << ", " << j << ") trial " << trial;
      }
    }
  }
}

TEST(RayCasterTest, CastMatchesCastExactOnRandomGrids) {
  std::mt19937 rng(5);
  int hits = 0, rays = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double res = trial % 2 ? 0.05 : 0.25;  // 0.25: grid coordinates are exact.
    const Eigen::Vector2d map_origin =
        trial % 2 ? Eigen::Vector2d(-1.3, 2.7) : Eigen::Vector2d::Zero();
    const MapLimits limits(res, map_origin, 1 + rng() % 80, 1 + rng() % 80);
    const RayCaster caster(RandomGrid(rng, limits));
    const double diag = std::hypot(limits.width(), limits.height()) * res;
    std::uniform_real_distribution<double> ux(-2.0, limits.width() + 2.0);
    std::uniform_real_distribution<double> uy(-2.0, limits.height() + 2.0);
    std::uniform_real_distribution<double> ua(-kPi, kPi), ur(0.0, 1.5 * diag);
    for (int k = 0; k < 400; ++k) {
      Eigen::Vector2d g(ux(rng), uy(rng));
      double angle = ua(rng);
      // Degenerate rays: from cell centres, corners and edges, along the axes
      // and the diagonals, where crossings tie and the rounding decides.
      if (k % 2) {
        g = (g.array() * 2.0).round() / 2.0;
        angle = (static_cast<int>(rng() % 16) - 8) * kPi / 8.0;
      }
      const double max_range = std::vector<double>{0.0, ur(rng), ur(rng), 1e6}[k % 4];
      const Eigen::Vector2d origin = map_origin + res * g;
      const RayHit exact = caster.CastExact(origin, angle, max_range);
      ASSERT_THAT(caster.Cast(origin, angle, max_range), IsSameHit(exact, 0.0))
          << "trial " << trial << " ray " << k;
      ++rays;
      hits += exact.hit;
    }
  }
  // Both outcomes were exercised.
  EXPECT_GT(hits, rays / 10);
  EXPECT_LT(hits, rays);
}

// Issue 17 §2: CastScan runs 8 beams at a time in AVX2 lanes (where the CPU
// has it); each lane must take exactly the scalar decisions, degenerate rays
// included (axis-aligned and diagonal scans from cell corners and edges).
TEST(RayCasterTest, CastScanMatchesCastExactOnRandomGrids) {
  std::mt19937 rng(9);
  int hits = 0, rays = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double res = trial % 2 ? 0.05 : 0.25;
    const Eigen::Vector2d map_origin =
        trial % 2 ? Eigen::Vector2d(-1.3, 2.7) : Eigen::Vector2d::Zero();
    const MapLimits limits(res, map_origin, 1 + rng() % 80, 1 + rng() % 80);
    const RayCaster caster(RandomGrid(rng, limits));
    const double diag = std::hypot(limits.width(), limits.height()) * res;
    std::uniform_real_distribution<double> ux(0.0, limits.width());
    std::uniform_real_distribution<double> uy(0.0, limits.height());
    std::uniform_real_distribution<double> ua(-kPi, kPi), ur(0.0, 1.5 * diag);
    for (int scan = 0; scan < 8; ++scan) {
      Eigen::Vector2d g(ux(rng), uy(rng));
      double start = ua(rng), increment = 0.0123;
      if (scan % 2) {  // 37 beams every 22.5°, from a half-cell point.
        g = (g.array() * 2.0).round() / 2.0;
        start = -kPi;
        increment = kPi / 8.0;
      }
      const double max_range = std::vector<double>{0.0, ur(rng), ur(rng), 1e6}[scan % 4];
      const Eigen::Vector2d origin = map_origin + res * g;
      std::vector<float> ranges(37);
      caster.CastScan(origin, start, increment, max_range, ranges);
      for (int k = 0; k < 37; ++k) {
        const RayHit exact = caster.CastExact(origin, start + k * increment, max_range);
        ASSERT_EQ(ranges[k], static_cast<float>(exact.range))
            << "trial " << trial << " scan " << scan << " beam " << k;
        ++rays;
        hits += exact.hit;
      }
    }
  }
  EXPECT_GT(hits, rays / 10);
  EXPECT_LT(hits, rays);
}

class HospitalSectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    CARTO_REQUIRE_DATA_FILE(path, "maps/hospital_section.png");
    caster_.emplace(LoadFloorPlan(path, 0.04));
  }
  std::optional<RayCaster> caster_;
};

TEST_F(HospitalSectionTest, FloorPlanIsTheExpectedSize) {
  EXPECT_EQ(caster_->walls().width(), 1086);
  EXPECT_EQ(caster_->walls().height(), 443);
}

TEST_F(HospitalSectionTest, CastMatchesCastExactOnFullScansFromRandomFreePoses) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> ua(-kPi, kPi);
  int hits = 0;
  for (int pose = 0; pose < 300; ++pose) {
    const Eigen::Vector2d origin = RandomFreePoint(*caster_, rng);
    const double start = ua(rng) - 0.75 * kPi;
    for (int k = 0; k < kBeams; ++k) {
      const double angle = start + k * kIncrement;
      const RayHit exact = caster_->CastExact(origin, angle, kMaxRange);
      ASSERT_THAT(caster_->Cast(origin, angle, kMaxRange), IsSameHit(exact, 0.0))
          << "pose " << pose << " beam " << k;
      hits += exact.hit;
    }
  }
  EXPECT_GT(hits, 300 * kBeams / 2);
}

TEST_F(HospitalSectionTest, CastExactIsTheFirstWallOnTheCoreGridTraversal) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ua(-kPi, kPi);
  for (int pose = 0; pose < 100; ++pose) {
    const Eigen::Vector2d origin = RandomFreePoint(*caster_, rng);
    const double start = ua(rng);
    for (int k = 0; k < kBeams; ++k) {
      const double angle = start + k * kIncrement;
      ASSERT_THAT(caster_->CastExact(origin, angle, kMaxRange),
                  IsSameHit(FirstWallOnGridTraversal(*caster_, origin, angle, kMaxRange), 1e-9))
          << "pose " << pose << " beam " << k;
    }
  }
}

TEST_F(HospitalSectionTest, CastScanIsCastPerBeam) {
  std::mt19937 rng(3);
  for (int pose = 0; pose < 20; ++pose) {
    const Eigen::Vector2d origin = RandomFreePoint(*caster_, rng);
    const double start = -0.75 * kPi + pose;
    std::vector<float> ranges(kBeams);
    caster_->CastScan(origin, start, kIncrement, kMaxRange, ranges);
    for (int k = 0; k < kBeams; ++k) {
      ASSERT_EQ(ranges[k],
                static_cast<float>(caster_->Cast(origin, start + k * kIncrement, kMaxRange).range));
    }
  }
}

// A closed room whose walls are one-pixel 8-connected lines at many slopes
// (including exact diagonals): every ray from inside stops on the room's wall.
TEST(RayCasterTest, RaysFromInsideAClosedDiagonalRoomNeverLeaveIt) {
  const MapLimits limits(0.05, Eigen::Vector2d(-3.0, -3.0), 120, 120);
  Grid2D<uint8_t> walls(limits, 0);
  const std::vector<CellIndex> polygon = {{60, 15}, {95, 50}, {101, 77}, {70, 105},
                                          {41, 96}, {20, 60}, {33, 31}};
  for (size_t k = 0; k < polygon.size(); ++k) {
    DrawLine(walls, polygon[k], polygon[(k + 1) % polygon.size()]);
  }
  // The inside: the 4-connected free component of the centre.
  Grid2D<uint8_t> inside(limits, 0);
  std::queue<CellIndex> open;
  open.push(CellIndex(60, 60));
  inside.at(60, 60) = 1;
  while (!open.empty()) {
    const CellIndex c = open.front();
    open.pop();
    for (const CellIndex& d :
         {CellIndex(1, 0), CellIndex(-1, 0), CellIndex(0, 1), CellIndex(0, -1)}) {
      const CellIndex n = c + d;
      if (!limits.Contains(n) || walls.at(n) || inside.at(n)) continue;
      inside.at(n) = 1;
      open.push(n);
    }
  }
  ASSERT_EQ(inside.at(2, 2), 0) << "the room is not closed";
  const RayCaster caster(walls);

  std::vector<CellIndex> inside_cells;
  for (int j = 0; j < limits.height(); ++j) {
    for (int i = 0; i < limits.width(); ++i) {
      if (inside.at(i, j)) inside_cells.emplace_back(i, j);
    }
  }
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u01(0.0, 1.0), ua(-kPi, kPi);
  for (int k = 0; k < 20000; ++k) {
    const CellIndex c = inside_cells[rng() % inside_cells.size()];
    // Half the rays start at cell centres along the diagonals: they cross the
    // walls exactly through the corners where two wall pixels touch.
    const bool diagonal = k % 2;
    const Eigen::Vector2d offset =
        diagonal ? Eigen::Vector2d(0.5, 0.5) : Eigen::Vector2d(u01(rng), u01(rng));
    const Eigen::Vector2d origin =
        limits.origin() + limits.resolution() * (c.cast<double>().matrix() + offset);
    const double angle = diagonal ? (2 * static_cast<int>(rng() % 4) + 1) * kPi / 4 : ua(rng);
    for (const RayHit& h :
         {caster.Cast(origin, angle, 100.0), caster.CastExact(origin, angle, 100.0)}) {
      ASSERT_TRUE(h.hit);
      ASSERT_TRUE(limits.Contains(h.cell) && walls.at(h.cell)) << "ray " << k << " left the room";
      bool next_to_inside = false;
      for (const CellIndex& d :
           {CellIndex(1, 0), CellIndex(-1, 0), CellIndex(0, 1), CellIndex(0, -1)}) {
        next_to_inside |= inside.ValueOr(h.cell + d, 0) != 0;
      }
      ASSERT_TRUE(next_to_inside) << "ray " << k << " stopped on a wall it cannot reach";
    }
  }
}

}  // namespace
}  // namespace cartomatic
