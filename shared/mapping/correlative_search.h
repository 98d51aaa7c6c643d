// A wide pose search for a scan against a map: multi-resolution correlative
// matching with branch and bound (Olson, "Real-time correlative scan
// matching", ICRA 2009; Hess et al., "Real-time loop closure in 2D LIDAR
// SLAM", ICRA 2016, §V).
//
// Nelder–Mead on the distance map (paper §II, Eq. 1; nelder_mead_scan_matcher.h)
// finds the minimum of the basin it starts in, about as wide as the truncation
// radius. When the prediction is unreliable (scans far apart, a fast turn, a
// lost robot, a loop-closure candidate) this search scores every pose of a
// window — metres in x and y, tens of degrees in heading — exactly, but
// prunes whole blocks of poses with an upper bound from pre-computed max
// grids, and returns the best pose on the search lattice; Nelder–Mead then
// refines it. The same search serves the SLAM front end's recovery, loop
// closure (robot and station) and relocalisation.
//
// The score of a pose is the mean, over the scan's points, of a match field
// in [0, 1] read at the cell each point falls in: 1 on an obstacle cell,
// falling off with the distance to the nearest obstacle, 0 beyond the field's
// radius. Level h of the precomputation holds, for each cell, the maximum of
// the field over the 2^h x 2^h cells above and to the right of it, so a
// lattice block of 2^h x 2^h translations at one heading is bounded by one
// read per point.
//
// Pure: SearchField is built once per map (or submap) and is then read-only;
// SearchPose is safe for concurrent use on one field. Deterministic: the same
// inputs give the same pose, bit for bit (ties are broken by lattice order).
#ifndef CARTOMATIC_SHARED_MAPPING_CORRELATIVE_SEARCH_H_
#define CARTOMATIC_SHARED_MAPPING_CORRELATIVE_SEARCH_H_

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "shared/core/distance_map.h"
#include "shared/core/grid2d.h"
#include "shared/core/occupancy_grid.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"

namespace cartomatic::mapping {

struct SearchFieldOptions {
  // Field value at distance d from the nearest obstacle cell centre:
  // exp(-d² / (2 sigma²)), 0 beyond `radius` (m). REQUIRES: radius is at most
  // the distance map's radius when built from one.
  double sigma = 0.05;
  double radius = 0.20;
  int levels = 7;  // Precomputation depth: blocks up to 2^(levels-1) cells wide.
  // Field value of cells the occupancy grid has never observed (or outside
  // it), when one is given: a point seeing space the map has not seen yet is
  // neither a hit nor a miss. In [0, 1]; 0 treats unknown as free.
  double unknown_value = 0.0;
};

// OK, or INVALID_ARGUMENT naming the first bad field (sigma and radius > 0,
// levels in [1, 16], unknown_value in [0, 1]). The factories below REQUIRE valid options (abort
// with this message otherwise); a configuration parser calls this first.
Status ValidateSearchFieldOptions(const SearchFieldOptions& options);

// The match field of one map at every precomputation level. Read-only once
// built; cells are stored as 8-bit fractions of 1 (255 = 1.0).
class SearchField {
 public:
  // From SLAM's distance map (the grid's obstacle cells and their distances).
  static SearchField FromDistanceMap(const DistanceMap& map,
                                     const SearchFieldOptions& options = {});
  // A window of the map for one search: the cells of `region` (world frame,
  // rounded out to whole cells; it may reach beyond the map). With `grid`
  // (the grid the distance map follows, same limits), its unknown cells and
  // those beyond it take options.unknown_value; without, 0. Cheaper than the
  // whole map when the map is much larger than a scan's reach.
  static SearchField FromDistanceMap(const DistanceMap& map, const SearchFieldOptions& options,
                                     const Eigen::Vector2d& region_min,
                                     const Eigen::Vector2d& region_max,
                                     const OccupancyGrid* grid = nullptr);
  // From an occupancy grid (a submap, the station's map): obstacle cells are
  // its IsObstacle cells; unknown cells take options.unknown_value.
  static SearchField FromOccupancyGrid(const OccupancyGrid& grid,
                                       const SearchFieldOptions& options = {});

  const MapLimits& limits() const;
  int levels() const;
  // The field (level 0) or its max grid (level h); 0 outside the map.
  // REQUIRES: 0 <= level < levels().
  uint8_t At(int level, const CellIndex& c) const {
    return levels_[static_cast<size_t>(level)].ValueOr(c + pad_, 0);
  }
  // Cells of padding on the low x and y sides of every level's grid (a max
  // grid reaches 2^h - 1 cells below the map) and the padded grids.
  int pad() const { return pad_; }
  const Grid2D<uint8_t>& level(int h) const { return levels_[static_cast<size_t>(h)]; }

 private:
  SearchField() = default;
  // Level 0 from the field values of `limits`' cells, then the max grids.
  template <typename CellValue>
  static SearchField Build(const MapLimits& limits, const SearchFieldOptions& options,
                           CellValue value);

  MapLimits limits_;
  int pad_ = 0;
  std::vector<Grid2D<uint8_t>> levels_;  // Padded by pad_ cells on the low sides.
};

struct CorrelativeSearchOptions {
  double linear_window = 1.0;   // Half-width of the window in x and y (m).
  double angular_window = 0.7;  // Half-width in heading (rad, 40°).
  // Heading step (rad); 0 chooses it so that the farthest point moves by at
  // most one cell per step (Hess 2016, Eq. 7).
  double angular_step = 0.0;
  double max_point_range = 15.0;  // Points farther from the sensor are not used (m).
  int max_points = 0;             // Evenly thinned to at most this many (0: all).
  // Poses whose score cannot reach this are pruned; no pose at or above it
  // means no match (found = false). In [0, 1].
  double min_score = 0.55;
  // false: scores every lattice pose (the exhaustive reference the tests and
  // the benchmark compare branch and bound against; same result, slower).
  bool branch_and_bound = true;
};

// OK, or INVALID_ARGUMENT naming the first bad field: windows >= 0 and finite
// (angular at most pi), angular_step >= 0, max_point_range > 0, max_points >=
// 0, min_score in [0, 1]. SearchPose REQUIRES valid options.
Status ValidateSearchOptions(const CorrelativeSearchOptions& options);

struct CorrelativeMatch {
  bool found = false;   // A pose scored at least min_score.
  Pose2 pose;           // Best lattice pose (the window's centre when not found).
  double score = 0.0;   // Its mean field value in [0, 1].
  int64_t scored = 0;   // Leaf poses scored exactly.
  int64_t bounded = 0;  // Upper bounds computed (inner nodes of the search).
  int64_t lattice = 0;  // Poses of the full window lattice, for the pruning ratio.
};

// Searches the window around `center` (world frame of the field) for the pose
// of `points` (robot frame, metres). The lattice: x and y at the field's
// resolution, ceil(window / step) steps either side of the centre; heading at
// angular_step. Returns the lattice pose of the highest score (ties: lowest
// heading index, then y, then x), exactly what scoring every lattice pose
// would return. Pure.
CorrelativeMatch SearchPose(const SearchField& field, std::span<const Eigen::Vector2f> points,
                            const Pose2& center, const CorrelativeSearchOptions& options = {});

// The exact score of one pose (mean level-0 field value). Pure.
double ScorePose(const SearchField& field, std::span<const Eigen::Vector2f> points,
                 const Pose2& pose);

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_CORRELATIVE_SEARCH_H_
