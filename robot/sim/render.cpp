#include "robot/sim/render.h"

#include <array>
#include <opencv2/imgproc.hpp>

#include "shared/core/status.h"

namespace cartomatic::sim {
namespace {

// Image pixel (sub-pixel, x right, y down) of a world point.
cv::Point2d ToPixel(const World& world, const Eigen::Vector2d& p, int scale) {
  // OpenCV pixel centres are at integer coordinates.
  const Eigen::Vector2d g = world.limits().WorldToGrid(p) * scale;
  return cv::Point2d(g.x() - 0.5, world.limits().height() * scale - g.y() - 0.5);
}

cv::Point ToPoint(const cv::Point2d& p) { return cv::Point(cvRound(p.x), cvRound(p.y)); }

}  // namespace

cv::Scalar RobotColour(int index) {
  // Tableau 10, BGR.
  static constexpr std::array<std::array<int, 3>, 10> kColours = {{{180, 119, 31},
                                                                   {14, 127, 255},
                                                                   {44, 160, 44},
                                                                   {40, 39, 214},
                                                                   {189, 103, 148},
                                                                   {75, 86, 140},
                                                                   {194, 119, 227},
                                                                   {127, 127, 127},
                                                                   {34, 189, 188},
                                                                   {207, 190, 23}}};
  const auto& c = kColours[static_cast<size_t>(index) % kColours.size()];
  return cv::Scalar(c[0], c[1], c[2]);
}

cv::Mat RenderWorld(const World& world, const std::vector<std::vector<Pose2>>& paths,
                    const std::vector<Pose2>& final_poses, const RenderOptions& options) {
  CARTO_CHECK(options.pixels_per_cell >= 1);
  const int s = options.pixels_per_cell;
  const Grid2D<uint8_t>& occupancy = world.occupancy();
  const int w = occupancy.width();
  const int h = occupancy.height();
  cv::Mat plan(h, w, CV_8UC3);
  for (int row = 0; row < h; ++row) {
    cv::Vec3b* out = plan.ptr<cv::Vec3b>(row);
    for (int i = 0; i < w; ++i) {
      const uint8_t v = occupancy.at(i, h - 1 - row);
      const uint8_t grey = v == kUnknownOccupancy ? 160 : (IsWallValue(v) ? 0 : 255);
      out[i] = cv::Vec3b(grey, grey, grey);
    }
  }
  cv::Mat image;
  if (s == 1) {
    image = plan;
  } else {
    cv::resize(plan, image, cv::Size(w * s, h * s), 0, 0, cv::INTER_NEAREST);
  }

  for (size_t k = 0; k < paths.size(); ++k) {
    std::vector<cv::Point> points;
    points.reserve(paths[k].size());
    for (const Pose2& p : paths[k]) points.push_back(ToPoint(ToPixel(world, p.translation(), s)));
    if (points.size() >= 2) {
      cv::polylines(image, points, false, RobotColour(static_cast<int>(k)), options.path_thickness,
                    cv::LINE_8);
    }
  }
  const double half = 0.5 * options.body_side;
  for (size_t k = 0; k < final_poses.size(); ++k) {
    const Pose2& pose = final_poses[k];
    std::vector<cv::Point> corners;
    for (const Eigen::Vector2d& c : {Eigen::Vector2d(half, half), Eigen::Vector2d(-half, half),
                                     Eigen::Vector2d(-half, -half), Eigen::Vector2d(half, -half)}) {
      corners.push_back(ToPoint(ToPixel(world, pose * c, s)));
    }
    const cv::Scalar colour = RobotColour(static_cast<int>(k));
    cv::fillConvexPoly(image, corners, colour, cv::LINE_8);
    cv::polylines(image, corners, true, cv::Scalar(0, 0, 0), 1, cv::LINE_8);
    cv::line(image, ToPoint(ToPixel(world, pose.translation(), s)),
             ToPoint(ToPixel(world, pose * Eigen::Vector2d(1.6 * half, 0.0), s)),
             cv::Scalar(0, 0, 0), std::max(1, s / 2), cv::LINE_8);
  }
  return image;
}

}  // namespace cartomatic::sim
