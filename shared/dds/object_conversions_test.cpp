#include "shared/dds/object_conversions.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "shared/dds/topic_traits.h"
#include "shared/testing/matchers.h"

namespace cartomatic::dds {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

ObjectDetection MakeDetection(int crop_side) {
  ObjectDetection d;
  d.seq = 12;
  d.stamp = Time(std::chrono::microseconds(4567890));
  d.robot_pose = Pose2(3.25, -1.5, 0.7);
  d.lidar_keyframe_seq = 88;
  d.footprint_centre = Eigen::Vector2d(1.75, 0.25);
  d.footprint_half = Eigen::Vector2d(0.25, 0.2);
  d.footprint_yaw = 0.4;
  d.height = 0.75;
  d.position_sigma = 0.03;
  d.class_probabilities = {0.05F, 0.1F, 0.6F, 0.05F, 0.1F, 0.1F};
  d.objectness = 0.9F;
  d.num_points = 812;
  d.mean_rgb = {200, 120, 40};
  d.truncated = true;
  d.top_hidden = true;
  if (crop_side > 0) {
    d.crop.width = crop_side;
    d.crop.height = crop_side - 8;
    d.crop.rgb.resize(static_cast<size_t>(d.crop.width * d.crop.height * 3));
    for (size_t i = 0; i < d.crop.rgb.size(); ++i) d.crop.rgb[i] = static_cast<uint8_t>(i / 97);
  }
  return d;
}

TEST(ObjectConversionsTest, RoundTripKeepsEveryField) {
  for (int side : {0, 48}) {
    const ObjectDetection d = MakeDetection(side);
    Sample<cartomatic_msgs_ObjectDetection> s = ToMessage(4, d);
    Result<RobotSample<ObjectDetection>> back = FromMessage(s.get(), MessageLimits{});
    ASSERT_THAT(back.status(), IsOk());
    EXPECT_EQ(back->robot_id, 4);
    const ObjectDetection& b = back->data;
    EXPECT_EQ(b.seq, 12u);
    EXPECT_EQ(b.stamp, d.stamp);
    EXPECT_NEAR(b.robot_pose.x(), 3.25, 1e-12);
    EXPECT_NEAR(b.robot_pose.theta(), 0.7, 1e-12);
    EXPECT_EQ(b.lidar_keyframe_seq, 88u);
    // Geometry travels as float: micrometres.
    EXPECT_NEAR((b.footprint_centre - d.footprint_centre).norm(), 0.0, 1e-6);
    EXPECT_NEAR((b.footprint_half - d.footprint_half).norm(), 0.0, 1e-6);
    EXPECT_NEAR(b.footprint_yaw, 0.4, 1e-6);
    EXPECT_NEAR(b.height, 0.75, 1e-6);
    EXPECT_NEAR(b.position_sigma, 0.03, 1e-6);
    EXPECT_EQ(b.class_probabilities, d.class_probabilities);
    EXPECT_EQ(b.best_class(), 2);
    EXPECT_FLOAT_EQ(b.objectness, 0.9F);
    EXPECT_EQ(b.num_points, 812);
    EXPECT_EQ(b.mean_rgb, d.mean_rgb);
    EXPECT_TRUE(b.truncated);
    EXPECT_TRUE(b.top_hidden);
    EXPECT_EQ(b.crop.width, d.crop.width);
    EXPECT_EQ(b.crop.height, d.crop.height);
    EXPECT_EQ(b.crop.rgb, d.crop.rgb);
    if (side > 0) {
      // Smooth colour deflates; the sample stays well inside the budget.
      EXPECT_EQ(s->crop_encoding, cartomatic_msgs_RGBD_ENCODING_ZLIB);
      EXPECT_LT(TopicTraits<cartomatic_msgs_ObjectDetection>::WireSize(s.get()), 1500u);
    } else {
      EXPECT_EQ(s->crop_encoding, cartomatic_msgs_RGBD_ENCODING_NONE);
      // Detections, not images: the bare detection is small.
      EXPECT_LT(TopicTraits<cartomatic_msgs_ObjectDetection>::WireSize(s.get()), 160u);
    }
  }
}

TEST(ObjectConversionsTest, NoisyCropTravelsRaw) {
  ObjectDetection d = MakeDetection(40);
  uint32_t x = 12345;
  for (uint8_t& v : d.crop.rgb) {
    x = x * 1664525u + 1013904223u;
    v = static_cast<uint8_t>(x >> 24);
  }
  Sample<cartomatic_msgs_ObjectDetection> s = ToMessage(0, d);
  EXPECT_EQ(s->crop_encoding, cartomatic_msgs_RGBD_ENCODING_RAW);
  Result<RobotSample<ObjectDetection>> back = FromMessage(s.get(), MessageLimits{});
  ASSERT_THAT(back.status(), IsOk());
  EXPECT_EQ(back->data.crop.rgb, d.crop.rgb);
}

TEST(ObjectConversionsTest, OversizedCropIsNotSent) {
  ObjectDetection d = MakeDetection(0);
  d.crop.width = 64;
  d.crop.height = 64;
  d.crop.rgb.assign(64 * 64 * 3, 7);
  Sample<cartomatic_msgs_ObjectDetection> s = ToMessage(0, d);
  EXPECT_EQ(s->crop_encoding, cartomatic_msgs_RGBD_ENCODING_NONE);
  EXPECT_EQ(s->crop._length, 0u);
}

// Each corruption of a valid sample is refused with an error naming the field.
TEST(ObjectConversionsTest, BadSamplesAreRefusedNamingTheField) {
  struct Case {
    const char* what;
    void (*corrupt)(cartomatic_msgs_ObjectDetection*);
    const char* message;
  };
  static const float nan_f = std::numeric_limits<float>::quiet_NaN();
  const Case cases[] = {
      {"robot", [](cartomatic_msgs_ObjectDetection* m) { m->robot_id = -1; }, "unknown robot"},
      {"pose", [](cartomatic_msgs_ObjectDetection* m) { m->x = 1e9; }, "pose x"},
      {"centre nan", [](cartomatic_msgs_ObjectDetection* m) { m->centre_y = nan_f; }, "centre_y"},
      {"centre far", [](cartomatic_msgs_ObjectDetection* m) { m->centre_x = 50.0F; }, "centre_x"},
      {"half", [](cartomatic_msgs_ObjectDetection* m) { m->half_x = -0.1F; }, "half_x"},
      {"height", [](cartomatic_msgs_ObjectDetection* m) { m->height = 9.0F; }, "height"},
      {"sigma", [](cartomatic_msgs_ObjectDetection* m) { m->position_sigma = -1.0F; },
       "position_sigma"},
      {"objectness", [](cartomatic_msgs_ObjectDetection* m) { m->objectness = 1.5F; },
       "objectness"},
      {"points", [](cartomatic_msgs_ObjectDetection* m) { m->num_points = -3; }, "num_points"},
      {"classes", [](cartomatic_msgs_ObjectDetection* m) { m->class_probabilities._length = 5; },
       "class_probabilities has 5"},
      {"probability",
       [](cartomatic_msgs_ObjectDetection* m) { m->class_probabilities._buffer[1] = nan_f; },
       "class_probabilities[1]"},
      {"sum", [](cartomatic_msgs_ObjectDetection* m) { m->class_probabilities._buffer[0] = 0.9F; },
       "sum to"},
      {"crop size", [](cartomatic_msgs_ObjectDetection* m) { m->crop_width = 49; }, "crop 49"},
      {"crop encoding", [](cartomatic_msgs_ObjectDetection* m) { m->crop_encoding = 9; },
       "unknown crop encoding"},
      {"crop none",
       [](cartomatic_msgs_ObjectDetection* m) {
         m->crop_encoding = cartomatic_msgs_RGBD_ENCODING_NONE;
       },
       "crop_encoding NONE"},
      {"crop zlib", [](cartomatic_msgs_ObjectDetection* m) { m->crop._buffer[5] ^= 0xff; },
       "crop zlib"},
      {"crop raw",
       [](cartomatic_msgs_ObjectDetection* m) {
         m->crop_encoding = cartomatic_msgs_RGBD_ENCODING_RAW;
       },
       "raw bytes"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    Sample<cartomatic_msgs_ObjectDetection> s = ToMessage(2, MakeDetection(48));
    ASSERT_EQ(s->crop_encoding, cartomatic_msgs_RGBD_ENCODING_ZLIB);
    c.corrupt(&s.get());
    Result<RobotSample<ObjectDetection>> back = FromMessage(s.get(), MessageLimits{});
    ASSERT_FALSE(back.ok());
    EXPECT_THAT(back.status().message(), HasSubstr(c.message));
    if (std::string(c.what) != "robot") {
      EXPECT_THAT(back.status().message(), HasSubstr("ObjectDetection robot 2 seq 12"));
    }
  }
  MessageLimits limits;
  limits.max_robots = 2;
  Sample<cartomatic_msgs_ObjectDetection> s = ToMessage(2, MakeDetection(0));
  EXPECT_THAT(FromMessage(s.get(), limits).status(),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("unknown robot id 2")));
}

}  // namespace
}  // namespace cartomatic::dds
