// The mission's walls at the station (issue 15 §2–4): shared/mapping/walls.h
// run on the station's mission map and every stored keyframe at the best pose
// the station has for it (the pose graph's correction, or the robot's own).
//
// Computed on demand, by whoever asks (a download on an HTTP thread), under
// this class's own mutex and never under the station's. Live missions: at
// most once per min_interval of wall time — a client polling faster gets the
// last result, so the dashboard cannot keep the station's cores busy. Ended
// missions: once, on the final map (the station waits for it), then kept.
//
// Thread-safety: every public member is safe from any thread.
#ifndef CARTOMATIC_GCS_SERVER_STATION_STATION_WALLS_H_
#define CARTOMATIC_GCS_SERVER_STATION_STATION_WALLS_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>

#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/mapping/walls.h"

namespace cartomatic::gcs {

struct StationWallsOptions {
  mapping::WallOptions walls;
  Duration min_interval = std::chrono::seconds(5);  // Wall time, live missions.
  size_t kept_missions = 4;                         // Cached results, newest ids kept.
};

struct StationWallsStats {
  int computations = 0;
  double last_compute_ms = 0.0;
  size_t last_walls = 0;
};

// A computed result with when (wall clock) and whether it is the final one.
struct MissionWalls {
  mapping::WallsResult result;
  Time computed{};
  bool final = false;
  size_t keyframes = 0;
};

class StationWalls {
 public:
  // Produces a mission's walls (map and keyframes read by the caller).
  using Compute = std::function<Result<MissionWalls>()>;

  StationWalls(StationWallsOptions options, const Clock* clock);

  const StationWallsOptions& options() const { return options_; }

  // The walls of `mission`: the cached ones when final, or when live and
  // computed less than min_interval ago; else `compute`'s, cached.
  Result<std::shared_ptr<const MissionWalls>> Get(int64_t mission, bool live,
                                                  const Compute& compute);
  StationWallsStats Stats() const;

 private:
  StationWallsOptions options_;
  const Clock* clock_;
  mutable std::mutex mu_;
  std::map<int64_t, std::shared_ptr<const MissionWalls>> cache_;
  StationWallsStats stats_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_STATION_WALLS_H_
