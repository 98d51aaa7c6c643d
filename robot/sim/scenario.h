// A simulation scenario: the floor plan (a map file or a generated building),
// the robots and their start poses in the contest start area, the mission time
// limit, the speed factor and the seed (docs/simulator.md, "Scenarios").
//
// Algorithm layer: parsed from and written to an nlohmann::json value; reading
// the file (JSON or YAML) and the map is the adapter's job
// (robot/sim_dds/scenario_loading.h).
#ifndef CARTOMATIC_ROBOT_SIM_SCENARIO_H_
#define CARTOMATIC_ROBOT_SIM_SCENARIO_H_

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "robot/sim/building_generator.h"
#include "robot/sim/scenario_3d.h"
#include "robot/sim/world.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::sim {

inline constexpr int kMaxScenarioRobots = 32;  // Issue 17 §4: 20 robots and some room.

// The kidnap fault (docs/simulator.md, "Faults"): robot `robot`'s body is
// moved to `to` at simulated time `at` without the node being told.
struct KidnapFault {
  int robot = 0;
  Duration at{};  // Since the start of the simulation.
  Pose2 to;
};

struct Scenario {
  std::string map_path;                       // ROS map YAML; empty = the generated building.
  BuildingOptions generated;                  // The building when map_path is empty.
  int robots = 1;                             // 1..kMaxScenarioRobots.
  std::vector<Pose2> starts;                  // One per robot; empty = World::StartArea.
  std::optional<Eigen::Vector2d> start_near;  // Centre of the start area; none = default.
  std::optional<double> start_heading;        // Heading of the start area's robots (rad); none = 0.
  Duration time_limit = std::chrono::minutes(30);  // Mission time limit (contest rule).
  double speed = 0.0;  // 0 = lockstep (as fast as the nodes allow); > 0 = real-time factor.
  uint64_t seed = 1;   // Simulator noise (and the building when generated.seed is unset).
  std::string strategy = "minpos";   // Frontier allocation: minpos, nearest, greedy, hungarian.
  std::vector<KidnapFault> kidnaps;  // Faults injected by the simulator.
  World3DSpec world3d;               // The 3D world's overrides (scenario_3d.h).
  RgbdSpec rgbd;                     // Simulated Kinect frames; off by default.
};

// Parses a scenario object. Keys (all optional but `robots` unless `starts`
// gives the count):
//   map          string   ROS map YAML (relative paths are the loader's business)
//   building     object   BuildingOptions fields: seed, rooms, resolution, length,
//                         corridor_width, min_room_depth, max_room_depth,
//                         min_room_width, door_width, door_inset, wall_cells,
//                         margin, yard; not with `map`. Its seed defaults to `seed`.
//   robots       integer  1..32
//   starts       array    [[x, y, theta], ...] or [{"x":, "y":, "theta":}, ...]
//   start_near   array    [x, y] or [x, y, theta] (theta: the robots' heading,
//                         rad); not with `starts`
//   time_limit_s number   (0, 86400], default 1800
//   speed        number   0 (lockstep) or a real-time factor in (0, 1000]
//   seed         integer  >= 0
//   strategy     string   minpos | nearest | greedy | hungarian
//   kidnap       array    [{"robot": 0, "at_s": 60, "to": [x, y, theta]}, ...]
//   world3d      object   the 3D world (scenario_3d.h ParseWorld3DSpec)
//   rgbd         object   Kinect frames, rate, resolution, mounts (ParseRgbdSpec)
// Errors are kInvalidArgument naming the key: "scenario: robots must be
// 1..32, got 40", "scenario: unknown key 'robot'".
Result<Scenario> ParseScenario(const nlohmann::json& json);

// The scenario as ParseScenario reads it back (every field explicit; the
// building only when there is no map, with its seed).
nlohmann::json ScenarioToJson(const Scenario& scenario);

struct ResolveStartsOptions {
  StartAreaOptions start_area;  // Spacing, footprint and margin of generated layouts.
  // Where the start area goes when the scenario has no start_near (the
  // generated building's start); none = the world's most clear point.
  std::optional<Eigen::Vector2d> default_near;
};

// The robots' start poses: the scenario's explicit starts, validated (inside
// the map, footprint clear of walls, no two footprints overlapping), or a
// start area near start_near / options.default_near / the most clear point.
// Errors: kOutOfRange (a start off the map), kFailedPrecondition (in a wall,
// overlapping), kNotFound (no start area fits), each naming the robot.
Result<std::vector<Pose2>> ResolveStarts(const World& world, const Scenario& scenario,
                                         const ResolveStartsOptions& options = {});

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_SCENARIO_H_
