#include "shared/dds/rgbd_conversions.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "shared/testing/matchers.h"

namespace cartomatic::dds {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

RgbdFrame Frame(int w, int h) {
  RgbdFrame f;
  f.stamp = FromMicros(123456);
  f.intrinsics = CameraIntrinsics::FromFieldOfView(w, h, 57.0 * std::numbers::pi / 180.0,
                                                   43.0 * std::numbers::pi / 180.0);
  f.depth_mm.resize(f.intrinsics.PixelCount());
  f.rgb.resize(3 * f.intrinsics.PixelCount());
  for (size_t i = 0; i < f.depth_mm.size(); ++i) {
    f.depth_mm[i] = static_cast<uint16_t>(i % 7 == 0 ? 0 : 500 + (i * 37) % 4000);
  }
  for (size_t i = 0; i < f.rgb.size(); ++i) f.rgb[i] = static_cast<uint8_t>(i * 13);
  return f;
}

TEST(RgbdConversionsTest, RoundTripRawAndZlib) {
  const RgbdFrame f = Frame(160, 120);
  for (const DepthEncoding e : {DepthEncoding::kRaw, DepthEncoding::kZlib}) {
    const Sample<cartomatic_msgs_RgbdImage> m = ToMessage(4, f, e);
    Result<RobotSample<RgbdFrame>> back = FromMessage(m.get(), MessageLimits{});
    ASSERT_THAT(back.status(), IsOk());
    EXPECT_EQ(back->robot_id, 4);
    EXPECT_EQ(back->data.stamp, f.stamp);
    EXPECT_EQ(back->data.depth_mm, f.depth_mm);
    EXPECT_EQ(back->data.rgb, f.rgb);
    EXPECT_DOUBLE_EQ(back->data.intrinsics.fx, f.intrinsics.fx);
    EXPECT_EQ(back->data.intrinsics.width, 160);
  }
  // Smooth depth deflates.
  RgbdFrame smooth = Frame(160, 120);
  for (size_t i = 0; i < smooth.depth_mm.size(); ++i) smooth.depth_mm[i] = 2000 + i / 160;
  const Sample<cartomatic_msgs_RgbdImage> z = ToMessage(0, smooth);
  EXPECT_EQ(z->depth_encoding, cartomatic_msgs_DEPTH_ENCODING_ZLIB);
  EXPECT_LT(z->depth._length, 2u * 160u * 120u / 4u);
  EXPECT_GT(TopicTraits<cartomatic_msgs_RgbdImage>::WireSize(z.get()),
            z->depth._length + z->rgb._length);
}

TEST(RgbdConversionsTest, MalformedSamplesAreRefusedNamingTheField) {
  const RgbdFrame f = Frame(80, 60);
  {
    Sample<cartomatic_msgs_RgbdImage> m = ToMessage(1, f, DepthEncoding::kRaw);
    m->depth._length -= 2;
    EXPECT_THAT(FromMessage(m.get(), {}).status(),
                StatusIs(StatusCode::kDataLoss, HasSubstr("RgbdImage robot 1: 9598 depth bytes")));
  }
  {
    Sample<cartomatic_msgs_RgbdImage> m = ToMessage(1, f, DepthEncoding::kZlib);
    ASSERT_EQ(m->depth_encoding, cartomatic_msgs_DEPTH_ENCODING_ZLIB);
    m->depth._length /= 2;
    EXPECT_THAT(FromMessage(m.get(), {}).status(),
                StatusIs(StatusCode::kDataLoss, HasSubstr("zlib depth")));
  }
  {
    Sample<cartomatic_msgs_RgbdImage> m = ToMessage(1, f);
    m->rgb._length = 10;
    EXPECT_THAT(FromMessage(m.get(), {}).status(),
                StatusIs(StatusCode::kDataLoss, HasSubstr("10 colour bytes")));
  }
  {
    Sample<cartomatic_msgs_RgbdImage> m = ToMessage(1, f);
    m->width = 2000;
    EXPECT_THAT(FromMessage(m.get(), {}).status(),
                StatusIs(StatusCode::kOutOfRange, HasSubstr("size 2000 x 60")));
  }
  {
    Sample<cartomatic_msgs_RgbdImage> m = ToMessage(1, f);
    m->fx = -1.0;
    EXPECT_THAT(FromMessage(m.get(), {}).status(),
                StatusIs(StatusCode::kOutOfRange, HasSubstr("focal lengths")));
  }
  {
    Sample<cartomatic_msgs_RgbdImage> m = ToMessage(1, f);
    m->depth_encoding = 9;
    EXPECT_THAT(FromMessage(m.get(), {}).status(),
                StatusIs(StatusCode::kDataLoss, HasSubstr("unknown depth_encoding 9")));
  }
  {
    Sample<cartomatic_msgs_RgbdImage> m = ToMessage(7, f);
    MessageLimits limits;
    limits.max_robots = 3;
    EXPECT_THAT(FromMessage(m.get(), limits).status(),
                StatusIs(StatusCode::kOutOfRange, HasSubstr("robot_id")));
  }
}

}  // namespace
}  // namespace cartomatic::dds
