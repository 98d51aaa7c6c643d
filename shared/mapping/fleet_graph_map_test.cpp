#include "shared/mapping/fleet_graph_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "shared/mapping/fleet_test_util.h"
#include "shared/mapping/mapping_test_util.h"

namespace cartomatic::mapping {
namespace {

using testing::Drive;
using testing::Hall;

double Rmse(const std::vector<Pose2>& a, const std::vector<Pose2>& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i)
    sum += (a[i].translation() - b[i].translation()).squaredNorm();
  return std::sqrt(sum / static_cast<double>(a.size()));
}

// Share of the map's occupied cells within one cell of a wall of the world.
double WallPrecision(const GlobalMap& map, const Grid2D<uint8_t>& world) {
  const Grid2D<uint8_t> encoded = map.Encoded();
  int occupied = 0, on_wall = 0;
  for (int j = 0; j < encoded.height(); ++j) {
    for (int i = 0; i < encoded.width(); ++i) {
      const uint8_t v = encoded.at(i, j);
      if (v == kUnknownCell || v < 65) continue;
      ++occupied;
      const CellIndex c = world.limits().WorldToCell(encoded.limits().CellCenter(CellIndex(i, j)));
      bool near = false;
      for (int dy = -1; dy <= 1 && !near; ++dy) {
        for (int dx = -1; dx <= 1 && !near; ++dx) {
          near = world.ValueOr(CellIndex(c.x() + dx, c.y() + dy), 0) != 0;
        }
      }
      on_wall += near ? 1 : 0;
    }
  }
  return occupied ? static_cast<double>(on_wall) / occupied : 0.0;
}

class FleetGraphMapTest : public ::testing::Test {
 protected:
  FleetGraphMapTest()
      : world_(Hall()), caster_(world_), drives_(testing::CrossingDrives(caster_)) {}

  // Both robots' keyframes, interleaved as the station receives them.
  void AddAll(FleetGraphMap* graph) {
    for (size_t k = 0; k < drives_[0].keyframes.size(); ++k) {
      for (const Drive& d : drives_) {
        ASSERT_TRUE(graph->Add(d.robot, d.keyframes[k]).ok());
      }
    }
    graph->Optimize();
  }

  Grid2D<uint8_t> world_;
  RayCaster caster_;
  std::vector<Drive> drives_;
};

TEST_F(FleetGraphMapTest, InterRobotClosuresMakeTheWallsSingleAndThePosesTrue) {
  FleetGraphMap graph;
  AddAll(&graph);
  const FleetGraphStats stats = graph.stats();
  EXPECT_EQ(stats.keyframes, 70);
  EXPECT_EQ(stats.robots, 2);
  EXPECT_GE(stats.inter_robot_closures, 20);  // 36 measured.
  EXPECT_GE(stats.optimizations, 1);
  ASSERT_TRUE(stats.last_optimized_t.has_value());
  EXPECT_DOUBLE_EQ(*stats.last_optimized_t, 34.5);

  // Trajectories: in (robot, seq) order, each closer to the truth than its front end.
  const std::vector<OptimizedPose> poses = graph.Trajectories();
  ASSERT_EQ(poses.size(), 70u);
  for (const Drive& d : drives_) {
    std::vector<Pose2> front, optimized;
    for (const OptimizedPose& p : poses) {
      if (p.robot != d.robot) continue;
      front.push_back(p.front_end);
      optimized.push_back(p.optimized);
    }
    const double before = Rmse(front, d.truth), after = Rmse(optimized, d.truth);
    EXPECT_GT(before, 0.18) << "robot " << d.robot;  // The drift is real (0.22 m)...
    EXPECT_LT(after, 0.045) << "robot " << d.robot;  // ...and the graph removes it (0.027 m).
  }

  // The map from the front ends' poses doubles the walls; the optimised one does not.
  GlobalMap plain;
  for (const Drive& d : drives_) {
    for (const Keyframe& k : d.keyframes) ASSERT_TRUE(plain.Insert(k, 0.0).ok());
  }
  const GlobalMap optimized = graph.BuildMap();
  EXPECT_EQ(optimized.keyframes(), 70);
  const double plain_precision = WallPrecision(plain, world_);
  const double optimized_precision = WallPrecision(optimized, world_);
  EXPECT_LT(plain_precision, 0.70);      // 0.52 measured.
  EXPECT_GT(optimized_precision, 0.92);  // 0.945 measured.
}

TEST_F(FleetGraphMapTest, SameKeyframesGiveTheSamePoses) {
  FleetGraphMap a, b;
  AddAll(&a);
  AddAll(&b);
  const std::vector<OptimizedPose> pa = a.Trajectories(), pb = b.Trajectories();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].optimized.x(), pb[i].optimized.x());
    EXPECT_EQ(pa[i].optimized.y(), pb[i].optimized.y());
    EXPECT_EQ(pa[i].optimized.theta(), pb[i].optimized.theta());
  }
}

TEST_F(FleetGraphMapTest, LateKeyframeJoinsItsTrajectoryAndIsCorrected) {
  FleetGraphMap graph;
  // Robot 1's keyframe 20 comes last (uploaded after a reconnect).
  const Keyframe late = drives_[1].keyframes[20];
  for (size_t k = 0; k < drives_[0].keyframes.size(); ++k) {
    for (const Drive& d : drives_) {
      if (d.robot == 1 && k == 20) continue;
      ASSERT_TRUE(graph.Add(d.robot, d.keyframes[k]).ok());
    }
  }
  graph.Optimize();
  // Before it is added, its neighbours' correction places it near the truth.
  const Pose2 predicted = graph.Corrected(1, late);
  EXPECT_LT((predicted.translation() - drives_[1].truth[20].translation()).norm(), 0.10);
  EXPECT_GT((late.pose.translation() - drives_[1].truth[20].translation()).norm(), 0.15);
  ASSERT_TRUE(graph.Add(1, late).ok());
  graph.Optimize();
  EXPECT_EQ(graph.num_keyframes(), 70);
  EXPECT_LT((graph.Corrected(1, late).translation() - drives_[1].truth[20].translation()).norm(),
            0.10);
  // A keyframe twice is refused, naming the robot.
  const Result<bool> again = graph.Add(1, late);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.status().message().find("robot 1"), std::string::npos);
}

TEST(FleetGraphMapOptionsTest, BadOptionsAndKeyframesAreRefused) {
  EXPECT_TRUE(ValidateFleetGraphMapOptions({}).ok());
  FleetGraphMapOptions o;
  o.closure.anchor_trajectories = false;
  EXPECT_NE(ValidateFleetGraphMapOptions(o).message().find("anchor_trajectories"),
            std::string::npos);
  o = {};
  o.closure.submap_keyframes = 0;
  EXPECT_NE(ValidateFleetGraphMapOptions(o).message().find("submap_keyframes"), std::string::npos);
  FleetGraphMap graph;
  Keyframe empty;
  const Result<bool> r = graph.Add(0, empty);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no beams"), std::string::npos);
  EXPECT_EQ(graph.num_keyframes(), 0);
  // Without any keyframe of the robot, its front-end pose is all there is.
  Keyframe k;
  k.pose = Pose2(1.0, 2.0, 0.5);
  EXPECT_EQ(graph.Corrected(3, k).x(), 1.0);
}

// How two maps of the same keyframes differ, cell by cell in the mission
// frame (their grids may cover different areas; beyond a grid, unknown).
struct MapDifference {
  int known = 0;   // Cells known in either map.
  int values = 0;  // Cells whose encoded value differs.
  int states = 0;  // Cells free in one and occupied (>= 65 %) in the other, or known in one only.
};
MapDifference Compare(const GlobalMap& a, const GlobalMap& b) {
  const Grid2D<uint8_t> ea = a.Encoded(), eb = b.Encoded();
  MapDifference d;
  auto value = [](const Grid2D<uint8_t>& g, const Eigen::Vector2d& p) {
    return g.ValueOr(g.limits().WorldToCell(p), kUnknownCell);
  };
  auto state = [](uint8_t v) { return v == kUnknownCell ? 0 : (v >= 65 ? 2 : 1); };
  auto scan = [&](const Grid2D<uint8_t>& g, const Grid2D<uint8_t>& other, bool count_both) {
    for (int j = 0; j < g.height(); ++j) {
      for (int i = 0; i < g.width(); ++i) {
        const Eigen::Vector2d p = g.limits().CellCenter(CellIndex(i, j));
        const uint8_t u = g.at(i, j), v = value(other, p);
        if (!count_both && v != kUnknownCell) continue;  // Counted from the other side.
        if (u == kUnknownCell && v == kUnknownCell) continue;
        ++d.known;
        d.values += u != v;
        d.states += state(u) != state(v);
      }
    }
  };
  scan(ea, eb, true);
  scan(eb, ea, false);
  return d;
}

// A map after every keyframe (the station builds one after each solve; this
// small hall has few), then the final one. Returns the least share of the
// keyframes that one of the builds with moved keyframes inserted.
double BuildAsTheStationDoes(const std::vector<Drive>& drives, FleetGraphMap* graph) {
  double least = 1.0;
  auto build = [&] {
    (void)graph->BuildMap();
    const FleetGraphStats s = graph->stats();
    if (s.rebuild_tiles > 0) {
      least = std::min(least, static_cast<double>(s.rebuild_keyframes) / s.keyframes);
    }
  };
  for (size_t k = 0; k < drives[0].keyframes.size(); ++k) {
    for (const Drive& d : drives) {
      const Result<bool> solved = graph->Add(d.robot, d.keyframes[k]);
      EXPECT_TRUE(solved.ok());
      if (solved.ok()) build();
    }
  }
  graph->Optimize();
  build();
  return least;
}

// Rays cut at 3 m, so that a keyframe covers part of the 20 m hall only.
FleetGraphMapOptions ShortRays() {
  FleetGraphMapOptions options;
  options.map.insertion.max_insert_range = 3.0;
  options.map.insertion.clear_range = 3.0;
  return options;
}

// Tile by tile, the incremental map is exactly the map of every keyframe at
// the pose it has in it (a cell depends only on the keyframes that touch it).
TEST_F(FleetGraphMapTest, TheIncrementalMapIsTheMapOfItsPosesCellForCell) {
  const FleetGraphMapOptions options = ShortRays();
  FleetGraphMap graph(options);
  const double least = BuildAsTheStationDoes(drives_, &graph);
  EXPECT_LT(least, 0.9);  // Some builds re-inserted part of the keyframes only.
  const GlobalMap incremental = graph.BuildMap();
  const std::vector<Pose2> poses = graph.MapPoses();
  ASSERT_EQ(static_cast<int>(poses.size()), graph.num_keyframes());
  GlobalMap reference(options.map);
  for (int n = 0; n < graph.num_keyframes(); ++n) {
    const LoopClosureKeyframe& k = graph.closure().keyframe(n);
    Keyframe at;
    at.seq = static_cast<uint32_t>(k.sequence);
    at.stamp = k.stamp;
    at.pose = poses[n];
    at.sensor_in_robot = k.sensor_in_robot;
    at.scan = k.scan;
    ASSERT_TRUE(reference.Insert(at, ToSeconds(k.stamp)).ok());
  }
  const MapDifference d = Compare(incremental, reference);
  EXPECT_GT(d.known, 10000);
  EXPECT_EQ(d.values, 0);
}

TEST_F(FleetGraphMapTest, AtZeroToleranceTheMapIsTheFullRebuild) {
  FleetGraphMapOptions options = ShortRays();
  options.rebuild_tolerance = 0.0;
  options.scratch_share = 1.0;  // Every move through the tiles.
  FleetGraphMap graph(options);
  BuildAsTheStationDoes(drives_, &graph);
  const MapDifference d = Compare(graph.BuildMap(), graph.BuildFullMap());
  EXPECT_GT(d.known, 10000);
  EXPECT_EQ(d.values, 0);
}

TEST_F(FleetGraphMapTest, TheIncrementalMapIsTheFullRebuildWithinTheTolerance) {
  FleetGraphMap graph(ShortRays());  // The station's tolerance.
  const double least = BuildAsTheStationDoes(drives_, &graph);
  EXPECT_LT(least, 0.9);
  const MapDifference d = Compare(graph.BuildMap(), graph.BuildFullMap());
  EXPECT_GT(d.known, 10000);
  // Rays within 1 cm of the rebuild's: a cell's state differs at the edges only.
  EXPECT_LT(static_cast<double>(d.states) / d.known, 0.01);
}

}  // namespace
}  // namespace cartomatic::mapping
