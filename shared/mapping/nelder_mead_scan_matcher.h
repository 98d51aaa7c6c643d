// Slam-O-matic scan-to-map matching (paper §II, Eq. 1; patent FR1155625 [11]).
//
// The pose of a scan is the minimum of
//     Cd(x, y, psi) = sum_i min(D(T(x, y, psi) * p_i), truncation)
// where p_i are the scan end points in the robot frame and D is the distance map
// (distance to the nearest obstacle cell), read with bilinear interpolation.
// The paper sums the exact distances; the truncation keeps end points that see
// space the map does not know yet (a new room, a door just opened) from
// dragging the pose: past the truncation radius a point adds a constant and no
// gradient. The minimiser is Nelder–Mead (no derivatives), restarted from its
// own result to escape a collapsed simplex ("global search of local minima").
//
// Speed: the runs from the prediction and the heading seeds use an evenly
// spaced subset of the points, the restarts every point; Cd is evaluated 8
// points at a time with AVX2 gathers where the CPU has them, with a portable
// fallback that returns the same value bit for bit. A map with sub-cell hit
// points (DistanceMap::EnableSubCellPoints) is read through them instead: D
// is then the distance to the nearest obstacle point of the 2 x 2 cells around
// the point (portable kernel only).
//
// Pure function of its inputs: no state, no I/O. Safe for concurrent use.
#ifndef CARTOMATIC_SHARED_MAPPING_NELDER_MEAD_SCAN_MATCHER_H_
#define CARTOMATIC_SHARED_MAPPING_NELDER_MEAD_SCAN_MATCHER_H_

#include <Eigen/Core>
#include <span>

#include "shared/core/distance_map.h"
#include "shared/core/pose2.h"
#include "shared/mapping/nelder_mead.h"

namespace cartomatic::mapping {

struct ScanMatcherOptions {
  double truncation = 0.30;           // Per-point cost cap (m); also capped by the map's radius.
  double initial_step_xy = 0.05;      // Initial simplex edge in x and y (m).
  double initial_step_theta = 0.035;  // Initial simplex edge in heading (rad, ~2°).
  int restarts = 1;                   // Extra Nelder–Mead runs from the best pose so far.
  // The runs before the restarts use an evenly spaced subset of at most this
  // many points (0: all points); the restarts (at least one) use every point.
  int coarse_max_points = 128;
  // Global search of local minima: besides the predicted pose, the simplex is
  // also started from the predicted heading +-k * heading_seed_step
  // (k = 1..heading_seeds) and the best end point wins. Fast turns that the
  // prediction misses by more than the simplex can travel are recovered so.
  int heading_seeds = 1;
  double seed_score_threshold = 0.03;  // Seeds only when the first match scores above (m).
  double heading_seed_step = 0.26;     // rad (15°).
  NelderMeadOptions nelder_mead;       // Coefficients, tolerances, iteration cap.
  // Confidence: the cost slope (mean metres of cost per metre of displacement,
  // i.e. the fraction of points that "feel" a shift) in the weakest direction.
  double probe_step = 0.10;             // Displacement used to probe the slopes (m).
  double probe_step_theta = 0.035;      // Rotation used to probe (rad).
  double min_translation_slope = 0.08;  // Below: translation is weakly constrained.
};

struct ScanMatchResult {
  Pose2 pose;                    // Best pose found (world frame of the map).
  double score = 0.0;            // Mean truncated distance per point (m): Cd / n.
  int iterations = 0;            // Nelder–Mead iterations over all runs.
  int evaluations = 0;           // Objective evaluations (runs and probes).
  double translation_slope = 0;  // Weakest translational constraint (see options).
  double rotation_slope = 0;     // Cost slope for rotation (m of cost per rad).
  bool low_confidence = false;   // Weak constraint (featureless corridor) or no points.
};

// How the cost is evaluated. The kernels give the same result bit for bit
// (the same single-precision operations in the same order, no fused
// multiply-add), so a trajectory does not depend on the CPU it ran on.
enum class CostKernel {
  kAuto,    // The fastest this CPU supports (chosen once per process).
  kScalar,  // Portable C++.
  kAvx2,    // x86-64 AVX2 gathers, 8 points at a time. REQUIRES: IsCostKernelAvailable.
};
bool IsCostKernelAvailable(CostKernel kernel);

// Cd / n at `pose`: mean truncated interpolated distance of the points.
double MeanPointDistance(const DistanceMap& map, std::span<const Eigen::Vector2f> points,
                         const Pose2& pose, double truncation,
                         CostKernel kernel = CostKernel::kAuto);

// REQUIRES: points in the robot frame (metres).
ScanMatchResult MatchScan(const DistanceMap& map, std::span<const Eigen::Vector2f> points,
                          const Pose2& initial, const ScanMatcherOptions& options = {});

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_NELDER_MEAD_SCAN_MATCHER_H_
