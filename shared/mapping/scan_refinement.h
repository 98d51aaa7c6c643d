// Sub-cell pose refinement: point-to-line ICP against a map of line elements
// built from the raw scan points of keyframes at their optimised poses.
//
// The grid matcher (nelder_mead_scan_matcher.h) measures distances to the
// centres of 0.05 m obstacle cells, so its poses carry about half a cell of
// error. Here the map keeps what the cells lose: every keyframe's points,
// with a normal per point from its neighbours along the scan (a local line
// fit), are accumulated into cells of `resolution`; each cell becomes a line
// element (the mean of its points and the principal direction of its points'
// normal tensor, Σ n nᵀ — sign-free, so points from both sides of a thin wall
// agree). A scan is then aligned by Gauss–Newton on the point-to-line
// distances n·(R p + t − q) to the nearest element (Censi, "An ICP variant
// using a point-to-line metric", ICRA 2008; Chen & Medioni 1992 for the
// point-to-plane residual), with Cauchy weights (IRLS) so that points on
// things the map does not hold pull little, a correspondence radius, and a
// cap on the correction: a refinement never moves a pose further than the
// grid matcher's error could explain.
//
// Pure functions and an immutable map: no state, no I/O, deterministic (the
// same input gives the same poses bit for bit). Safe for concurrent reads.
#ifndef CARTOMATIC_SHARED_MAPPING_SCAN_REFINEMENT_H_
#define CARTOMATIC_SHARED_MAPPING_SCAN_REFINEMENT_H_

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/status.h"

namespace cartomatic::mapping {

struct LineMapOptions {
  double resolution = 0.05;  // Cell of the line elements (m).
  // Per-point normals: a line fit over the points within `normal_radius`
  // among the `normal_neighbors` on each side along the scan.
  int normal_neighbors = 2;
  double normal_radius = 0.15;  // m.
  // A fit whose smaller/larger eigenvalue ratio exceeds this is no line (a
  // corner, clutter): the point gets no normal and does not enter the map.
  double max_normal_flatness = 0.10;
  // A cell whose normals disagree (coherence (λ1 − λ2)/(λ1 + λ2) of Σ n nᵀ
  // below this) is dropped: two walls meet there.
  double min_coherence = 0.5;
};

// OK, or INVALID_ARGUMENT naming the first bad field.
Status ValidateLineMapOptions(const LineMapOptions& options);

// Unit normals of scan points (robot frame, in beam order), NaN where the
// neighbourhood is no line. REQUIRES: options valid.
std::vector<Eigen::Vector2f> ScanNormals(std::span<const Eigen::Vector2f> points,
                                         const LineMapOptions& options);

class LineMap {
 public:
  struct Element {
    Eigen::Vector2d point;   // Mean of the cell's points (world frame).
    Eigen::Vector2d normal;  // Unit.
    int count = 0;           // Points in the cell.
  };
  // One keyframe: its pose and its points (robot frame, beam order).
  struct Scan {
    Pose2 pose;
    std::span<const Eigen::Vector2f> points;
  };

  // REQUIRES: options valid.
  static LineMap Build(std::span<const Scan> scans, const LineMapOptions& options);

  // The element nearest to `p` among the 2 x 2 cells nearest to it (they
  // hold every element within half a cell of p), if one is within
  // `max_distance`; nullptr otherwise.
  const Element* Nearest(const Eigen::Vector2d& p, double max_distance) const;

  int size() const { return static_cast<int>(elements_.size()); }
  double resolution() const { return resolution_; }

 private:
  int64_t Find(int64_t key) const;  // Index into elements_, or -1.

  double resolution_ = 0.05;
  std::vector<Element> elements_;
  // Open addressing: slot -> element index + 1 (0: empty); keys_ per slot.
  std::vector<int64_t> keys_;
  std::vector<int32_t> slots_;
  uint64_t mask_ = 0;
};

struct RefineOptions {
  int max_iterations = 5;            // On MIT CSAIL 10 gave the same figures (docs/slam.md).
  double max_correspondence = 0.10;  // m: farther points have no element.
  double cauchy_scale = 0.02;        // m: IRLS weight 1 / (1 + (r / c)²).
  int max_points = 0;                // Evenly spaced subset (0: all points).
  int min_correspondences = 30;      // Fewer: the pose is left as it is.
  // A correction larger than this is refused (the pose is left as it is):
  // the grid matcher is within a cell or so when it is right.
  double max_translation = 0.15;  // m.
  double max_rotation = 0.05;     // rad.
  double step_tolerance = 1e-4;   // Largest update (m, rad) that ends the iterations.
  // Levenberg damping relative to the Hessian's trace / 3: a direction the
  // lines do not constrain (a corridor's axis) keeps its value.
  double damping = 1e-3;
};

// OK, or INVALID_ARGUMENT naming the first bad field.
Status ValidateRefineOptions(const RefineOptions& options);

struct RefineResult {
  Pose2 pose;               // Refined (or the initial pose when not accepted).
  bool accepted = false;    // The refinement converged to a plausible pose.
  int correspondences = 0;  // At the last iteration.
  int iterations = 0;
  double rms = 0.0;        // Weighted RMS point-to-line distance at the end (m).
  double min_eigen = 0.0;  // Smallest eigenvalue of the Hessian (per point).
};

// Aligns `points` (robot frame) to the map from `initial`. REQUIRES: options
// valid.
RefineResult RefinePose(const LineMap& map, std::span<const Eigen::Vector2f> points,
                        const Pose2& initial, const RefineOptions& options);

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_SCAN_REFINEMENT_H_
