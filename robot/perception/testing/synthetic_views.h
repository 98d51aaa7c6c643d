// Synthetic calibration views for the perception tests: a floor plane and
// vertical walls (2D segments extruded to a height) rendered into a depth
// image by exact ray-plane intersection, and the same walls as a planar LIDAR
// scan. Depth noise follows the Kinect v1's axial model sigma = k z^2
// (Khoshelham & Elberink 2012, k = 1.425e-3 /m), rounded to millimetres.
// Test-only; the simulator's Kinect (robot/sim) is the full model.
#ifndef CARTOMATIC_ROBOT_PERCEPTION_TESTING_SYNTHETIC_VIEWS_H_
#define CARTOMATIC_ROBOT_PERCEPTION_TESTING_SYNTHETIC_VIEWS_H_

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include "robot/perception/kinect_calibration.h"
#include "shared/core/pose2.h"
#include "shared/core/rgbd.h"

namespace cartomatic::perception::testing {

struct SyntheticWall {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  // World frame (m).
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  double height = 2.5;  // Top of the wall above the floor (m).
};

struct SyntheticScene {
  std::vector<SyntheticWall> walls;
  bool floor = true;  // The plane z = 0.
};

struct SyntheticSensorOptions {
  CameraIntrinsics intrinsics = CameraIntrinsics::FromFieldOfView(
      320, 240, 57.0 * std::numbers::pi / 180.0, 43.0 * std::numbers::pi / 180.0);
  double depth_noise = 1.425e-3;  // k in sigma = k z^2 (1/m); 0 = exact.
  double lidar_sigma = 0.01;      // LIDAR range noise (m).
  int lidar_beams = 1081;
  double lidar_angle_min = -0.75 * std::numbers::pi;
  double lidar_increment = 0.25 * std::numbers::pi / 180.0;
  double lidar_range_max = 30.0;
};

// A rectangular room [0, w] x [0, h].
inline SyntheticScene RectangularRoom(double w, double h, double height = 2.5) {
  SyntheticScene s;
  s.walls = {{{0, 0}, {w, 0}, height},
             {{w, 0}, {w, h}, height},
             {{w, h}, {0, h}, height},
             {{0, h}, {0, 0}, height}};
  return s;
}

// Distance along a 2D ray (origin o, direction d, any length) to segment a-b;
// t in units of |d|, nullopt when missed.
inline std::optional<double> RaySegment(const Eigen::Vector2d& o, const Eigen::Vector2d& d,
                                        const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d e = b - a;
  const double den = d.x() * e.y() - d.y() * e.x();
  if (std::abs(den) < 1e-12) return std::nullopt;
  const Eigen::Vector2d w = a - o;
  const double t = (w.x() * e.y() - w.y() * e.x()) / den;
  const double s = (w.x() * d.y() - w.y() * d.x()) / den;
  if (t <= 1e-9 || s < 0.0 || s > 1.0) return std::nullopt;
  return t;
}

// The view from `robot` (world frame) with the camera at `camera_in_robot`
// and the LIDAR at `lidar_in_robot` (at height lidar_height).
inline CalibrationView RenderView(const SyntheticScene& scene, const Pose2& robot,
                                  const Eigen::Isometry3d& camera_in_robot,
                                  const Pose2& lidar_in_robot, const SyntheticSensorOptions& o,
                                  std::mt19937_64& rng, double lidar_height = 0.3) {
  CalibrationView view;
  RgbdFrame& f = view.frame;
  f.intrinsics = o.intrinsics;
  f.depth_mm.assign(o.intrinsics.PixelCount(), 0);
  const Eigen::Isometry3d cam = LiftPose2(robot) * camera_in_robot;
  const Eigen::Vector3d origin = cam.translation();
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int v = 0; v < o.intrinsics.height; ++v) {
    for (int u = 0; u < o.intrinsics.width; ++u) {
      // Camera ray with unit z: the hit's parameter is its depth.
      const Eigen::Vector3d d = cam.linear() * o.intrinsics.Ray(u, v);
      double best = std::numeric_limits<double>::infinity();
      if (scene.floor && d.z() < -1e-12) best = -origin.z() / d.z();
      for (const SyntheticWall& w : scene.walls) {
        const std::optional<double> t = RaySegment(origin.head<2>(), d.head<2>(), w.a, w.b);
        if (!t || *t >= best) continue;
        const double z = origin.z() + *t * d.z();
        if (z >= 0.0 && z <= w.height) best = *t;
      }
      if (!std::isfinite(best)) continue;
      const double z = best + o.depth_noise * best * best * unit(rng);
      if (z < f.depth_min || z > f.depth_max) continue;
      f.depth_mm[static_cast<size_t>(v) * static_cast<size_t>(o.intrinsics.width) +
                 static_cast<size_t>(u)] = static_cast<uint16_t>(std::lround(z * 1000.0));
    }
  }
  LaserScan& s = view.scan;
  s.angle_min = o.lidar_angle_min;
  s.angle_increment = o.lidar_increment;
  s.range_min = 0.1;
  s.range_max = o.lidar_range_max;
  const Pose2 lidar = robot * lidar_in_robot;
  for (int k = 0; k < o.lidar_beams; ++k) {
    const double a = lidar.theta() + s.BeamAngle(static_cast<size_t>(k));
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double best = o.lidar_range_max;
    for (const SyntheticWall& w : scene.walls) {
      if (w.height < lidar_height) continue;
      const std::optional<double> t = RaySegment(lidar.translation(), d, w.a, w.b);
      if (t && *t < best) best = *t;
    }
    if (best < o.lidar_range_max) best += o.lidar_sigma * unit(rng);
    s.ranges.push_back(static_cast<float>(std::min(best, o.lidar_range_max)));
  }
  return view;
}

// A robot turning in place at `robot`: `count` views evenly over a full turn.
inline std::vector<CalibrationView> TurnInPlace(const SyntheticScene& scene, const Pose2& robot,
                                                int count, const Eigen::Isometry3d& camera_in_robot,
                                                const Pose2& lidar_in_robot,
                                                const SyntheticSensorOptions& o, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<CalibrationView> views;
  for (int i = 0; i < count; ++i) {
    const Pose2 pose(robot.x(), robot.y(),
                     robot.theta() + 2.0 * std::numbers::pi * i / static_cast<double>(count));
    views.push_back(RenderView(scene, pose, camera_in_robot, lidar_in_robot, o, rng));
  }
  return views;
}

}  // namespace cartomatic::perception::testing

#endif  // CARTOMATIC_ROBOT_PERCEPTION_TESTING_SYNTHETIC_VIEWS_H_
