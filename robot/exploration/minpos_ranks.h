// Every robot's MinPos decision (paper §V, Algorithm 1; Bautin, Simonin &
// Charpillet 2012) from one pruned multi-robot wavefront instead of n full
// ones: the ranks MinPos needs are small, and a rank below K at a frontier
// only depends on the K robots nearest to it.
//
// The wave is a multi-label Dijkstra (the "k nearest sources" wavefront, as in
// k-th order geodesic Voronoi diagrams): every passable cell keeps the labels
// (robot, path distance) of the robots among its K nearest, and a robot's
// label stops spreading where K other robots are closer by a margin delta.
// Pruning is exact for what it keeps: if K robots are closer than robot k to a
// cell u by delta, they are closer by delta to every cell whose shortest path
// from k runs through u (each step adds the same length to k and at most that
// to them), so k is not among the K nearest there either.
//
// From the kept labels, per frontier F_j, every robot's rank is known exactly
// when it is below K (together with its cost C_ij), and reads >= K otherwise;
// so a robot whose best rank is below K gets exactly AssignMinPos's decision on
// the full matrix (frontier, cost, rank, ties by cost then index). delta is
// two float ulps of the largest distance, so "closer by delta" implies
// "strictly closer" in the float costs the reference compares: a float tie
// between two different fixed-point distances is never pruned. A robot whose
// best rank reads >= K is retried with a larger K; past max_labels, or when a
// cell would need more label slots than it has (many robots within delta of
// each other), the robots still open get the reference's answer (n full
// wavefronts, CostsFromRobotWavefronts). Distances are the wavefront's exact
// fixed-point keys (shared/core/wavefront.cpp), so kept costs are bit-identical.
#ifndef CARTOMATIC_ROBOT_EXPLORATION_MINPOS_RANKS_H_
#define CARTOMATIC_ROBOT_EXPLORATION_MINPOS_RANKS_H_

#include <cstdint>
#include <span>
#include <vector>

#include "robot/exploration/allocator.h"
#include "robot/exploration/cost_matrix.h"
#include "robot/exploration/frontiers.h"
#include "shared/core/grid2d.h"
#include "shared/core/status.h"

namespace cartomatic::exploration {

struct MinPosRanksOptions {
  int first_labels = 1;  // K of the first pass: ranks 0..K-1 are exact.
  int max_labels = 4;    // K is doubled up to this; then the reference for the rest.
};

struct MinPosRanksResult {
  // Per robot: exactly AssignMinPos(CostsFromRobotWavefronts(...), i, frontiers).
  std::vector<Result<Assignment>> decisions;
  int passes = 0;              // Pruned waves run (K = first_labels, 2K, ...).
  int last_labels = 0;         // K of the last pruned pass.
  int reference_robots = 0;    // Robots decided by the reference (n full waves).
  int64_t settled_labels = 0;  // (cell, robot) labels made final, over all passes.
};

// One pruned pass with K = `labels` (1..8): a partial cost matrix, exact for
// every rank below K (see the file comment). ok = false when the pass
// overflowed (too many near-ties, or a path longer than the bound): then
// nothing is known.
struct MinPosPartialCosts {
  CostMatrix costs{0, 0};
  int labels = 0;
  uint32_t exact_rows = 0;  // Bit i: robot i was never pruned, its row is exact.
  bool ok = false;
  int64_t settled_labels = 0;
};
MinPosPartialCosts PrunedMinPosCosts(const Grid2D<uint8_t>& passable,
                                     std::span<const CellIndex> robot_cells,
                                     std::span<const Frontier> frontiers, int labels);

// Whether `decision` = AssignMinPos(p.costs restricted to any subset of its
// columns, robot, ...) is the decision on the full matrix (same subset).
bool IsExactMinPosDecision(const MinPosPartialCosts& p, int robot,
                           const Result<Assignment>& decision);

// passable, robot_cells, frontiers as for CostsFromRobotWavefronts (8-connected,
// whole component); at most 32 robots (more: every decision from the reference).
MinPosRanksResult AssignMinPosAll(const Grid2D<uint8_t>& passable,
                                  std::span<const CellIndex> robot_cells,
                                  std::span<const Frontier> frontiers,
                                  const MinPosRanksOptions& options = {});

}  // namespace cartomatic::exploration

#endif  // CARTOMATIC_ROBOT_EXPLORATION_MINPOS_RANKS_H_
