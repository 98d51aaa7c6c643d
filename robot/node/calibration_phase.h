// The calibration phase at a mission's start (issue 14 §3, paper §IV: "the
// RGB-D sensor of each robot is calibrated before the mission"): the robot
// turns in place in steps of 360° / views, stops, pairs the next Kinect frame
// with the LIDAR scan nearest to it in time, and after the last view (or when
// the time budget in simulated seconds runs out) runs
// perception::CalibrateKinect on what it collected. The status is what
// RobotState carries (NONE / RUNNING / OK / REFUSED); the estimated extrinsic
// replaces the nominal one only when the calibration succeeded.
//
// Not thread-safe; owned by the node's thread. No I/O; time comes from the
// stamps the caller passes.
#ifndef CARTOMATIC_ROBOT_NODE_CALIBRATION_PHASE_H_
#define CARTOMATIC_ROBOT_NODE_CALIBRATION_PHASE_H_

#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "robot/perception/kinect_calibration.h"
#include "shared/core/fleet.h"
#include "shared/core/rgbd.h"
#include "shared/core/sensor_data.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::node {

struct CalibrationPhaseOptions {
  bool enabled = true;                               // false: skipped (status NONE), nominal mount.
  int views = 12;                                    // Headings over one full turn.
  Duration budget = std::chrono::seconds(30);        // Simulated time for the whole phase.
  double turn_rate = 0.6;                            // Turning in place (rad/s).
  double heading_tolerance = 0.05;                   // A step is done within this (rad).
  Duration settle = std::chrono::milliseconds(300);  // At rest before a view is taken.
  Duration max_pair_gap = std::chrono::milliseconds(40);  // Frame-scan stamp difference.
};

class CalibrationPhase {
 public:
  // `calibration`: the fit's options, with the LIDAR mount and the prior
  // (nominal) camera mount.
  CalibrationPhase(const CalibrationPhaseOptions& options,
                   const perception::CalibrationOptions& calibration);

  // Starts at `now` with the robot's heading (rad). No-op when disabled.
  void Start(Time now, double heading);
  // The sensors, as they arrive.
  void OnScan(const LaserScan& scan);
  void OnFrame(const RgbdFrame& frame);
  // One control cycle: the turn rate to command (rad/s, counter-clockwise;
  // 0 = stay at rest). Runs the calibration when the views are in or the
  // budget is spent.
  double Step(Time now, double heading);

  CalibrationState status() const { return status_; }
  bool done() const {
    return status_ == CalibrationState::kOk || status_ == CalibrationState::kRefused;
  }
  // The extrinsic to use: the estimate when OK, else the prior.
  const Eigen::Isometry3d& camera_in_robot() const { return camera_in_robot_; }
  // RMS of the walls' offset equations (m); 0 unless OK.
  double residual() const { return result_ ? result_->residual_rms : 0.0; }
  const std::optional<perception::CalibrationResult>& result() const { return result_; }
  // Why it was refused (empty otherwise).
  const std::string& refusal() const { return refusal_; }
  int views_collected() const { return static_cast<int>(views_.size()); }

 private:
  void Finish();

  CalibrationPhaseOptions options_;
  perception::CalibrationOptions calibration_options_;
  CalibrationState status_ = CalibrationState::kNone;
  Eigen::Isometry3d camera_in_robot_;
  Time start_{};
  double target_heading_ = 0.0;
  bool at_rest_ = false;
  Time rest_since_{};
  std::vector<LaserScan> scans_;  // Recent scans (a few), for pairing.
  std::optional<RgbdFrame> pending_frame_;
  std::vector<perception::CalibrationView> views_;
  std::optional<perception::CalibrationResult> result_;
  std::string refusal_;
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_CALIBRATION_PHASE_H_
