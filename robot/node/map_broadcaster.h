// The robot's outbox to the fleet and the ground station: its map as tiles at
// the fleet's share level (paper §V: "each robot broadcasts ... a sub-sampled
// map"), paced, and the scans SLAM inserted, as keyframes for the station's map.
#ifndef CARTOMATIC_ROBOT_NODE_MAP_BROADCASTER_H_
#define CARTOMATIC_ROBOT_NODE_MAP_BROADCASTER_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "robot/node/fleet_map.h"
#include "shared/core/fleet.h"
#include "shared/core/map_tiles.h"
#include "shared/core/occupancy_grid.h"
#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"
#include "shared/core/time.h"

namespace cartomatic::node {

struct MapBroadcasterOptions {
  int share_level = 1;         // Broadcast map = SLAM grid sub-sampled by 2^this.
  double tile_period = 1.0;    // Broadcast changed map tiles this often (s).
  size_t max_keyframes = 512;  // Kept when nobody takes them, oldest dropped (not in the config).
};

// Not thread-safe; owned by the node's thread.
class MapBroadcaster {
 public:
  // `grid` (the SLAM grid: its dirty tiles are taken here) and `fleet` (the
  // robot's fleet map: the own tiles are stored there as they are extracted)
  // are borrowed and must outlive this. `sensor_in_robot` is the LIDAR mount
  // the keyframes carry.
  // REQUIRES: fleet's resolution is grid's times 2^share_level.
  MapBroadcaster(int robot, const MapBroadcasterOptions& options, const Pose2& sensor_in_robot,
                 OccupancyGrid* grid, FleetMap* fleet);
  MapBroadcaster(const MapBroadcaster&) = delete;
  MapBroadcaster& operator=(const MapBroadcaster&) = delete;

  // Extracts the grid's tiles changed since the last extraction at share_level,
  // stores them in the fleet map and queues them for broadcast.
  void Refresh();

  // Every tile_period (the first call at once): Refresh, then the queued
  // tiles, the latest version of each key only; empty in between. The first
  // call returns every tile the grid has changed since it was made.
  std::vector<MapTile> TakeTiles(Time now);

  // Queues the scan SLAM inserted at `pose`, with the next sequence number.
  void AddKeyframe(const LaserScan& scan, const Pose2& pose);
  // The queued keyframes, oldest first.
  std::vector<Keyframe> TakeKeyframes();
  // Keyframes recorded so far (the next one's seq).
  uint32_t keyframes_recorded() const { return keyframe_seq_; }

  // Moves the broadcast deadline by `shift` (the own clock restarted).
  void RebaseTime(Duration shift);

 private:
  int robot_;
  MapBroadcasterOptions options_;
  Pose2 sensor_in_robot_;
  OccupancyGrid* grid_;
  FleetMap* fleet_;
  std::vector<MapTile> pending_;  // Extracted, not yet taken for broadcast.
  Time last_tiles_{};
  std::vector<Keyframe> keyframes_;
  uint32_t keyframe_seq_ = 0;
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_MAP_BROADCASTER_H_
