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

}  // namespace
}  // namespace cartomatic::mapping
