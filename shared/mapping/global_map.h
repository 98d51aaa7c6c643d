// The mission's single global map, built at the ground station from every
// robot's keyframes (pose + scan). This is how the 2012 Cart-O-matic system
// produced its contest map (paper §V: the robots send their data and "the
// central station" computes the map), as opposed to merging the robots' own
// sub-sampled maps (robot/node FleetMap, which the robots use to explore).
//
// Keyframes go in with the robots' own insertion rules (scan_insertion.h). The
// map grows as keyframes arrive (no size to guess). Every change of a
// tile takes the next number of one map-wide sequence, so a client that holds
// versions up to N needs exactly the tiles with a version above N to catch up
// (docs/api.md "tiles_since").
//
// When the keyframes' poses change (the station's pose graph was solved,
// fleet_graph_map.h), the map is rebuilt from scratch at the new poses and
// swapped in with Replace: versions go on, and only the tiles whose cells
// differ from what was handed out get a new one.
#ifndef CARTOMATIC_SHARED_MAPPING_GLOBAL_MAP_H_
#define CARTOMATIC_SHARED_MAPPING_GLOBAL_MAP_H_

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "shared/core/fleet.h"
#include "shared/core/grid2d.h"
#include "shared/core/map_tiles.h"
#include "shared/core/occupancy_grid.h"
#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"
#include "shared/core/status.h"
#include "shared/mapping/frontier_detection.h"
#include "shared/mapping/scan_insertion.h"

namespace cartomatic::mapping {

// The area a mission's map may cover (mission frame, m): the floor plan's
// limits with a margin, or the mission's area.
struct MapExtent {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
  bool Contains(const Eigen::Vector2d& p) const {
    return p.x() >= min.x() && p.y() >= min.y() && p.x() <= max.x() && p.y() <= max.y();
  }
};

struct GlobalMapOptions {
  double resolution = 0.05;        // Cell size (m); the robots' SLAM resolution.
  ScanInsertionOptions insertion;  // The robots' rules (slam::SlamOptions::insertion).
  size_t max_beams = 8192;         // Longer scans are refused.
  double max_coordinate = 1.0e4;   // |x|, |y| of poses beyond this are refused (m).
  // Issue 18 §2: a keyframe 1 km away grew the grid to 20k x 20k cells (5 GB,
  // 15 s under the station's lock). A keyframe whose LIDAR is outside
  // `extent` is refused (kOutOfRange), and so is one that would grow the grid
  // beyond `max_cells` (16 M cells: 200 m x 200 m at 5 cm, 96 MB) or make
  // one side longer than `max_side_cells` (8192: 410 m at 5 cm; a keyframe
  // 1 km down a corridor makes a thin grid of few cells but no building).
  std::optional<MapExtent> extent;
  size_t max_cells = size_t{16} << 20;
  int max_side_cells = 8192;
  // Frontiers on the map as it is downloaded (ROS thresholds): free at or
  // below this percent; any other known cell counts as (maybe) an obstacle.
  int frontier_free_percent = 25;
  // Two cells of clearance: grazing beams leave free cells in wall bands.
  FrontierOptions frontiers = {.min_size = 0.3, .obstacle_clearance_cells = 2};
};

// OK, or kInvalidArgument naming what is wrong with the keyframe for a map
// with these options (the checks of GlobalMap::Insert).
Status ValidateKeyframe(const Keyframe& keyframe, const GlobalMapOptions& options);

// A tile of the map at one version, with the mission time of that version.
struct VersionedTile {
  MapTile tile;  // tile.version: the map-wide sequence number.
  double t = 0.0;
};

// A copy of a map's cells and options, for the whole-grid work (coverage
// areas, frontier search) done outside the lock that owns the map: copying the
// cells is one memcpy, the scans below are what took the station's lock for up
// to a second (issue 18 §2). Empty grid before any insert.
struct MapSnapshot {
  std::optional<OccupancyGrid> grid;
  GlobalMapOptions options;
};

// Area of the cells observed (free or occupied), m².
double ExploredArea(const MapSnapshot& map);
// Area of the cells observed free (at the download's threshold), m².
double FreeArea(const MapSnapshot& map);
// Centroids of frontier clusters (free cells next to unknown ones), mission frame.
std::vector<Eigen::Vector2d> FrontierCentroids(const MapSnapshot& map);

// Not thread-safe: owned by the station's state lock.
class GlobalMap {
 public:
  explicit GlobalMap(const GlobalMapOptions& options = {});

  // Inserts one keyframe: its scan seen from keyframe.pose *
  // keyframe.sensor_in_robot (the LIDAR, mission frame), at mission time `t`.
  // Errors (nothing inserted): kInvalidArgument for a scan with no beams, too
  // many beams, a zero angle increment, a pose that is not finite or absurdly
  // far, or a mount that is not finite; kOutOfRange for a LIDAR outside the
  // options' extent or a scan that would grow the grid beyond max_cells.
  Status Insert(const Keyframe& keyframe, double t);

  // Takes `rebuilt`'s cells (the same keyframes at new poses, built with the
  // same options); this map's versions go on. The next TakeChanged returns
  // every tile whose cells differ from the version last handed out, tiles the
  // rebuilt map no longer covers included (then unknown).
  void Replace(GlobalMap&& rebuilt);

  // The tiles changed since the last call, each with a new version.
  std::vector<VersionedTile> TakeChanged();
  // The latest version of every tile with a version above `since`, in version order.
  std::vector<VersionedTile> TilesSince(uint64_t since) const;
  // Highest version handed out (0 before any).
  uint64_t version() const { return sequence_; }
  // Continue numbering above `version` (after a restart, above what is stored).
  void ResumeVersionsAbove(uint64_t version) { sequence_ = std::max(sequence_, version); }

  bool empty() const { return !grid_.has_value(); }
  // 0..100 occupancy percent, kUnknownCell where unknown; empty grid before any insert.
  Grid2D<uint8_t> Encoded() const;
  // Area of the cells observed (free or occupied), m².
  double ExploredArea() const;
  // Area of the cells observed free (at the download's 25 % threshold), m²: the
  // numerator of a coverage fraction against a floor plan's reachable area.
  double FreeArea() const;
  // Centroids of frontier clusters (free cells next to unknown ones), mission frame.
  std::vector<Eigen::Vector2d> FrontierCentroids() const;
  // A copy of the cells for the functions above, outside the owner's lock.
  MapSnapshot Snapshot() const { return MapSnapshot{grid_, options_}; }
  int keyframes() const { return keyframes_; }

 private:
  GlobalMapOptions options_;
  std::optional<OccupancyGrid> grid_;
  uint64_t sequence_ = 0;
  // Latest version handed out per tile, with its time (for TilesSince).
  std::unordered_map<TileKey, VersionedTile, TileKeyHash> latest_;
  int keyframes_ = 0;
  double last_t_ = 0.0;         // Mission time of the last insert (stamps the changed tiles).
  std::vector<TileKey> stale_;  // Handed out before a Replace: to compare again.
};

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_GLOBAL_MAP_H_
