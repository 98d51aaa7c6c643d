// The simulated Kinect v1 (issue 14 §2, paper §IV and §VII-A: each MiniRex
// carried a Kinect for the 3D map): registered depth + colour images of a
// World3D from a camera mounted on the robot.
//
// Geometry: pinhole, 57° x 43° field of view, 640 x 480 (lower resolutions
// scale the intrinsics), 0.5–4.5 m usable range; depth is along the optical
// axis in millimetres, 0 where there is no measurement (out of range, sky
// above the walls, glass lets the IR pattern through).
//
// Depth noise (noise on): Khoshelham & Elberink, "Accuracy and Resolution of
// Kinect Depth Data for Indoor Mapping Applications", Sensors 12(2):1437–1454,
// 2012. The Kinect measures disparity d = f b / z (f ≈ 580 px, baseline
// b = 7.5 cm) in 1/8 pixel steps; its random error grows with the square of
// the range, σ_z ≈ 1.43e-3 · z² (m) — here drawn as a normal disparity error
// of σ_d = 1.43e-3 · f · b px (the same σ_z to first order), then the
// disparity is quantised to 1/8 px. Colour: the material's colour (or its
// procedural texture) with Lambert shading against a fixed light, an ambient
// term and distance attenuation, plus pixel noise when noise is on.
//
// Renderer: walls are vertical and the floor is planar. For a level camera
// (no roll, no pitch in the world) every image column's rays lie in one
// vertical plane, so one 2D ray cast on the wall grid per column gives the
// wall's horizontal distance, and each row is then filled analytically (wall
// between floor and wall top, floor below, nothing above). For a tilted camera
// the rays of a column do not share a vertical plane: 2D casts at 4 azimuth
// bins per image column are shared by the pixels between two casts that meet
// the same wall line (solved exactly on the line, no trigonometry per pixel:
// the bin is found by cross products from the previous pixel's); corners get
// their own cast (exact; measured in docs/benchmarks.md). Objects are analytic shapes intersected
// per pixel against the few whose footprint the column's (or the frame's) rays can reach. The test
// checks both against World3D::CastExact on sampled pixels.
#ifndef CARTOMATIC_ROBOT_SIM_RGBD_CAMERA_H_
#define CARTOMATIC_ROBOT_SIM_RGBD_CAMERA_H_

#include <Eigen/Geometry>
#include <numbers>
#include <random>

#include "robot/sim/world3d.h"
#include "shared/core/pose2.h"
#include "shared/core/rgbd.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::sim {

struct KinectOptions {
  int width = 640;                                          // Pixels (640, 320, 160, 80 ...).
  int height = 480;                                         // Pixels (480, 240, 120, 60 ...).
  double horizontal_fov = 57.0 * std::numbers::pi / 180.0;  // Kinect v1 (rad).
  double vertical_fov = 43.0 * std::numbers::pi / 180.0;    // Kinect v1 (rad).
  double depth_min = 0.5;                                   // Usable range (m).
  double depth_max = 4.5;                                   // Usable range (m).
  bool noise = true;                     // Depth and colour noise (needs an Rng).
  double focal_length_px = 580.0;        // f of the disparity model (at 640 px).
  double baseline = 0.075;               // IR projector–camera baseline (m).
  double disparity_step = 1.0 / 8.0;     // Disparity quantisation (px).
  double sigma_z_coefficient = 1.43e-3;  // σ_z = k · z² (m), Khoshelham & Elberink 2012.
  double colour_sigma = 2.0;             // Colour noise std dev (0..255 levels).
  Duration period = std::chrono::microseconds(33333);  // 30 Hz nominal.

  CameraIntrinsics Intrinsics() const {
    return CameraIntrinsics::FromFieldOfView(width, height, horizontal_fov, vertical_fov);
  }
  // Size, FOV, range and noise parameters sane: kInvalidArgument naming the field.
  Status Validate() const;
};

// Renders one frame. camera_in_robot: the camera optical frame in the robot
// base frame (shared/core/rgbd.h); robot_pose: the robot's true pose. rng may
// be nullptr for a noise-free frame (then options.noise is ignored).
// REQUIRES: options.Validate().ok().
RgbdFrame RenderRgbd(const World3D& world, const Pose2& robot_pose,
                     const Eigen::Isometry3d& camera_in_robot, const KinectOptions& options,
                     std::mt19937_64* rng, Time stamp = Time());

// Whether RenderRgbd can use the per-column renderer for this mount and pose
// (the camera's image y axis is vertical in the world within 1e-9).
bool IsLevelCamera(const Eigen::Isometry3d& camera_in_robot);

// The colour of a surface point before shading (texture applied).
Rgb SurfaceAlbedo(const Material& material, const Eigen::Vector3d& point,
                  const Eigen::Vector3d& normal);

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_RGBD_CAMERA_H_
