#include "robot/node/rgbd_keyframer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace cartomatic::node {
namespace {

Time At(double s) { return Time(FromSeconds(s)); }

RgbdFrame Frame(double stamp, int w = 64, int h = 48, uint16_t depth = 2000) {
  RgbdFrame f;
  f.stamp = At(stamp);
  f.intrinsics = CameraIntrinsics::FromFieldOfView(w, h, 57.0 * std::numbers::pi / 180,
                                                   43.0 * std::numbers::pi / 180);
  f.depth_mm.assign(f.intrinsics.PixelCount(), depth);
  f.rgb.assign(3 * f.intrinsics.PixelCount(), 100);
  return f;
}

TEST(DecimateRgbdFrameTest, KeepsGeometryAndEdges) {
  RgbdFrame f = Frame(1.0, 640, 480, 1000);
  // Left half near (1 m), right half far (3 m): decimation must not blend.
  for (int v = 0; v < 480; ++v) {
    for (int u = 320; u < 640; ++u) f.depth_mm[static_cast<size_t>(v) * 640 + u] = 3000;
  }
  f.depth_mm[0] = 0;  // A hole in the first block: a neighbour fills it.
  const RgbdFrame d = DecimateRgbdFrame(f, 4);
  ASSERT_TRUE(d.Validate().ok());
  EXPECT_EQ(d.intrinsics.width, 160);
  EXPECT_EQ(d.intrinsics.height, 120);
  for (uint16_t z : d.depth_mm) EXPECT_TRUE(z == 1000 || z == 3000) << z;
  EXPECT_EQ(d.depth_mm[0], 1000);
  // The same ray: pixel centre (u + 0.5) * 4 - 0.5 of the full image.
  const Eigen::Vector3d a = d.intrinsics.Ray(10, 20);
  const Eigen::Vector3d b = f.intrinsics.Ray(10 * 4 + 1.5, 20 * 4 + 1.5);
  EXPECT_NEAR((a - b).norm(), 0.0, 1e-12);
  EXPECT_EQ(d.rgb[0], 100);
}

TEST(RgbdKeyframerTest, SelectsOnMotionWithTheRateCap) {
  RgbdKeyframerOptions o;
  o.max_width = 16;  // The 64-pixel test frames are sent at a quarter.
  o.min_translation = 0.3;
  o.min_period = 1.0;
  RgbdKeyframer k(o);
  const Eigen::Isometry3d mount = NominalCameraInRobot();
  // 0.5 m/s along x; scans at 40 Hz, frames at 30 Hz, for 10 s.
  int frame = 0;
  for (int scan = 0; scan <= 400; ++scan) {
    const double t = scan / 40.0;
    while (frame / 30.0 <= t) {
      ASSERT_TRUE(k.OnFrame(Frame(frame / 30.0)).ok());
      ++frame;
    }
    k.OnPose(At(t), Pose2(0.5 * t, 0, 0), static_cast<uint32_t>(scan / 10), mount);
  }
  const std::vector<RgbdKeyframe> keys = k.Take();
  // 5 m at 0.3 m spacing would be 16; the 1 s cap allows one per second.
  ASSERT_GE(keys.size(), 9u);
  ASSERT_LE(keys.size(), 11u);
  for (size_t i = 0; i < keys.size(); ++i) {
    EXPECT_EQ(keys[i].seq, i);
    EXPECT_EQ(keys[i].frame.intrinsics.width, 16);  // Decimated by 4.
    // Interpolated pose at the frame's stamp: exact on this straight drive.
    EXPECT_NEAR(keys[i].pose.x(), 0.5 * ToSeconds(keys[i].frame.stamp), 1e-9);
    if (i > 0) {
      EXPECT_GE(ToSeconds(keys[i].frame.stamp) - ToSeconds(keys[i - 1].frame.stamp), 1.0 - 1e-9);
    }
  }
  EXPECT_TRUE(k.Take().empty());
  ASSERT_TRUE(k.TakeFullResolution().has_value());
  EXPECT_FALSE(k.TakeFullResolution().has_value());
}

TEST(RgbdKeyframerTest, StandingStillOrTurningFastGivesNoNewKeyframes) {
  RgbdKeyframerOptions o;
  o.fast_turn_rotation = 0.0;  // The rule without keyframes on fast turns.
  RgbdKeyframer k(o);
  const Eigen::Isometry3d mount = NominalCameraInRobot();
  for (int i = 0; i <= 200; ++i) {  // 5 s standing.
    const double t = i / 40.0;
    ASSERT_TRUE(k.OnFrame(Frame(t - 0.01)).ok());
    k.OnPose(At(t), Pose2(1, 1, 0), 0, mount);
  }
  EXPECT_EQ(k.Take().size(), 1u);     // The first view only.
  for (int i = 201; i <= 400; ++i) {  // Turning at 1.5 rad/s: too fast.
    const double t = i / 40.0;
    ASSERT_TRUE(k.OnFrame(Frame(t - 0.01)).ok());
    k.OnPose(At(t), Pose2(1, 1, NormalizeAngle(1.5 * (t - 5.0))), 0, mount);
  }
  EXPECT_TRUE(k.Take().empty());
  EXPECT_GT(k.stats().too_fast, 100u);
}

// rgbd5: a robot turning in place faster than max_turn_rate still leaves a
// keyframe each time the view turned by fast_turn_rotation, within the rate
// cap; a slow turn below it is the ordinary rule's.
TEST(RgbdKeyframerTest, FastTurnsInPlaceKeepAKeyframePerNewView) {
  RgbdKeyframer k({});
  const Eigen::Isometry3d mount = NominalCameraInRobot();
  ASSERT_TRUE(k.OnFrame(Frame(-0.01)).ok());
  k.OnPose(At(-0.01), Pose2(1, 1, 0), 0, mount);
  k.OnPose(At(0.0), Pose2(1, 1, 0), 0, mount);
  const std::vector<RgbdKeyframe> first = k.Take();
  ASSERT_EQ(first.size(), 1u);       // The first view, standing still:
  EXPECT_FALSE(first[0].fast_turn);  // the object detector sees it.
  for (int i = 1; i <= 200; ++i) {   // 5 s turning at 1.5 rad/s; frames at 30 Hz.
    const double t = i / 40.0;
    ASSERT_TRUE(k.OnFrame(Frame(t - 0.01)).ok());
    k.OnPose(At(t), Pose2(1, 1, NormalizeAngle(1.5 * t)), 0, mount);
  }
  const std::vector<RgbdKeyframe> keys = k.Take();
  // 7.5 rad turned: one keyframe a second (the cap), each ≥ 0.5 rad on.
  ASSERT_GE(keys.size(), 4u);
  ASSERT_LE(keys.size(), 5u);
  EXPECT_EQ(k.stats().fast_turn, keys.size());
  // Marked, so that the object detector skips them (robot_node_rgbd.cpp).
  for (const RgbdKeyframe& key : keys) EXPECT_TRUE(key.fast_turn) << key.seq;
  for (size_t i = 1; i < keys.size(); ++i) {
    EXPECT_GE(ToSeconds(keys[i].frame.stamp) - ToSeconds(keys[i - 1].frame.stamp), 1.0 - 1e-9);
    EXPECT_GE(std::abs(NormalizeAngle(keys[i].pose.theta() - keys[i - 1].pose.theta())), 0.5);
  }
  EXPECT_GT(k.stats().too_fast, 100u);  // The frames between them are still skipped.
  RgbdKeyframerOptions bad;
  bad.fast_turn_rotation = -0.1;
  EXPECT_NE(ValidateRgbdKeyframerOptions(bad).message().find("fast_turn_rotation"),
            std::string::npos);
}

TEST(RgbdKeyframerTest, BadInputIsRefused) {
  RgbdKeyframerOptions o;
  o.max_width = 0;
  EXPECT_NE(ValidateRgbdKeyframerOptions(o).message().find("max_width"), std::string::npos);
  RgbdKeyframer k({});
  RgbdFrame f = Frame(1.0);
  f.depth_mm.pop_back();
  EXPECT_EQ(k.OnFrame(f).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(k.OnFrame(Frame(1.0, 640, 2)).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(k.stats().refused, 2u);
}

}  // namespace
}  // namespace cartomatic::node
