// The ground station's side of its pose graph (station_graph.h): the graph
// of a mission, the rebuilt map swapped in, the final map awaited by a
// download, the trajectories moved by the corrections. GroundStation members
// declared in ground_station.h; kept apart from ground_station.cpp.
#include <algorithm>
#include <cstdio>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/store_rows.h"

namespace cartomatic::gcs {

std::shared_ptr<StationGraph> GroundStation::MakeGraph(int64_t mission) {
  if (!options_.optimize_map) return nullptr;
  StationGraphOptions options = options_.graph;
  options.graph.map = options_.map;
  return std::make_shared<StationGraph>(
      options, clock_, [this, mission](mapping::GlobalMap rebuilt, const MapOptimization& o) {
        OnGraphMap(mission, std::move(rebuilt), o);
      });
}

void GroundStation::OnGraphMap(int64_t mission, mapping::GlobalMap rebuilt,
                               const MapOptimization& o) {
  Outbox out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const bool live = live_mission_ && live_mission_->info.id == mission;
    Live* m = live ? live_mission_.get()
                   : (finishing_ && finishing_->info.id == mission ? finishing_.get() : nullptr);
    if (m == nullptr || !m->graph) return;  // A mission gone since (a new one started).
    // What the graph has not taken yet is in the live map: it stays, at its
    // corrected pose.
    for (const auto& [robot, keyframe] : m->graph->Pending()) {
      Keyframe placed = keyframe;
      placed.pose = m->graph->Corrected(robot, keyframe);
      (void)InsertKeyframe(placed, keyframe.stamp, &rebuilt);
    }
    m->map.Replace(std::move(rebuilt));
    m->info.optimization = o;
    if (o.final) {
      std::fprintf(stderr,
                   "gcs-server: mission %lld's final map: %d keyframes, %d closures (%d between "
                   "robots), solve %.0f ms, rebuild %.0f ms\n",
                   static_cast<long long>(mission), o.keyframes, o.closures, o.inter_robot_closures,
                   o.last_solve_ms, o.last_rebuild_ms);
    }
    // The fleet state (every Tick) carries the live mission's optimisation;
    // the mission API the ended one's.
    if (live) {
      FlushTiles(&out);
    } else {
      std::vector<mapping::VersionedTile> changed = m->map.TakeChanged();
      for (const mapping::VersionedTile& v : changed) {
        store_->AppendTile(RowOfTile(mission, kGlobalLayer, v));
      }
      for (TileBatch& batch : SplitIntoBatches(changed))
        out.tiles.push_back({mission, std::move(batch)});
      UpdateCoverage(m);
      if (last_ended_ && last_ended_->id == mission) {
        last_ended_->optimization = o;
        last_ended_->explored_m2 = m->info.explored_m2;
        last_ended_->coverage = m->info.coverage;
      }
    }
    Post(&out);
  }
  Deliver();
}

void GroundStation::AwaitFinalMap(int64_t mission) const {
  if (options_.final_map_timeout <= Duration::zero()) return;
  std::shared_ptr<StationGraph> graph;
  {
    std::lock_guard<std::mutex> lock(mu_);
    // One wait per mission: the parts of a bundle do not each wait again.
    if (finishing_ && finishing_->info.id == mission && final_wait_expired_ != mission) {
      graph = finishing_->graph;
    }
  }
  if (graph && !graph->WaitFinal(options_.final_map_timeout)) {
    std::fprintf(stderr,
                 "gcs-server: mission %lld's final map optimisation is still running; serving "
                 "the map as it is\n",
                 static_cast<long long>(mission));
    std::lock_guard<std::mutex> lock(mu_);
    final_wait_expired_ = mission;
  }
}

std::vector<PoseRow> GroundStation::Optimized(int64_t mission, std::vector<PoseRow> rows) const {
  std::shared_ptr<StationGraph> graph;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const Live* m : {live_mission_.get(), finishing_.get()}) {
      if (m && m->info.id == mission) graph = m->graph;
    }
  }
  if (!graph) {
    // A mission read back from the store: at its replayed graph's poses when
    // its 3D map loaded them (station_map3d_glue.cpp), else as the robots
    // estimated.
    std::shared_ptr<const PoseCorrections> poses;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (const auto it = stored_poses_.find(mission); it != stored_poses_.end()) {
        poses = it->second;
      }
    }
    if (poses) {
      for (PoseRow& row : rows) {
        row.pose = poses->CorrectedAt(row.robot, TimeOfSeconds(row.t), row.pose);
      }
    }
    return rows;
  }
  for (PoseRow& row : rows)
    row.pose = graph->CorrectedAt(row.robot, TimeOfSeconds(row.t), row.pose);
  return rows;
}

}  // namespace cartomatic::gcs
