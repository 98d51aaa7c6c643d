#include "shared/dds/rgbd_keyframe_conversions.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "shared/dds/topic_traits.h"
#include "shared/testing/matchers.h"

namespace cartomatic::dds {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

RgbdKeyframe MakeKeyframe(bool colour = true) {
  RgbdKeyframe k;
  k.seq = 7;
  k.pose = Pose2(1.5, -2.0, 0.3);
  k.camera_in_robot = CameraInRobot(0.08, 0.01, 0.45, 0.01, -0.02, 0.03);
  k.lidar_keyframe_seq = 41;
  RgbdFrame& f = k.frame;
  f.stamp = Time(std::chrono::microseconds(987654));
  f.intrinsics = CameraIntrinsics::FromFieldOfView(160, 120, 57.0 * std::numbers::pi / 180,
                                                   43.0 * std::numbers::pi / 180);
  f.depth_mm.resize(f.intrinsics.PixelCount());
  for (size_t i = 0; i < f.depth_mm.size(); ++i) {
    f.depth_mm[i] = i % 17 == 0 ? 0 : static_cast<uint16_t>(600 + (i * 7919) % 3000);
  }
  if (colour) {
    f.rgb.resize(3 * f.intrinsics.PixelCount());
    for (size_t i = 0; i < f.rgb.size(); ++i) f.rgb[i] = static_cast<uint8_t>(i / 480);
  }
  return k;
}

TEST(RgbdKeyframeConversionsTest, RoundTripIsExact) {
  for (bool colour : {true, false}) {
    const RgbdKeyframe k = MakeKeyframe(colour);
    Sample<cartomatic_msgs_RgbdKeyframe> s = ToMessage(3, k);
    // Smooth colour deflates; depth is stored exactly in either encoding.
    if (colour) {
      EXPECT_EQ(s->colour_encoding, cartomatic_msgs_RGBD_ENCODING_ZLIB);
    }
    EXPECT_LT(TopicTraits<cartomatic_msgs_RgbdKeyframe>::WireSize(s.get()),
              2 * k.frame.depth_mm.size() + k.frame.rgb.size() + 400);
    Result<RobotSample<RgbdKeyframe>> back = FromMessage(s.get(), MessageLimits{});
    ASSERT_THAT(back.status(), IsOk());
    EXPECT_EQ(back->robot_id, 3);
    const RgbdKeyframe& b = back->data;
    EXPECT_EQ(b.seq, 7u);
    EXPECT_EQ(b.lidar_keyframe_seq, 41u);
    EXPECT_NEAR(b.pose.x(), 1.5, 1e-12);
    EXPECT_NEAR(b.pose.theta(), 0.3, 1e-12);
    EXPECT_TRUE(b.camera_in_robot.isApprox(k.camera_in_robot, 1e-15));
    EXPECT_EQ(b.frame.stamp, k.frame.stamp);
    EXPECT_EQ(b.frame.intrinsics.fx, k.frame.intrinsics.fx);
    EXPECT_EQ(b.frame.depth_mm, k.frame.depth_mm);
    EXPECT_EQ(b.frame.rgb, k.frame.rgb);
    EXPECT_THAT(b.frame.Validate(), IsOk());
  }
}

TEST(RgbdKeyframeConversionsTest, MalformedSamplesNameTheField) {
  const RgbdKeyframe k = MakeKeyframe();
  {
    Sample<cartomatic_msgs_RgbdKeyframe> s = ToMessage(3, k);
    MessageLimits limits;
    limits.max_robots = 2;
    EXPECT_THAT(FromMessage(s.get(), limits).status(),
                StatusIs(StatusCode::kOutOfRange, HasSubstr("unknown robot id 3")));
  }
  {
    Sample<cartomatic_msgs_RgbdKeyframe> s = ToMessage(3, k);
    s->x = std::nan("");
    EXPECT_THAT(FromMessage(s.get(), {}).status(),
                StatusIs(StatusCode::kDataLoss, HasSubstr("robot 3 seq 7: pose x")));
  }
  {
    Sample<cartomatic_msgs_RgbdKeyframe> s = ToMessage(3, k);
    s->camera_in_robot[0] = 2.0;
    EXPECT_THAT(FromMessage(s.get(), {}).status(),
                StatusIs(StatusCode::kDataLoss, HasSubstr("not a rotation")));
  }
  {
    Sample<cartomatic_msgs_RgbdKeyframe> s = ToMessage(3, k);
    s->width = 1000;
    EXPECT_THAT(FromMessage(s.get(), {}).status(),
                StatusIs(StatusCode::kOutOfRange, HasSubstr("image 1000 x 120")));
  }
  {
    Sample<cartomatic_msgs_RgbdKeyframe> s = ToMessage(3, k);
    s->width = 80;  // The depth bytes no longer match the size.
    s->cx = 39.5;
    EXPECT_THAT(FromMessage(s.get(), {}).status(),
                StatusIs(StatusCode::kDataLoss, HasSubstr("depth zlib data inflates to")));
  }
  {
    Sample<cartomatic_msgs_RgbdKeyframe> s = ToMessage(3, k);
    s->depth._buffer[s->depth._length / 2] ^= 0x5a;
    s->depth._buffer[s->depth._length / 2 + 1] ^= 0xa5;
    EXPECT_THAT(FromMessage(s.get(), {}).status(),
                StatusIs(StatusCode::kDataLoss, HasSubstr("depth")));
  }
  {
    Sample<cartomatic_msgs_RgbdKeyframe> s = ToMessage(3, k);
    s->colour_encoding = 9;
    EXPECT_THAT(FromMessage(s.get(), {}).status(),
                StatusIs(StatusCode::kDataLoss, HasSubstr("unknown colour encoding 9")));
  }
  {
    Sample<cartomatic_msgs_RgbdKeyframe> s = ToMessage(3, k);
    s->depth_max = 0.1f;
    EXPECT_THAT(FromMessage(s.get(), {}).status(),
                StatusIs(StatusCode::kDataLoss, HasSubstr("depth range")));
  }
  {
    Sample<cartomatic_msgs_RgbdKeyframe> s = ToMessage(3, k);
    s->fx = -1.0;
    EXPECT_THAT(FromMessage(s.get(), {}).status(),
                StatusIs(StatusCode::kDataLoss, HasSubstr("focal")));
  }
}

}  // namespace
}  // namespace cartomatic::dds
