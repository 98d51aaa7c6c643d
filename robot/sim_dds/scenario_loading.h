// Scenario files for the simulator and the mission launcher (the file side of
// robot/sim/scenario.h, beside the simulator's DDS runner that runs them): JSON or YAML text ->
// nlohmann::json -> Scenario, and the world it describes (the map file or the generated building,
// with resolved start poses).
#ifndef CARTOMATIC_ROBOT_SIM_DDS_SCENARIO_LOADING_H_
#define CARTOMATIC_ROBOT_SIM_DDS_SCENARIO_LOADING_H_

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "robot/sim/scenario.h"
#include "robot/sim/world3d.h"
#include "shared/core/grid2d.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"

namespace cartomatic::sim_dds {

// Parses scenario text: JSON when `source_name` ends in .json, YAML when it
// ends in .yaml or .yml (YAML scalars become JSON numbers, booleans, null or
// strings). Errors are kDataLoss ("scenario.yaml:3:5: ...") for text that does
// not parse, kInvalidArgument for an unknown extension.
Result<nlohmann::json> ParseScenarioText(std::string_view text, std::string_view source_name);

// Reads and parses a scenario file. A relative map path is made relative to
// the file's folder (so the returned Scenario's map_path is usable from any
// working directory). Errors name the file.
Result<sim::Scenario> LoadScenarioFile(const std::string& path);

// A scenario file (or the defaults) with command-line flags on top; the result
// goes through ParseScenario again, so an override is checked like a file key.
struct ScenarioOverrides {
  std::string scenario_file;             // Empty: the defaults.
  std::string map;                       // Replaces the file's map or building.
  std::optional<int> generate_building;  // Rooms of a generated building instead of a map.
  std::optional<int> robots;             // Drops the file's starts if they are for another count.
  std::optional<std::string> strategy;
  std::optional<double> speed;
  std::optional<uint64_t> seed;
  std::optional<double> time_limit_s;
  // With `robots`: drop the file's starts if they are for another count (a
  // launcher places the new fleet itself); false keeps them, which is then an error.
  bool drop_mismatched_starts = true;
};
Result<sim::Scenario> ScenarioWithOverrides(const ScenarioOverrides& overrides);

// Writes ScenarioToJson(scenario) as JSON, atomically (`cartomatic mission`
// writes the resolved scenario, with explicit starts, for the simulator).
Status WriteScenarioFile(const std::string& path, const sim::Scenario& scenario);

// The world of a scenario.
struct LoadedScenario {
  sim::Scenario scenario;                         // As given.
  Grid2D<uint8_t> occupancy;                      // The floor plan (core encoding).
  std::vector<Pose2> starts;                      // One per robot, resolved.
  std::optional<Eigen::Vector2d> building_start;  // The generated building's start, if generated.
  std::string source;  // "maps/floor.yaml" or "generated building, 14 rooms, seed 1".
  // The 3D world (ground truth, robot/sim/scenario_3d.h BuildWorld3D): the
  // generated building's seeded materials and objects or a plan's defaults,
  // with the scenario's world3d overrides. Built on `occupancy`.
  std::shared_ptr<const sim::World3D> world3d;
};

// Loads the map (scenario.map_path, as is: relative to the working directory)
// or generates the building, and resolves the starts (sim::ResolveStarts; a
// generated building's start area defaults to its start point). Errors name
// the map file or the start that is wrong.
Result<LoadedScenario> LoadScenarioWorld(const sim::Scenario& scenario);

}  // namespace cartomatic::sim_dds

#endif  // CARTOMATIC_ROBOT_SIM_DDS_SCENARIO_LOADING_H_
