// The mission's coloured 3D map at the station (issue 14 §4): every robot's
// RGB-D keyframes (decimated, rgbd_keyframer.h) fused into a ColorMap3d
// (shared/mapping/color_map3d.h) at the best pose the station has for each —
// the robot's own pose moved by the correction the station's pose graph found
// for that robot's nearest LIDAR keyframe in time (StationGraph::CorrectedAt),
// or the robot's pose without a graph.
//
// Built on demand, by whoever asks for the points (a download on an HTTP
// thread), under this class's own mutex and never under the station's: new
// keyframes are inserted incrementally at their current best pose; when the
// pose graph has re-optimised since the last build (the caller passes its
// optimisation count), the map is rebuilt from scratch at the new poses — at
// most once per min_rebuild_interval of wall time, so a client polling every
// few seconds cannot keep the station's cores busy; between two rebuilds new
// keyframes go in at their corrected poses.
//
// Thread-safety: every public member is safe from any thread.
#ifndef CARTOMATIC_GCS_SERVER_STATION_STATION_MAP3D_H_
#define CARTOMATIC_GCS_SERVER_STATION_STATION_MAP3D_H_

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/rgbd.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/mapping/color_map3d.h"

namespace cartomatic::gcs {

struct StationMap3dOptions {
  mapping::ColorMap3dOptions map;
  size_t max_points = 300000;  // An export holds at most this many (decimated beyond).
  // Keyframes kept per mission (each ~100 KB at 160 x 120): beyond, new ones
  // are refused and counted (Stats().refused), never silently lost.
  size_t max_keyframes = 6000;
  Duration min_rebuild_interval = std::chrono::seconds(10);  // Wall time.
  // The robots' end-of-run flush (robot/node/rgbd_journal.h): a keyframe's
  // full-resolution copy replaces its decimated one while the copies held
  // stay within this many image bytes (5 B a pixel: ~700 at 640 x 480);
  // beyond, the decimated one stays and the copy is counted refused.
  size_t max_full_resolution_bytes = size_t{1} << 30;
};

struct StationMap3dStats {
  size_t keyframes = 0;             // Held.
  size_t refused = 0;               // Over max_keyframes, or invalid.
  size_t inserted = 0;              // Into the current map.
  int rebuilds = 0;                 // From scratch, after re-optimisations.
  int built_for_optimization = -1;  // The graph optimisation count the poses are from.
  double last_build_ms = 0.0;       // Of the last Points() that inserted anything.
  double frames_per_second = 0.0;   // Integration rate of that build.
  // The end-of-run flush: decimated keyframes replaced by their
  // full-resolution copies, and copies refused over the byte budget.
  size_t full_resolution = 0;
  size_t full_resolution_refused = 0;
  mapping::ColorMap3dStats map;
};

class StationMap3d {
 public:
  // The best mission-frame pose of robot `robot` at `stamp`, given its own
  // front-end estimate.
  using Placer = std::function<Pose2(int robot, Time stamp, const Pose2& front_end)>;

  // `clock` (wall time, for the rebuild rate) is borrowed and must outlive this.
  // REQUIRES: options.map.Validate().ok().
  StationMap3d(const StationMap3dOptions& options, const Clock* clock);

  // Keeps the keyframe (once per (robot, seq, stamp); a repeat is ignored):
  // true if it is new (the caller stores it), false for a repeat. A repeat
  // with a wider image is the robot's full-resolution copy (the end-of-run
  // flush): it replaces the held one (true: the caller stores it over the
  // stored row) and the next Points() rebuilds the map, within the rebuild
  // interval. Invalid frames are refused: kInvalidArgument naming the robot
  // and the seq; kOutOfRange beyond max_keyframes (or, for a copy, beyond
  // max_full_resolution_bytes).
  Result<bool> Add(int robot, const RgbdKeyframe& keyframe);

  // The map's exportable points, at most max_points, after bringing the map
  // up to date: new keyframes inserted at `placer`'s poses, or everything
  // re-placed when `optimization` (the graph's rebuild count) moved on and
  // the rebuild interval allows (a negative `optimization`: the poses are
  // final, never rebuild). kNotFound when no RGB-D keyframe arrived.
  Result<std::vector<mapping::ColorVoxelPoint>> Points(
      const Placer& placer, int optimization,
      mapping::ColorMap3d::PointKind kind = mapping::ColorMap3d::PointKind::kMean);

  StationMap3dStats Stats() const;
  // Keyframes held, without the map's lock (never blocked by a build): for
  // the mission list under the station's lock.
  size_t keyframes() const { return held_count_.load(std::memory_order_relaxed); }

 private:
  struct Held {
    int robot = 0;
    RgbdKeyframe keyframe;
  };
  // REQUIRES mu_ held. Add's repeat: a full-resolution copy replaces.
  Result<bool> Replace(int robot, const RgbdKeyframe& keyframe, const std::string& what);
  // REQUIRES mu_ held.
  void Insert(const Held& held, const Placer& placer);

  const StationMap3dOptions options_;
  const Clock* clock_;
  mutable std::mutex mu_;
  std::vector<Held> held_;
  std::atomic<size_t> held_count_{0};  // held_.size().
  // Sorted (robot, seq, stamp in us): a restarted node numbers from 0 again.
  std::vector<std::tuple<int, uint32_t, int64_t>> seen_;
  mapping::ColorMap3d map_;
  size_t inserted_ = 0;    // held_[0, inserted_) are in map_.
  bool replaced_ = false;  // A held keyframe replaced since the last build.
  size_t full_bytes_ = 0;  // Image bytes of the full-resolution copies held.
  std::optional<Time> last_rebuild_;
  StationMap3dStats stats_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_STATION_MAP3D_H_
