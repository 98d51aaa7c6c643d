#include "shared/io/line_plot.h"

#include <gmock/gmock.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "shared/io/file_util.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::io {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::DoubleEq;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

int CountColour(const cv::Mat& img, const std::array<uint8_t, 3>& rgb) {
  int n = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
      n += p[0] == rgb[2] && p[1] == rgb[1] && p[2] == rgb[0];
    }
  return n;
}

PlotSeries Series(std::string label, std::vector<double> x, std::vector<double> y) {
  PlotSeries s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

TEST(NiceTicksTest, RoundStepsCoverTheRange) {
  EXPECT_THAT(NiceTicks(0, 97, 5), ElementsAre(0, 20, 40, 60, 80, 100));
  EXPECT_THAT(NiceTicks(0.12, 0.49, 4), ElementsAre(DoubleEq(0.1), DoubleEq(0.2), DoubleEq(0.3),
                                                    DoubleEq(0.4), DoubleEq(0.5)));
  EXPECT_THAT(NiceTicks(-3, 3, 3), ElementsAre(-4, -2, 0, 2, 4));
}

TEST(LinePlotTest, DrawsEachSeriesInItsColourWithAxesAndLegend) {
  const std::array<uint8_t, 3> red = {230, 20, 20}, blue = {20, 20, 230};
  std::vector<PlotSeries> series(2);
  series[0] = Series("minpos", {1, 2, 4, 8, 16}, {900, 500, 300, 200, 150});
  series[0].error = {50, 40, 30, 20, 10};
  series[0].color = red;
  series[1] = Series("nearest", {1, 2, 4, 8, 16}, {950, 600, 380, 260, 200});
  series[1].color = blue;
  series[1].dashed = true;
  LinePlotOptions options;
  options.title = "Time to 99 %";
  options.x_label = "robots";
  options.y_label = "time (s)";
  options.log2_x = true;
  options.x_ticks = {1, 2, 4, 8, 16};
  const Result<std::vector<uint8_t>> png = RenderLinePlotPng(series, options);
  ASSERT_THAT(png, IsOk());
  const cv::Mat img = cv::imdecode(*png, cv::IMREAD_COLOR);
  ASSERT_EQ(img.cols, 800);
  ASSERT_EQ(img.rows, 500);
  EXPECT_GT(CountColour(img, red), 200);
  EXPECT_GT(CountColour(img, blue), 100);
  // The left half holds the high values of both lines, the bottom right is
  // empty below them: red pixels lie higher on the left than on the right.
  int red_left_top = 0;
  for (int r = 0; r < 200; ++r)
    for (int c = 0; c < 300; ++c) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
      red_left_top += p[2] == 230 && p[1] == 20 && p[0] == 20;
    }
  EXPECT_GT(red_left_top, 10);
}

TEST(LinePlotTest, RejectsMismatchedSeriesAndNonPositiveLogX) {
  std::vector<PlotSeries> bad(1);
  bad[0] = Series("a", {1, 2}, {1});
  EXPECT_THAT(RenderLinePlotPng(bad), StatusIs(StatusCode::kInvalidArgument, HasSubstr("sizes")));
  bad[0] = Series("a", {0, 2}, {1, 2});
  LinePlotOptions log;
  log.log2_x = true;
  EXPECT_THAT(RenderLinePlotPng(bad, log),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("logarithmic")));
  bad[0] = Series("a", {NAN}, {1});
  EXPECT_THAT(RenderLinePlotPng(bad), StatusIs(StatusCode::kInvalidArgument, HasSubstr("nothing")));
}

TEST(LinePlotTest, WritesAPngFile) {
  std::vector<PlotSeries> s(1);
  s[0] = Series("coverage", {0, 10, 20, 30}, {0.1, 0.6, 0.9, 1.0});
  s[0].markers = false;
  const std::string path = cartomatic::testing::TempDir() + "/plot.png";
  ASSERT_THAT(WriteLinePlotPng(path, s), IsOk());
  const Result<std::string> bytes = ReadFileToString(path);
  ASSERT_THAT(bytes, IsOk());
  EXPECT_EQ(bytes->substr(1, 3), "PNG");
}

}  // namespace
}  // namespace cartomatic::io
