#include "robot/node/map_broadcaster.h"

#include <map>
#include <utility>

#include "shared/core/status.h"
#include "shared/mapping/grid_tiles.h"

namespace cartomatic::node {

MapBroadcaster::MapBroadcaster(int robot, const MapBroadcasterOptions& options,
                               const Pose2& sensor_in_robot, OccupancyGrid* grid, FleetMap* fleet)
    : robot_(robot),
      options_(options),
      sensor_in_robot_(sensor_in_robot),
      grid_(grid),
      fleet_(fleet) {
  CARTO_CHECK(grid_ != nullptr && fleet_ != nullptr);
  CARTO_CHECK(options_.max_keyframes >= 1);
}

void MapBroadcaster::Refresh() {
  const std::vector<TileKey> dirty = grid_->tiles().TakeDirty();
  if (dirty.empty()) return;
  for (MapTile& tile : mapping::ExtractChangedTilesAtLevel(*grid_, dirty, options_.share_level)) {
    const Status s = fleet_->Update(robot_, tile);
    CARTO_CHECK(s.ok());  // Same resolution by construction.
    pending_.push_back(std::move(tile));
  }
}

std::vector<MapTile> MapBroadcaster::TakeTiles(Time now) {
  if (last_tiles_ != Time() && now - last_tiles_ < FromSeconds(options_.tile_period)) return {};
  last_tiles_ = now;
  Refresh();
  // Latest version of each key only.
  std::vector<MapTile> out;
  std::map<std::pair<int, int>, size_t> index;
  for (MapTile& t : pending_) {
    auto [it, inserted] = index.try_emplace({t.key.tx, t.key.ty}, out.size());
    if (inserted) {
      out.push_back(std::move(t));
    } else if (t.version > out[it->second].version) {
      out[it->second] = std::move(t);
    }
  }
  pending_.clear();
  return out;
}

void MapBroadcaster::AddKeyframe(const LaserScan& scan, const Pose2& pose) {
  if (keyframes_.size() >= options_.max_keyframes) keyframes_.erase(keyframes_.begin());
  keyframes_.push_back(Keyframe{keyframe_seq_++, scan.stamp, pose, sensor_in_robot_, scan});
}

std::vector<Keyframe> MapBroadcaster::TakeKeyframes() {
  std::vector<Keyframe> out;
  out.swap(keyframes_);
  return out;
}

void MapBroadcaster::RebaseTime(Duration shift) {
  if (last_tiles_ != Time()) last_tiles_ += shift;
}

}  // namespace cartomatic::node
