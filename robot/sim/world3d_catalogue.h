// What fills the 3D world (issue 14 §1): the object catalogue (simple shapes
// with a class, a size and a colour) and the materials and objects of a
// generated building from its seed, or the defaults of a floor plan from an
// image. Sizes are typical office furniture; the LIDAR plane (0.40 m) cuts
// chairs, tables and cabinets but passes over boxes, balls and bins.
#ifndef CARTOMATIC_ROBOT_SIM_WORLD3D_CATALOGUE_H_
#define CARTOMATIC_ROBOT_SIM_WORLD3D_CATALOGUE_H_

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "robot/sim/building_generator.h"
#include "robot/sim/world.h"
#include "robot/sim/world3d.h"

namespace cartomatic::sim {

struct ObjectClass {
  std::string name;
  ShapeKind shape = ShapeKind::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Ones();  // As WorldObject::size.
  Rgb colour;
  double remission = 0.5;
};

// chair, table, box, ball, bin, cabinet.
const std::vector<ObjectClass>& ObjectCatalogue();
// nullptr when the class is not in the catalogue.
const ObjectClass* FindObjectClass(std::string_view name);
WorldObject MakeObject(const ObjectClass& object_class, const Eigen::Vector2d& at, double yaw);

struct GeneratedWorld3DOptions {
  double wall_height = 2.5;      // m.
  double glass_fraction = 0.0;   // Share of rooms whose corridor wall is glass (0..1).
  int min_objects_per_room = 2;  // Objects per room, drawn uniformly in [min, max].
  int max_objects_per_room = 5;
  double door_clearance = 1.0;  // Objects stay this far from a door's centre (m).
  double wall_gap = 0.05;       // Gap between an object and the wall it stands against (m).
};

// Paints per room and corridor, optional glass fronts, a tiled floor and
// objects against the rooms' walls, all from `seed`.
World3DDescription DescribeGeneratedBuilding(const Building& building, const World& world,
                                             uint64_t seed, const GeneratedWorld3DOptions& options);

// A floor plan from an image: one wall paint, one floor, no objects.
World3DDescription DefaultDescription(const World& world, double wall_height = 2.5);

// n objects of random classes in free space, each footprint clear of walls by
// `clearance` and of the others, from `seed` (floor plans without rooms).
// Fewer when the space runs out.
std::vector<WorldObject> ScatterObjects(const World& world, int n, uint64_t seed,
                                        double clearance = 0.3);

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_WORLD3D_CATALOGUE_H_
