// Walls with location and type (issue 15 §2, paper §I: "location and type of
// walls"), from the mission's occupancy map and the keyframes that saw them.
//
// 0. Surfaces from the beam ends: cells where enough beams end (and a fair
//    share of the ends around them) are obstacles whatever the map says —
//    the map holds a glass pane as free, since the beams that pass clear it;
//    gaps of up to two cells across them are closed (a morphological closing).
// 1. Boundary points: the midpoint of every edge between an obstacle cell and
//    a free 4-neighbour, with the edge's normal into free space; each point's
//    local normal is the PCA normal of its neighbours within a radius.
// 2. Segments: sequential RANSAC (Fischler & Bolles, CACM 24(6), 1981) over
//    each connected set of boundary points, the candidates being the local
//    tangent lines of sampled points (the "line-tracking"/RANSAC family of
//    Nguyen et al., "A comparison of line extraction algorithms using 2D
//    laser rangefinder for indoor mobile robotics", IROS 2005); a candidate's
//    inliers are the points near the line whose normal agrees, split where
//    they leave a gap. Two sides of a wall are two segments (their normals
//    point into opposite free spaces), as they are two faces.
// 3. Fit: the keyframe beam endpoints near each segment, hit from its free
//    side, refine it by a weighted total-least-squares line fit (weights from
//    the UTM-30LX range noise) with the fit's covariance (offset and angle
//    sigma from the residuals; Arras & Siegwart, "Feature extraction and
//    scene interpretation for map-based navigation", SPIE 1997, §3). Every
//    robot's beams go into one fit: walls are merged across robots and views.
// 4. Type: the beams' remission corrected for range and incidence
//    (shared/core/remission.h), its median against the classes of
//    shared/core/wall_types.h, and the glass signature: the share of beams
//    that cross the segment's inner part and end beyond it (a pane lets part
//    of them through) or the weak returns. A confidence from the support, the
//    fit and the margin of the class decision.
// 5. Views merged (a segment on a better-supported one's line goes) and
//    furniture against a wall dropped by its shape: a short face with a
//    longer face of the same facing just behind it, and its sides.
// 6. Split where the type changes along a wall, collinear pieces joined
//    (walls_refine.h). docs/walls.md "Extraction".
//
// Pure: no I/O, no clock, deterministic for given inputs and options.
#ifndef CARTOMATIC_SHARED_MAPPING_WALLS_H_
#define CARTOMATIC_SHARED_MAPPING_WALLS_H_

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "shared/core/grid2d.h"
#include "shared/core/pose2.h"
#include "shared/core/remission.h"
#include "shared/core/sensor_data.h"
#include "shared/core/status.h"

namespace cartomatic::mapping {

// One keyframe scan at its best mission-frame sensor pose (borrowed).
struct WallScan {
  int robot = 0;
  Pose2 sensor_pose;  // The LIDAR in the mission frame.
  const LaserScan* scan = nullptr;
};

struct WallOptions {
  // The map: 0..100 occupancy percent, kUnknownCell (255) unknown.
  int occupied_percent = 50;  // Cells at or above: obstacles.
  int free_percent = 25;      // Cells at or below: free.
  // Cells where at least this many beams end are obstacles whatever the map
  // says (glass: the beams that pass clear the pane's cell); 0: the map only.
  // and hold at least surface_share of the most ends any 4-neighbour holds
  // (not the cells that range noise reaches in front of a face).
  int min_surface_hits = 5;
  double surface_share = 0.15;
  // Segment extraction (distances in map cells where marked).
  double normal_radius_cells = 2.5;  // Neighbourhood of the local PCA normal.
  double inlier_cells = 0.8;         // Point-to-line distance of a RANSAC inlier.
  double max_normal_angle = 0.6;     // Rad between a point's normal and the line's.
  double max_gap_cells = 2.5;        // A run of inliers splits where they are further apart.
  int candidates = 40;               // RANSAC candidates per segment.
  int min_points = 8;                // Boundary points of a segment.
  double min_length = 0.4;           // Shorter segments are dropped (m).
  uint64_t seed = 1;                 // RANSAC sampling.
  // Merging views: a segment within this of a better-supported one's line,
  // half of it overlapping, facing the same way, is a duplicate (m, rad).
  double duplicate_offset = 0.05;
  double duplicate_angle = 0.15;
  // Furniture against a wall: a face no longer than furniture_max_length with
  // a face of the same facing furniture_min_depth..max_depth behind it whose
  // extent ends within furniture_end_gap of its own is an object's front, and
  // faces across it (no longer than max_depth) from its ends its sides. 0: off.
  double furniture_max_length = 2.0;
  double furniture_min_depth = 0.15;
  double furniture_max_depth = 1.2;
  double furniture_end_gap = 0.3;
  // Beam fit.
  double beam_tolerance = 0.08;  // Endpoint-to-line distance of a fit's beam (m).
  double range_sigma = 0.01;     // Beam range noise (m), for the weights.
  int beam_stride = 1;           // Every n-th beam of a scan.
  int min_fit_beams = 10;        // Fewer: the map's line stands, sigmas from the map.
  // Classification.
  RemissionModel remission;
  double min_cos_incidence = 0.35;  // Grazing beams carry little remission evidence.
  double min_range = 0.3;           // Closer returns (often saturated) are not used.
  double plaster_min_remission = 0.55;
  double glass_max_remission = 0.28;
  double glass_min_pass_fraction = 0.08;  // Beams through the segment's inner part.
  double pass_margin = 0.15;              // Beyond the line by this much = through (m).
  int min_type_beams = 15;                // Fewer: "unknown".
  // A wall is split where its type changes for at least min_type_run (m),
  // judged on type_bin (m) bins; pieces whose decision margin (0..1) is
  // below min_type_split_margin join their neighbour again. 0: never split.
  double min_type_run = 0.8;
  double type_bin = 0.25;
  double min_type_split_margin = 0.25;
  // Collinear pieces (facing within join_angle, each one's ends within
  // max(join_offset, a cell) of the other's line, apart by at most join_gap
  // with the wall going on behind the gap and nothing crossing it) of the
  // same type are one wall (m, rad). join_gap < 0: never joined.
  double join_gap = 1.0;
  double join_offset = 0.04;
  double join_angle = 0.1;
};

struct Wall {
  int id = 0;
  Eigen::Vector2d a =
      Eigen::Vector2d::Zero();  // Endpoints, mission frame (m); free side on the left of a -> b.
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();  // Unit, into free space.
  std::string type = "unknown";                      // shared/core/wall_types.h.
  double confidence = 0.0;                           // 0..1.
  double offset_sigma = 0.0;                         // Of the line's offset at its centre (m).
  double angle_sigma = 0.0;                          // Of its direction (rad).
  std::vector<int> robots;                           // Whose beams it was fitted to, ascending.
  int observations = 0;                              // Beams in the fit.
  int map_points = 0;                                // Boundary points of the map it came from.
  double remission = 0.0;  // Median corrected remission of the typed beams (0: none).
  int typed_beams = 0;
  double pass_fraction = 0.0;  // Beams through its inner part / beams reaching it.

  double length() const { return (b - a).norm(); }
};

struct WallsResult {
  std::vector<Wall> walls;
  size_t boundary_points = 0;
  size_t beams_used = 0;  // Endpoints assigned to a wall.
};

// kInvalidArgument naming the option when options are out of range or a scan
// is null.
Result<WallsResult> ExtractWalls(const Grid2D<uint8_t>& map, std::span<const WallScan> scans,
                                 const WallOptions& options = {});

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_WALLS_H_
