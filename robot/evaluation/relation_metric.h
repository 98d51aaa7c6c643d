// SLAM accuracy from relative relations: the metric of R. Kümmerle, B. Steder,
// C. Dornhege, M. Ruhnke, G. Grisetti, C. Stachniss and A. Kleiner, "On measuring
// the accuracy of SLAM algorithms", Autonomous Robots 27(4):387-407, 2009.
//
// A relation δ*_ij is the pose of the robot at t_j expressed in its frame at t_i
// (ground truth). With the estimated poses P_i, P_j at those times,
// δ_ij = P_i^-1 · P_j and the error is e_ij = δ_ij ⊖ δ*_ij = (δ*_ij)^-1 · δ_ij.
// We report, as the paper's result tables do, the absolute errors ‖e_xy‖ (m)
// and |e_θ| (angle normalised, degrees) with mean, standard deviation
// (population, 1/N), maximum and N, rather than the paper's combined sum of
// squared translational and rotational errors. Relative poses make the metric
// independent of the global frame: a trajectory rotated or shifted as a whole
// scores exactly the same.
//
// Results are split by time span: relations with |t2 - t1| below a threshold
// (5 s) are "local" (scan-to-scan accuracy), the others "loop revisits" (the
// same place seen again later, i.e. how well loops are closed).
#ifndef CARTOMATIC_ROBOT_EVALUATION_RELATION_METRIC_H_
#define CARTOMATIC_ROBOT_EVALUATION_RELATION_METRIC_H_

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "shared/core/pose2.h"

namespace cartomatic::evaluation {

// One estimated pose. `t` in seconds, on the clock of the relations (CARMEN
// ipc_timestamp for the Freiburg benchmark logs).
struct TimedPose {
  double t = 0.0;
  Pose2 pose;
};

// Ground truth: the pose at t2 in the frame of the pose at t1 (δ*).
struct Relation {
  double t1 = 0.0;
  double t2 = 0.0;
  Pose2 delta;
};

struct EvaluationOptions {
  double match_tolerance = 1e-3;  // A relation time takes the nearest pose within this (s).
  double loop_min_dt = 5.0;       // |t2 - t1| >= this is a "loop revisit", shorter is "local" (s).
};

// The pose of `trajectory` nearest in time to `t`, if one lies within
// `tolerance` seconds (ties: the earlier one). Binary search, O(log n).
// REQUIRES: trajectory sorted by t, non-decreasing.
std::optional<Pose2> PoseAt(std::span<const TimedPose> trajectory, double t, double tolerance);

struct Summary {
  double mean = 0.0;
  double std = 0.0;  // Population standard deviation (divides by N).
  double max = 0.0;
};

// Statistics over one set of relations; all zero when n == 0.
struct ErrorStats {
  size_t n = 0;
  Summary translation_m;  // ‖e_xy‖, metres.
  Summary rotation_deg;   // |e_θ|, degrees.
};

// The error of one relation that could be evaluated.
struct RelationError {
  size_t index = 0;          // Position in the relations given to Evaluate.
  double translation = 0.0;  // ‖e_xy‖, metres.
  double rotation = 0.0;     // |e_θ|, radians, in [0, pi].
  bool loop = false;         // |t2 - t1| >= options.loop_min_dt.
};

// A relation with a time that has no trajectory pose within the tolerance.
struct UnmatchedRelation {
  size_t index = 0;  // Position in the relations given to Evaluate.
  bool t1_missing = false;
  bool t2_missing = false;
};

struct RelationErrors {
  ErrorStats all;                            // Every matched relation.
  ErrorStats local;                          // |t2 - t1| < options.loop_min_dt.
  ErrorStats loop;                           // |t2 - t1| >= options.loop_min_dt.
  std::vector<RelationError> errors;         // One per matched relation, in input order.
  std::vector<UnmatchedRelation> unmatched;  // Not evaluated, in input order; never dropped.
};

// Scores `trajectory` against `relations`. The trajectory may be in any order
// (it is sorted by time here). Every relation is either in `errors` or in
// `unmatched`. REQUIRES: options non-negative (CHECKed).
RelationErrors Evaluate(std::span<const TimedPose> trajectory, std::span<const Relation> relations,
                        const EvaluationOptions& options = {});

// The statistics of a subset of errors (e.g. the relations of one source).
ErrorStats Summarize(std::span<const RelationError> errors);

}  // namespace cartomatic::evaluation

#endif  // CARTOMATIC_ROBOT_EVALUATION_RELATION_METRIC_H_
