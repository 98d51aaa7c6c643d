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
  if (!(o.lidar_wall_length >= 0.0) || !(o.lidar_wall_tolerance >= 0.0) ||
      !(o.lidar_wall_gap >= 0.0)) {
    return InvalidArgumentError(
        "objects.lidar_wall_length, lidar_wall_tolerance and lidar_wall_gap must be >= 0 (m)");
  }
  if (!(o.min_pixel_share >= 0.0 && o.min_pixel_share <= 1.0)) {
    return InvalidArgumentError("objects.min_pixel_share must be in [0, 1]");
  }
  if (o.min_image_side < 0) return InvalidArgumentError("objects.min_image_side must be >= 0");
  if (!(o.min_seen_share >= 0.0 && o.min_seen_share <= 1.0)) {
    return InvalidArgumentError("objects.min_seen_share must be in [0, 1]");
  }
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

bool IsFragment(const Eigen::Vector2d& seen_half, bool truncated, double class_short_side,
                double min_seen_share) {
  return truncated && 2.0 * seen_half.maxCoeff() < min_seen_share * class_short_side;
}

bool IsSliver(int u0, int v0, int u1, int v1, int min_side) {
  return u1 - u0 + 1 < min_side || v1 - v0 + 1 < min_side;
}

bool IsUndersized(int pixels, bool truncated, double range, double focal_px,
                  double class_short_side, double class_height, double min_share) {
  if (truncated || min_share <= 0.0 || !(range > 0.0)) return false;
  const double scale = focal_px / range;  // Pixels per metre at the range.
  return pixels < min_share * class_short_side * class_height * scale * scale;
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
  constexpr size_t kNoRecord = static_cast<size_t>(-1);
  std::vector<size_t> kept_records;  // Index of each kept one's record, or kNoRecord.
  for (perception::ObjectCandidate& c : r->candidates) {
    // The footprint the view saw (a truncated view's completion may go the
    // wrong way: the veto tests only what was seen there).
    ObjectDetection seen;
    seen.footprint_centre = c.detection.footprint_centre;
    seen.footprint_half = c.detection.footprint_half;
    seen.footprint_yaw = c.detection.footprint_yaw;
    classifier_->Classify(kf.camera_in_robot, c, options_.classify);
    ObjectCandidateRecord record;
    const auto outcome = [&](const char* what) {
      if (!options_.keep_records) return false;
      if (records_.size() >= options_.max_records) {
        ++stats_.records_dropped;
        return false;
      }
      record.stamp = kf.frame.stamp;
      record.robot_pose = kf.pose;
      record.detection = c.detection;
      record.detection.crop = {};
      record.seen_half = seen.footprint_half;
      record.cut_top = c.cut_top;
      record.range = c.range;
      record.image_box = {c.u0, c.v0, c.u1, c.v1};
      record.outcome = what;
      records_.push_back(std::move(record));
      return true;
    };
    if (c.detection.objectness < options_.min_objectness) {
      ++stats_.rejected;
      outcome("objectness");
      continue;
    }
    if (IsSliver(c.u0, c.v0, c.u1, c.v1, options_.min_image_side)) {
      ++stats_.rejected;
      ++stats_.slivers;
      outcome("sliver");
      continue;
    }
    {
      const Eigen::Vector3d& smallest = classifier_->class_size_min(c.detection.best_class());
      if (IsUndersized(c.pixels, c.detection.truncated, c.range, kf.frame.intrinsics.fx,
                       smallest.y(), smallest.z(), options_.min_pixel_share)) {
        ++stats_.rejected;
        ++stats_.undersized;
        outcome("undersized");
        continue;
      }
    }
    if (IsFragment(seen.footprint_half, c.detection.truncated,
                   classifier_->class_size(c.detection.best_class()).y(),
                   options_.min_seen_share)) {
      ++stats_.rejected;
      ++stats_.fragments;
      outcome("fragment");
      continue;
    }
    const bool reaches_scan = c.detection.height >= options_.lidar_veto_height;
    if (options_.lidar_veto_beams > 0 && reaches_scan) {
      record.lidar_beams_through =
          perception::LidarBeamsThrough(c.detection.truncated ? seen : c.detection, lidar_points,
                                        options_.lidar_origin, options_.lidar_veto_margin);
      if (record.lidar_beams_through >= options_.lidar_veto_beams) {
        ++stats_.rejected;
        ++stats_.vetoed;
        outcome("lidar_veto");
        continue;
      }
    }
    // The LIDAR's wall extent of the face the view saw.
    if (reaches_scan && !lidar_points.empty()) {
      record.lidar_wall_extent =
          options_.lidar_wall_refit
              ? perception::LidarWallExtentOnScanLine(seen, lidar_points, options_.lidar_origin,
                                                      options_.lidar_wall_tolerance,
                                                      options_.lidar_wall_gap)
              : perception::LidarWallExtent(seen, lidar_points, options_.lidar_origin,
                                            options_.lidar_wall_tolerance, options_.lidar_wall_gap);
      if (options_.lidar_wall_length > 0.0 &&
          record.lidar_wall_extent >= options_.lidar_wall_length) {
        ++stats_.rejected;
        ++stats_.wall_vetoed;
        outcome("wall_extent");
        continue;
      }
    }
    kept.push_back(c.detection);
    kept_records.push_back(outcome("sent") ? records_.size() - 1 : kNoRecord);
  }
  std::vector<size_t> order(kept.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&kept](size_t a, size_t b) { return kept[a].objectness > kept[b].objectness; });
  if (static_cast<int>(order.size()) > options_.max_per_frame) {
    stats_.rejected += order.size() - static_cast<size_t>(options_.max_per_frame);
    for (size_t i = static_cast<size_t>(options_.max_per_frame); i < order.size(); ++i) {
      const size_t record = kept_records[order[i]];
      if (record != kNoRecord) records_[record].outcome = "max_per_frame";
    }
    order.resize(static_cast<size_t>(options_.max_per_frame));
  }
  std::vector<ObjectDetection> sorted;
  sorted.reserve(order.size());
  for (const size_t i : order) sorted.push_back(std::move(kept[i]));
  kept = std::move(sorted);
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
