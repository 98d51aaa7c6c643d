// Objects on the robot (issue 16 §1-2 and the robot side of §4): the
// detector and the classifier (robot/perception) run on the RGB-D keyframes
// (rgbd_keyframer.h: at most one per min_period, after the calibration, with
// the SLAM pose interpolated to the frame and the calibrated mount), and the
// detections that are objects (objectness at least min_objectness) queue for
// the station, which fuses them (docs/objects.md). The robot sends
// detections, not images: a footprint, a height, class probabilities and a
// small crop. Pure: the model arrives parsed (the executable reads its file).
#ifndef CARTOMATIC_ROBOT_NODE_OBJECT_REPORTER_H_
#define CARTOMATIC_ROBOT_NODE_OBJECT_REPORTER_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "robot/perception/object_classifier.h"
#include "robot/perception/object_detection.h"
#include "shared/core/objects.h"
#include "shared/core/pose2.h"
#include "shared/core/rgbd.h"
#include "shared/core/status.h"

namespace cartomatic::node {

struct ObjectReporterOptions {
  double min_objectness = 0.5;  // Candidates less likely to be objects are not sent.
  int max_per_frame = 12;       // The most object-like first.
  size_t max_pending = 64;      // Untaken detections kept, oldest dropped.
  bool send_crops = true;       // Crops (at most detection.crop_max_side px) with each detection.
  perception::ObjectDetectionOptions detection;
  perception::ObjectClassifyOptions classify;
  // The LIDAR veto (perception::LidarBeamsThrough): a candidate reaching
  // lidar_veto_height above the floor (the scan plane, 0.40 m, and a margin)
  // through whose footprint, shrunk by lidar_veto_margin, at least
  // lidar_veto_beams of the last scan's beams passed is not an object: a
  // solid object there would have stopped them. 0 beams: no veto.
  int lidar_veto_beams = 3;
  double lidar_veto_margin = 0.06;                         // m.
  double lidar_veto_height = 0.45;                         // m.
  Eigen::Vector2d lidar_origin = Eigen::Vector2d::Zero();  // The LIDAR in the robot frame (m).
  // The LIDAR's wall extent (perception::LidarWallExtent, objects8): a
  // candidate reaching lidar_veto_height whose visible face the scan
  // continues, as one line with gaps of at most lidar_wall_gap, to at least
  // lidar_wall_length is a piece of a wall, not an object. 0: off.
  double lidar_wall_length = 2.0;      // m.
  double lidar_wall_tolerance = 0.05;  // m, across the face's line.
  double lidar_wall_gap = 0.15;        // m, along it.
  // objects11: measure the wall extent on a line fitted to the scan points on
  // the face (perception::LidarWallExtentOnScanLine) rather than on the Kinect
  // rectangle's near side. false: objects8's line.
  bool lidar_wall_refit = true;
  // Fragments (objects8): a truncated view whose visible footprint is, on
  // both sides, below min_seen_share of its class's short side (the model's
  // median) is not sent — completing a sliver (mixed pixels at a
  // silhouette, a corner behind a jamb) to a whole object places it only to
  // within the object's size. 0: off.
  double min_seen_share = 0.5;
  // Slivers (objects11): a candidate whose image box is narrower than
  // min_image_side pixels across or down is a silhouette's mixed pixels (one
  // column or row of them), whole or truncated: no shape is measured from
  // it. The smallest catalogue object (a ball, ~0.18 m) spans ~6 px of the
  // mission's 160 px, 57° image at the 4.3 m range limit; half of that is 3.
  // 0: off.
  int min_image_side = 3;
  // Undersized whole views (objects11): a view not truncated whose segment
  // covers fewer than min_pixel_share of the pixels that its class's smallest
  // instance (short side x height, the model's) would cover at the view's
  // range is a piece of something (a far table's edge, a jamb's corner), not
  // that object whole. 0: off.
  double min_pixel_share = 0.5;
  // Keep a record of every classified candidate (ObjectCandidateRecord), for
  // the robot's objects.jsonl: tracing a fused object to its views.
  bool keep_records = false;
  // At most this many records (~0.3 kB each): later candidates are counted in
  // ObjectReporterStats::records_dropped, not kept, so a long mission's memory
  // stays bounded.
  size_t max_records = 20000;
};

// What became of one classified candidate (keep_records).
struct ObjectCandidateRecord {
  Time stamp;
  Pose2 robot_pose;           // SLAM pose at the frame (mission frame).
  ObjectDetection detection;  // Classified and completed, without its crop.
  Eigen::Vector2d seen_half = Eigen::Vector2d::Zero();  // The visible footprint's half extents.
  double lidar_wall_extent = -1.0;  // m; -1: not measured (below the scan plane, no scan).
  int lidar_beams_through = -1;     // -1: not tested.
  bool cut_top = false;             // The view's top was hidden (ObjectCandidate::cut_top).
  double range = 0.0;               // Median distance from the camera (m).
  std::array<int, 4> image_box = {0, 0, 0, 0};  // u0, v0, u1, v1 (pixels, inclusive).
  // "sent", "objectness", "sliver", "undersized", "fragment", "lidar_veto", "wall_extent",
  // "max_per_frame".
  std::string outcome;
};

Status ValidateObjectReporterOptions(const ObjectReporterOptions& options);

// The fragment rule (ObjectReporterOptions::min_seen_share): a truncated view
// whose visible footprint (half extents, m) is shorter on both sides than
// min_seen_share of its class's short side (m). 0 never is.
bool IsFragment(const Eigen::Vector2d& seen_half, bool truncated, double class_short_side,
                double min_seen_share);

// The sliver rule (ObjectReporterOptions::min_image_side): the image box
// (inclusive pixel bounds) is narrower than min_side pixels either way.
// min_side 0 never is.
bool IsSliver(int u0, int v0, int u1, int v1, int min_side);

// The undersized rule (ObjectReporterOptions::min_pixel_share): a whole view
// of `pixels` at `range` (m) with a camera of focal length `focal_px` covers
// less than min_share of class_short_side x class_height (m, the class's
// smallest) projected there. Truncated views and min_share 0 never are.
bool IsUndersized(int pixels, bool truncated, double range, double focal_px,
                  double class_short_side, double class_height, double min_share);

struct ObjectReporterStats {
  uint64_t frames = 0;           // Keyframes run.
  uint64_t failed = 0;           // Frames the detector refused (bad frame).
  uint64_t candidates = 0;       // Segments found.
  uint64_t rejected = 0;         // Below min_objectness or over max_per_frame.
  uint64_t vetoed = 0;           // Of those, by the LIDAR veto.
  uint64_t wall_vetoed = 0;      // Of those, by the LIDAR's wall extent.
  uint64_t fragments = 0;        // Of those, truncated fragments (min_seen_share).
  uint64_t slivers = 0;          // Of those, slivers (min_image_side).
  uint64_t undersized = 0;       // Of those, undersized whole views (min_pixel_share).
  uint64_t detections = 0;       // Queued.
  uint64_t dropped = 0;          // Not taken in time.
  uint64_t records_dropped = 0;  // Candidates not recorded: max_records reached.
};

class ObjectReporter {
 public:
  // REQUIRES: classifier != nullptr, ValidateObjectReporterOptions(options).ok().
  ObjectReporter(const ObjectReporterOptions& options,
                 std::shared_ptr<const perception::ObjectClassifier> classifier);

  // Detects and classifies the objects of one keyframe; lidar_points: the
  // LIDAR's points in the robot frame near the frame's time (may be empty),
  // for the detector and the LIDAR veto. Returns how many detections it
  // queued.
  int OnKeyframe(const RgbdKeyframe& keyframe, std::span<const Eigen::Vector2d> lidar_points);

  std::vector<ObjectDetection> Take();
  const ObjectReporterStats& stats() const { return stats_; }
  const std::vector<ObjectCandidateRecord>& records() const { return records_; }

 private:
  ObjectReporterOptions options_;
  std::shared_ptr<const perception::ObjectClassifier> classifier_;
  std::deque<ObjectDetection> pending_;
  uint32_t next_seq_ = 0;
  ObjectReporterStats stats_;
  std::vector<ObjectCandidateRecord> records_;
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_OBJECT_REPORTER_H_
