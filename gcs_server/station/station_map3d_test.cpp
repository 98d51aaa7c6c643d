#include "gcs_server/station/station_map3d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gcs_server/station/testing/wall_keyframe.h"

namespace cartomatic::gcs {
namespace {

class FakeClock final : public Clock {
 public:
  Time Now() const override { return now; }
  Time now = Time(std::chrono::seconds(1000));
};

using testing::WallKeyframe;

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
  ASSERT_TRUE(map.Add(0, WallKeyframe(0, Pose2(0, 0, 0))).value());
  ASSERT_FALSE(map.Add(0, WallKeyframe(0, Pose2(0, 0, 0))).value());  // A repeat: ignored.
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
  const Status refused = map.Add(1, WallKeyframe(2, Pose2(0, 1, 0))).status();
  EXPECT_EQ(refused.code(), StatusCode::kOutOfRange);
  EXPECT_NE(refused.message().find("maximum of 2"), std::string::npos);
  RgbdKeyframe bad = WallKeyframe(3, Pose2(0, 0, 0));
  bad.frame.rgb.pop_back();
  EXPECT_EQ(map.Add(1, bad).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(map.Stats().refused, 2u);
  Result<std::vector<mapping::ColorVoxelPoint>> points =
      map.Points([](int, Time, const Pose2& p) { return p; }, -1);
  ASSERT_TRUE(points.ok());
  EXPECT_EQ(points->size(), 50u);
}

}  // namespace
}  // namespace cartomatic::gcs
