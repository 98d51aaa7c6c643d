#include "gcs_server/station/station_map3d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace cartomatic::gcs {
namespace {

class FakeClock final : public Clock {
 public:
  Time Now() const override { return now; }
  Time now = Time(std::chrono::seconds(1000));
};

// A robot at `pose` looking at the wall x = 3 (exact depths, red).
RgbdKeyframe WallKeyframe(uint32_t seq, const Pose2& pose) {
  RgbdKeyframe k;
  k.seq = seq;
  k.pose = pose;
  k.camera_in_robot = NominalCameraInRobot();
  RgbdFrame& f = k.frame;
  f.stamp = Time(std::chrono::seconds(seq));
  f.intrinsics = CameraIntrinsics::FromFieldOfView(80, 60, 57.0 * std::numbers::pi / 180,
                                                   43.0 * std::numbers::pi / 180);
  f.depth_mm.assign(f.intrinsics.PixelCount(), 0);
  f.rgb.assign(3 * f.intrinsics.PixelCount(), 0);
  const Eigen::Isometry3d cam = LiftPose2(pose) * k.camera_in_robot;
  for (int v = 0; v < 60; ++v) {
    for (int u = 0; u < 80; ++u) {
      const Eigen::Vector3d ray = cam.linear() * f.intrinsics.Ray(u, v);
      if (ray.x() <= 1e-6) continue;
      const double t = (3.0 - cam.translation().x()) / ray.x();
      const Eigen::Vector3d p = cam.translation() + t * ray;
      if (p.z() < 0.0 || t > 4.0) continue;
      const size_t i = static_cast<size_t>(v) * 80 + u;
      f.depth_mm[i] = static_cast<uint16_t>(std::lround(t * 1000));
      f.rgb[3 * i] = 220;
    }
  }
  return k;
}

double MeanWallError(const std::vector<mapping::ColorVoxelPoint>& points, double wall_x) {
  double sum = 0.0;
  for (const auto& p : points) sum += std::abs(p.position.x() - wall_x);
  return sum / static_cast<double>(points.size());
}

TEST(StationMap3dTest, BuildsIncrementallyAndRebuildsAfterAnOptimisation) {
  FakeClock clock;
  StationMap3d map({}, &clock);
  auto identity = [](int, Time, const Pose2& p) { return p; };
  EXPECT_EQ(map.Points(identity, 0).status().code(), StatusCode::kNotFound);
  // The robot believes it is 0.2 m further forward than it is: its wall lands
  // at 3.2 m until the graph corrects it.
  ASSERT_TRUE(map.Add(0, WallKeyframe(0, Pose2(0, 0, 0))).ok());
  ASSERT_TRUE(map.Add(0, WallKeyframe(0, Pose2(0, 0, 0))).ok());  // A repeat: ignored.
  ASSERT_TRUE(map.Add(0, WallKeyframe(1, Pose2(0.5, 0.1, 0))).ok());
  auto shifted = [](int, Time, const Pose2& p) { return Pose2(p.x() + 0.2, p.y(), p.theta()); };
  Result<std::vector<mapping::ColorVoxelPoint>> points = map.Points(shifted, 0);
  ASSERT_TRUE(points.ok());
  ASSERT_GT(points->size(), 100u);
  EXPECT_NEAR(MeanWallError(*points, 3.2), 0.0, 0.003);
  EXPECT_EQ(map.Stats().keyframes, 2u);
  EXPECT_EQ(map.Stats().inserted, 2u);
  // Optimisation 1 says the poses were right, but the rebuild interval has
  // not passed: unchanged.
  points = map.Points(identity, 1);
  EXPECT_NEAR(MeanWallError(*points, 3.2), 0.0, 0.003);
  clock.now += std::chrono::seconds(11);
  points = map.Points(identity, 1);
  EXPECT_NEAR(MeanWallError(*points, 3.0), 0.0, 0.003);
  EXPECT_EQ(map.Stats().rebuilds, 2);
  EXPECT_EQ(map.Stats().built_for_optimization, 1);
  EXPECT_GT(map.Stats().frames_per_second, 0.0);
}

TEST(StationMap3dTest, CapsKeyframesAndPoints) {
  FakeClock clock;
  StationMap3dOptions options;
  options.max_keyframes = 2;
  options.max_points = 50;
  StationMap3d map(options, &clock);
  ASSERT_TRUE(map.Add(1, WallKeyframe(0, Pose2(0, 0, 0))).ok());
  ASSERT_TRUE(map.Add(1, WallKeyframe(1, Pose2(0, 0.5, 0))).ok());
  const Status refused = map.Add(1, WallKeyframe(2, Pose2(0, 1, 0)));
  EXPECT_EQ(refused.code(), StatusCode::kOutOfRange);
  EXPECT_NE(refused.message().find("maximum of 2"), std::string::npos);
  RgbdKeyframe bad = WallKeyframe(3, Pose2(0, 0, 0));
  bad.frame.rgb.pop_back();
  EXPECT_EQ(map.Add(1, bad).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(map.Stats().refused, 2u);
  Result<std::vector<mapping::ColorVoxelPoint>> points =
      map.Points([](int, Time, const Pose2& p) { return p; }, -1);
  ASSERT_TRUE(points.ok());
  EXPECT_EQ(points->size(), 50u);
}

}  // namespace
}  // namespace cartomatic::gcs
