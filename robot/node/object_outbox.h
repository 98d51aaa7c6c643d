// The robot's detections on their way to the station (issue 16 §4,
// docs/protocol.md "ObjectDetection"): the detector (robot/perception, fed by
// RobotNode) pushes each object candidate it saw in an RGB-D frame; the node's
// DDS side takes them at every clock and publishes them. The outbox numbers
// them (ObjectDetection::seq, one per detection of the robot), keeps at most
// `capacity` waiting (the oldest dropped and counted beyond), and holds the
// crops to the bandwidth budget: a detection keeps its crop only while the
// token bucket of `crop_rate` crops per second (burst `crop_burst`, in the
// stamps' time) has a token; beyond, it goes without (counted). Which
// detections carry a crop at all (the best view so far of a candidate) is the
// detector's choice.
//
// Pure state, driven by the detections' stamps; not thread-safe.
#ifndef CARTOMATIC_ROBOT_NODE_OBJECT_OUTBOX_H_
#define CARTOMATIC_ROBOT_NODE_OBJECT_OUTBOX_H_

#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include "shared/core/objects.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::node {

struct ObjectOutboxOptions {
  size_t capacity = 256;    // Detections waiting for the DDS side.
  double crop_rate = 0.5;   // Crops per second, on average.
  double crop_burst = 3.0;  // Crops at once after a quiet spell.
};

Status ValidateObjectOutboxOptions(const ObjectOutboxOptions& options);

struct ObjectOutboxStats {
  int64_t pushed = 0;
  int64_t dropped = 0;         // Oldest waiting ones dropped at capacity.
  int64_t crops = 0;           // Crops kept.
  int64_t crops_stripped = 0;  // Crops removed by the rate cap.
};

class ObjectOutbox {
 public:
  // REQUIRES: ValidateObjectOutboxOptions(options).ok().
  explicit ObjectOutbox(const ObjectOutboxOptions& options = {});

  // Numbers the detection (seq), applies the crop cap and queues it.
  void Push(ObjectDetection detection);
  // Everything waiting, oldest first.
  std::vector<ObjectDetection> Take();

  size_t waiting() const { return queue_.size(); }
  uint32_t next_seq() const { return next_seq_; }
  const ObjectOutboxStats& stats() const { return stats_; }

 private:
  ObjectOutboxOptions options_;
  std::deque<ObjectDetection> queue_;
  uint32_t next_seq_ = 0;
  double tokens_;
  bool stamped_ = false;
  Time last_stamp_{};
  ObjectOutboxStats stats_;
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_OBJECT_OUTBOX_H_
