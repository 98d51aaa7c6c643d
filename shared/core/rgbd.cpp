#include "shared/core/rgbd.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace cartomatic {
namespace {

// Columns: the optical frame's x (right), y (down), z (forward) axes in the
// camera's body frame (x forward, y left, z up).
Eigen::Matrix3d OpticalInBody() {
  Eigen::Matrix3d m;
  m << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  return m;
}

}  // namespace

CameraIntrinsics CameraIntrinsics::FromFieldOfView(int width, int height, double horizontal_fov,
                                                   double vertical_fov) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5 * width / std::tan(0.5 * horizontal_fov);
  k.fy = 0.5 * height / std::tan(0.5 * vertical_fov);
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

CameraIntrinsics CameraIntrinsics::Scaled(int new_width, int new_height) const {
  CameraIntrinsics k;
  const double sx = static_cast<double>(new_width) / width;
  const double sy = static_cast<double>(new_height) / height;
  k.width = new_width;
  k.height = new_height;
  k.fx = fx * sx;
  k.fy = fy * sy;
  // Pixel centres at integers: the image edge at -0.5 scales.
  k.cx = (cx + 0.5) * sx - 0.5;
  k.cy = (cy + 0.5) * sy - 0.5;
  return k;
}

Status CameraIntrinsics::Validate() const {
  if (width <= 0 || height <= 0) {
    return InvalidArgumentError("camera intrinsics: size " + std::to_string(width) + " x " +
                                std::to_string(height) + " is not positive");
  }
  if (!(fx > 0.0) || !(fy > 0.0) || !std::isfinite(fx) || !std::isfinite(fy)) {
    return InvalidArgumentError("camera intrinsics: focal lengths must be positive and finite");
  }
  if (!(cx >= -0.5 && cx <= width - 0.5 && cy >= -0.5 && cy <= height - 0.5)) {
    return InvalidArgumentError("camera intrinsics: principal point outside the image");
  }
  return Status::Ok();
}

Status RgbdFrame::Validate() const {
  CARTO_RETURN_IF_ERROR(intrinsics.Validate());
  if (depth_mm.size() != intrinsics.PixelCount()) {
    return InvalidArgumentError("rgbd frame: " + std::to_string(depth_mm.size()) +
                                " depth values for " + std::to_string(intrinsics.width) + " x " +
                                std::to_string(intrinsics.height) + " pixels");
  }
  if (!rgb.empty() && rgb.size() != 3 * intrinsics.PixelCount()) {
    return InvalidArgumentError("rgbd frame: " + std::to_string(rgb.size()) +
                                " colour bytes, expected 3 per pixel or none");
  }
  if (!(depth_min > 0.0) || !(depth_max > depth_min) || !std::isfinite(depth_max)) {
    return InvalidArgumentError("rgbd frame: depth range must satisfy 0 < min < max");
  }
  return Status::Ok();
}

Eigen::Isometry3d LiftPose2(const Pose2& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(pose.x(), pose.y(), 0.0);
  t.linear() = Eigen::AngleAxisd(pose.theta(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

Eigen::Isometry3d CameraInRobot(double x, double y, double z, double roll, double pitch,
                                double yaw) {
  const Eigen::Matrix3d body = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  t.linear() = body * OpticalInBody();
  return t;
}

Eigen::Isometry3d NominalCameraInRobot() {
  // On top of the 0.5 m MiniRex (paper §VII-A, Fig. 10), looking forward, level.
  return CameraInRobot(0.08, 0.0, 0.45, 0.0, 0.0, 0.0);
}

MountAngles MountAnglesOf(const Eigen::Isometry3d& camera_in_robot) {
  const Eigen::Matrix3d body = camera_in_robot.linear() * OpticalInBody().transpose();
  // body = Rz(yaw) Ry(pitch) Rx(roll).
  MountAngles a;
  a.pitch = std::asin(std::clamp(-body(2, 0), -1.0, 1.0));
  a.roll = std::atan2(body(2, 1), body(2, 2));
  a.yaw = std::atan2(body(1, 0), body(0, 0));
  return a;
}

}  // namespace cartomatic
