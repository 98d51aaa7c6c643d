#include "shared/mapping/walls.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "shared/core/map_tiles.h"
#include "shared/testing/matchers.h"

namespace cartomatic::mapping {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

constexpr double kRes = 0.05;

// A map of `w` x `h` m: free where `inside`, wall within 0.15 m of it,
// unknown beyond.
template <typename Inside>
Grid2D<uint8_t> MapOf(double w, double h, Inside inside) {
  Grid2D<uint8_t> g(MapLimits(kRes, Eigen::Vector2d::Zero(), static_cast<int>(w / kRes),
                              static_cast<int>(h / kRes)),
                    kUnknownCell);
  for (int j = 0; j < g.height(); ++j) {
    for (int i = 0; i < g.width(); ++i) {
      const Eigen::Vector2d c = g.limits().CellCenter(CellIndex(i, j));
      if (inside(c)) {
        g.at(i, j) = 0;
        continue;
      }
      bool near = false;
      for (double dx = -0.15; dx <= 0.151 && !near; dx += 0.05) {
        for (double dy = -0.15; dy <= 0.151 && !near; dy += 0.05) {
          near = inside(c + Eigen::Vector2d(dx, dy));
        }
      }
      if (near) g.at(i, j) = 100;
    }
  }
  return g;
}

const Wall* Near(const std::vector<Wall>& walls, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                 double tol) {
  for (const Wall& w : walls) {
    if (((w.a - a).norm() < tol && (w.b - b).norm() < tol) ||
        ((w.a - b).norm() < tol && (w.b - a).norm() < tol)) {
      return &w;
    }
  }
  return nullptr;
}

TEST(WallsTest, LShapedRoomGivesItsSixSidesFromTheMapAlone) {
  // L: [1, 5] x [1, 3] plus [1, 3] x [3, 5].
  const auto inside = [](const Eigen::Vector2d& p) {
    return (p.x() > 1 && p.x() < 5 && p.y() > 1 && p.y() < 3) ||
           (p.x() > 1 && p.x() < 3 && p.y() > 1 && p.y() < 5);
  };
  auto result = ExtractWalls(MapOf(6.0, 6.0, inside), {});
  ASSERT_THAT(result, IsOk());
  const std::vector<Wall>& walls = result->walls;
  EXPECT_EQ(walls.size(), 6u);
  const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> sides = {
      {{1, 1}, {5, 1}}, {{5, 1}, {5, 3}}, {{5, 3}, {3, 3}},
      {{3, 3}, {3, 5}}, {{3, 5}, {1, 5}}, {{1, 5}, {1, 1}}};
  for (const auto& [a, b] : sides) {
    const Wall* w = Near(walls, a, b, 0.08);
    ASSERT_NE(w, nullptr) << a.transpose() << " -> " << b.transpose();
    EXPECT_EQ(w->type, "unknown") << "no beams, no type";
    // The normal points into the room.
    const Eigen::Vector2d mid = 0.5 * (w->a + w->b);
    EXPECT_TRUE(inside(mid + 0.1 * w->normal));
    EXPECT_FALSE(inside(mid - 0.1 * w->normal));
  }
}

TEST(WallsTest, AWallInTheOpenIsTwoFacesWithOppositeNormals) {
  // Free [0.5, 5.5] x [0.5, 5.5] except a wall [1, 5] x [2.9, 3.1].
  const auto inside = [](const Eigen::Vector2d& p) {
    const bool room = p.x() > 0.5 && p.x() < 5.5 && p.y() > 0.5 && p.y() < 5.5;
    const bool wall = p.x() > 1 && p.x() < 5 && p.y() > 2.9 && p.y() < 3.1;
    return room && !wall;
  };
  auto result = ExtractWalls(MapOf(6.0, 6.0, inside), {});
  ASSERT_THAT(result, IsOk());
  const Wall* south = Near(result->walls, {1, 2.9}, {5, 2.9}, 0.08);
  const Wall* north = Near(result->walls, {1, 3.1}, {5, 3.1}, 0.08);
  ASSERT_NE(south, nullptr);
  ASSERT_NE(north, nullptr);
  EXPECT_NEAR(south->normal.y(), -1.0, 0.01);
  EXPECT_NEAR(north->normal.y(), 1.0, 0.01);
}

// A rectangular room [x0, x1] x [y0, y1] off the map's grid; beams from
// inside with intensities from `model`: south wall brick (0.45), east wall a
// glass pane (0.10, a third of the beams pass and end 2 m beyond on plaster),
// north and west plaster (0.75).
struct Room {
  double x0 = 0.512, y0 = 0.537, x1 = 5.468, y1 = 3.921;
  double glass_south_x0 = 0.0, glass_south_x1 = 0.0;  // A pane in the south wall.
  bool Inside(const Eigen::Vector2d& p) const {
    return p.x() > x0 && p.x() < x1 && p.y() > y0 && p.y() < y1;
  }
  LaserScan Scan(const Pose2& pose, const RemissionModel& model, std::mt19937_64& rng) const {
    LaserScan s;
    s.angle_min = -0.75 * std::numbers::pi;
    s.angle_increment = 0.25 * std::numbers::pi / 180.0;
    s.range_min = 0.1;
    s.range_max = 30.0;
    std::normal_distribution<double> noise(0.0, 1.0);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int k = 0; k < 1081; ++k) {
      const double a = pose.theta() + s.BeamAngle(static_cast<size_t>(k));
      const Eigen::Vector2d u(std::cos(a), std::sin(a));
      const Eigen::Vector2d o = pose.translation();
      double t = 1e9, rho = 0.75, cos_i = 1.0;
      const auto side = [&](double tt, double r, double c) {
        if (tt > 0 && tt < t) t = tt, rho = r, cos_i = c;
      };
      if (u.x() > 0) side((x1 - o.x()) / u.x(), 0.10, u.x());
      if (u.x() < 0) side((x0 - o.x()) / u.x(), 0.75, -u.x());
      if (u.y() > 0) side((y1 - o.y()) / u.y(), 0.75, u.y());
      if (u.y() < 0) {
        const double tt = (y0 - o.y()) / u.y();
        const double x = o.x() + tt * u.x();
        side(tt, x > glass_south_x0 && x < glass_south_x1 ? 0.10 : 0.45, -u.y());
      }
      if (rho == 0.10 && unit(rng) < 0.3) t += 2.0, rho = 0.75;  // Through the pane.
      const double range = t + 0.01 * noise(rng);
      s.ranges.push_back(static_cast<float>(range));
      const double i = model.Intensity(rho, t, cos_i) * (1.0 + 0.05 * noise(rng));
      s.intensities.push_back(static_cast<float>(std::max(0.0, i)));
    }
    return s;
  }
};

TEST(WallsTest, BeamsFitTheFacesOffTheGridAndTellTheirTypes) {
  const Room room;
  const RemissionModel model;
  std::mt19937_64 rng(7);
  std::vector<LaserScan> scans;
  std::vector<Pose2> poses;
  for (int k = 0; k < 12; ++k) {
    poses.emplace_back(1.2 + 0.3 * k, 1.4 + 0.15 * (k % 5), 0.5 * k);
    scans.push_back(room.Scan(poses.back(), model, rng));
  }
  std::vector<WallScan> views;
  for (size_t k = 0; k < scans.size(); ++k) {
    views.push_back(WallScan{static_cast<int>(k % 3), poses[k], &scans[k]});
  }
  auto result = ExtractWalls(
      MapOf(6.0, 4.5, [&](const Eigen::Vector2d& p) { return room.Inside(p); }), views);
  ASSERT_THAT(result, IsOk());
  struct Expect {
    Eigen::Vector2d a, b;
    const char* type;
  };
  const std::vector<Expect> expected = {{{room.x0, room.y0}, {room.x1, room.y0}, "brick"},
                                        {{room.x1, room.y0}, {room.x1, room.y1}, "glass"},
                                        {{room.x1, room.y1}, {room.x0, room.y1}, "plaster"},
                                        {{room.x0, room.y1}, {room.x0, room.y0}, "plaster"}};
  EXPECT_EQ(result->walls.size(), 4u);
  for (const Expect& e : expected) {
    const Wall* w = Near(result->walls, e.a, e.b, 0.1);
    ASSERT_NE(w, nullptr) << e.type;
    EXPECT_EQ(w->type, e.type);
    // The beams put the line within a few millimetres of the true face (the
    // map alone: up to half a cell, 25 mm).
    const Eigen::Vector2d n = w->normal;
    EXPECT_LT(std::abs(n.dot(w->a - e.a)), 0.006) << e.type;
    EXPECT_LT(std::abs(n.dot(w->b - e.b)), 0.006) << e.type;
    EXPECT_GT(w->confidence, 0.5) << e.type;
    EXPECT_LT(w->offset_sigma, 0.01);
    EXPECT_GT(w->observations, 100);
    EXPECT_EQ(w->robots, (std::vector<int>{0, 1, 2}));
  }
}

// The map holds a glass pane as free (the beams that pass clear its cells):
// the beam ends make it a surface again, and the pane is found and typed.
TEST(WallsTest, AGlassPaneTheMapHoldsAsFreeIsFoundFromTheBeamEnds) {
  const Room room;
  const RemissionModel model;
  std::mt19937_64 rng(11);
  std::vector<LaserScan> scans;
  std::vector<Pose2> poses;
  for (int k = 0; k < 12; ++k) {
    poses.emplace_back(1.2 + 0.3 * k, 1.4 + 0.15 * (k % 5), 0.5 * k);
    scans.push_back(room.Scan(poses.back(), model, rng));
  }
  std::vector<WallScan> views;
  for (size_t k = 0; k < scans.size(); ++k) {
    views.push_back(WallScan{static_cast<int>(k % 3), poses[k], &scans[k]});
  }
  Grid2D<uint8_t> map = MapOf(6.0, 4.5, [&](const Eigen::Vector2d& p) { return room.Inside(p); });
  for (int j = 0; j < map.height(); ++j) {
    for (int i = 0; i < map.width(); ++i) {
      const Eigen::Vector2d c = map.limits().CellCenter(CellIndex(i, j));
      if (c.x() > room.x1 - 0.03 && c.y() > room.y0 + 0.1 && c.y() < room.y1 - 0.1) {
        map.at(i, j) = 12;  // As the station's map holds a pane: mostly free.
      }
    }
  }
  const Eigen::Vector2d a(room.x1, room.y0), b(room.x1, room.y1);
  WallOptions map_only;
  map_only.min_surface_hits = 0;
  auto without = ExtractWalls(map, views, map_only);
  ASSERT_THAT(without, IsOk());
  EXPECT_EQ(Near(without->walls, a, b, 0.15), nullptr) << "the map alone has no pane";
  auto result = ExtractWalls(map, views);
  ASSERT_THAT(result, IsOk());
  const Wall* w = Near(result->walls, a, b, 0.15);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->type, "glass");
  EXPECT_NEAR(w->normal.x(), -1.0, 0.01);
  EXPECT_LT(std::abs(w->a.x() - room.x1), 0.01);
  EXPECT_LT(std::abs(w->b.x() - room.x1), 0.01);
  // One face, not one per layer of beam ends.
  int facing_west = 0;
  for (const Wall& x : result->walls) {
    if (x.normal.x() < -0.9 && x.a.x() > room.x1 - 0.2) ++facing_west;
  }
  EXPECT_EQ(facing_west, 1);
}

// A cabinet against a wall: its front and sides are not walls, the wall
// beside it is.
TEST(WallsTest, FurnitureAgainstAWallIsNotAWall) {
  // Room [0.5, 5.5] x [0.5, 4.0], a 1.0 x 0.5 m cabinet on its north wall.
  const auto inside = [](const Eigen::Vector2d& p) {
    const bool room = p.x() > 0.5 && p.x() < 5.5 && p.y() > 0.5 && p.y() < 4.0;
    const bool cabinet = p.x() > 2.0 && p.x() < 3.0 && p.y() > 3.5;
    return room && !cabinet;
  };
  auto result = ExtractWalls(MapOf(6.0, 4.5, inside), {});
  ASSERT_THAT(result, IsOk());
  for (const Wall& w : result->walls) {
    const Eigen::Vector2d m = 0.5 * (w.a + w.b);
    EXPECT_FALSE(m.x() > 1.9 && m.x() < 3.1 && m.y() > 3.4 && m.y() < 3.9)
        << "a cabinet face at " << m.transpose();
  }
  // The north wall either side of it is still there.
  EXPECT_NE(Near(result->walls, {2.0, 4.0}, {0.5, 4.0}, 0.1), nullptr);
  EXPECT_NE(Near(result->walls, {5.5, 4.0}, {3.0, 4.0}, 0.1), nullptr);
  WallOptions off;
  off.furniture_max_length = 0;
  auto kept = ExtractWalls(MapOf(6.0, 4.5, inside), {}, off);
  ASSERT_THAT(kept, IsOk());
  EXPECT_GT(kept->walls.size(), result->walls.size());
}

// A wall a little off the grid is a staircase of cells in the map: one wall,
// not a piece per step; a door in a wall is not bridged.
TEST(WallsTest, CollinearPiecesJoinButNotAcrossADoor) {
  // Room [0.5, 5.5] x [0.5, ~4.0], its north side 2 degrees off the grid.
  const double slope = std::tan(2.0 * std::numbers::pi / 180.0);
  const auto tilted = [&](const Eigen::Vector2d& p) {
    return p.x() > 0.5 && p.x() < 5.5 && p.y() > 0.5 && p.y() < 4.0 + slope * (p.x() - 0.5);
  };
  const Eigen::Vector2d a(5.5, 4.0 + slope * 5.0), b(0.5, 4.0);
  auto joined = ExtractWalls(MapOf(6.0, 4.8, tilted), {});
  ASSERT_THAT(joined, IsOk());
  const Wall* north = Near(joined->walls, a, b, 0.12);
  ASSERT_NE(north, nullptr) << "the tilted side is one wall";
  EXPECT_NEAR(north->length(), 5.0, 0.12);
  WallOptions no_join;
  no_join.join_gap = -1;
  auto pieces = ExtractWalls(MapOf(6.0, 4.8, tilted), {}, no_join);
  ASSERT_THAT(pieces, IsOk());
  EXPECT_EQ(Near(pieces->walls, a, b, 0.12), nullptr) << "without the join: pieces";
  // Two rooms, the wall between them (y 2.9..3.1) with a 0.9 m door.
  const auto two_rooms = [](const Eigen::Vector2d& p) {
    const bool hall = p.x() > 0.5 && p.x() < 5.5 && p.y() > 0.5 && p.y() < 5.5;
    const bool wall = p.y() > 2.9 && p.y() < 3.1 && !(p.x() > 2.5 && p.x() < 3.4);
    return hall && !wall;
  };
  auto doors = ExtractWalls(MapOf(6.0, 6.0, two_rooms), {});
  ASSERT_THAT(doors, IsOk());
  for (const Wall& w : doors->walls) {
    const double x0 = std::min(w.a.x(), w.b.x()), x1 = std::max(w.a.x(), w.b.x());
    if (std::abs(w.a.y() - 3.0) < 0.2 && std::abs(w.b.y() - 3.0) < 0.2) {
      EXPECT_TRUE(x1 < 2.6 || x0 > 3.3) << "a wall across the door: " << x0 << " .. " << x1;
    }
  }
  EXPECT_NE(Near(doors->walls, {2.5, 2.9}, {0.5, 2.9}, 0.1), nullptr);
  EXPECT_NE(Near(doors->walls, {3.4, 3.1}, {5.5, 3.1}, 0.1), nullptr);
}

// A glass pane in a brick wall: the wall is cut where its type changes, the
// pane typed glass and the brick either side brick.
TEST(WallsTest, AWallIsSplitWhereItsTypeChanges) {
  Room room;
  room.glass_south_x0 = 2.2;
  room.glass_south_x1 = 3.8;
  const RemissionModel model;
  std::mt19937_64 rng(5);
  std::vector<LaserScan> scans;
  std::vector<Pose2> poses;
  for (int k = 0; k < 12; ++k) {
    poses.emplace_back(1.2 + 0.3 * k, 1.4 + 0.15 * (k % 5), 0.5 * k);
    scans.push_back(room.Scan(poses.back(), model, rng));
  }
  std::vector<WallScan> views;
  for (size_t k = 0; k < scans.size(); ++k) views.push_back(WallScan{0, poses[k], &scans[k]});
  auto result = ExtractWalls(
      MapOf(6.0, 4.5, [&](const Eigen::Vector2d& p) { return room.Inside(p); }), views);
  ASSERT_THAT(result, IsOk());
  double correct = 0.0, total = 0.0;
  int pieces = 0;
  for (const Wall& w : result->walls) {
    if (std::abs(w.a.y() - room.y0) > 0.05 || std::abs(w.b.y() - room.y0) > 0.05) continue;
    ++pieces;
    const int n = static_cast<int>(w.length() / 0.01);
    for (int k = 0; k < n; ++k) {
      const double x = w.a.x() + (k + 0.5) / n * (w.b.x() - w.a.x());
      const bool glass = x > room.glass_south_x0 && x < room.glass_south_x1;
      total += 0.01;
      if (w.type == (glass ? "glass" : "brick")) correct += 0.01;
    }
  }
  EXPECT_EQ(pieces, 3);
  EXPECT_GT(total, 4.5);
  EXPECT_GT(correct / total, 0.9) << "typed right for " << correct << " of " << total << " m";
  WallOptions whole;
  whole.min_type_run = 0;
  auto unsplit = ExtractWalls(
      MapOf(6.0, 4.5, [&](const Eigen::Vector2d& p) { return room.Inside(p); }), views, whole);
  ASSERT_THAT(unsplit, IsOk());
  EXPECT_NE(Near(unsplit->walls, {room.x0, room.y0}, {room.x1, room.y0}, 0.1), nullptr)
      << "without the split: one wall";
}

TEST(WallsTest, BadOptionsAndNullScansAreNamed) {
  const Grid2D<uint8_t> map(MapLimits(kRes, Eigen::Vector2d::Zero(), 10, 10), 0);
  WallOptions o;
  o.free_percent = 60;
  EXPECT_THAT(ExtractWalls(map, {}, o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("free_percent")));
  const std::vector<WallScan> scans = {WallScan{}};
  EXPECT_THAT(ExtractWalls(map, scans),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("scan 0 is null")));
}

}  // namespace
}  // namespace cartomatic::mapping
