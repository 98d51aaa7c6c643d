#include "robot/sim/scenario.h"

#include <cmath>
#include <cstdio>
#include <set>
#include <string_view>

#include "robot/sim/geometry.h"
#include "robot/sim/json_text.h"

namespace cartomatic::sim {
namespace {

using nlohmann::json;

std::string Fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

Status Bad(std::string_view key, const std::string& what) {
  return InvalidArgumentError("scenario: " + std::string(key) + " " + what);
}

// What a JSON value is, for messages ("a string", "an array").
std::string KindOf(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::string:
      return "a string";
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "an integer";
    case json::value_t::number_float:
      return "a number";
    default:
      return "an unsupported value";
  }
}

Status RejectUnknownKeys(const json& object, std::string_view where,
                         const std::set<std::string_view>& known) {
  for (const auto& [key, value] : object.items()) {
    if (!known.contains(key)) {
      std::string list;
      for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      return InvalidArgumentError("scenario: unknown key '" + std::string(where) + key +
                                  "' (expected one of " + list + ")");
    }
  }
  return Status::Ok();
}

// A finite number in [lo, hi].
Result<double> Number(const json& v, std::string_view key, double lo, double hi) {
  if (!v.is_number()) return Bad(key, "must be a number, got " + KindOf(v));
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi) {
    return Bad(key, "must be in " + Fmt(lo) + ".." + Fmt(hi) + ", got " + Fmt(x));
  }
  return x;
}

// An integer in [lo, hi] (a float with an integral value is accepted: YAML
// and JSON writers disagree on "3" vs "3.0").
Result<int64_t> Integer(const json& v, std::string_view key, int64_t lo, int64_t hi) {
  if (!v.is_number()) return Bad(key, "must be an integer, got " + KindOf(v));
  if (v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)) {
    return Bad(key, "must be " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
                        JsonValueText(v));
  }
  int64_t n = 0;
  if (v.is_number_float()) {
    const double x = v.get<double>();
    if (!std::isfinite(x) || x != std::floor(x) || std::fabs(x) > 9.0e15) {
      return Bad(key, "must be an integer, got " + Fmt(x));
    }
    n = static_cast<int64_t>(x);
  } else {
    n = v.get<int64_t>();
  }
  if (n < lo || n > hi) {
    return Bad(key, "must be " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
                        std::to_string(n));
  }
  return n;
}

Result<uint64_t> Seed(const json& v, std::string_view key) {
  if (v.is_number_unsigned()) return v.get<uint64_t>();
  Result<int64_t> n = Integer(v, key, 0, INT64_MAX);
  if (!n.ok()) return n.status();
  return static_cast<uint64_t>(*n);
}

// A pose [x, y, theta] or {"x", "y", "theta"}.
Result<Pose2> ParsePose(const json& v, const std::string& key) {
  double xyz[3];
  if (v.is_array()) {
    if (v.size() != 3) {
      return Bad(key, "must be [x, y, theta], got " + std::to_string(v.size()) + " values");
    }
    for (int k = 0; k < 3; ++k) {
      Result<double> x = Number(v[k], key + "[" + std::to_string(k) + "]", -1.0e5, 1.0e5);
      if (!x.ok()) return x.status();
      xyz[k] = *x;
    }
  } else if (v.is_object()) {
    CARTO_RETURN_IF_ERROR(RejectUnknownKeys(v, key + ".", {"x", "y", "theta"}));
    const char* names[3] = {"x", "y", "theta"};
    for (int k = 0; k < 3; ++k) {
      if (!v.contains(names[k])) return Bad(key, std::string("is missing '") + names[k] + "'");
      Result<double> x = Number(v[names[k]], key + "." + names[k], -1.0e5, 1.0e5);
      if (!x.ok()) return x.status();
      xyz[k] = *x;
    }
  } else {
    return Bad(key, "must be [x, y, theta] or {x, y, theta}, got " + KindOf(v));
  }
  return Pose2(xyz[0], xyz[1], NormalizeAngle(xyz[2]));
}

Status ParseBuilding(const json& v, BuildingOptions* b, bool* has_seed) {
  if (!v.is_object()) return Bad("building", "must be an object, got " + KindOf(v));
  CARTO_RETURN_IF_ERROR(
      RejectUnknownKeys(v, "building.",
                        {"seed", "rooms", "resolution", "length", "corridor_width",
                         "min_room_depth", "max_room_depth", "min_room_width", "door_width",
                         "door_inset", "wall_cells", "margin", "yard", "wings"}));
  const auto number = [&](const char* name, double lo, double hi, double* out) -> Status {
    if (!v.contains(name)) return Status::Ok();
    Result<double> x = Number(v[name], std::string("building.") + name, lo, hi);
    if (!x.ok()) return x.status();
    *out = *x;
    return Status::Ok();
  };
  if (v.contains("seed")) {
    Result<uint64_t> s = Seed(v["seed"], "building.seed");
    if (!s.ok()) return s.status();
    b->seed = *s;
    *has_seed = true;
  }
  if (v.contains("rooms")) {
    Result<int64_t> n = Integer(v["rooms"], "building.rooms", 1, 64);
    if (!n.ok()) return n.status();
    b->rooms = static_cast<int>(*n);
  }
  if (v.contains("wall_cells")) {
    Result<int64_t> n = Integer(v["wall_cells"], "building.wall_cells", 1, 20);
    if (!n.ok()) return n.status();
    b->wall_cells = static_cast<int>(*n);
  }
  if (v.contains("wings")) {
    Result<int64_t> n = Integer(v["wings"], "building.wings", 1, 16);
    if (!n.ok()) return n.status();
    b->wings = static_cast<int>(*n);
  }
  CARTO_RETURN_IF_ERROR(number("resolution", 0.01, 0.2, &b->resolution));
  CARTO_RETURN_IF_ERROR(number("length", 1.0, 500.0, &b->length));
  CARTO_RETURN_IF_ERROR(number("corridor_width", 1.0, 20.0, &b->corridor_width));
  CARTO_RETURN_IF_ERROR(number("min_room_depth", 1.0, 50.0, &b->min_room_depth));
  CARTO_RETURN_IF_ERROR(number("max_room_depth", 1.0, 50.0, &b->max_room_depth));
  CARTO_RETURN_IF_ERROR(number("min_room_width", 1.0, 50.0, &b->min_room_width));
  CARTO_RETURN_IF_ERROR(number("door_width", 0.5, 5.0, &b->door_width));
  CARTO_RETURN_IF_ERROR(number("door_inset", 0.0, 5.0, &b->door_inset));
  CARTO_RETURN_IF_ERROR(number("margin", 0.0, 5.0, &b->margin));
  CARTO_RETURN_IF_ERROR(number("yard", 0.0, 200.0, &b->yard));
  if (b->min_room_depth > b->max_room_depth) {
    return Bad("building.min_room_depth", "(" + Fmt(b->min_room_depth) +
                                              ") must not exceed building.max_room_depth (" +
                                              Fmt(b->max_room_depth) + ")");
  }
  if (b->door_width + 2 * b->door_inset > b->min_room_width) {
    return Bad("building.door_width", "plus twice building.door_inset must fit in " +
                                          Fmt(b->min_room_width) + " m (building.min_room_width)");
  }
  // GenerateBuilding's precondition, with its own rounding: the rooms of the
  // longer (north) side fit along the corridor.
  const auto cells = [&](double m) { return static_cast<int64_t>(std::lround(m / b->resolution)); };
  const int64_t per_side = (b->rooms + 1) / 2;
  const int64_t spare =
      cells(b->length) - (per_side - 1) * b->wall_cells - per_side * cells(b->min_room_width);
  if (spare < 0) {
    return Bad("building.rooms", "(" + std::to_string(b->rooms) + ", " + std::to_string(per_side) +
                                     " per side of " + Fmt(b->min_room_width) +
                                     " m) do not fit along a " + Fmt(b->length) +
                                     " m corridor (building.length)");
  }
  const double around = 2 * b->margin + (b->yard > 0.0 ? 2 * b->yard : 0.0);
  const double spines = b->wings > 1 ? 2 * b->corridor_width : 0.0;  // GenerateBuilding's spines.
  const double cells_total = static_cast<double>(cells(b->length + spines + around)) *
                             cells(b->wings * (b->corridor_width + 2 * b->max_room_depth) + around);
  if (cells_total > 50.0e6) {
    return Bad("building", "would have " + Fmt(cells_total) +
                               " cells, more than 5e+07 (coarser resolution or smaller)");
  }
  return Status::Ok();
}

}  // namespace

Result<Scenario> ParseScenario(const json& v) {
  if (!v.is_object()) {
    return InvalidArgumentError("scenario: must be an object, got " + KindOf(v));
  }
  CARTO_RETURN_IF_ERROR(
      RejectUnknownKeys(v, "",
                        {"map", "building", "robots", "starts", "start_near", "time_limit_s",
                         "speed", "seed", "strategy", "kidnap", "world3d", "rgbd"}));
  Scenario s;
  if (v.contains("map")) {
    if (!v["map"].is_string() || v["map"].get<std::string>().empty()) {
      return Bad("map", "must be a non-empty path, got " + JsonValueText(v["map"]));
    }
    if (v.contains("building")) {
      return InvalidArgumentError("scenario: give either map or building, not both");
    }
    s.map_path = v["map"].get<std::string>();
  }
  if (v.contains("seed")) {
    Result<uint64_t> seed = Seed(v["seed"], "seed");
    if (!seed.ok()) return seed.status();
    s.seed = *seed;
  }
  bool building_seed = false;
  if (v.contains("building"))
    CARTO_RETURN_IF_ERROR(ParseBuilding(v["building"], &s.generated, &building_seed));
  if (!building_seed) s.generated.seed = s.seed;

  if (v.contains("robots")) {
    Result<int64_t> n = Integer(v["robots"], "robots", 1, kMaxScenarioRobots);
    if (!n.ok()) return n.status();
    s.robots = static_cast<int>(*n);
  }
  if (v.contains("starts")) {
    const json& starts = v["starts"];
    if (!starts.is_array())
      return Bad("starts", "must be an array of poses, got " + KindOf(starts));
    if (starts.empty() || starts.size() > kMaxScenarioRobots) {
      return Bad("starts", "must have 1.." + std::to_string(kMaxScenarioRobots) + " poses, got " +
                               std::to_string(starts.size()));
    }
    for (size_t k = 0; k < starts.size(); ++k) {
      Result<Pose2> p = ParsePose(starts[k], "starts[" + std::to_string(k) + "]");
      if (!p.ok()) return p.status();
      s.starts.push_back(*p);
    }
    if (!v.contains("robots")) {
      s.robots = static_cast<int>(s.starts.size());
    } else if (static_cast<int>(s.starts.size()) != s.robots) {
      return Bad("starts", "has " + std::to_string(s.starts.size()) + " poses for " +
                               std::to_string(s.robots) + " robots");
    }
  } else if (!v.contains("robots")) {
    return InvalidArgumentError("scenario: robots is missing (1.." +
                                std::to_string(kMaxScenarioRobots) + ")");
  }
  if (v.contains("start_near")) {
    if (!s.starts.empty()) {
      return InvalidArgumentError("scenario: give either starts or start_near, not both");
    }
    const json& near = v["start_near"];
    if (!near.is_array() || (near.size() != 2 && near.size() != 3)) {
      return Bad("start_near", "must be [x, y] or [x, y, theta], got " + JsonValueText(near));
    }
    Result<double> x = Number(near[0], "start_near[0]", -1.0e5, 1.0e5);
    if (!x.ok()) return x.status();
    Result<double> y = Number(near[1], "start_near[1]", -1.0e5, 1.0e5);
    if (!y.ok()) return y.status();
    s.start_near = Eigen::Vector2d(*x, *y);
    if (near.size() == 3) {
      Result<double> theta = Number(near[2], "start_near[2]", -10.0, 10.0);
      if (!theta.ok()) return theta.status();
      s.start_heading = *theta;
    }
  }
  if (v.contains("time_limit_s")) {
    Result<double> t = Number(v["time_limit_s"], "time_limit_s", 0.0, 86400.0);
    if (!t.ok()) return t.status();
    if (*t <= 0.0) return Bad("time_limit_s", "must be positive, got " + Fmt(*t));
    s.time_limit = FromSeconds(*t);
  }
  if (v.contains("speed")) {
    Result<double> x = Number(v["speed"], "speed", 0.0, 1000.0);
    if (!x.ok()) return x.status();
    s.speed = *x;
  }
  if (v.contains("strategy")) {
    const json& st = v["strategy"];
    const std::string name = st.is_string() ? st.get<std::string>() : "";
    if (name != "minpos" && name != "nearest" && name != "greedy" && name != "hungarian") {
      return Bad("strategy",
                 "must be minpos, nearest, greedy or hungarian, got " + JsonValueText(st));
    }
    s.strategy = name;
  }
  if (v.contains("kidnap")) {
    const json& list = v["kidnap"];
    if (!list.is_array()) return Bad("kidnap", "must be an array, got " + KindOf(list));
    for (size_t k = 0; k < list.size(); ++k) {
      const std::string key = "kidnap[" + std::to_string(k) + "]";
      const json& f = list[k];
      if (!f.is_object()) return Bad(key, "must be an object, got " + KindOf(f));
      CARTO_RETURN_IF_ERROR(RejectUnknownKeys(f, key + ".", {"robot", "at_s", "to"}));
      if (!f.contains("robot") || !f.contains("at_s") || !f.contains("to")) {
        return Bad(key, "needs robot, at_s and to");
      }
      KidnapFault fault;
      Result<int64_t> robot = Integer(f["robot"], key + ".robot", 0, s.robots - 1);
      if (!robot.ok()) return robot.status();
      fault.robot = static_cast<int>(*robot);
      Result<double> at = Number(f["at_s"], key + ".at_s", 0.0, 86400.0);
      if (!at.ok()) return at.status();
      fault.at = FromSeconds(*at);
      Result<Pose2> to = ParsePose(f["to"], key + ".to");
      if (!to.ok()) return to.status();
      fault.to = *to;
      s.kidnaps.push_back(fault);
    }
  }
  if (v.contains("world3d")) {
    Result<World3DSpec> w = ParseWorld3DSpec(v["world3d"]);
    if (!w.ok()) return w.status();
    s.world3d = std::move(w).value();
  }
  if (v.contains("rgbd")) {
    Result<RgbdSpec> r = ParseRgbdSpec(v["rgbd"], s.robots);
    if (!r.ok()) return r.status();
    s.rgbd = std::move(r).value();
  }
  return s;
}

json ScenarioToJson(const Scenario& s) {
  json out = json::object();
  if (!s.map_path.empty()) {
    out["map"] = s.map_path;
  } else {
    const BuildingOptions& b = s.generated;
    out["building"] = {{"seed", b.seed},
                       {"rooms", b.rooms},
                       {"resolution", b.resolution},
                       {"length", b.length},
                       {"corridor_width", b.corridor_width},
                       {"min_room_depth", b.min_room_depth},
                       {"max_room_depth", b.max_room_depth},
                       {"min_room_width", b.min_room_width},
                       {"door_width", b.door_width},
                       {"door_inset", b.door_inset},
                       {"wall_cells", b.wall_cells},
                       {"margin", b.margin},
                       {"yard", b.yard},
                       {"wings", b.wings}};
  }
  out["robots"] = s.robots;
  if (!s.starts.empty()) {
    json starts = json::array();
    for (const Pose2& p : s.starts) starts.push_back({p.x(), p.y(), p.theta()});
    out["starts"] = std::move(starts);
  } else if (s.start_near) {
    out["start_near"] = {s.start_near->x(), s.start_near->y()};
    if (s.start_heading) out["start_near"].push_back(*s.start_heading);
  }
  out["time_limit_s"] = ToSeconds(s.time_limit);
  out["speed"] = s.speed;
  out["seed"] = s.seed;
  out["strategy"] = s.strategy;
  if (!s.kidnaps.empty()) {
    json list = json::array();
    for (const KidnapFault& f : s.kidnaps) {
      list.push_back({{"robot", f.robot},
                      {"at_s", ToSeconds(f.at)},
                      {"to", {f.to.x(), f.to.y(), f.to.theta()}}});
    }
    out["kidnap"] = std::move(list);
  }
  // The 3D parts only when they differ from the defaults.
  if (json w = World3DSpecToJson(s.world3d); w != World3DSpecToJson(World3DSpec{})) {
    out["world3d"] = std::move(w);
  }
  if (s.rgbd.enabled || !s.rgbd.mounts.empty()) out["rgbd"] = RgbdSpecToJson(s.rgbd);
  return out;
}

Result<std::vector<Pose2>> ResolveStarts(const World& world, const Scenario& scenario,
                                         const ResolveStartsOptions& options) {
  const double side = options.start_area.body_side;
  if (!scenario.starts.empty()) {
    if (static_cast<int>(scenario.starts.size()) != scenario.robots) {
      return InvalidArgumentError("scenario: " + std::to_string(scenario.starts.size()) +
                                  " starts for " + std::to_string(scenario.robots) + " robots");
    }
    const auto where = [](size_t k, const Pose2& p) {
      return "start of robot " + std::to_string(k) + " (" + Fmt(p.x()) + ", " + Fmt(p.y()) + ")";
    };
    for (size_t k = 0; k < scenario.starts.size(); ++k) {
      const Pose2& p = scenario.starts[k];
      if (!world.limits().Contains(p.translation())) {
        const Eigen::Vector2d lo = world.limits().origin();
        const Eigen::Vector2d hi =
            lo + world.limits().resolution() *
                     Eigen::Vector2d(world.limits().width(), world.limits().height());
        return OutOfRangeError(where(k, p) + " is off the map [" + Fmt(lo.x()) + ", " +
                               Fmt(hi.x()) + "] x [" + Fmt(lo.y()) + ", " + Fmt(hi.y()) + "]");
      }
      if (world.SquareHitsWall(p, side)) {
        return FailedPreconditionError(where(k, p) + ": the " + Fmt(side) +
                                       " m footprint overlaps a wall");
      }
      for (size_t o = 0; o < k; ++o) {
        if (SquaresOverlap(p, side, scenario.starts[o], side)) {
          return FailedPreconditionError(where(k, p) + " overlaps the start of robot " +
                                         std::to_string(o));
        }
      }
    }
    return scenario.starts;
  }
  const std::optional<Eigen::Vector2d> near =
      scenario.start_near ? scenario.start_near : options.default_near;
  StartAreaOptions area_options = options.start_area;
  if (scenario.start_heading) area_options.heading = *scenario.start_heading;
  Result<std::vector<Pose2>> area = near ? world.StartArea(scenario.robots, *near, area_options)
                                         : world.StartArea(scenario.robots, area_options);
  if (!area.ok()) return area.status().WithContext("placing the start area");
  return area;
}

}  // namespace cartomatic::sim
