#include "robot/sim/scenario_3d.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <string>
#include <string_view>

#include "robot/sim/json_text.h"
#include "robot/sim/world3d_catalogue.h"
#include "shared/core/rgbd.h"
#include "shared/core/wall_types.h"

namespace cartomatic::sim {
namespace {

using nlohmann::json;

constexpr double kDeg = std::numbers::pi / 180.0;

std::string Fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

Status Bad(const std::string& key, const std::string& what) {
  return InvalidArgumentError("scenario: " + key + " " + what);
}

Status Known(const json& object, const std::string& where,
             const std::set<std::string_view>& known) {
  if (!object.is_object()) return Bad(where, "must be an object, got " + JsonValueText(object));
  for (const auto& [key, value] : object.items()) {
    if (!known.contains(key)) {
      std::string list;
      for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      return InvalidArgumentError("scenario: unknown key '" + where + "." + key +
                                  "' (expected one of " + list + ")");
    }
  }
  return Status::Ok();
}

Status Number(const json& v, const std::string& key, double lo, double hi, double* out) {
  if (!v.is_number()) return Bad(key, "must be a number, got " + JsonValueText(v));
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi) {
    return Bad(key, "must be in " + Fmt(lo) + ".." + Fmt(hi) + ", got " + Fmt(x));
  }
  *out = x;
  return Status::Ok();
}

Status Int(const json& v, const std::string& key, int lo, int hi, int* out) {
  double x = 0.0;
  CARTO_RETURN_IF_ERROR(Number(v, key, lo, hi, &x));
  if (x != std::floor(x)) return Bad(key, "must be an integer, got " + Fmt(x));
  *out = static_cast<int>(x);
  return Status::Ok();
}

Status Colour(const json& v, const std::string& key, Rgb* out) {
  if (!v.is_array() || v.size() != 3) return Bad(key, "must be [r, g, b], got " + JsonValueText(v));
  int c[3];
  for (int k = 0; k < 3; ++k) {
    CARTO_RETURN_IF_ERROR(Int(v[k], key + "[" + std::to_string(k) + "]", 0, 255, &c[k]));
  }
  *out = Rgb{static_cast<uint8_t>(c[0]), static_cast<uint8_t>(c[1]), static_cast<uint8_t>(c[2])};
  return Status::Ok();
}

constexpr const char* kTextureNames[kNumTextures] = {"plain", "stripes", "tiles", "bricks"};

Status ParseMaterial(const json& v, const std::string& key, Material* m) {
  CARTO_RETURN_IF_ERROR(Known(v, key, {"colour", "texture", "remission", "type"}));
  m->name = key;
  if (v.contains("type")) {
    const std::string type = v["type"].is_string() ? v["type"].get<std::string>() : "";
    if (!IsWallType(type)) {
      return Bad(key + ".type",
                 "must be plaster, brick, glass or unknown, got " + JsonValueText(v["type"]));
    }
    m->type = type;
  }
  if (v.contains("colour")) CARTO_RETURN_IF_ERROR(Colour(v["colour"], key + ".colour", &m->colour));
  if (v.contains("remission")) {
    CARTO_RETURN_IF_ERROR(Number(v["remission"], key + ".remission", 0.0, 1.0, &m->remission));
  }
  if (v.contains("texture")) {
    const std::string name = v["texture"].is_string() ? v["texture"].get<std::string>() : "";
    bool found = false;
    for (int k = 0; k < kNumTextures; ++k) {
      if (name == kTextureNames[k]) {
        m->texture = static_cast<Texture>(k);
        found = true;
      }
    }
    if (!found) {
      return Bad(key + ".texture",
                 "must be plain, stripes, tiles or bricks, got " + JsonValueText(v["texture"]));
    }
  }
  return Status::Ok();
}

json MaterialToJson(const Material& m) {
  return {{"colour", {m.colour.r, m.colour.g, m.colour.b}},
          {"texture", kTextureNames[static_cast<int>(m.texture)]},
          {"remission", m.remission},
          {"type", m.type}};
}

}  // namespace

Eigen::Isometry3d CameraMountSpec::CameraInRobot() const {
  const Eigen::Vector3d nominal = NominalCameraInRobot().translation();
  return cartomatic::CameraInRobot(nominal.x() + dx_cm / 100.0, nominal.y() + dy_cm / 100.0,
                                   nominal.z() + dz_cm / 100.0, roll_deg * kDeg, pitch_deg * kDeg,
                                   yaw_deg * kDeg);
}

Result<World3DSpec> ParseWorld3DSpec(const json& v) {
  CARTO_RETURN_IF_ERROR(Known(v, "world3d",
                              {"wall_height", "wall", "floor", "glass_fraction", "glass",
                               "objects_per_room", "scatter_objects", "objects"}));
  World3DSpec s;
  if (v.contains("wall_height")) {
    CARTO_RETURN_IF_ERROR(
        Number(v["wall_height"], "world3d.wall_height", 1.0, 20.0, &s.wall_height));
  }
  for (const char* name : {"wall", "floor"}) {
    if (!v.contains(name)) continue;
    Material m;
    CARTO_RETURN_IF_ERROR(ParseMaterial(v[name], std::string("world3d.") + name, &m));
    (std::string(name) == "wall" ? s.wall : s.floor) = m;
  }
  if (v.contains("glass_fraction")) {
    CARTO_RETURN_IF_ERROR(
        Number(v["glass_fraction"], "world3d.glass_fraction", 0.0, 1.0, &s.glass_fraction));
  }
  if (v.contains("glass")) {
    const json& list = v["glass"];
    if (!list.is_array()) return Bad("world3d.glass", "must be an array of [x0, y0, x1, y1]");
    for (size_t k = 0; k < list.size(); ++k) {
      const std::string key = "world3d.glass[" + std::to_string(k) + "]";
      if (!list[k].is_array() || list[k].size() != 4) {
        return Bad(key, "must be [x0, y0, x1, y1], got " + JsonValueText(list[k]));
      }
      double c[4];
      for (int i = 0; i < 4; ++i) {
        CARTO_RETURN_IF_ERROR(
            Number(list[k][i], key + "[" + std::to_string(i) + "]", -1e5, 1e5, &c[i]));
      }
      if (c[2] <= c[0] || c[3] <= c[1]) return Bad(key, "must have x1 > x0 and y1 > y0");
      s.glass.emplace_back(Eigen::Vector2d(c[0], c[1]), Eigen::Vector2d(c[2], c[3]));
    }
  }
  if (v.contains("objects_per_room")) {
    const json& r = v["objects_per_room"];
    if (!r.is_array() || r.size() != 2) {
      return Bad("world3d.objects_per_room", "must be [min, max], got " + JsonValueText(r));
    }
    CARTO_RETURN_IF_ERROR(Int(r[0], "world3d.objects_per_room[0]", 0, 50, &s.min_objects_per_room));
    CARTO_RETURN_IF_ERROR(Int(r[1], "world3d.objects_per_room[1]", s.min_objects_per_room, 50,
                              &s.max_objects_per_room));
  }
  if (v.contains("scatter_objects")) {
    CARTO_RETURN_IF_ERROR(
        Int(v["scatter_objects"], "world3d.scatter_objects", 0, 1000, &s.scatter_objects));
  }
  if (v.contains("objects")) {
    const json& list = v["objects"];
    if (!list.is_array()) return Bad("world3d.objects", "must be an array of objects");
    for (size_t k = 0; k < list.size(); ++k) {
      const std::string key = "world3d.objects[" + std::to_string(k) + "]";
      const json& o = list[k];
      CARTO_RETURN_IF_ERROR(Known(o, key, {"class", "at", "yaw_deg", "colour", "scale"}));
      std::string classes;
      for (const ObjectClass& c : ObjectCatalogue())
        classes += (classes.empty() ? "" : ", ") + c.name;
      const std::string name = o.contains("class") && o["class"].is_string()
                                   ? o["class"].get<std::string>()
                                   : std::string();
      const ObjectClass* c = FindObjectClass(name);
      if (c == nullptr) {
        return Bad(key + ".class",
                   "must be one of " + classes + ", got " +
                       (o.contains("class") ? JsonValueText(o["class"]) : "nothing"));
      }
      if (!o.contains("at") || !o["at"].is_array() || o["at"].size() != 2) {
        return Bad(key + ".at", "must be [x, y]");
      }
      double x = 0, y = 0, yaw = 0, scale = 1.0;
      CARTO_RETURN_IF_ERROR(Number(o["at"][0], key + ".at[0]", -1e5, 1e5, &x));
      CARTO_RETURN_IF_ERROR(Number(o["at"][1], key + ".at[1]", -1e5, 1e5, &y));
      if (o.contains("yaw_deg")) {
        CARTO_RETURN_IF_ERROR(Number(o["yaw_deg"], key + ".yaw_deg", -360, 360, &yaw));
      }
      if (o.contains("scale")) {
        CARTO_RETURN_IF_ERROR(Number(o["scale"], key + ".scale", 0.1, 10.0, &scale));
      }
      WorldObject obj = MakeObject(*c, Eigen::Vector2d(x, y), yaw * kDeg);
      obj.size *= scale;
      if (o.contains("colour"))
        CARTO_RETURN_IF_ERROR(Colour(o["colour"], key + ".colour", &obj.colour));
      s.objects.push_back(obj);
    }
  }
  return s;
}

json World3DSpecToJson(const World3DSpec& s) {
  json out = {{"wall_height", s.wall_height},
              {"glass_fraction", s.glass_fraction},
              {"objects_per_room", {s.min_objects_per_room, s.max_objects_per_room}},
              {"scatter_objects", s.scatter_objects}};
  if (s.wall) out["wall"] = MaterialToJson(*s.wall);
  if (s.floor) out["floor"] = MaterialToJson(*s.floor);
  out["glass"] = json::array();
  for (const auto& b : s.glass) {
    out["glass"].push_back({b.min().x(), b.min().y(), b.max().x(), b.max().y()});
  }
  out["objects"] = json::array();
  for (const WorldObject& o : s.objects) {
    const ObjectClass* c = FindObjectClass(o.class_name);
    out["objects"].push_back({{"class", o.class_name},
                              {"at", {o.position.x(), o.position.y()}},
                              {"yaw_deg", o.yaw / kDeg},
                              {"colour", {o.colour.r, o.colour.g, o.colour.b}},
                              {"scale", c != nullptr ? o.size.x() / c->size.x() : 1.0}});
  }
  return out;
}

Result<RgbdSpec> ParseRgbdSpec(const json& v, int robots) {
  CARTO_RETURN_IF_ERROR(
      Known(v, "rgbd", {"enabled", "rate_hz", "width", "height", "noise", "mounts"}));
  RgbdSpec s;
  s.enabled = true;
  if (v.contains("enabled")) {
    if (!v["enabled"].is_boolean()) return Bad("rgbd.enabled", "must be true or false");
    s.enabled = v["enabled"].get<bool>();
  }
  if (v.contains("noise")) {
    if (!v["noise"].is_boolean()) return Bad("rgbd.noise", "must be true or false");
    s.noise = v["noise"].get<bool>();
  }
  if (v.contains("rate_hz")) {
    CARTO_RETURN_IF_ERROR(Number(v["rate_hz"], "rgbd.rate_hz", 0.01, 30.0, &s.rate_hz));
  }
  if (v.contains("width")) CARTO_RETURN_IF_ERROR(Int(v["width"], "rgbd.width", 8, 640, &s.width));
  if (v.contains("height")) {
    CARTO_RETURN_IF_ERROR(Int(v["height"], "rgbd.height", 8, 480, &s.height));
  }
  if (v.contains("mounts")) {
    const json& list = v["mounts"];
    if (!list.is_array()) return Bad("rgbd.mounts", "must be an array");
    s.mounts.assign(static_cast<size_t>(robots), CameraMountSpec{});
    for (size_t k = 0; k < list.size(); ++k) {
      const std::string key = "rgbd.mounts[" + std::to_string(k) + "]";
      const json& m = list[k];
      CARTO_RETURN_IF_ERROR(
          Known(m, key, {"robot", "roll_deg", "pitch_deg", "yaw_deg", "dx_cm", "dy_cm", "dz_cm"}));
      if (!m.contains("robot")) return Bad(key, "is missing 'robot'");
      int robot = 0;
      CARTO_RETURN_IF_ERROR(Int(m["robot"], key + ".robot", 0, robots - 1, &robot));
      CameraMountSpec& mount = s.mounts[static_cast<size_t>(robot)];
      const std::pair<const char*, double*> fields[] = {
          {"roll_deg", &mount.roll_deg}, {"pitch_deg", &mount.pitch_deg},
          {"yaw_deg", &mount.yaw_deg},   {"dx_cm", &mount.dx_cm},
          {"dy_cm", &mount.dy_cm},       {"dz_cm", &mount.dz_cm}};
      for (const auto& [name, out] : fields) {
        const bool angle = std::string_view(name).ends_with("_deg");
        if (m.contains(name)) {
          CARTO_RETURN_IF_ERROR(
              Number(m[name], key + "." + name, angle ? -30.0 : -20.0, angle ? 30.0 : 20.0, out));
        }
      }
    }
  }
  return s;
}

json RgbdSpecToJson(const RgbdSpec& s) {
  json out = {{"enabled", s.enabled}, {"rate_hz", s.rate_hz}, {"width", s.width},
              {"height", s.height},   {"noise", s.noise},     {"mounts", json::array()}};
  for (size_t k = 0; k < s.mounts.size(); ++k) {
    const CameraMountSpec& m = s.mounts[k];
    if (m.roll_deg == 0 && m.pitch_deg == 0 && m.yaw_deg == 0 && m.dx_cm == 0 && m.dy_cm == 0 &&
        m.dz_cm == 0) {
      continue;  // Nominal.
    }
    out["mounts"].push_back({{"robot", k},
                             {"roll_deg", m.roll_deg},
                             {"pitch_deg", m.pitch_deg},
                             {"yaw_deg", m.yaw_deg},
                             {"dx_cm", m.dx_cm},
                             {"dy_cm", m.dy_cm},
                             {"dz_cm", m.dz_cm}});
  }
  return out;
}

Result<World3D> BuildWorld3D(const World& world, const World3DSpec& spec, const Building* building,
                             uint64_t seed) {
  World3DDescription d;
  if (building != nullptr) {
    GeneratedWorld3DOptions o;
    o.wall_height = spec.wall_height;
    o.glass_fraction = spec.glass_fraction;
    o.min_objects_per_room = spec.min_objects_per_room;
    o.max_objects_per_room = spec.max_objects_per_room;
    d = DescribeGeneratedBuilding(*building, world, seed, o);
  } else {
    d = DefaultDescription(world, spec.wall_height);
  }
  if (spec.wall) {
    // One paint everywhere: every opaque material but the floor becomes it.
    for (size_t k = 0; k < d.materials.size(); ++k) {
      if (static_cast<int>(k) != d.floor_material && !d.materials[k].glass) {
        d.materials[k] = *spec.wall;
      }
    }
  }
  if (spec.floor) d.materials[static_cast<size_t>(d.floor_material)] = *spec.floor;
  if (!spec.glass.empty()) {
    int glass = -1;
    for (size_t k = 0; k < d.materials.size(); ++k) {
      if (d.materials[k].glass) glass = static_cast<int>(k);
    }
    if (glass < 0) {
      glass = static_cast<int>(d.materials.size());
      d.materials.push_back(
          Material{"glass", {170, 200, 205}, Texture::kPlain, 0.10, true, "glass"});
    }
    const MapLimits& lim = world.limits();
    const Grid2D<uint8_t>& walls = world.ray_caster().walls();
    for (int j = 0; j < lim.height(); ++j) {
      for (int i = 0; i < lim.width(); ++i) {
        if (walls.at(i, j) == 0) continue;
        const Eigen::Vector2d c = lim.CellCenter(CellIndex(i, j));
        for (const auto& box : spec.glass) {
          if (box.contains(c)) d.cell_material.at(i, j) = static_cast<uint8_t>(glass);
        }
      }
    }
  }
  for (size_t k = 0; k < spec.objects.size(); ++k) {
    const WorldObject& o = spec.objects[k];
    if (!world.limits().Contains(o.position) || world.IsWall(o.position)) {
      return Bad(
          "world3d.objects[" + std::to_string(k) + "].at",
          "(" + Fmt(o.position.x()) + ", " + Fmt(o.position.y()) + ") is in a wall or off the map");
    }
    d.objects.push_back(o);
  }
  if (spec.scatter_objects > 0) {
    const std::vector<WorldObject> more = ScatterObjects(world, spec.scatter_objects, seed);
    d.objects.insert(d.objects.end(), more.begin(), more.end());
  }
  return World3D::Create(world, std::move(d));
}

}  // namespace cartomatic::sim
