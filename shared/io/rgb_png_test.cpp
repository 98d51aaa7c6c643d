#include "shared/io/rgb_png.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

namespace cartomatic::io {
namespace {

TEST(RgbPngTest, RoundTripsThroughTheDecoder) {
  RgbThumbnail t;
  t.width = 5;
  t.height = 3;
  for (int i = 0; i < 15; ++i) {
    t.rgb.insert(t.rgb.end(), {static_cast<uint8_t>(10 * i), 200, static_cast<uint8_t>(255 - i)});
  }
  Result<std::string> png = EncodeRgbPng(t);
  ASSERT_TRUE(png.ok()) << png.status().ToString();
  const std::vector<uchar> bytes(png->begin(), png->end());
  const cv::Mat bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  ASSERT_EQ(bgr.cols, 5);
  ASSERT_EQ(bgr.rows, 3);
  const cv::Vec3b p = bgr.at<cv::Vec3b>(1, 2);  // Pixel 7.
  EXPECT_EQ(p[2], 70);                          // Red.
  EXPECT_EQ(p[1], 200);
  EXPECT_EQ(p[0], 248);
}

TEST(RgbPngTest, RefusesMalformedImages) {
  EXPECT_EQ(EncodeRgbPng(RgbThumbnail{}).status().code(), StatusCode::kInvalidArgument);
  RgbThumbnail t;
  t.width = 2;
  t.height = 2;
  t.rgb.assign(11, 0);
  const Status s = EncodeRgbPng(t).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("11 bytes"), std::string::npos);
}

}  // namespace
}  // namespace cartomatic::io
