#include "gcs_server/station/station_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>

#include "gcs_server/station/pose_corrections.h"
#include "shared/mapping/fleet_test_util.h"

namespace cartomatic::gcs {
namespace {

class FixedClock final : public Clock {
 public:
  Time Now() const override { return TimeFromSeconds(1000.0); }
};

// Two robots' drifting keyframes through the worker: the final map comes
// once the queue is drained, and corrections move the front-end poses to
// the truth (the graph itself: shared/mapping/fleet_graph_map_test.cpp).
TEST(StationGraphTest, FinalOptimisationCorrectsEveryRobotOffTheCallersThread) {
  const Grid2D<uint8_t> world = mapping::testing::Hall();
  const RayCaster caster(world);
  const std::vector<mapping::testing::Drive> drives = mapping::testing::CrossingDrives(caster);
  FixedClock clock;
  std::mutex mu;
  std::vector<MapOptimization> seen;
  int map_keyframes = 0;
  StationGraphOptions options;
  options.min_interval = std::chrono::hours(1);  // Only the final optimisation.
  StationGraph graph(options, &clock, [&](mapping::GlobalMap rebuilt, const MapOptimization& o) {
    std::lock_guard<std::mutex> lock(mu);
    seen.push_back(o);
    map_keyframes = rebuilt.keyframes();
  });
  EXPECT_TRUE(graph.WaitFinal(std::chrono::seconds(0)));  // Nothing asked for yet.
  EXPECT_FALSE(graph.FinalApplied());                     // Nor applied.
  for (size_t k = 0; k < drives[0].keyframes.size(); ++k) {
    for (const auto& d : drives) graph.Add(d.robot, d.keyframes[k]);
  }
  graph.Finish();
  ASSERT_TRUE(graph.WaitFinal(std::chrono::seconds(60)));
  EXPECT_TRUE(graph.FinalApplied());
  {
    std::lock_guard<std::mutex> lock(mu);
    ASSERT_FALSE(seen.empty());
    EXPECT_TRUE(seen.back().final);
    EXPECT_EQ(seen.back().keyframes, 70);
    EXPECT_GE(seen.back().inter_robot_closures, 20);
    ASSERT_TRUE(seen.back().last_t);
    EXPECT_DOUBLE_EQ(ToSeconds(*seen.back().last_t), 34.5);
    EXPECT_EQ(seen.back().last_wall, TimeFromSeconds(1000.0));
    EXPECT_EQ(map_keyframes, 70);
  }
  EXPECT_TRUE(graph.status().final);
  EXPECT_TRUE(graph.Pending().empty());
  for (const auto& d : drives) {
    double front = 0.0, corrected = 0.0;
    for (size_t k = 0; k < d.keyframes.size(); ++k) {
      const Eigen::Vector2d truth = d.truth[k].translation();
      front += (d.keyframes[k].pose.translation() - truth).squaredNorm();
      corrected += (graph.Corrected(d.robot, d.keyframes[k]).translation() - truth).squaredNorm();
    }
    EXPECT_GT(std::sqrt(front / 35), 0.18) << "robot " << d.robot;
    EXPECT_LT(std::sqrt(corrected / 35), 0.045) << "robot " << d.robot;
  }
  // A keyframe after the end asks for another final optimisation.
  Keyframe late = drives[1].keyframes[34];
  late.seq = 35;
  late.stamp = TimeFromSeconds(40.0);
  graph.Add(1, late);
  EXPECT_FALSE(graph.FinalApplied());  // Not before its final optimisation.
  ASSERT_TRUE(graph.WaitFinal(std::chrono::seconds(60)));
  EXPECT_TRUE(graph.FinalApplied());
  std::lock_guard<std::mutex> lock(mu);
  EXPECT_EQ(seen.back().keyframes, 71);
  EXPECT_TRUE(seen.back().final);
}

// Issue 14 §4 (docs/map3d.md, rgbd4): FitGauge recovers a rigid offset of a
// whole solved graph against unbiased front ends, and stays at identity when
// off, with too few keyframes, or (rotation) with too little spread.
TEST(GaugeAlignmentTest, FitGaugeRecoversTheGraphsRigidOffset) {
  const Pose2 offset(0.05, -0.02, 0.004);  // What the solved graph is off by.
  std::vector<mapping::OptimizedPose> poses;
  for (int i = 0; i < 40; ++i) {
    mapping::OptimizedPose p;
    p.front_end = Pose2(0.5 * i, 3.0 * std::sin(0.3 * i), 0.1 * i);
    p.optimized = offset * p.front_end;
    poses.push_back(p);
  }
  GaugeAlignment on;
  on.enabled = true;
  const Pose2 g = FitGauge(poses, on);
  const Pose2 fixed = g * offset;  // Identity if g undoes the offset.
  EXPECT_NEAR(fixed.x(), 0.0, 1e-9);
  EXPECT_NEAR(fixed.y(), 0.0, 1e-9);
  EXPECT_NEAR(fixed.theta(), 0.0, 1e-9);
  const PoseCorrections c = PoseCorrections::FromTrajectories(poses, on);
  const Pose2 served = c.CorrectedAt(0, poses[7].stamp, poses[7].front_end);
  EXPECT_NEAR((served.translation() - poses[7].front_end.translation()).norm(), 0.0, 1e-9);

  EXPECT_NEAR(FitGauge(poses).x(), 0.0, 0.0);  // Off by default.
  std::vector<mapping::OptimizedPose> few(poses.begin(), poses.begin() + 5);
  EXPECT_NEAR(FitGauge(few, on).x(), 0.0, 0.0);  // Fewer than min_keyframes.
  std::vector<mapping::OptimizedPose> huddle;
  for (int i = 0; i < 20; ++i) {
    mapping::OptimizedPose p;
    p.front_end = Pose2(0.01 * i, 0.0, 0.0);
    p.optimized = offset * p.front_end;
    huddle.push_back(p);
  }
  const Pose2 h = FitGauge(huddle, on);
  EXPECT_EQ(h.theta(), 0.0);               // Rotation not determined: left at 0.
  EXPECT_NEAR(h.x(), -offset.x(), 0.002);  // The translation still fitted.
}

}  // namespace
}  // namespace cartomatic::gcs
