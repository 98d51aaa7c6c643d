// RGB-D data in core types (issue 14): what the simulated Kinect (or a
// hardware driver) produces, what calibration (robot/perception) and the
// coloured 3D map (shared/mapping/color_map3d.h) consume. Message structs
// (DDS) convert to these in one place (shared/dds/conversions).
//
// Frames (REP 103 / REP 105 conventions):
// - robot base: x forward, y left, z up; origin on the floor plane at the
//   robot's centre of rotation, so a Pose2 in the mission frame lifts to 3D
//   with z = 0 (`LiftPose2`).
// - camera optical frame: z along the optical axis, x right, y down in the
//   image; pixel (u, v) = (column, row), row 0 at the top.
// - the extrinsic `camera_in_robot` maps camera-frame points into the robot
//   base frame. A nominal Kinect mount looks forward with its optical axis
//   level (`NominalCameraInRobot`).
#ifndef CARTOMATIC_SHARED_CORE_RGBD_H_
#define CARTOMATIC_SHARED_CORE_RGBD_H_

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic {

// Pinhole intrinsics, no distortion (the Kinect's registered depth is
// rectified by its driver).
struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0;  // Focal lengths (pixels).
  double fy = 0.0;
  double cx = 0.0;  // Principal point (pixels), pixel centres at integers.
  double cy = 0.0;

  // Square pixels from a horizontal and vertical field of view (rad), centred
  // principal point. Kinect v1: 640 x 480, 57° x 43°.
  static CameraIntrinsics FromFieldOfView(int width, int height, double horizontal_fov,
                                          double vertical_fov);
  // Scaled to another resolution of the same sensor (e.g. 640 -> 160).
  CameraIntrinsics Scaled(int new_width, int new_height) const;
  Status Validate() const;  // Positive size and focal lengths, centre inside.
  size_t PixelCount() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }
  // Unit-depth ray of pixel (u, v) in the camera frame: ((u-cx)/fx, (v-cy)/fy, 1).
  Eigen::Vector3d Ray(double u, double v) const { return {(u - cx) / fx, (v - cy) / fy, 1.0}; }
};

// One registered depth + colour image.
struct RgbdFrame {
  Time stamp;
  CameraIntrinsics intrinsics;
  double depth_min = 0.5;  // Usable range (m); 0 in depth_mm marks no measurement.
  double depth_max = 4.5;
  // Row-major, width * height, depth along the optical axis (z, not the ray
  // length) in millimetres; 0 = no measurement.
  std::vector<uint16_t> depth_mm;
  // Row-major RGB8, 3 * width * height, registered to depth; may be empty
  // (depth-only frame).
  std::vector<uint8_t> rgb;

  bool HasColour() const { return !rgb.empty(); }
  uint16_t DepthMm(int u, int v) const {
    return depth_mm[static_cast<size_t>(v) * static_cast<size_t>(intrinsics.width) +
                    static_cast<size_t>(u)];
  }
  // Sizes agree with the intrinsics, depth range sane.
  Status Validate() const;
};

// The camera-frame point of pixel (u, v) at depth z (m).
inline Eigen::Vector3d BackProject(const CameraIntrinsics& k, double u, double v, double z) {
  return k.Ray(u, v) * z;
}

// A 2D pose in the mission frame as a 3D robot-base pose (z = 0, yaw only).
Eigen::Isometry3d LiftPose2(const Pose2& pose);

// Camera optical frame in the robot base frame for a camera at (x, y, z) in
// the base frame with roll, pitch, yaw (rad, intrinsic Z-Y-X of the camera's
// body frame: x forward, y left, z up) — the way a mount is described and
// mis-mounted; zero angles look straight ahead along the robot's x axis.
Eigen::Isometry3d CameraInRobot(double x, double y, double z, double roll, double pitch,
                                double yaw);
// The MiniRex's nominal Kinect mount (docs/simulator.md).
Eigen::Isometry3d NominalCameraInRobot();

// Roll, pitch, yaw of a camera_in_robot built by CameraInRobot (inverse of it).
struct MountAngles {
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
};
MountAngles MountAnglesOf(const Eigen::Isometry3d& camera_in_robot);

// A decimated RGB-D keyframe as a robot sends it to the station: the frame,
// the robot's 2D pose when it was taken and the calibrated extrinsic.
struct RgbdKeyframe {
  uint32_t seq = 0;  // Increases by one per RGB-D keyframe of a robot.
  Pose2 pose;        // Robot pose, mission frame (the SLAM estimate).
  Eigen::Isometry3d camera_in_robot = Eigen::Isometry3d::Identity();
  // The LIDAR keyframe (fleet.h Keyframe::seq) this frame is nearest to, so
  // the station can re-place it at that keyframe's optimised pose.
  uint32_t lidar_keyframe_seq = 0;
  RgbdFrame frame;
  // On the robot only (not on the wire): taken while the robot turned faster
  // than the keyframer's max_turn_rate (rgbd_keyframer.h fast_turn_rotation).
  // Such a view is kept for the 3D map, but the object detector does not see
  // it (the pose is interpolated through a fast turn).
  bool fast_turn = false;
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_RGBD_H_
