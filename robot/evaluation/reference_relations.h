// Relations for logs without official ones: generated from a reference
// trajectory (e.g. the GMapping-corrected poses of intel-corrected.log.gz), to
// score another trajectory with the metric of Kümmerle et al. 2009
// (relation_metric.h). The paper builds its relations from manually verified
// scan alignments; these inherit whatever error the reference has, so they
// measure agreement with the reference, not absolute accuracy.
//
// Rule, for one distance d > 0: with s_k the path length from the first pose
// to pose k along the reference in the order given (the sum of the straight
// segments between consecutive positions; turning on the spot adds nothing),
// let h be the first pose after i with s_h - s_i >= d. Pose i gets one
// relation δ* = P_i^-1 · P_j, where j is h or the pose just before it
// (if that is after i), whichever has s_j - s_i nearer to d (a tie goes to
// h). Poses with less than d of path left get none. So |s_j - s_i - d| is at
// most half the reference's step there: with keyframes 0.55 m apart (Intel),
// "1 m" pairs are 0.7-1.3 m apart along the path rather than always above
// 1 m. The straight-line distance can be shorter (a corner in between).
#ifndef CARTOMATIC_ROBOT_EVALUATION_REFERENCE_RELATIONS_H_
#define CARTOMATIC_ROBOT_EVALUATION_REFERENCE_RELATIONS_H_

#include <span>
#include <vector>

#include "robot/evaluation/relation_metric.h"

namespace cartomatic::evaluation {

// The distances of the standard sets: about 1 m and about 5 m apart.
inline constexpr double kReferenceDistances[] = {1.0, 5.0};

// s_k as defined above: s_0 = 0, s_k = s_{k-1} + ‖p_k - p_{k-1}‖ (metres).
std::vector<double> PathLengths(std::span<const TimedPose> reference);

// The relations of one distance, in the order of i. O(n).
// REQUIRES: distance > 0 (CHECKed).
std::vector<Relation> RelationsFromReference(std::span<const TimedPose> reference, double distance);

}  // namespace cartomatic::evaluation

#endif  // CARTOMATIC_ROBOT_EVALUATION_REFERENCE_RELATIONS_H_
