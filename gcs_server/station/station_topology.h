// The mission's topological map at the station (issue 15 §3–4): rooms,
// corridors, doors and their graph (shared/mapping/topology.h) computed from
// the mission's global map — live while it runs, on the final map after.
//
// Computed on the station's timer while a mission runs (on_timer) and on
// demand, by whoever asks (a download or the dashboard's poll on an HTTP
// thread), under this class's own mutex and never under the
// station's: the caller fetches the map (a short copy under the station's
// lock) only when Fresh() says the cached result is stale. The result is
// recomputed at most once per min_interval of wall time (UpdateTopology,
// which reuses the previous result when the map's cells did not change, so
// an ended mission's map — final, or still getting its final optimisation —
// costs a comparison per interval).
//
// Thread-safety: every public member is safe from any thread.
#ifndef CARTOMATIC_GCS_SERVER_STATION_STATION_TOPOLOGY_H_
#define CARTOMATIC_GCS_SERVER_STATION_STATION_TOPOLOGY_H_

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>

#include "shared/core/grid2d.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/mapping/topology.h"

namespace cartomatic::gcs {

struct StationTopologyOptions {
  mapping::TopologyOptions topology;
  Duration min_interval = std::chrono::seconds(5);  // Between two live recomputes (wall).
  // The station's timer (GroundStation::Tick) brings a live mission's
  // topology up to date every min_interval, after the tick's outbox went out
  // and outside the station's lock, so that a download or the dashboard's
  // poll gets it without computing (walls4). false: on demand only.
  bool on_timer = true;
};

struct TopologySnapshot {
  mapping::Topology topology;
  uint64_t version = 0;  // Grows by one each time the spaces, doors or edges change.
  bool final = false;    // Of an ended mission's map.
  double compute_ms = 0.0;
  Time computed{};  // Wall time.
};

class StationTopology {
 public:
  // `clock` (wall time) is borrowed and must outlive this.
  // REQUIRES: mapping::ValidateTopologyOptions(options.topology).ok().
  StationTopology(const StationTopologyOptions& options, const Clock* clock);

  // The cached result if it is younger than min_interval and of the same
  // kind (`final`: the mission has ended), else nullptr: the caller then
  // fetches the map and calls Update.
  std::shared_ptr<const TopologySnapshot> Fresh(bool final) const;
  // The cached result whatever its age (nullptr: none yet).
  std::shared_ptr<const TopologySnapshot> Cached() const;

  // Brings the result up to date with `map` (the mission's map now, or its
  // final map) and returns it. Errors: ComputeTopology's.
  Result<std::shared_ptr<const TopologySnapshot>> Update(const Grid2D<uint8_t>& map, bool final);

 private:
  const StationTopologyOptions options_;
  const Clock* clock_;
  mutable std::mutex mu_;
  std::shared_ptr<const TopologySnapshot> current_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_STATION_TOPOLOGY_H_
