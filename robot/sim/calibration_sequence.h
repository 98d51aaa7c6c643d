// A simulated calibration sequence: the robot turning in place, a Kinect
// frame and a LIDAR scan from each heading, taken at the same time (the
// sequence `cartomatic calibrate`, the calibration tests and benchmark feed to
// robot/perception's CalibrateKinect, paper §IV). Ground truth in, sensor data
// out; the mount is whatever the caller mis-mounts.
#ifndef CARTOMATIC_ROBOT_SIM_CALIBRATION_SEQUENCE_H_
#define CARTOMATIC_ROBOT_SIM_CALIBRATION_SEQUENCE_H_

#include <Eigen/Geometry>
#include <memory>
#include <random>
#include <vector>

#include "robot/sim/building_generator.h"
#include "robot/sim/rgbd_camera.h"
#include "robot/sim/sensors.h"
#include "robot/sim/world.h"
#include "robot/sim/world3d.h"
#include "robot/sim/world3d_catalogue.h"
#include "shared/core/pose2.h"
#include "shared/core/rgbd.h"
#include "shared/core/sensor_data.h"

namespace cartomatic::sim {

struct TurnInPlaceOptions {
  int views = 12;        // Headings evenly over a full turn from the start pose's.
  KinectOptions kinect;  // Resolution, noise.
  LidarOptions lidar;    // Mount, noise.
};

struct RgbdScanPair {
  Pose2 pose;  // The robot's true pose.
  RgbdFrame frame;
  LaserScan scan;
};

// REQUIRES: options.kinect.Validate().ok(), options.views >= 1. Draws the
// sensors' noise from rng (options.kinect.noise = false: noise-free frames).
std::vector<RgbdScanPair> SimulateTurnInPlace(const World& world, const World3D& world3d,
                                              const Pose2& start,
                                              const Eigen::Isometry3d& camera_in_robot,
                                              const TurnInPlaceOptions& options,
                                              std::mt19937_64& rng);

// A generated building (building_generator.h) with its 3D description from
// the same seed: what the calibration benchmark and command turn in.
struct GeneratedScene {
  Building building;
  std::unique_ptr<World> world;
  std::unique_ptr<World3D> world3d;
};
Result<GeneratedScene> GenerateScene3D(const BuildingOptions& building,
                                       const GeneratedWorld3DOptions& world3d);

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_CALIBRATION_SEQUENCE_H_
