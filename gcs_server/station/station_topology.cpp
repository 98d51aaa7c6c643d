#include "gcs_server/station/station_topology.h"

#include <chrono>

namespace cartomatic::gcs {
namespace {

// Same spaces, doors and edges (ids, kinds, areas to the cell, door places).
bool SameGraph(const mapping::Topology& a, const mapping::Topology& b) {
  if (a.spaces.size() != b.spaces.size() || a.doors.size() != b.doors.size()) return false;
  for (size_t k = 0; k < a.spaces.size(); ++k) {
    if (a.spaces[k].kind != b.spaces[k].kind || a.spaces[k].area_m2 != b.spaces[k].area_m2 ||
        a.spaces[k].centroid != b.spaces[k].centroid) {
      return false;
    }
  }
  for (size_t k = 0; k < a.doors.size(); ++k) {
    if (a.doors[k].spaces != b.doors[k].spaces || a.doors[k].position != b.doors[k].position ||
        a.doors[k].width_m != b.doors[k].width_m) {
      return false;
    }
  }
  return true;
}

}  // namespace

StationTopology::StationTopology(const StationTopologyOptions& options, const Clock* clock)
    : options_(options), clock_(clock) {
  CARTO_CHECK(mapping::ValidateTopologyOptions(options.topology).ok());
}

std::shared_ptr<const TopologySnapshot> StationTopology::Fresh(bool final) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (!current_ || current_->final != final) return nullptr;
  return clock_->Now() - current_->computed < options_.min_interval ? current_ : nullptr;
}

std::shared_ptr<const TopologySnapshot> StationTopology::Cached() const {
  std::lock_guard<std::mutex> lock(mu_);
  return current_;
}

Result<std::shared_ptr<const TopologySnapshot>> StationTopology::Update(const Grid2D<uint8_t>& map,
                                                                        bool final) {
  // One computation at a time per mission; the station's lock is not held.
  std::lock_guard<std::mutex> lock(mu_);
  // Another caller (the timer, a download) computed it while this one waited.
  if (current_ && current_->final == final &&
      clock_->Now() - current_->computed < options_.min_interval) {
    return current_;
  }
  const auto t0 = std::chrono::steady_clock::now();
  Result<mapping::Topology> t =
      current_ ? mapping::UpdateTopology(current_->topology, map, options_.topology)
               : mapping::ComputeTopology(map, options_.topology);
  if (!t.ok()) return t.status();
  auto next = std::make_shared<TopologySnapshot>();
  next->compute_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  next->version = !current_                                  ? 1
                  : SameGraph(current_->topology, t.value()) ? current_->version
                                                             : current_->version + 1;
  next->topology = std::move(t).value();
  next->final = final;
  next->computed = clock_->Now();
  current_ = std::move(next);
  return current_;
}

}  // namespace cartomatic::gcs
