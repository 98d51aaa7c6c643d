// MinPos (paper §V, Algorithm 1): for every frontier F_j, the rank RK_ij of
// the deciding robot R_i is the number of robots strictly closer to F_j
// (C_kj < C_ij); R_i takes argmin_j RK_ij, ties by the lowest C_ij, then by the
// lowest frontier index (deterministic). Reasoning on ranks instead of
// distances sends two close robots to frontiers in distinct directions, where
// each is first. O(nm) given C.
#ifndef CARTOMATIC_ROBOT_EXPLORATION_MINPOS_ALLOCATOR_H_
#define CARTOMATIC_ROBOT_EXPLORATION_MINPOS_ALLOCATOR_H_

#include "robot/exploration/allocator.h"

namespace cartomatic::exploration {

// Algorithm 1 on a cost matrix whose ranks are right for `own` (either
// CostMatrix method). Frontiers with C_own,j = +inf are not candidates.
// kNotFound if none is left. REQUIRES: c.frontiers() == frontiers.size().
Result<Assignment> AssignMinPos(const CostMatrix& c, int own, std::span<const Frontier> frontiers);

class MinPosAllocator final : public FrontierAllocator {
 public:
  explicit MinPosAllocator(CostMethod method = CostMethod::kFrontierWavefronts) : method_(method) {}
  std::string_view name() const override { return "minpos"; }
  Result<Assignment> Allocate(const AllocationInput& input) const override;

 private:
  CostMethod method_;
};

}  // namespace cartomatic::exploration

#endif  // CARTOMATIC_ROBOT_EXPLORATION_MINPOS_ALLOCATOR_H_
