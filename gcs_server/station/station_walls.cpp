#include "gcs_server/station/station_walls.h"

#include <utility>

namespace cartomatic::gcs {

StationWalls::StationWalls(StationWallsOptions options, const Clock* clock)
    : options_(std::move(options)), clock_(clock) {}

Result<std::shared_ptr<const MissionWalls>> StationWalls::Get(int64_t mission, bool live,
                                                              const Compute& compute) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = cache_.find(mission);
  if (it != cache_.end()) {
    const MissionWalls& c = *it->second;
    if (c.final && !live) return it->second;
    if (live && clock_->Now() - c.computed < options_.min_interval) return it->second;
  }
  const auto start = std::chrono::steady_clock::now();
  Result<MissionWalls> computed = compute();
  if (!computed.ok()) return computed.status();
  computed->computed = clock_->Now();
  computed->final = !live;
  ++stats_.computations;
  stats_.last_compute_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  stats_.last_walls = computed->result.walls.size();
  auto shared = std::make_shared<const MissionWalls>(std::move(computed).value());
  cache_[mission] = shared;
  while (cache_.size() > options_.kept_missions) cache_.erase(cache_.begin());  // Oldest id.
  return shared;
}

StationWallsStats StationWalls::Stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

}  // namespace cartomatic::gcs
