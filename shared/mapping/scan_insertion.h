// Scan insertion: how one range scan updates a log-odds grid (paper §II, the
// mapping step), the one rule that the robots' SLAM (robot/slam) and the
// station's global map (global_map.h) share.
//
// Each beam is a miss in every cell it crosses and, if it returned, a hit at
// its end cell (Thrun et al., "Probabilistic Robotics", ch. 9: the inverse
// sensor model). Free space along a return stops short of it: by hit_free_gap,
// and further on a grazing beam, which runs within grazing_free_cells cells of
// the surface it hits for grazing_free_cells * resolution / sin(angle) before
// its end (the surface's direction from the neighbouring returns). Without
// that, range noise, cell quantisation and another robot's slightly different
// pose carve the walls that the beams hit. On the 5-minute hospital drive the
// two gaps with SLAM's max_match_range took ATE from 0.062 m and wall recall
// 0.87 to 0.024 m and 0.92 (docs/slam.md).
#ifndef CARTOMATIC_SHARED_MAPPING_SCAN_INSERTION_H_
#define CARTOMATIC_SHARED_MAPPING_SCAN_INSERTION_H_

#include <Eigen/Core>
#include <vector>

#include "shared/core/occupancy_grid.h"
#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"

namespace cartomatic::mapping {

struct ScanInsertionOptions {
  double max_insert_range = 25.0;   // Returns beyond this are not hits; they only clear (m).
  double clear_range = 8.0;         // No-return beams and farther returns clear to here (m).
  double hit_free_gap = 0.10;       // Free space along a return stops this short of it (m).
  double grazing_free_cells = 1.0;  // ...or this many cells off a grazed surface; 0 = off.
  double max_free_gap = 1.0;        // Cap of the gap, grazing or not (m).
  // Returns beyond this are not hits: they only clear, up to max_free_range.
  // Off by default: 10 m gave the hospital drive 0.025 m, but MIT CSAIL's halls
  // need the far walls (docs/slam.md) (m).
  double max_hit_range = 1e9;
  double max_free_range = 1e9;  // No returning beam clears beyond this (m).
  double grow_margin = 2.0;     // Room kept between the map edge and any inserted point (m).
};

// One scan as the rays a map inserts: returns up to max_insert_range are hits;
// no-return beams and farther returns only clear, up to clear_range; readings
// below range_min (and NaN) are dropped.
struct ScanRays {
  struct Ray {
    Eigen::Vector2d end;  // World, mission frame.
    bool hit = false;
  };
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // The sensor.
  std::vector<Ray> rays;                             // In beam order.
  Eigen::Vector2d lo = Eigen::Vector2d::Zero();      // Bounding box of origin and ends.
  Eigen::Vector2d hi = Eigen::Vector2d::Zero();
};

// REQUIRES: `sensor` is the LIDAR's pose in the mission frame (robot pose *
// LIDAR mount); the scan is in the sensor frame.
ScanRays ComputeScanRays(const Pose2& sensor, const LaserScan& scan,
                         const ScanInsertionOptions& options);

// Cells whose obstacle state flipped, in update order: the feed of an
// incremental distance map (SLAM, paper §II Fig. 1). A cell can flip more than
// once within a scan; a consumer follows its final state.
struct ObstacleChanges {
  std::vector<CellIndex> became_obstacle;
  std::vector<CellIndex> stopped_being_obstacle;

  void Record(ObstacleFlip flip, const CellIndex& cell);
  // Moves the recorded cells with the grid's content when it grows.
  void Shift(const CellIndex& by);
};

// Grows `grid` (in whole tiles) to hold the rays plus grow_margin, then inserts
// them. Obstacle flips are appended to `changes` when it is given (cells
// already recorded there move with a growth). Returns true if the grid grew
// (its limits changed). `grid` and `changes` are borrowed for the call.
bool InsertScanRays(const ScanRays& rays, const ScanInsertionOptions& options, OccupancyGrid* grid,
                    ObstacleChanges* changes = nullptr);

// ComputeScanRays, then InsertScanRays.
bool InsertScan(const Pose2& sensor, const LaserScan& scan, const ScanInsertionOptions& options,
                OccupancyGrid* grid, ObstacleChanges* changes = nullptr);

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_SCAN_INSERTION_H_
