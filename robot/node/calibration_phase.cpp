#include "robot/node/calibration_phase.h"

#include <cmath>
#include <numbers>
#include <utility>

#include "shared/core/pose2.h"

namespace cartomatic::node {
namespace {

constexpr size_t kKeptScans = 8;

Duration AbsDiff(Time a, Time b) { return a > b ? a - b : b - a; }

}  // namespace

CalibrationPhase::CalibrationPhase(const CalibrationPhaseOptions& options,
                                   const perception::CalibrationOptions& calibration)
    : options_(options),
      calibration_options_(calibration),
      camera_in_robot_(calibration.prior_camera_in_robot) {}

void CalibrationPhase::Start(Time now, double heading) {
  if (!options_.enabled || status_ != CalibrationState::kNone) return;
  status_ = CalibrationState::kRunning;
  start_ = now;
  target_heading_ = heading;
  at_rest_ = false;
  rest_since_ = now;
}

void CalibrationPhase::OnScan(const LaserScan& scan) {
  if (status_ != CalibrationState::kRunning) return;
  scans_.push_back(scan);
  if (scans_.size() > kKeptScans) scans_.erase(scans_.begin());
}

void CalibrationPhase::OnFrame(const RgbdFrame& frame) {
  if (status_ != CalibrationState::kRunning || !at_rest_) return;
  if (frame.stamp - rest_since_ < options_.settle) return;
  pending_frame_ = frame;
}

double CalibrationPhase::Step(Time now, double heading) {
  if (status_ != CalibrationState::kRunning) return 0.0;
  if (now - start_ >= options_.budget) {
    Finish();
    return 0.0;
  }
  const double error = NormalizeAngle(target_heading_ - heading);
  if (!at_rest_) {
    if (std::abs(error) > options_.heading_tolerance) {
      return error > 0.0 ? options_.turn_rate : -options_.turn_rate;
    }
    at_rest_ = true;
    rest_since_ = now;
    return 0.0;
  }
  // At rest: a frame taken after settling, paired with the nearest scan.
  if (pending_frame_) {
    const LaserScan* best = nullptr;
    for (const LaserScan& s : scans_) {
      if (AbsDiff(s.stamp, pending_frame_->stamp) > options_.max_pair_gap) continue;
      if (!best ||
          AbsDiff(s.stamp, pending_frame_->stamp) < AbsDiff(best->stamp, pending_frame_->stamp)) {
        best = &s;
      }
    }
    if (best) {
      views_.push_back({std::move(*pending_frame_), *best});
      pending_frame_.reset();
      if (static_cast<int>(views_.size()) >= options_.views) {
        Finish();
        return 0.0;
      }
      target_heading_ = NormalizeAngle(target_heading_ + 2.0 * std::numbers::pi / options_.views);
      at_rest_ = false;
    }
  }
  return 0.0;
}

void CalibrationPhase::Finish() {
  if (views_.empty()) {
    status_ = CalibrationState::kRefused;
    refusal_ = "no views: no Kinect frame paired with a LIDAR scan within the " +
               std::to_string(std::chrono::duration<double>(options_.budget).count()) + " s budget";
    return;
  }
  Result<perception::CalibrationResult> r =
      perception::CalibrateKinect(views_, calibration_options_);
  views_.clear();
  scans_.clear();
  if (!r.ok()) {
    status_ = CalibrationState::kRefused;
    refusal_ = r.status().message();
    return;
  }
  result_ = std::move(r).value();
  camera_in_robot_ = result_->camera_in_robot;
  status_ = CalibrationState::kOk;
}

}  // namespace cartomatic::node
