#include "robot/sim/world3d_catalogue.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

namespace cartomatic::sim {
namespace {

using Box = Eigen::AlignedBox2d;

// Wall paints (muted office colours), the corridor's, the glass and the floor.
const std::array<Material, 6> kPaints = {
    Material{"white", {232, 230, 222}, Texture::kPlain, 0.80, false, "plaster"},
    Material{"cream", {236, 222, 180}, Texture::kPlain, 0.75, false, "plaster"},
    Material{"pale blue", {176, 200, 222}, Texture::kPlain, 0.65, false, "plaster"},
    Material{"sage", {180, 204, 170}, Texture::kStripes, 0.65, false, "plaster"},
    Material{"salmon", {232, 176, 150}, Texture::kPlain, 0.65, false, "plaster"},
    Material{"grey wallpaper", {190, 190, 196}, Texture::kStripes, 0.60, false, "plaster"},
};
const Material kCorridorWall{"brick", {168, 84, 60}, Texture::kBricks, 0.45, false, "brick"};
const Material kGlass{"glass", {170, 200, 205}, Texture::kPlain, 0.10, true, "glass"};
const Material kFloor{"floor tiles", {150, 135, 115}, Texture::kTiles, 0.40, false, "unknown"};

bool Overlaps(const WorldObject& o, const std::vector<WorldObject>& others, double gap) {
  return std::any_of(others.begin(), others.end(), [&](const WorldObject& p) {
    return (p.position - o.position).norm() < p.footprint_radius() + o.footprint_radius() + gap;
  });
}

// Every cell under the footprint circle (plus clearance) is free.
bool FootprintClear(const World& world, const WorldObject& o, double clearance) {
  return world.Clearance(o.position) >= o.footprint_radius() + clearance;
}

WorldObject RandomObject(const Eigen::Vector2d& at, double yaw, std::mt19937_64& rng) {
  const auto& catalogue = ObjectCatalogue();
  std::uniform_int_distribution<size_t> pick(0, catalogue.size() - 1);
  std::uniform_real_distribution<double> jitter(0.9, 1.1);
  WorldObject o = MakeObject(catalogue[pick(rng)], at, yaw);
  const double s = jitter(rng);
  o.size *= s;
  const double c = jitter(rng);
  o.colour = {static_cast<uint8_t>(std::min(255.0, o.colour.r * c)),
              static_cast<uint8_t>(std::min(255.0, o.colour.g * c)),
              static_cast<uint8_t>(std::min(255.0, o.colour.b * c))};
  return o;
}

}  // namespace

const std::vector<ObjectClass>& ObjectCatalogue() {
  static const std::vector<ObjectClass> kCatalogue = {
      {"chair", ShapeKind::kBox, {0.45, 0.45, 0.90}, {60, 90, 150}, 0.4},
      {"table", ShapeKind::kBox, {1.20, 0.70, 0.75}, {160, 120, 80}, 0.5},
      {"box", ShapeKind::kBox, {0.40, 0.30, 0.30}, {190, 150, 100}, 0.6},
      {"ball", ShapeKind::kSphere, {0.25, 0.25, 0.25}, {220, 60, 40}, 0.5},
      {"bin", ShapeKind::kCylinder, {0.30, 0.30, 0.35}, {70, 70, 70}, 0.3},
      {"cabinet", ShapeKind::kBox, {0.80, 0.45, 1.20}, {200, 200, 205}, 0.7},
  };
  return kCatalogue;
}

const ObjectClass* FindObjectClass(std::string_view name) {
  for (const ObjectClass& c : ObjectCatalogue()) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

WorldObject MakeObject(const ObjectClass& c, const Eigen::Vector2d& at, double yaw) {
  WorldObject o;
  o.class_name = c.name;
  o.shape = c.shape;
  o.position = at;
  o.yaw = c.shape == ShapeKind::kBox ? yaw : 0.0;
  o.size = c.size;
  o.colour = c.colour;
  o.remission = c.remission;
  return o;
}

World3DDescription DefaultDescription(const World& world, double wall_height) {
  World3DDescription d;
  d.wall_height = wall_height;
  d.cell_material = Grid2D<uint8_t>(world.limits(), 0);
  const auto& walls = world.ray_caster().walls().data();
  for (size_t k = 0; k < walls.size(); ++k) {
    if (walls[k] != 0) d.cell_material.data()[k] = kPaintOfFreeSide;
  }
  return d;
}

World3DDescription DescribeGeneratedBuilding(const Building& building, const World& world,
                                             uint64_t seed, const GeneratedWorld3DOptions& o) {
  CARTO_CHECK(o.min_objects_per_room >= 0 && o.max_objects_per_room >= o.min_objects_per_room);
  std::mt19937_64 rng(seed ^ 0x3d3d3d3d3d3dULL);
  World3DDescription d = DefaultDescription(world, o.wall_height);
  d.materials.assign(kPaints.begin(), kPaints.end());
  const int corridor_paint = static_cast<int>(d.materials.size());
  d.materials.push_back(kCorridorWall);
  const int glass = static_cast<int>(d.materials.size());
  d.materials.push_back(kGlass);
  d.floor_material = static_cast<int>(d.materials.size());
  d.materials.push_back(kFloor);

  const MapLimits& lim = world.limits();
  const Grid2D<uint8_t>& walls = world.ray_caster().walls();
  const auto paint_box = [&](const Box& box, uint8_t material, bool wall_cells) {
    const CellIndex lo = lim.WorldToCell(box.min());
    const CellIndex hi = lim.WorldToCell(box.max() - Eigen::Vector2d::Constant(1e-9));
    for (int j = std::max(0, lo.y()); j <= std::min(lim.height() - 1, hi.y()); ++j) {
      for (int i = std::max(0, lo.x()); i <= std::min(lim.width() - 1, hi.x()); ++i) {
        if ((walls.at(i, j) != 0) == wall_cells) d.cell_material.at(i, j) = material;
      }
    }
  };
  // Every free cell not in a room (corridor, doorways) gets the corridor paint.
  for (size_t k = 0; k < walls.data().size(); ++k) {
    if (walls.data()[k] == 0) d.cell_material.data()[k] = static_cast<uint8_t>(corridor_paint);
  }
  std::uniform_int_distribution<int> paint(0, static_cast<int>(kPaints.size()) - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (size_t r = 0; r < building.rooms.size(); ++r) {
    const Box& room = building.rooms[r];
    paint_box(room, static_cast<uint8_t>(paint(rng)), false);
    // A glass front: the wall cells between the room and the corridor.
    if (unit(rng) < o.glass_fraction) {
      // The room's own wing's corridor (several with BuildingOptions::wings).
      const Box& hall = r < building.room_wing.size()
                            ? building.corridors[static_cast<size_t>(building.room_wing[r])]
                            : building.corridor;
      const bool south = room.max().y() <= hall.min().y();
      const Box front = south ? Box(Eigen::Vector2d(room.min().x(), room.max().y()),
                                    Eigen::Vector2d(room.max().x(), hall.min().y()))
                              : Box(Eigen::Vector2d(room.min().x(), hall.max().y()),
                                    Eigen::Vector2d(room.max().x(), room.min().y()));
      paint_box(front, static_cast<uint8_t>(glass), true);
    }
  }
  // Objects against the rooms' walls, clear of the door.
  std::uniform_int_distribution<int> count(o.min_objects_per_room, o.max_objects_per_room);
  for (size_t r = 0; r < building.rooms.size(); ++r) {
    const Box& room = building.rooms[r];
    const Eigen::Vector2d door =
        r < building.doors.size() ? building.doors[r].center() : room.center();
    const int n = count(rng);
    std::vector<WorldObject> placed;
    for (int tries = 0; tries < 30 * n && static_cast<int>(placed.size()) < n; ++tries) {
      const int side = std::uniform_int_distribution<int>(0, 3)(rng);
      const bool along_x = side < 2;  // Against the south or north wall.
      const double yaw = along_x ? 0.0 : 0.5 * std::numbers::pi;
      WorldObject obj = RandomObject(Eigen::Vector2d::Zero(), yaw, rng);
      // Half depth away from the wall (boxes: their y extent faces the wall).
      const double half_depth =
          obj.shape == ShapeKind::kBox ? 0.5 * obj.size.y() : 0.5 * obj.size.x();
      const double half_width =
          obj.shape == ShapeKind::kBox ? 0.5 * obj.size.x() : 0.5 * obj.size.x();
      const double inset = half_depth + o.wall_gap;
      const double lo = (along_x ? room.min().x() : room.min().y()) + half_width + o.wall_gap;
      const double hi = (along_x ? room.max().x() : room.max().y()) - half_width - o.wall_gap;
      if (hi <= lo) continue;
      const double at = std::uniform_real_distribution<double>(lo, hi)(rng);
      switch (side) {
        case 0:
          obj.position = {at, room.min().y() + inset};
          break;
        case 1:
          obj.position = {at, room.max().y() - inset};
          break;
        case 2:
          obj.position = {room.min().x() + inset, at};
          break;
        default:
          obj.position = {room.max().x() - inset, at};
          break;
      }
      if ((obj.position - door).norm() < o.door_clearance + obj.footprint_radius()) continue;
      if (Overlaps(obj, placed, 0.1)) continue;
      placed.push_back(obj);
    }
    d.objects.insert(d.objects.end(), placed.begin(), placed.end());
  }
  return d;
}

std::vector<WorldObject> ScatterObjects(const World& world, int n, uint64_t seed,
                                        double clearance) {
  std::mt19937_64 rng(seed ^ 0x5ca77e4ULL);
  const MapLimits& lim = world.limits();
  std::uniform_real_distribution<double> x(lim.origin().x(), lim.max().x());
  std::uniform_real_distribution<double> y(lim.origin().y(), lim.max().y());
  std::uniform_real_distribution<double> yaw(0.0, std::numbers::pi);
  std::vector<WorldObject> placed;
  for (int tries = 0; tries < 200 * n && static_cast<int>(placed.size()) < n; ++tries) {
    WorldObject obj = RandomObject(Eigen::Vector2d(x(rng), y(rng)), yaw(rng), rng);
    if (!FootprintClear(world, obj, clearance) || Overlaps(obj, placed, clearance)) continue;
    placed.push_back(obj);
  }
  return placed;
}

}  // namespace cartomatic::sim
