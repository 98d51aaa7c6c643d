// The simulator's world in 3D (issue 14 §1, paper §IV: the contest's 3D map
// of the building): the floor plan's walls extruded to a height, the floor
// plane z = 0, door openings (free cells of the plan stay open), a material
// per wall face and objects from a small catalogue (world3d_catalogue.h).
// Ground truth only: the simulated sensors (LIDAR, Kinect) read it, the
// evaluation measures against it; nothing above the sensor topics sees it.
//
// Geometry. The World's wall grid defines the walls: every edge between a free
// cell and a wall cell (or the grid border) is a vertical face from z = 0 to
// wall_height; collinear edges of one side with the same material are merged
// into one rectangular face (`faces()`). Faces are axis-aligned, so a 2D ray
// cast on the wall grid (shared/core/ray_casting.h) finds the face any
// vertical ray plane meets first: that is what makes the Kinect renderer
// cheap (rgbd_camera.h). The camera and the LIDAR are below the wall top, so a
// ray above a wall's top never meets anything (no ceiling).
//
// Materials. A material has a colour (and an optional procedural texture), a
// LIDAR remission and a glass flag. The material of a face is the one of its
// wall cell when that cell has its own (e.g. a glass pane), else the paint of
// the free cell in front of it (so the two sides of a wall between two rooms
// can differ). Glass is partly transparent to the LIDAR
// (LidarOptions::glass_pass_probability) and transparent to the Kinect (its IR
// pattern passes the pane; docs/simulator.md).
#ifndef CARTOMATIC_ROBOT_SIM_WORLD3D_H_
#define CARTOMATIC_ROBOT_SIM_WORLD3D_H_

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "robot/sim/world.h"
#include "shared/core/grid2d.h"
#include "shared/core/ray_casting.h"
#include "shared/core/status.h"

namespace cartomatic::sim {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

// Procedural textures (texture coordinates: metres along the surface).
enum class Texture : uint8_t {
  kPlain = 0,
  kStripes = 1,  // Vertical wallpaper stripes, 0.2 m period.
  kTiles = 2,    // 0.5 m checkerboard (floors).
  kBricks = 3,   // 0.25 x 0.08 m running bond with mortar lines.
};
inline constexpr int kNumTextures = 4;

struct Material {
  std::string name;
  Rgb colour{200, 200, 200};
  Texture texture = Texture::kPlain;
  double remission = 0.6;  // LIDAR diffuse reflectance at 905 nm (0..1).
  bool glass = false;      // LIDAR partly, Kinect fully sees through.
  // Ground-truth wall type (issue 15 §1; vocabulary in shared/core/
  // wall_types.h, docs/api.md "walls.geojson"): "plaster", "brick", "glass",
  // ... or "unknown".
  std::string type = "plaster";
};

enum class ShapeKind : uint8_t { kBox = 0, kCylinder = 1, kSphere = 2 };

// One object standing on the floor (ground truth for the 3D map).
struct WorldObject {
  std::string class_name;  // Catalogue class: chair, table, box, ball, bin, cabinet.
  ShapeKind shape = ShapeKind::kBox;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // Footprint centre (world, m).
  double yaw = 0.0;                                    // Boxes: about z (rad).
  // Box: full extents along its own x, y and z. Cylinder (vertical): x =
  // diameter, z = height (y ignored). Sphere: x = diameter (y, z ignored).
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  Rgb colour{128, 128, 128};
  double remission = 0.5;

  double height() const { return shape == ShapeKind::kSphere ? size.x() : size.z(); }
  // Radius of a vertical cylinder around the footprint (m).
  double footprint_radius() const;
};

// A vertical rectangle from (a, 0) to (b, height); its free side is on the
// left of a -> b, where `normal` points.
struct WallFace {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();  // Unit, into free space.
  double height = 0.0;
  int material = 0;

  double length() const { return (b - a).norm(); }
};

// What a 3D world is made of, before the faces are derived.
struct World3DDescription {
  double wall_height = 2.5;  // m, above the floor.
  std::vector<Material> materials{
      Material{"wall", {225, 222, 210}, Texture::kPlain, 0.7, false, "plaster"},
      Material{"floor", {150, 135, 115}, Texture::kTiles, 0.4, false, "unknown"}};
  int floor_material = 1;
  // Per cell of the World's grid (same limits) or empty (= all 0): for a free
  // cell, the material (paint) of the faces bounding it; for a wall cell, a
  // material of its own (e.g. glass) or kPaintOfFreeSide.
  Grid2D<uint8_t> cell_material;
  std::vector<WorldObject> objects;
};
inline constexpr uint8_t kPaintOfFreeSide = 255;

// Which kind of surface a ray met.
enum class SurfaceKind : uint8_t { kNone = 0, kWall = 1, kFloor = 2, kObject = 3 };

struct SurfaceHit {
  SurfaceKind kind = SurfaceKind::kNone;
  double t = 0.0;  // Ray parameter (origin + t * direction).
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // Unit, against the ray.
  int index = -1;                                    // Face or object index.
};

// A horizontal cross-section of an object at one height (what a planar LIDAR
// sees of it): a circle or an oriented rectangle.
struct ObjectSection {
  bool circle = true;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;  // Circle radius, or the rectangle's bounding radius.
  double yaw = 0.0;     // Rectangle orientation.
  Eigen::Vector2d half = Eigen::Vector2d::Zero();  // Rectangle half extents.
  double remission = 0.5;                          // The object's (LIDAR intensities).
};

// Distance along a 2D ray (unit direction) to the section, nullopt if missed.
std::optional<double> RaySectionDistance(const Eigen::Vector2d& origin,
                                         const Eigen::Vector2d& direction,
                                         const ObjectSection& section);

// Exact 3D ray–shape intersection (direction need not be unit); nullopt when
// missed or only behind t_min.
std::optional<SurfaceHit> IntersectObject(const WorldObject& object, const Eigen::Vector3d& origin,
                                          const Eigen::Vector3d& direction, double t_min = 0.0);
// Same, with the cosine and sine of object.yaw precomputed (renderer).
std::optional<SurfaceHit> IntersectObject(const WorldObject& object, const Eigen::Vector3d& origin,
                                          const Eigen::Vector3d& direction, double t_min,
                                          double cos_yaw, double sin_yaw);
std::optional<SurfaceHit> IntersectFace(const WallFace& face, const Eigen::Vector3d& origin,
                                        const Eigen::Vector3d& direction, double t_min = 0.0);

// Immutable after construction; safe for concurrent use.
class World3D {
 public:
  // Validates the description against the world (materials indexed exist,
  // the cell grid has the world's limits, objects inside the map with a
  // positive size): kInvalidArgument naming what is wrong.
  static Result<World3D> Create(const World& world, World3DDescription description);

  const MapLimits& limits() const { return walls_.walls().limits(); }
  double wall_height() const { return wall_height_; }
  const std::vector<Material>& materials() const { return materials_; }
  const Material& floor_material() const { return materials_[floor_material_]; }
  const std::vector<WallFace>& faces() const { return faces_; }
  const std::vector<WorldObject>& objects() const { return objects_; }
  bool has_glass() const { return has_glass_; }

  // 2D ray casting on every wall cell, and on the opaque ones only (glass
  // cells free); the same caster when there is no glass.
  const RayCaster& walls() const { return walls_; }
  const RayCaster& opaque_walls() const { return has_glass_ ? opaque_ : walls_; }
  bool IsGlass(const CellIndex& c) const;

  // Material index of the wall face that a 2D ray entering wall cell `wall`
  // from neighbouring free cell `free_side` meets.
  int FaceMaterial(const CellIndex& wall, const CellIndex& free_side) const;

  // Cross-sections at height z of the objects that reach it (bottom <= z <=
  // top): what a LIDAR at that height sees.
  std::vector<ObjectSection> SectionsAt(double z) const;

  // Exact nearest intersection of a 3D ray with every surface (floor, wall
  // faces, objects; glass faces skipped when skip_glass): the brute-force
  // reference of the renderer, O(faces + objects) per ray.
  SurfaceHit CastExact(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                       double t_max, bool skip_glass = true) const;

  // Exact Euclidean distance from p to the nearest true surface (floor
  // z = 0 within the map, wall faces, objects), capped at max_distance. Fast:
  // faces are bucketed on a 1 m grid.
  double DistanceToSurface(const Eigen::Vector3d& p, double max_distance = 1.0) const;

  // Total area (m²) of the wall faces below height z (z capped at the wall
  // height); glass included.
  double WallAreaBelow(double z) const;

 private:
  World3D(const World& world, World3DDescription description);
  void BuildFaces(const Grid2D<uint8_t>& walls);
  void BucketFaces();

  RayCaster walls_;
  RayCaster opaque_;
  bool has_glass_ = false;
  double wall_height_ = 2.5;
  std::vector<Material> materials_;
  int floor_material_ = 0;
  Grid2D<uint8_t> cell_material_;
  std::vector<WallFace> faces_;
  std::vector<WorldObject> objects_;
  // Face buckets: a 1 m grid over the map, each bucket the faces within it.
  double bucket_size_ = 1.0;
  int bucket_w_ = 0, bucket_h_ = 0;
  std::vector<std::vector<int>> buckets_;
};

}  // namespace cartomatic::sim

#endif  // CARTOMATIC_ROBOT_SIM_WORLD3D_H_
