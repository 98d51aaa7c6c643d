#include "shared/mapping/map_products.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace cartomatic::mapping {
namespace {

using nlohmann::json;

// Millimetres are plenty for a map at a few centimetres a cell.
double Round(double v, double unit = 1e-3) { return std::round(v / unit) * unit; }
json Point(const Eigen::Vector2d& p) { return json::array({Round(p.x()), Round(p.y())}); }

}  // namespace

std::string WallsGeoJson(const WallsResult& walls) {
  json features = json::array();
  for (const Wall& w : walls.walls) {
    features.push_back(
        {{"type", "Feature"},
         {"geometry",
          {{"type", "LineString"},
           {"coordinates",
            json::array({json::array({Round(w.a.x(), 0.001), Round(w.a.y(), 0.001)}),
                         json::array({Round(w.b.x(), 0.001), Round(w.b.y(), 0.001)})})}}},
         {"properties",
          {{"id", w.id},
           {"type", w.type},
           {"confidence", Round(w.confidence, 0.001)},
           {"length_m", Round(w.length(), 0.001)},
           {"offset_sigma_m", Round(w.offset_sigma, 0.0001)},
           {"angle_sigma_rad", Round(w.angle_sigma, 0.0001)},
           {"robots", w.robots},
           {"observations", w.observations},
           {"remission", Round(w.remission, 0.001)},
           {"pass_fraction", Round(w.pass_fraction, 0.001)}}}});
  }
  return json{{"type", "FeatureCollection"}, {"frame", kWallsFrame}, {"features", features}}.dump();
}

std::string TopologyJson(const Topology& t, uint64_t version, bool final) {
  json spaces = json::array();
  for (const Space& s : t.spaces) {
    json polygon = json::array();
    for (const Eigen::Vector2d& p : s.polygon) polygon.push_back(Point(p));
    spaces.push_back({{"id", s.id},
                      {"kind", SpaceKindName(s.kind)},
                      {"polygon", polygon},
                      {"area_m2", Round(s.area_m2, 1e-2)},
                      {"centroid", Point(s.centroid)},
                      {"label", s.label},
                      {"doors", s.doors}});
  }
  json doors = json::array();
  for (const Door& d : t.doors) {
    doors.push_back({{"id", d.id},
                     {"position", Point(d.position)},
                     {"yaw", Round(d.yaw, 1e-4)},
                     {"width_m", Round(d.width_m)},
                     {"spaces", json::array({d.spaces[0], d.spaces[1]})}});
  }
  json edges = json::array();
  for (const TopologyEdge& e : t.edges) {
    edges.push_back({{"from", e.from}, {"to", e.to}, {"door", e.door}});
  }
  return json{{"frame", "cartomatic mission frame, metres"},
              {"version", version},
              {"final", final},
              {"spaces", spaces},
              {"doors", doors},
              {"edges", edges}}
      .dump();
}

}  // namespace cartomatic::mapping
