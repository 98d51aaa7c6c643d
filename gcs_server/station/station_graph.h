// The station's joint pose graph for one mission (shared/mapping/
// fleet_graph_map.h: every robot's keyframes, inter-robot closures, the map
// rebuilt from the optimised poses), run on its own worker thread so that a
// search, a solve or a rebuild never holds the station's lock (and never
// stalls live streaming).
//
// The station hands every keyframe it takes to Add (under its lock: a queue
// push) and inserts it into its live map at Corrected(): the robot's front-end
// pose moved by the correction the last solve found for that robot's nearest
// keyframe in time. The worker adds the queued keyframes to the graph; after
// a solve (at most one optimisation and rebuild per min_interval of wall time,
// the graph's own solves in between keep it consistent) it builds the map of
// every graphed keyframe at its optimised pose and calls the MapSink with it
// (no lock held). The sink swaps it into the live map, with the keyframes
// still queued (Pending()) inserted at their corrected poses, and publishes
// the tiles that changed. Finish() asks for the final optimisation (after the
// queue is drained); keyframes that arrive later (robots uploading what the
// station lacks after the end) get another one.
//
// Thread-safety: every public member is safe from any thread. Lock order: a
// caller may hold its own lock while calling Add/Pending/Corrected/status; the
// worker holds none of this class's locks while it calls the sink.
#ifndef CARTOMATIC_GCS_SERVER_STATION_STATION_GRAPH_H_
#define CARTOMATIC_GCS_SERVER_STATION_STATION_GRAPH_H_

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "gcs_server/station/pose_corrections.h"
#include "gcs_server/station/station_types.h"
#include "shared/core/fleet.h"
#include "shared/core/pose2.h"
#include "shared/core/time.h"
#include "shared/mapping/fleet_graph_map.h"
#include "shared/mapping/global_map.h"

namespace cartomatic::gcs {

struct StationGraphOptions {
  mapping::FleetGraphMapOptions graph;
  // Wall time between two live optimisations (solve + rebuild + swap): at
  // least this, and at least 4 times the last one took.
  Duration min_interval = std::chrono::seconds(5);
};

class StationGraph {
 public:
  // Called on the worker with the rebuilt map; `optimization` describes it.
  using MapSink =
      std::function<void(mapping::GlobalMap rebuilt, const MapOptimization& optimization)>;

  StationGraph(const StationGraphOptions& options, const Clock* clock, MapSink sink);
  ~StationGraph();  // Stops the worker (what is queued is dropped). Do not call from the sink.
  StationGraph(const StationGraph&) = delete;
  StationGraph& operator=(const StationGraph&) = delete;

  void Add(int robot, const Keyframe& keyframe);
  // The final optimisation, once the queue is drained.
  void Finish();
  // Waits (at most `timeout`) until a final optimisation that includes every
  // keyframe added before the call is applied (keyframes added while it waits
  // do not prolong it). True when it is (or Finish was never called).
  bool WaitFinal(Duration timeout) const;
  // Finish() was called and a final optimisation that includes every
  // keyframe added so far has been applied (its sink returned).
  bool FinalApplied() const;

  // The keyframe's pose corrected by its robot's nearest keyframe (in time) of
  // the last optimisation; its own pose before any.
  Pose2 Corrected(int robot, const Keyframe& keyframe) const;
  Pose2 CorrectedAt(int robot, Time stamp, const Pose2& front_end) const;
  // The queued keyframes (not yet in the graph), in arrival order.
  std::vector<std::pair<int, Keyframe>> Pending() const;
  MapOptimization status() const;

 private:
  void Run();
  void Optimize(mapping::FleetGraphMap& graph, bool final);

  const StationGraphOptions options_;
  const Clock* clock_;
  MapSink sink_;

  mutable std::mutex mu_;
  mutable std::condition_variable cv_;  // Queue, finish, stop; and the final map applied.
  std::deque<std::pair<int, Keyframe>> queue_;
  bool stop_ = false;
  bool finish_requested_ = false;  // Finish() called: every later batch ends in a final solve.
  bool final_outstanding_ = false;
  uint64_t added_ = 0;           // Keyframes added...
  uint64_t taken_ = 0;           // ...taken from the queue into the graph...
  uint64_t final_through_ = 0;   // ...and in the last final optimisation's map.
  PoseCorrections corrections_;  // Of the last optimisation.
  MapOptimization status_;

  std::thread worker_;  // Last: started once everything above is built.
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_STATION_GRAPH_H_
