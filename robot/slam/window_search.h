// A wider search for scans the local match cannot follow (the patent title of
// the paper's ref. [11]: "global search of local minima").
//
// Nelder–Mead (paper §II) finds the minimum of Eq. 1 in the basin it starts
// in; the basin is about as wide as the truncation radius (0.3 m). Logs whose
// scans are far apart — Intel's corrected log keeps one scan per 1–2 s, up to
// 1 m and 35° apart, with no odometry — start most matches outside it. When a
// match scores poorly, Eq. 1 is evaluated on a grid of poses in a window
// around the prediction with a thinned point set, and Nelder–Mead is run again
// from the best few grid poses with every point; the best end point wins if it
// beats the local match.
//
// Pure function: no state, no I/O.
#ifndef CARTOMATIC_ROBOT_SLAM_WINDOW_SEARCH_H_
#define CARTOMATIC_ROBOT_SLAM_WINDOW_SEARCH_H_

#include <Eigen/Core>
#include <span>

#include "shared/core/distance_map.h"
#include "shared/core/pose2.h"
#include "shared/mapping/nelder_mead_scan_matcher.h"

namespace cartomatic::slam {

struct WindowSearchOptions {
  bool enabled = false;  // Off by default: see docs/slam.md (Intel) for what it buys and costs.
  double trigger_score = 0.05;  // A local match scoring above this (m) triggers the search.
  double xy_radius = 1.0;       // Window half-width in x and y (m)...
  double xy_step = 0.1;         // ...sampled every (m).
  double theta_radius = 0.70;   // Window half-width in heading (rad, 40°)...
  double theta_step = 0.035;    // ...sampled every (rad, 2°).
  int grid_points = 90;         // Points used on the grid (evenly thinned).
  int candidates = 4;           // Grid poses refined by Nelder–Mead.
  double min_gain = 0.005;      // Required improvement over the local score (m).
};

struct WindowSearchResult {
  mapping::ScanMatchResult match;  // The refined best candidate.
  bool improved = false;           // Beat the local match by min_gain.
  int grid_poses = 0;              // Poses evaluated on the grid.
};

// Searches the window around `center`; `local` is the match to beat.
WindowSearchResult SearchWindow(const DistanceMap& map, std::span<const Eigen::Vector2f> points,
                                const Pose2& center, const mapping::ScanMatchResult& local,
                                const WindowSearchOptions& options,
                                const mapping::ScanMatcherOptions& matcher);

}  // namespace cartomatic::slam

#endif  // CARTOMATIC_ROBOT_SLAM_WINDOW_SEARCH_H_
