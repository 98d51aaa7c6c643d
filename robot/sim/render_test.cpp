#include "robot/sim/render.h"

#include <gtest/gtest.h>

#include "robot/sim/floor_plan_image.h"
#include "robot/sim/test_worlds.h"

namespace cartomatic::sim {
namespace {

TEST(RenderTest, FloorPlanColoursPathsAndRobots) {
  Grid2D<uint8_t> grid = testing::BoxRoom(4.0, 2.0, 0.05);
  grid.at(30, 30) = 255;
  const World world(std::move(grid));
  const std::vector<std::vector<Pose2>> paths = {{Pose2(0.525, 0.525, 0), Pose2(3.525, 0.525, 0)}};
  const std::vector<Pose2> finals = {Pose2(3.0, 1.5, 0.0)};
  const cv::Mat image = RenderWorld(world, paths, finals);
  ASSERT_EQ(image.type(), CV_8UC3);
  ASSERT_EQ(image.cols, world.limits().width());
  ASSERT_EQ(image.rows, world.limits().height());
  const auto at = [&](const Eigen::Vector2d& p) {
    const CellIndex c = world.limits().WorldToCell(p);
    return image.at<cv::Vec3b>(image.rows - 1 - c.y(), c.x());
  };
  EXPECT_EQ(at(Eigen::Vector2d(0.01, 1.0)), cv::Vec3b(0, 0, 0));       // Wall.
  EXPECT_EQ(at(Eigen::Vector2d(1.0, 1.5)), cv::Vec3b(255, 255, 255));  // Free.
  const cv::Vec3b unknown = image.at<cv::Vec3b>(image.rows - 1 - 30, 30);
  EXPECT_EQ(unknown, cv::Vec3b(160, 160, 160));
  const cv::Scalar c0 = RobotColour(0);
  const cv::Vec3b colour(c0[0], c0[1], c0[2]);
  EXPECT_EQ(at(Eigen::Vector2d(2.0, 0.525)), colour);  // On the path.
  EXPECT_EQ(at(Eigen::Vector2d(2.95, 1.55)), colour);  // Inside the final square.
}

TEST(RenderTest, UpscalesAndColoursAreDistinct) {
  const World world(testing::BoxRoom(2.0, 1.0, 0.05));
  const cv::Mat image = RenderWorld(world, {}, {}, RenderOptions{.pixels_per_cell = 3});
  EXPECT_EQ(image.cols, 3 * world.limits().width());
  for (int a = 0; a < 10; ++a) {
    for (int b = a + 1; b < 10; ++b) EXPECT_NE(RobotColour(a), RobotColour(b));
  }
}

TEST(FloorPlanImageTest, MapServerThresholdsAndRowFlip) {
  cv::Mat image(2, 3, CV_8UC1);
  image.at<uint8_t>(0, 0) = 0;    // Top-left: black = wall, at the largest y.
  image.at<uint8_t>(0, 1) = 255;  // White = free.
  image.at<uint8_t>(0, 2) = 128;  // Grey = unknown.
  image.at<uint8_t>(1, 0) = 254;
  image.at<uint8_t>(1, 1) = 60;   // p = 0.76 > 0.65: wall.
  image.at<uint8_t>(1, 2) = 210;  // p = 0.18 < 0.196: free.
  const Grid2D<uint8_t> grid = OccupancyFromImage(image, 0.05, Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(grid.limits().origin(), Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(grid.at(0, 1), 100);
  EXPECT_EQ(grid.at(1, 1), 0);
  EXPECT_EQ(grid.at(2, 1), 255);
  EXPECT_EQ(grid.at(0, 0), 0);
  EXPECT_EQ(grid.at(1, 0), 100);
  EXPECT_EQ(grid.at(2, 0), 0);
}

}  // namespace
}  // namespace cartomatic::sim
