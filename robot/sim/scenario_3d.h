// The 3D parts of a scenario (docs/simulator.md, "The 3D world" and "The
// Kinect"): the world3d object (wall height, paint and floor overrides, glass,
// objects) and the rgbd object (whether the simulator renders and publishes
// Kinect frames, at what rate and resolution, and each robot's camera mount,
// which the scenario may mis-mount and only the simulator knows).
#ifndef CARTOMATIC_ROBOT_SIM_SCENARIO_3D_H_
#define CARTOMATIC_ROBOT_SIM_SCENARIO_3D_H_

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "robot/sim/building_generator.h"
#include "robot/sim/world.h"
#include "robot/sim/world3d.h"
#include "shared/core/status.h"

namespace cartomatic::sim {

struct World3DSpec {
  double wall_height = 2.5;
  std::optional<Material> wall;   // Replaces the paint of every wall (and room paints).
  std::optional<Material> floor;  // Replaces the floor.
  double glass_fraction = 0.0;    // Generated buildings: share of rooms with a glass front.
  std::vector<Eigen::AlignedBox2d> glass;  // Wall cells whose centre is inside become glass.
  int min_objects_per_room = 2;            // Generated buildings.
  int max_objects_per_room = 5;
  int scatter_objects = 0;           // Random objects in free space (any plan).
  std::vector<WorldObject> objects;  // Explicit objects.
};

// A camera mount as the scenario writes it: offsets from the nominal mount.
struct CameraMountSpec {
  double roll_deg = 0.0, pitch_deg = 0.0, yaw_deg = 0.0;
  double dx_cm = 0.0, dy_cm = 0.0, dz_cm = 0.0;
  // The camera optical frame in the robot base frame.
  Eigen::Isometry3d CameraInRobot() const;
};

struct RgbdSpec {
  bool enabled = false;  // Off: no frames rendered or published (today's missions).
  double rate_hz = 2.0;  // Frames per second per robot (<= 30, the Kinect's rate).
  int width = 160;       // Mission resolution (a quarter of 640 x 480 per side).
  int height = 120;
  bool noise = true;
  std::vector<CameraMountSpec> mounts;  // Per robot; missing robots use the nominal mount.
};

// "world3d": {"wall_height": 2.5, "wall": {...material}, "floor": {...material},
//   "glass_fraction": 0.2, "glass": [[x0, y0, x1, y1], ...],
//   "objects_per_room": [2, 5], "scatter_objects": 10,
//   "objects": [{"class": "chair", "at": [x, y], "yaw_deg": 0, "colour": [r, g, b],
//                "scale": 1.0}, ...]}
// material: {"colour": [r, g, b], "texture": "plain|stripes|tiles|bricks",
//            "remission": 0.7}
// Errors: kInvalidArgument naming the key ("scenario: world3d.objects[2].class
// must be one of chair, ..., got 'sofa'").
Result<World3DSpec> ParseWorld3DSpec(const nlohmann::json& v);
nlohmann::json World3DSpecToJson(const World3DSpec& spec);

// "rgbd": {"rate_hz": 2, "width": 160, "height": 120, "noise": true,
//   "mounts": [{"robot": 0, "roll_deg": 2, "pitch_deg": -1, "yaw_deg": 3,
//               "dx_cm": 1, "dy_cm": -2, "dz_cm": 0.5}, ...]}
// Present = enabled unless "enabled": false. robots bounds the mount indices.
Result<RgbdSpec> ParseRgbdSpec(const nlohmann::json& v, int robots);
nlohmann::json RgbdSpecToJson(const RgbdSpec& spec);

// The scenario's 3D world: a generated building's seeded materials and
// objects (building given) or the defaults of a floor plan, with the spec's
// overrides on top. Errors name the key that is wrong (an object in a wall).
Result<World3D> BuildWorld3D(const World& world, const World3DSpec& spec, const Building* building,
                             uint64_t seed);

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_SCENARIO_3D_H_
