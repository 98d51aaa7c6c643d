#include "shared/io/image_codec.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

namespace cartomatic::io {
namespace {

std::string Encode(const cv::Mat& image) {
  std::vector<uchar> bytes;
  EXPECT_TRUE(cv::imencode(".png", image, bytes));
  return std::string(bytes.begin(), bytes.end());
}

// Every sample of a decoded image against OpenCV's decoding (BGR order there).
void ExpectSameAsOpenCv(const DecodedImage& image, const cv::Mat& reference) {
  ASSERT_EQ(image.width, reference.cols);
  ASSERT_EQ(image.height, reference.rows);
  ASSERT_EQ(image.channels, reference.channels());
  ASSERT_EQ(image.bit_depth, reference.depth() == CV_16U ? 16 : 8);
  const int c = image.channels;
  int differ = 0;
  for (int r = 0; r < image.height; ++r) {
    for (int i = 0; i < image.width; ++i) {
      for (int k = 0; k < c; ++k) {
        // OpenCV's colour order is B, G, R(, A); ours R, G, B(, A).
        const int ck = c >= 3 && k < 3 ? 2 - k : k;
        const int want = reference.depth() == CV_16U ? reference.ptr<uint16_t>(r)[i * c + ck]
                                                     : reference.ptr<uint8_t>(r)[i * c + ck];
        differ += image.row(r)[i * c + k] != want;
      }
    }
  }
  EXPECT_EQ(differ, 0);
}

cv::Mat Pattern(int type, int rows, int cols) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(17);
  rng.fill(m, cv::RNG::UNIFORM, 0, m.depth() == CV_16U ? 65536 : 256);
  return m;
}

TEST(ImageCodecTest, DecodesOpenCvPngsOfEveryLayout) {
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3}) {
    SCOPED_TRACE(type);
    const cv::Mat m = Pattern(type, 37, 53);
    const Result<DecodedImage> image = DecodeImage(Encode(m), "m.png");
    ASSERT_TRUE(image.ok()) << image.status().ToString();
    ExpectSameAsOpenCv(*image, m);
  }
}

TEST(ImageCodecTest, EncodesWhatOpenCvDecodes) {
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4}) {
    SCOPED_TRACE(type);
    const cv::Mat m = Pattern(type, 29, 31);
    // From BGR(A) memory, as the renderers hand it over.
    const Result<std::string> png =
        EncodePng8(m.cols, m.rows, m.channels(), m.data, m.step[0], PixelOrder::kBgr);
    ASSERT_TRUE(png.ok()) << png.status().ToString();
    const std::vector<uchar> bytes(png->begin(), png->end());
    const cv::Mat back = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), m.type());
    EXPECT_EQ(cv::norm(back, m, cv::NORM_INF), 0.0);
    // And through our decoder, in R, G, B order.
    const Result<DecodedImage> image = DecodeImage(*png, "p.png");
    ASSERT_TRUE(image.ok()) << image.status().ToString();
    ExpectSameAsOpenCv(*image, m);
  }
}

TEST(ImageCodecTest, ReadsBinaryNetpbm) {
  const char samples[] = "\x00\x10\x20\x30\x40\xff";
  const std::string pgm = "P5\n# comment\n3 2\n255\n" + std::string(samples, 6);
  const Result<DecodedImage> gray = DecodeImage(pgm, "a.pgm");
  ASSERT_TRUE(gray.ok()) << gray.status().ToString();
  EXPECT_EQ(gray->width, 3);
  EXPECT_EQ(gray->height, 2);
  EXPECT_EQ(gray->channels, 1);
  EXPECT_EQ(gray->samples, (std::vector<uint16_t>{0, 16, 32, 48, 64, 255}));

  const std::string wide = std::string("P5 1 1 65535\n") + "\x12\x34";
  const Result<DecodedImage> sixteen = DecodeImage(wide, "b.pgm");
  ASSERT_TRUE(sixteen.ok()) << sixteen.status().ToString();
  EXPECT_EQ(sixteen->bit_depth, 16);
  EXPECT_EQ(sixteen->samples[0], 0x1234);

  const Result<DecodedImage> rgb = DecodeImage(std::string("P6 1 1 255\n") + "\x01\x02\x03", "c");
  ASSERT_TRUE(rgb.ok()) << rgb.status().ToString();
  EXPECT_EQ(rgb->samples, (std::vector<uint16_t>{1, 2, 3}));
}

TEST(ImageCodecTest, NamesWhatIsWrong) {
  const std::string png = Encode(Pattern(CV_8UC1, 20, 20));
  const Status truncated = DecodeImage(png.substr(0, png.size() / 2), "t.png").status();
  EXPECT_EQ(truncated.code(), StatusCode::kDataLoss);
  EXPECT_NE(truncated.message().find("t.png"), std::string::npos);

  EXPECT_EQ(DecodeImage("GIF89a....", "g.gif").status().code(), StatusCode::kDataLoss);
  EXPECT_NE(DecodeImage("GIF89a", "g.gif").status().message().find("unsupported image format"),
            std::string::npos);
  EXPECT_NE(DecodeImage("P2 1 1 255 0", "a.pgm").status().message().find("P2"), std::string::npos);
  EXPECT_NE(DecodeImage("P5 2 2 255\n\x01", "s.pgm").status().message().find("truncated"),
            std::string::npos);
  EXPECT_EQ(DecodeImage("P5 2 x 255\n", "h.pgm").status().code(), StatusCode::kDataLoss);

  DecodeLimits small;
  small.max_pixels = 100;
  const Status big = DecodeImage(png, "big.png", small).status();
  EXPECT_EQ(big.code(), StatusCode::kOutOfRange);
  EXPECT_NE(big.message().find("20x20"), std::string::npos);

  const uint8_t pixel[3] = {1, 2, 3};
  EXPECT_EQ(EncodePng8(0, 1, 1, pixel, 1).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodePng8(1, 1, 2, pixel, 2).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodePng8(3, 1, 1, pixel, 2).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace cartomatic::io
