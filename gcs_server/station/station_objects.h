// The mission's objects at the station (issue 16 §3-4): every robot's
// detections (ObjectDetection, over DDS) kept and fused into one entry per
// object (object_fusion.h) at the best poses the station has — the robot's
// own pose at the detection's stamp moved by the correction the station's
// pose graph found for that robot's nearest LIDAR keyframe in time
// (StationGraph::CorrectedAt, as the 3D map does; the detection carries
// lidar_keyframe_seq for that pairing), or the robot's pose without a graph.
//
// Fused on demand, by whoever asks (the live poll, a download), under this
// class's own mutex, never under the station's: new detections are fused
// incrementally; when the graph has re-optimised since (the caller passes its
// optimisation count) everything is re-placed and fused again from scratch,
// at most once per min_refuse_interval of wall time.
//
// Ids are stable: an object keeps its id across updates and re-fusions (the
// dashboard and `objects?since=` rely on it). Each view remembers the id of
// the object it was last listed in; a new snapshot's object takes the id most
// of its views had (greedily, the largest vote first: when two objects merge
// the merged one keeps the id of the larger, when one splits the larger part
// keeps it), and an object none of whose views was listed gets a new id.
// Ids start at 1 and are never reused.
//
// Thread-safety: every public member is safe from any thread.
#ifndef CARTOMATIC_GCS_SERVER_STATION_STATION_OBJECTS_H_
#define CARTOMATIC_GCS_SERVER_STATION_STATION_OBJECTS_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <tuple>
#include <vector>

#include "gcs_server/station/object_fusion.h"
#include "shared/core/objects.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::gcs {

struct StationObjectsOptions {
  ObjectFusionOptions fusion = {};
  // Detections kept per mission (≈ 200 bytes each, crops ≤ 7 kB): beyond,
  // new ones are refused and counted, never silently lost.
  size_t max_detections = 200000;
  Duration min_refuse_interval = std::chrono::seconds(5);  // Wall time.
};

Status ValidateStationObjectsOptions(const StationObjectsOptions& options);

struct StationObjectsStats {
  size_t detections = 0;  // Held.
  size_t refused = 0;     // Over max_detections.
  size_t duplicates = 0;  // The same (robot, seq, stamp) again.
  size_t crops = 0;       // Held detections with a crop.
  int refusions = 0;      // From scratch, after re-optimisations.
  int fused_for_optimization = -1;
  double last_fusion_ms = 0.0;    // Of the last Snapshot that fused anything.
  double views_per_second = 0.0;  // Fusion rate of that call.
  ObjectFusionStats fusion;
};

// One object as served (objects.json, the dashboard), listed in first_seen
// order; its id is stable (header comment).
struct StationObject {
  int id = 0;
  FusedObject object;
};

struct ObjectsSnapshot {
  uint64_t version = 0;  // Increases whenever the objects may have changed.
  std::vector<StationObject> objects;
  StationObjectsStats stats;
};

class StationObjects {
 public:
  // The best mission-frame pose of robot `robot` at `stamp`, given its own estimate.
  using Placer = std::function<Pose2(int robot, Time stamp, const Pose2& front_end)>;

  // `clock` (wall time, for the re-fusion rate) is borrowed and must outlive this.
  // REQUIRES: ValidateStationObjectsOptions(options).ok().
  StationObjects(const StationObjectsOptions& options, const Clock* clock);

  // Keeps the detection (once per (robot, seq, stamp)); kUnavailable
  // beyond max_detections.
  Status Add(int robot, const ObjectDetection& detection);

  // The fused objects, brought up to date at `placer`'s poses (a negative
  // `optimization`: the poses are final, never re-fuse).
  ObjectsSnapshot Snapshot(const Placer& placer, int optimization);
  // The version the next Snapshot would report if nothing else arrives.
  uint64_t version() const;
  StationObjectsStats Stats() const;

 private:
  struct Held {
    int robot = 0;
    ObjectDetection detection;  // Without its crop (below).
    std::shared_ptr<const RgbThumbnail> crop;
  };
  // REQUIRES mu_ held.
  void Fuse(const Held& held, const Placer& placer);
  // The objects' stable ids (header comment). REQUIRES mu_ held.
  std::vector<int> AssignIds(const std::vector<FusedObject>& objects);

  const StationObjectsOptions options_;
  const Clock* clock_;
  mutable std::mutex mu_;
  std::vector<Held> held_;
  std::set<std::tuple<int, uint32_t, int64_t>> seen_;  // (robot, seq, stamp in us).
  ObjectFuser fuser_;
  size_t fused_ = 0;  // held_[0, fused_) are in fuser_.
  uint64_t version_ = 0;
  std::optional<Time> last_refusion_;
  std::map<ViewKey, int> view_ids_;  // The id of the object each view was last listed in.
  int next_id_ = 1;
  StationObjectsStats stats_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_STATION_OBJECTS_H_
