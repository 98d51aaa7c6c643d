// RobotNode's RGB-D side: the Kinect's frames, the calibration phase that
// consumes them at the start (issue 14 §3), the RGB-D keyframes and their
// end-of-run upload (issue 14 §4), and the object detector that sees each
// keyframe (issue 16). The rest of RobotNode is in robot_node.cpp.
#include <chrono>
#include <iterator>
#include <utility>

#include "robot/node/robot_node.h"

namespace cartomatic::node {

// --- RGB-D keyframes (issue 14 §4). ---
std::vector<RgbdKeyframe> RobotNode::TakeRgbdKeyframes() {
  std::vector<RgbdKeyframe> keyframes = rgbd_keyframer_.Take();
  // The last keyframe's full-resolution copy (at most one keyframe a
  // min_period, taken every tick) for the end-of-run upload.
  if (std::optional<RgbdKeyframe> full = rgbd_keyframer_.TakeFullResolution();
      full && !keyframes.empty()) {
    rgbd_journal_.Keep(std::move(*full), keyframes.back().frame.intrinsics.width);
  }
  // Issue 16: the object detector sees each keyframe.
  if (objects_ && !keyframes.empty()) {
    // Not the views of a fast turn (rgbd5's keyframes for the 3D map): with
    // them the 3-robot objects mission listed the start area's chair twice.
    for (const RgbdKeyframe& k : keyframes) {
      if (k.fast_turn) continue;
      // The scan nearest the frame's stamp (robot frame at the scan's time).
      const LaserScan* nearest = nullptr;
      for (const LaserScan& scan : recent_scans_) {
        if (nearest == nullptr || std::chrono::abs(scan.stamp - k.frame.stamp) <
                                      std::chrono::abs(nearest->stamp - k.frame.stamp)) {
          nearest = &scan;
        }
      }
      std::vector<Eigen::Vector2d> lidar;
      if (nearest != nullptr) {
        for (const Eigen::Vector2f& p : slam_.ScanPoints(*nearest, 6.0)) {
          lidar.push_back(p.cast<double>());
        }
      }
      objects_->OnKeyframe(k, lidar);
    }
    QueueObjectDetections(objects_->Take());  // To the station (object_outbox.h).
  }
  return keyframes;
}

std::vector<RgbdKeyframe> RobotNode::TakeRgbdUpload(Time now) {
  if (recording_keyframes()) return {};
  return rgbd_journal_.TakeUpload(now);
}

std::optional<RgbdKeyframe> RobotNode::TakeFullResolutionRgbdKeyframe() {
  return rgbd_keyframer_.TakeFullResolution();
}

// The calibrated extrinsic when the calibration succeeded, else the prior
// (the nominal mount).
Eigen::Isometry3d RobotNode::RgbdKeyframeMount() const { return calibration_.camera_in_robot(); }

// --- RGB-D (issue 14). ---------------------------------------------------
void RobotNode::OnRgbdFrame(const RgbdFrame& frame) {
  OnCalibrationFrame(frame);  // Issue 14 §3: the calibration phase at the mission's start.
  // Issue 14 §4 (a refusal is in its stats); none while the mount is being
  // estimated: those frames would be placed with the prior.
  if (calibration_.status() != CalibrationState::kRunning) (void)rgbd_keyframer_.OnFrame(frame);
  ++rgbd_received_;
  latest_rgbd_ = frame;
  rgbd_queue_.push_back(frame);
  while (rgbd_queue_.size() > kRgbdQueueCapacity) {
    rgbd_queue_.pop_front();
    ++rgbd_dropped_;
  }
}

std::vector<RgbdFrame> RobotNode::TakeRgbdFrames() {
  std::vector<RgbdFrame> frames(std::make_move_iterator(rgbd_queue_.begin()),
                                std::make_move_iterator(rgbd_queue_.end()));
  rgbd_queue_.clear();
  return frames;
}

// --- RGB-D calibration (issue 14 §3) ---

void RobotNode::OnCalibrationFrame(const RgbdFrame& frame) { calibration_.OnFrame(frame); }

// --- objects (issue 16) ---

void RobotNode::SetObjectClassifier(
    std::shared_ptr<const perception::ObjectClassifier> classifier) {
  if (classifier == nullptr) {
    objects_.reset();
    return;
  }
  ObjectReporterOptions objects = options_.objects;
  objects.lidar_origin = options_.slam.sensor_in_robot.translation();  // For the LIDAR veto.
  objects_.emplace(objects, std::move(classifier));
}

// --- Objects (issue 16 §4). ---
void RobotNode::QueueObjectDetections(std::vector<ObjectDetection> detections) {
  for (ObjectDetection& d : detections) object_outbox_.Push(std::move(d));
}

}  // namespace cartomatic::node
