// The obstacle-free cost table of Hybrid-A* planners (Dolgov, Thrun,
// Montemerlo & Diebel, "Path Planning for Autonomous Vehicles in Unknown
// Semi-structured Environments", IJRR 29(5), 2010, §3.2 "non-holonomic-
// without-obstacles" heuristic), for the state lattice of motion_primitives.h.
//
// The lattice is translation-invariant: the primitives leaving (x, y, θ, v)
// depend on θ and v only. So the least travel time from a state to rest at the
// goal cell, ignoring obstacles, depends only on the offset to the goal, θ and
// v, and one backward Dijkstra from the goal states (offset 0, any heading,
// speed 0) over the reversed primitives fills the whole table once per
// lattice. That time accounts for the turns, the speed changes and the braking
// that the 2D wavefront ignores. Obstacles only remove paths and the planner's
// obstacle penalty is >= 0, so the table is a lower bound on the planner's cost
// (admissible) and, being an exact cost-to-go of a relaxed graph, consistent;
// the planner takes the max of it and the wavefront bound.
//
// The Dijkstra runs inside a window of +-radius cells. A path that leaves the
// window passes a point at Chebyshev distance >= radius + 1 from the goal, so
// it is at least (radius + 1 - |offset|_inf) + (radius + 1) cells long; every
// entry is capped by that length at top speed, which keeps the windowed table
// a lower bound on the unbounded one. Outside the window the bound is 0.
#ifndef CARTOMATIC_ROBOT_PLANNING_FREE_SPACE_HEURISTIC_H_
#define CARTOMATIC_ROBOT_PLANNING_FREE_SPACE_HEURISTIC_H_

#include <memory>
#include <vector>

#include "robot/planning/motion_primitives.h"

namespace cartomatic::planning {

// Immutable after Build; safe for concurrent use.
class FreeSpaceCostTable {
 public:
  // REQUIRES: radius >= 1. O(radius^2 * headings * speeds * primitives) time.
  static FreeSpaceCostTable Build(const MotionPrimitiveSet& primitives, int radius);

  int radius() const { return radius_; }
  // A lower bound on the time (s) from (goal + (dx, dy), heading, speed) to
  // rest at the goal cell with any heading, obstacles ignored; 0 outside the
  // window.
  double LowerBound(int dx, int dy, int heading, int speed) const {
    if (dx < -radius_ || dx > radius_ || dy < -radius_ || dy > radius_) return 0.0;
    const size_t cell = static_cast<size_t>(dy + radius_) * side_ + (dx + radius_);
    return seconds_[(cell * kNumHeadings + heading) * num_speeds_ + speed];
  }

 private:
  int radius_ = 0;
  int side_ = 0;
  int num_speeds_ = 0;
  std::vector<float> seconds_;  // Rounded down from the double Dijkstra.
};

// One table per lattice and radius in the process, built on first use
// (tens of ms) and shared by every planner; thread-safe.
std::shared_ptr<const FreeSpaceCostTable> SharedFreeSpaceCostTable(
    const MotionPrimitiveSet& primitives, int radius);

}  // namespace cartomatic::planning

#endif  // CARTOMATIC_ROBOT_PLANNING_FREE_SPACE_HEURISTIC_H_
