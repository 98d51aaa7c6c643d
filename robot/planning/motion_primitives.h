// The state lattice of the 4D A* planner (paper §VI): states (x, y, θ, v) with
// x, y on the centres of a square grid, θ one of 16 lattice headings and v one
// of a few lattice speeds, joined by motion primitives that a tracked MiniRex
// (paper §VII.A) can drive: straight moves, arcs, and turns in place at rest.
//
// The 16 headings are the directions of the grid vectors (1,0), (2,1), (1,1),
// (1,2) and their rotations by multiples of 90° (0°, 26.6°, 45°, 63.4°, ...),
// so every straight move ends exactly on a cell centre and every primitive
// joins two lattice states exactly: the search is a plain graph search with no
// rounding, and it is optimal on the lattice for an admissible heuristic.
#ifndef CARTOMATIC_ROBOT_PLANNING_MOTION_PRIMITIVES_H_
#define CARTOMATIC_ROBOT_PLANNING_MOTION_PRIMITIVES_H_

#include <array>
#include <span>
#include <vector>

#include "shared/core/status.h"

namespace cartomatic::planning {

// Drive limits of the robot. Defaults: MiniRex, the same numbers as
// robot/sim's MiniRexOptions (docs/simulator.md); planning does not depend on
// the simulator.
struct DriveLimits {
  double track_separation = 0.20;       // Centre-to-centre distance of the tracks (m).
  double max_track_speed = 0.5;         // Speed limit of each track (m/s).
  double max_track_acceleration = 1.0;  // Ramp of each track (m/s²); bounds the body's dv/dt too.
  double skid_factor = 0.75;  // Actual / geometric yaw rate (r - l) / B of skidding tracks.
};

// The faster track's speed for a body twist: |v| + |w| B / (2 skid), with
// v = (l + r) / 2 and w = skid (r - l) / B (the simulator's kinematics).
double TrackSpeedFor(double v, double w, const DriveLimits& limits);

struct LatticeOptions {
  double resolution = 0.10;  // Spacing of the lattice cells (m).
  // Lattice speeds (m/s), increasing, the first 0 (rest: the only speed where the
  // robot may turn in place, and the speed at the goal). The top one is the
  // speed of the heuristics' time bound.
  // Cruising at 0.4 m/s leaves each track 0.1 m/s to steer with (arcs of
  // radius >= 0.53 m at cruise, and room for the follower's corrections).
  std::vector<double> speeds = {0.0, 0.2, 0.4};
  double turn_in_place_rate = 2.0;  // Yaw rate of turns in place (rad/s), tracks at ±0.27 m/s.
  int max_turn_steps = 1;           // Arcs change the heading by up to this many lattice headings.
  double min_turn_radius = 0.2;     // Smallest arc radius (m), on top of the track-speed limit.
  double max_primitive_length = 0.6;  // Search range for arc end cells (m).
  double sample_spacing = 0.02;       // Max motion of any footprint point between samples (m).
  double footprint_radius = 0.177;  // Circumradius of the 0.25 m square body (m), for turn samples.
  DriveLimits limits;
};

// Validates the options (speeds increasing from 0, positive sizes, reachable top speed).
Status ValidateLatticeOptions(const LatticeOptions& options);

inline constexpr int kNumHeadings = 16;

// Lattice direction of heading k (grid vector) and its angle (rad, [-π, π)).
std::array<int, 2> HeadingVector(int k);
double HeadingAngle(int k);
// The lattice heading nearest to an angle.
int NearestHeading(double theta);

// A sample along a primitive, relative to its start cell centre, in map axes.
struct PrimitiveSample {
  double x = 0.0;      // m.
  double y = 0.0;      // m.
  double theta = 0.0;  // Absolute heading (rad).
  double t = 0.0;      // Seconds since the primitive's start.
  double v = 0.0;      // Forward speed at the sample (m/s).
  double w = 0.0;      // Mean yaw rate since the previous sample (rad/s).
};

// The lattice cells a primitive passes through, in order, with the time spent
// in each and the samples that lie in it.
struct CellVisit {
  int dx = 0;  // Cell offset from the start cell.
  int dy = 0;
  double dt = 0.0;       // Time spent there (s), for the obstacle penalty.
  int first_sample = 0;  // samples[first_sample, first_sample + num_samples) are in this cell.
  int num_samples = 0;
};

struct MotionPrimitive {
  enum class Kind { kStraight, kArc, kTurnInPlace };
  Kind kind = Kind::kStraight;
  int start_heading = 0;
  int start_speed = 0;  // Index into LatticeOptions::speeds.
  int end_heading = 0;
  int end_speed = 0;
  int dx = 0;  // End cell offset.
  int dy = 0;
  double duration = 0.0;  // s.
  double length = 0.0;    // Distance travelled by the centre (m).
  // Samples after the start, the last one exactly at the end state.
  std::vector<PrimitiveSample> samples;
  std::vector<CellVisit> visits;
};

// All primitives of a lattice, indexed by start (heading, speed). Immutable
// after Build; safe for concurrent use.
class MotionPrimitiveSet {
 public:
  // REQUIRES: ValidateLatticeOptions(options).ok().
  static MotionPrimitiveSet Build(const LatticeOptions& options);

  const LatticeOptions& options() const { return options_; }
  int num_speeds() const { return static_cast<int>(options_.speeds.size()); }
  double speed(int index) const { return options_.speeds[index]; }
  double top_speed() const { return options_.speeds.back(); }

  // Primitives leaving (heading, speed); ids are positions in all().
  std::span<const int> From(int heading, int speed) const {
    return by_start_[heading * num_speeds() + speed];
  }
  const MotionPrimitive& primitive(int id) const { return all_[id]; }
  const std::vector<MotionPrimitive>& all() const { return all_; }

 private:
  LatticeOptions options_;
  std::vector<MotionPrimitive> all_;
  std::vector<std::vector<int>> by_start_;
};

}  // namespace cartomatic::planning

#endif  // CARTOMATIC_ROBOT_PLANNING_MOTION_PRIMITIVES_H_
