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

uint64_t Hits(const std::vector<mapping::ColorVoxelPoint>& points) {
  uint64_t hits = 0;
  for (const auto& p : points) hits += p.hits;
  return hits;
}

// The end-of-run flush (robot/node/rgbd_journal.h): a keyframe's
// full-resolution copy replaces its decimated one and the map is rebuilt
// from it; a copy over the byte budget is refused with the decimated one kept.
TEST(StationMap3dTest, FullResolutionCopiesReplaceTheDecimatedKeyframes) {
  FakeClock clock;
  StationMap3dOptions options;
  options.max_full_resolution_bytes = 320 * 240 * 5;  // One 320 x 240 copy.
  StationMap3d map(options, &clock);
  auto identity = [](int, Time, const Pose2& p) { return p; };
  const Pose2 a(0, 0, 0), b(0.5, 0.1, 0.05);
  ASSERT_TRUE(map.Add(0, WallKeyframe(0, a)).value());
  ASSERT_TRUE(map.Add(0, WallKeyframe(1, b)).value());
  Result<std::vector<mapping::ColorVoxelPoint>> decimated = map.Points(identity, -1);
  ASSERT_TRUE(decimated.ok());
  const uint64_t decimated_hits = Hits(*decimated);
  ASSERT_GT(decimated_hits, 1000u);

  EXPECT_TRUE(map.Add(0, WallKeyframe(0, a, 3.0, -1.0, 320)).value());  // 16x the pixels.
  EXPECT_FALSE(map.Add(0, WallKeyframe(0, a, 3.0, -1.0, 80)).value());  // A repeat again.
  Result<bool> over = map.Add(0, WallKeyframe(1, b, 3.0, -1.0, 320));
  EXPECT_EQ(over.status().code(), StatusCode::kOutOfRange);
  EXPECT_NE(over.status().message().find("full-resolution"), std::string::npos);
  EXPECT_EQ(map.Stats().full_resolution, 1u);
  EXPECT_EQ(map.Stats().full_resolution_refused, 1u);
  EXPECT_EQ(map.Stats().keyframes, 2u);

  // The final map (poses final: -1) is rebuilt from the copy and keyframe 1.
  Result<std::vector<mapping::ColorVoxelPoint>> full = map.Points(identity, -1);
  ASSERT_TRUE(full.ok());
  EXPECT_EQ(map.Stats().rebuilds, 1);
  EXPECT_GT(Hits(*full), 6 * decimated_hits);  // 16 + 1 against 1 + 1 frames' points.
  EXPECT_NEAR(MeanWallError(*full, 3.0), 0.0, 0.003);
  // Nothing new: no second rebuild.
  clock.now += std::chrono::seconds(11);
  ASSERT_TRUE(map.Points(identity, -1).ok());
  EXPECT_EQ(map.Stats().rebuilds, 1);
}

}  // namespace
}  // namespace cartomatic::gcs
