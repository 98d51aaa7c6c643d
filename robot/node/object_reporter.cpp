#include "robot/node/object_reporter.h"

#include <algorithm>

namespace cartomatic::node {

Status ValidateObjectReporterOptions(const ObjectReporterOptions& o) {
  if (!(o.min_objectness >= 0.0 && o.min_objectness <= 1.0)) {
    return InvalidArgumentError("objects.min_objectness must be in [0, 1]");
  }
  if (o.max_per_frame < 1) return InvalidArgumentError("objects.max_per_frame must be >= 1");
  if (o.max_pending < 1) return InvalidArgumentError("objects.max_pending must be >= 1");
  if (o.lidar_veto_beams < 0) return InvalidArgumentError("objects.lidar_veto_beams must be >= 0");
  if (!(o.lidar_veto_margin >= 0.0) || !(o.lidar_veto_height >= 0.0)) {
    return InvalidArgumentError("objects.lidar_veto_margin and lidar_veto_height must be >= 0 (m)");
  }
  if (Status s = perception::ValidateObjectDetectionOptions(o.detection); !s.ok()) {
    return s.WithContext("objects.detection");
  }
  return Status::Ok();
}

ObjectReporter::ObjectReporter(const ObjectReporterOptions& options,
                               std::shared_ptr<const perception::ObjectClassifier> classifier)
    : options_(options), classifier_(std::move(classifier)) {
  CARTO_CHECK(classifier_ != nullptr);
  CARTO_CHECK(ValidateObjectReporterOptions(options_).ok());
  if (!options_.send_crops) options_.detection.crop_max_side = 0;
}

int ObjectReporter::OnKeyframe(const RgbdKeyframe& kf,
                               std::span<const Eigen::Vector2d> lidar_points) {
  ++stats_.frames;
  Result<perception::ObjectDetectionResult> r =
      perception::DetectObjects(kf.frame, kf.camera_in_robot, lidar_points, options_.detection);
  if (!r.ok()) {
    ++stats_.failed;
    return 0;
  }
  stats_.candidates += r->candidates.size();
  std::vector<ObjectDetection> kept;
  for (perception::ObjectCandidate& c : r->candidates) {
    // The footprint the view saw (a truncated view's completion may go the
    // wrong way: the veto tests only what was seen there).
    ObjectDetection seen;
    seen.footprint_centre = c.detection.footprint_centre;
    seen.footprint_half = c.detection.footprint_half;
    seen.footprint_yaw = c.detection.footprint_yaw;
    classifier_->Classify(kf.camera_in_robot, c, options_.classify);
    if (c.detection.objectness < options_.min_objectness) {
      ++stats_.rejected;
      continue;
    }
    if (options_.lidar_veto_beams > 0 && c.detection.height >= options_.lidar_veto_height &&
        perception::LidarBeamsThrough(c.detection.truncated ? seen : c.detection, lidar_points,
                                      options_.lidar_origin,
                                      options_.lidar_veto_margin) >= options_.lidar_veto_beams) {
      ++stats_.rejected;
      ++stats_.vetoed;
      continue;
    }
    kept.push_back(std::move(c.detection));
  }
  std::stable_sort(kept.begin(), kept.end(),
                   [](const ObjectDetection& a, const ObjectDetection& b) {
                     return a.objectness > b.objectness;
                   });
  if (static_cast<int>(kept.size()) > options_.max_per_frame) {
    stats_.rejected += kept.size() - static_cast<size_t>(options_.max_per_frame);
    kept.resize(static_cast<size_t>(options_.max_per_frame));
  }
  for (ObjectDetection& d : kept) {
    d.seq = next_seq_++;
    d.stamp = kf.frame.stamp;
    d.robot_pose = kf.pose;
    d.lidar_keyframe_seq = kf.lidar_keyframe_seq;
    pending_.push_back(std::move(d));
    ++stats_.detections;
  }
  while (pending_.size() > options_.max_pending) {
    pending_.pop_front();
    ++stats_.dropped;
  }
  return static_cast<int>(kept.size());
}

std::vector<ObjectDetection> ObjectReporter::Take() {
  std::vector<ObjectDetection> out(std::make_move_iterator(pending_.begin()),
                                   std::make_move_iterator(pending_.end()));
  pending_.clear();
  return out;
}

}  // namespace cartomatic::node
