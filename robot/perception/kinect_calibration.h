// LIDAR–Kinect extrinsic calibration as the paper does it (§IV): "First step
// consists in computing roll and pitch while the robot is resting on a planar
// floor (ground is used as a reference). Next step consists in estimating yaw
// in front of a wall: the wall is simultaneously observed by the LIDAR and
// the RGB-D sensor. A line and a plane are extracted respectively from the
// scan and 3D data ... Similar operations are performed for estimating
// translation parameters."
//
// With camera_in_robot = (R, t) mapping camera points into the robot base
// frame (shared/core/rgbd.h), R = Rz(yaw) Ry(pitch) Rx(roll) * optical:
// - floor: the plane n.p + d = 0 fitted in the camera frame (normal facing
//   the camera) is the robot's z = 0, so n = R^T e_z — it fixes roll and
//   pitch, not yaw — and d = t_z, the camera's height;
// - a wall seen at once as a LIDAR line m.p + e = 0 (robot frame, through the
//   known LIDAR mount) and as a depth plane n.p + d = 0 (camera frame), both
//   facing their sensor: m = R n, so the angle between m and the levelled n
//   is the yaw; and m.t = d - e, one linear equation in (t_x, t_y) per wall;
// - walls in two non-parallel directions (the robot turning in place sees
//   them) fix t_x and t_y by least squares.
// Robust fits (RANSAC then least squares: plane_fit.h, line_fit.h), outliers
// among the per-wall estimates dropped by their distance to the median, and a
// degeneracy check: a parameter the views cannot determine is refused with a
// Status naming it. Pure function, no I/O.
#ifndef CARTOMATIC_ROBOT_PERCEPTION_KINECT_CALIBRATION_H_
#define CARTOMATIC_ROBOT_PERCEPTION_KINECT_CALIBRATION_H_

#include <Eigen/Geometry>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "robot/perception/line_fit.h"
#include "robot/perception/plane_fit.h"
#include "shared/core/pose2.h"
#include "shared/core/rgbd.h"
#include "shared/core/sensor_data.h"
#include "shared/core/status.h"

namespace cartomatic::perception {

// One depth frame and the LIDAR scan taken at the same time from the same
// robot pose (the robot at rest, or turning in place slowly enough that the
// two are simultaneous).
struct CalibrationView {
  RgbdFrame frame;
  LaserScan scan;
};

struct CalibrationOptions {
  Pose2 lidar_in_robot;  // The LIDAR mount in the robot frame (known).
  // The nominal camera mount: where the search for floor and walls starts.
  Eigen::Isometry3d prior_camera_in_robot = NominalCameraInRobot();
  double max_angle_error = 8.0 * std::numbers::pi / 180.0;  // Per angle, from the prior (rad).
  double max_offset_error = 0.10;                           // Per axis, from the prior (m).
  int pixel_stride = 4;           // Every n-th pixel of every n-th row is used.
  double max_depth = 3.5;         // Deeper pixels are ignored: the noise grows with z^2 (m).
  double wall_min_height = 0.10;  // Wall points must be this far above the floor (m).
  // A wall plane's normal within this of horizontal once levelled (rad).
  double wall_vertical_tolerance = 3.0 * std::numbers::pi / 180.0;
  int max_walls_per_view = 4;     // Depth planes tried per view.
  int max_lines_per_view = 8;     // LIDAR lines tried per view.
  double min_wall_overlap = 0.3;  // LIDAR line and depth plane overlap along the wall (m).
  // Walls' directions must spread: smallest / largest eigenvalue of the
  // weighted sum of m m^T (0 for parallel walls, 1 for an even spread).
  double min_direction_ratio = 0.03;
  double outlier_mad_factor = 4.0;  // Per-wall estimates beyond this many MADs are dropped.
  double min_yaw_outlier = 0.3 * std::numbers::pi / 180.0;    // ... but never within this (rad).
  double min_offset_outlier = 0.01;                           // ... or this (m).
  double min_floor_outlier = 0.3 * std::numbers::pi / 180.0;  // Floor normals, likewise (rad).
  PlaneFitOptions floor_fit{.inlier_distance = 0.02, .min_inliers = 300};
  PlaneFitOptions wall_fit{.inlier_distance = 0.025, .min_inliers = 300};
  LineFitOptions line_fit;
  // The Kinect's noise model for the planes' final fits; its max_depth is
  // capped by max_depth above.
  DepthPlaneRefineOptions depth_refine;
};

// One parameter of the mount.
struct ParameterEstimate {
  double value = 0.0;
  double stddev = 0.0;        // Standard error of the value (the larger of formal and spread).
  double residual_rms = 0.0;  // RMS of the per-view / per-wall estimates around the value.
  int observations = 0;       // Views (floor) or walls (yaw, offsets) behind it.
};

// What one view contributed.
struct CalibrationViewUse {
  int view = 0;
  bool floor = false;     // A floor plane was found.
  int wall_planes = 0;    // Vertical depth planes found.
  int lidar_lines = 0;    // LIDAR lines found.
  int walls_matched = 0;  // Walls seen by both sensors and used.
  std::string note;       // Why the view did not contribute, when it did not.
};

struct CalibrationResult {
  Eigen::Isometry3d camera_in_robot = Eigen::Isometry3d::Identity();
  ParameterEstimate x, y, z;           // Offsets in the robot frame (m).
  ParameterEstimate roll, pitch, yaw;  // Mount angles (rad), CameraInRobot convention.
  double residual_rms = 0.0;           // RMS of the walls' offset equations m.t - (d - e) (m).
  double floor_rms = 0.0;              // Mean RMS residual of the floor planes (m).
  double wall_rms = 0.0;               // Mean RMS residual of the matched depth wall planes (m).
  double line_rms = 0.0;               // Mean RMS residual of the matched LIDAR lines (m).
  double direction_ratio = 0.0;        // The walls' direction spread (see min_direction_ratio).
  int walls_used = 0;                  // Wall observations after outlier rejection.
  int walls_rejected = 0;              // Dropped as outliers.
  std::vector<CalibrationViewUse> views;
};

// FAILED_PRECONDITION naming the parameter when the views cannot determine
// it ("roll, pitch and height: no floor seen ...", "yaw: no wall seen by both
// sensors ...", "walls in one direction only: x offset undetermined ...");
// INVALID_ARGUMENT for no views, an invalid frame or bad options.
Result<CalibrationResult> CalibrateKinect(const std::vector<CalibrationView>& views,
                                          const CalibrationOptions& options);

// The camera-frame points of a depth frame, every `stride`-th pixel with a
// depth in [frame.depth_min, min(frame.depth_max, max_depth)], and their
// weights 1 / z^4 (z in m; the Kinect's depth variance grows as z^4) for the
// RANSAC stage.
struct DepthPoints {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> weights;
};
DepthPoints BackProjectDepth(const RgbdFrame& frame, int stride, double max_depth);

}  // namespace cartomatic::perception

#endif  // CARTOMATIC_ROBOT_PERCEPTION_KINECT_CALIBRATION_H_
