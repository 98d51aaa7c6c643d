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

const char* CalibrationStatusName(CalibrationStatus status) {
  switch (status) {
    case CalibrationStatus::kNone:
      return "none";
    case CalibrationStatus::kRunning:
      return "running";
    case CalibrationStatus::kOk:
      return "ok";
    case CalibrationStatus::kRefused:
      return "refused";
  }
  return "none";
}

CalibrationPhase::CalibrationPhase(const CalibrationPhaseOptions& options)
    : options_(options), camera_in_robot_(options.calibration.prior_camera_in_robot) {}

void CalibrationPhase::Start(Time now, double heading) {
  if (!options_.enabled || status_ != CalibrationStatus::kNone) return;
  status_ = CalibrationStatus::kRunning;
  start_ = now;
  target_heading_ = heading;
  at_rest_ = false;
  rest_since_ = now;
}

void CalibrationPhase::OnScan(const LaserScan& scan) {
  if (status_ != CalibrationStatus::kRunning) return;
  scans_.push_back(scan);
  if (scans_.size() > kKeptScans) scans_.erase(scans_.begin());
}

void CalibrationPhase::OnFrame(const RgbdFrame& frame) {
  if (status_ != CalibrationStatus::kRunning || !at_rest_) return;
  if (frame.stamp - rest_since_ < options_.settle) return;
  pending_frame_ = frame;
}

double CalibrationPhase::Step(Time now, double heading) {
  if (status_ != CalibrationStatus::kRunning) return 0.0;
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
    status_ = CalibrationStatus::kRefused;
    refusal_ = "no views: no Kinect frame paired with a LIDAR scan within the " +
               std::to_string(std::chrono::duration<double>(options_.budget).count()) + " s budget";
    return;
  }
  Result<perception::CalibrationResult> r =
      perception::CalibrateKinect(views_, options_.calibration);
  views_.clear();
  scans_.clear();
  if (!r.ok()) {
    status_ = CalibrationStatus::kRefused;
    refusal_ = r.status().message();
    return;
  }
  result_ = std::move(r).value();
  camera_in_robot_ = result_->camera_in_robot;
  status_ = CalibrationStatus::kOk;
}

}  // namespace cartomatic::node
