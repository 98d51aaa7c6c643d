// Test fixture: the exact RGB-D keyframe (decimated size, 80 x 60, or `width`
// x 3/4 `width`: a full-resolution copy) of a robot
// at `pose` looking at the wall x = wall_x, red, on the floor z = 0 of the
// mission frame, with the nominal mount — so a test knows where every point
// of the 3D map built from it must lie.
#ifndef CARTOMATIC_GCS_SERVER_STATION_TESTING_WALL_KEYFRAME_H_
#define CARTOMATIC_GCS_SERVER_STATION_TESTING_WALL_KEYFRAME_H_

#include <chrono>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "shared/core/pose2.h"
#include "shared/core/rgbd.h"
#include "shared/core/time.h"

namespace cartomatic::gcs::testing {

// Stamped `t` seconds of mission time (the seq's seconds by default).
inline RgbdKeyframe WallKeyframe(uint32_t seq, const Pose2& pose, double wall_x = 3.0,
                                 double t = -1.0, int width = 80) {
  const int height = width * 3 / 4;
  RgbdKeyframe k;
  k.seq = seq;
  k.pose = pose;
  k.camera_in_robot = NominalCameraInRobot();
  RgbdFrame& f = k.frame;
  f.stamp = t < 0.0 ? Time(std::chrono::seconds(seq))
                    : Time(std::chrono::round<Duration>(std::chrono::duration<double>(t)));
  f.intrinsics = CameraIntrinsics::FromFieldOfView(width, height, 57.0 * std::numbers::pi / 180,
                                                   43.0 * std::numbers::pi / 180);
  f.depth_mm.assign(f.intrinsics.PixelCount(), 0);
  f.rgb.assign(3 * f.intrinsics.PixelCount(), 0);
  const Eigen::Isometry3d cam = LiftPose2(pose) * k.camera_in_robot;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3d ray = cam.linear() * f.intrinsics.Ray(u, v);
      if (ray.x() <= 1e-6) continue;
      const double range = (wall_x - cam.translation().x()) / ray.x();
      const Eigen::Vector3d p = cam.translation() + range * ray;
      if (p.z() < 0.0 || range > 4.0) continue;
      const size_t i = static_cast<size_t>(v) * static_cast<size_t>(width) + u;
      f.depth_mm[i] = static_cast<uint16_t>(std::lround(range * 1000));
      f.rgb[3 * i] = 220;
    }
  }
  return k;
}

}  // namespace cartomatic::gcs::testing

#endif  // CARTOMATIC_GCS_SERVER_STATION_TESTING_WALL_KEYFRAME_H_
