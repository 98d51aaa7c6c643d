#include "shared/mapping/topology.h"

#include <gtest/gtest.h>

#include <cmath>

#include "shared/core/map_tiles.h"

namespace cartomatic::mapping {
namespace {

constexpr double kRes = 0.05;

// A synthetic floor: everything unknown, then free rectangles (m) with walls
// one wall_cells thick around each, then openings.
class Floor {
 public:
  Floor(double width_m, double height_m)
      : grid_(MapLimits(kRes, Eigen::Vector2d::Zero(), Cells(width_m), Cells(height_m)),
              kUnknownCell) {}
  static int Cells(double m) { return static_cast<int>(std::lround(m / kRes)); }
  // Walls around [x0, x1] x [y0, y1], inside free.
  Floor& Room(double x0, double y0, double x1, double y1) {
    Paint(x0 - 0.15, y0 - 0.15, x1 + 0.15, y1 + 0.15, 100, /*keep_free=*/true);
    Paint(x0, y0, x1, y1, 0, false);
    return *this;
  }
  Floor& Open(double x0, double y0, double x1, double y1) {
    Paint(x0, y0, x1, y1, 0, false);
    return *this;
  }
  Floor& Unknown(double x0, double y0, double x1, double y1) {
    Paint(x0, y0, x1, y1, kUnknownCell, false);
    return *this;
  }
  const Grid2D<uint8_t>& grid() const { return grid_; }

 private:
  void Paint(double x0, double y0, double x1, double y1, uint8_t v, bool keep_free) {
    for (int j = Cells(y0); j < Cells(y1); ++j) {
      for (int i = Cells(x0); i < Cells(x1); ++i) {
        if (!grid_.Contains(CellIndex(i, j))) continue;
        if (keep_free && grid_.at(i, j) == 0) continue;
        grid_.at(i, j) = v;
      }
    }
  }
  Grid2D<uint8_t> grid_;
};

int CountKind(const Topology& t, SpaceKind kind) {
  int n = 0;
  for (const Space& s : t.spaces) n += s.kind == kind;
  return n;
}

int SpaceAt(const Topology& t, double x, double y) {
  return t.labels.at(t.labels.limits().WorldToCell(Eigen::Vector2d(x, y)));
}

class TopologyMethods : public ::testing::TestWithParam<SegmentationMethod> {
 protected:
  TopologyOptions Options() const {
    TopologyOptions o;
    o.method = GetParam();
    // Morphological segmentation takes a component off when its core is
    // small enough: here smaller than the two test rooms together.
    o.max_core_area = 20.0;
    return o;
  }
};

TEST_P(TopologyMethods, TwoRoomsAndADoor) {
  // Rooms [1, 5] x [1, 5] and [5.15, 9] x [1, 5]; a 0.9 m door at y in [2.5, 3.4].
  Floor f(10.0, 6.0);
  f.Room(1, 1, 5, 5).Room(5.15, 1, 9, 5).Open(5.0, 2.5, 5.15, 3.4);
  const Result<Topology> t = ComputeTopology(f.grid(), Options());
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  ASSERT_EQ(t->spaces.size(), 2u);
  ASSERT_EQ(t->doors.size(), 1u);
  const Door& d = t->doors[0];
  EXPECT_NEAR(d.position.x(), 5.075, 0.2);
  EXPECT_NEAR(d.position.y(), 2.95, 0.2);
  EXPECT_NEAR(d.width_m, 0.9, 0.1);
  EXPECT_NEAR(std::abs(std::cos(d.yaw)), 1.0, 0.1);  // Passage along x.
  EXPECT_NE(SpaceAt(*t, 3, 3), SpaceAt(*t, 7, 3));
  EXPECT_EQ(CountKind(*t, SpaceKind::kRoom), 2);
  for (const Space& s : t->spaces) {
    EXPECT_NEAR(s.area_m2, 15.7, 0.5);  // 4 x 4 and 3.85 x 4, + the door's cells.
    EXPECT_GE(s.polygon.size(), 4u);
    EXPECT_EQ(s.doors.size(), 1u);
  }
  std::string why;
  EXPECT_TRUE(TopologyIsConsistent(*t, &why)) << why;
}

TEST_P(TopologyMethods, LShapedRoomIsOneSpace) {
  Floor f(9.0, 9.0);
  // An L: [1, 8] x [1, 4] and [1, 4] x [1, 8], walls only outside.
  f.Room(1, 1, 8, 4).Room(1, 1, 4, 8).Open(1, 1, 8, 4).Open(1, 1, 4, 8);
  const Result<Topology> t = ComputeTopology(f.grid(), Options());
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  ASSERT_EQ(t->spaces.size(), 1u);
  EXPECT_TRUE(t->doors.empty());
  EXPECT_NEAR(t->spaces[0].area_m2, 7 * 3 + 3 * 4, 0.6);
  EXPECT_EQ(t->spaces[0].kind, SpaceKind::kRoom);
}

TEST_P(TopologyMethods, CorridorWithRoomsOffIt) {
  // A 2.4 m x 20 m corridor along x, three rooms south, two north, doors 0.9 m.
  Floor f(22.0, 14.0);
  f.Room(1, 6, 21, 8.4);
  const double xs[3] = {1, 7.15, 13.3};
  for (double x : xs) {
    f.Room(x, 1, x + 6.0, 5.85).Open(x + 2, 5.85, x + 2.9, 6);
  }
  f.Room(1, 8.55, 10.9, 13).Open(4, 8.4, 4.9, 8.55);
  f.Room(11.05, 8.55, 21, 13).Open(15, 8.4, 15.9, 8.55);
  const Result<Topology> t = ComputeTopology(f.grid(), Options());
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->spaces.size(), 6u);
  EXPECT_EQ(CountKind(*t, SpaceKind::kCorridor), 1);
  EXPECT_EQ(t->doors.size(), 5u);
  const int corridor = SpaceAt(*t, 10, 7.2);
  ASSERT_GE(corridor, 0);
  EXPECT_EQ(t->spaces[corridor].kind, SpaceKind::kCorridor);
  EXPECT_EQ(t->spaces[corridor].doors.size(), 5u);
  EXPECT_EQ(t->spaces[corridor].label, "corridor 1");
  for (const Door& d : t->doors) {
    EXPECT_TRUE(d.spaces[0] == corridor || d.spaces[1] == corridor);
    EXPECT_NEAR(d.width_m, 0.9, 0.1);
  }
  std::string why;
  EXPECT_TRUE(TopologyIsConsistent(*t, &why)) << why;
}

TEST_P(TopologyMethods, PartialMapFrontiersMakeNoRoomsOrDoors) {
  // The corridor and one room are known; the corridor's east half and the
  // second room are unknown, so the corridor ends in a frontier.
  Floor f(22.0, 9.0);
  f.Room(1, 6, 21, 8.4).Room(1, 1, 8, 5.85).Open(3, 5.85, 3.9, 6);
  f.Room(8.15, 1, 15, 5.85).Open(10, 5.85, 10.9, 6);
  f.Unknown(11, 0, 22, 9).Unknown(8.15, 0, 15, 5.8);
  const Result<Topology> t = ComputeTopology(f.grid(), Options());
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  // The room and the corridor; the unseen room and the sliver of its door
  // make nothing, and no unknown cell is in a space.
  EXPECT_EQ(t->spaces.size(), 2u);
  EXPECT_EQ(t->doors.size(), 1u);
  EXPECT_EQ(SpaceAt(*t, 12, 7), -1);
  EXPECT_EQ(SpaceAt(*t, 11, 3), -1);
  std::string why;
  EXPECT_TRUE(TopologyIsConsistent(*t, &why)) << why;
}

TEST(TopologyTest, DoorSeenThroughOneSideIsAtItsJambs) {
  // A corridor [1, 11] x [1, 3.4] and a room north of it behind a 0.9 m door
  // at x in [5.5, 6.4]. The robots saw the room only through the door's east
  // half: the west half of the opening and the room beyond a 1.2 m wedge
  // are unknown; the jambs are mapped.
  Floor f(12.0, 9.0);
  f.Room(1, 1, 11, 3.4).Room(1, 3.55, 11, 8).Open(5.5, 3.4, 6.4, 3.55);
  f.Unknown(1, 3.55, 11, 8).Unknown(5.5, 3.4, 5.95, 3.55).Open(5.95, 3.55, 7.2, 6.5);
  for (bool jambs : {true, false}) {
    TopologyOptions o;
    o.door_from_jambs = jambs;
    const Result<Topology> t = ComputeTopology(f.grid(), o);
    ASSERT_TRUE(t.ok()) << t.status().ToString();
    ASSERT_EQ(t->spaces.size(), 2u) << "jambs " << jambs;
    ASSERT_EQ(t->doors.size(), 1u) << "jambs " << jambs;
    const Door& d = t->doors[0];
    const double error = (d.position - Eigen::Vector2d(5.95, 3.475)).norm();
    if (jambs) {
      EXPECT_LE(error, 0.1);
      EXPECT_NEAR(d.width_m, 0.9, 0.1);
    } else {
      // The boundary's middle: the middle of the half a robot saw through.
      EXPECT_GT(error, 0.15);
    }
  }
}

TEST(TopologyTest, DoorOfARoomSeenAsAWedgeIsAtItsOpening) {
  // A corridor [1, 11] x [1, 3.4] and a room north of it behind a 0.9 m door
  // at x in [5.5, 6.4]. The robots saw the room only as a narrow wedge of
  // beams through the door's east end, rising east at 20 degrees: the rest of
  // the room and the opening's west part are unknown, both jambs mapped. The
  // corridor's front comes through the opening before the wedge's, so the two
  // spaces meet inside the room, where no chord between the jambs crosses.
  Floor f(12.0, 9.0);
  f.Room(1, 1, 11, 3.4).Room(1, 3.55, 11, 8).Open(5.5, 3.4, 6.4, 3.55);
  f.Unknown(1, 3.55, 11, 8).Unknown(5.5, 3.4, 6.1, 3.55);
  Grid2D<uint8_t> map = f.grid();
  const Eigen::Vector2d root(6.25, 3.5);
  const Eigen::Vector2d along(std::cos(0.35), std::sin(0.35));
  for (int j = 0; j < map.height(); ++j) {
    for (int i = 0; i < map.width(); ++i) {
      const Eigen::Vector2d q = map.limits().CellCenter(CellIndex(i, j)) - root;
      const double s = q.dot(along);
      const double off = std::abs(q.x() * along.y() - q.y() * along.x());
      if (map.at(i, j) == kUnknownCell && s >= 0.0 && s <= 4.0 && off <= 0.1 + 0.15 * s) {
        map.at(i, j) = 0;
      }
    }
  }
  for (bool near : {true, false}) {
    TopologyOptions o;
    o.door_chord_near_boundary = near;
    const Result<Topology> t = ComputeTopology(map, o);
    ASSERT_TRUE(t.ok()) << t.status().ToString();
    ASSERT_EQ(t->spaces.size(), 2u) << "near " << near;
    ASSERT_EQ(t->doors.size(), 1u) << "near " << near;
    const Door& d = t->doors[0];
    const double error = (d.position - Eigen::Vector2d(5.95, 3.475)).norm();
    if (near) {
      EXPECT_LE(error, 0.1) << d.position.transpose();
      EXPECT_NEAR(d.width_m, 0.9, 0.1);
    } else {
      // The boundary's middle, inside the wedge.
      EXPECT_GT(error, 0.2) << d.position.transpose();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Both, TopologyMethods,
                         ::testing::Values(SegmentationMethod::kDistance,
                                           SegmentationMethod::kMorphological),
                         [](const auto& info) { return SegmentationMethodName(info.param); });

TEST(TopologyTest, UpdateReusesUnchangedAndFollowsChanges) {
  Floor f(10.0, 6.0);
  f.Room(1, 1, 5, 5).Room(5.15, 1, 9, 5).Open(5.0, 2.5, 5.15, 3.4);
  const Result<Topology> first = ComputeTopology(f.grid());
  ASSERT_TRUE(first.ok());
  const Result<Topology> same = UpdateTopology(*first, f.grid());
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->spaces.size(), 2u);
  EXPECT_EQ(same->labels.data(), first->labels.data());
  // The door closes: one space on each side, no door, and a disconnected graph.
  f.Room(5.0, 2.4, 5.15, 3.5);
  Grid2D<uint8_t> closed = f.grid();
  for (int j = Floor::Cells(2.4); j < Floor::Cells(3.5); ++j) {
    for (int i = Floor::Cells(5.0); i < Floor::Cells(5.15); ++i) closed.at(i, j) = 100;
  }
  const Result<Topology> after = UpdateTopology(*first, closed);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(after->spaces.size(), 2u);
  EXPECT_TRUE(after->doors.empty());
  std::string why;
  EXPECT_FALSE(TopologyIsConsistent(*after, &why));
  EXPECT_NE(why.find("not connected"), std::string::npos) << why;
}

TEST(TopologyTest, BadInputIsNamed) {
  TopologyOptions o;
  o.max_door_width = -1.0;
  const Result<Topology> t = ComputeTopology(Floor(2, 2).grid(), o);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().ToString().find("max_door_width"), std::string::npos);
  const Result<Topology> empty = ComputeTopology(Grid2D<uint8_t>());
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().ToString().find("empty"), std::string::npos);
}

}  // namespace
}  // namespace cartomatic::mapping
