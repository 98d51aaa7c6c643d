#include "gcs_server/app/topology_export.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace cartomatic::gcs {
namespace {

using nlohmann::json;

// Millimetres are plenty for a map at a few centimetres a cell.
double Round(double v, double unit = 1e-3) { return std::round(v / unit) * unit; }
json Point(const Eigen::Vector2d& p) { return json::array({Round(p.x()), Round(p.y())}); }

}  // namespace

std::string TopologyJson(const TopologySnapshot& snapshot) {
  const mapping::Topology& t = snapshot.topology;
  json spaces = json::array();
  for (const mapping::Space& s : t.spaces) {
    json polygon = json::array();
    for (const Eigen::Vector2d& p : s.polygon) polygon.push_back(Point(p));
    spaces.push_back({{"id", s.id},
                      {"kind", mapping::SpaceKindName(s.kind)},
                      {"polygon", polygon},
                      {"area_m2", Round(s.area_m2, 1e-2)},
                      {"centroid", Point(s.centroid)},
                      {"label", s.label},
                      {"doors", s.doors}});
  }
  json doors = json::array();
  for (const mapping::Door& d : t.doors) {
    doors.push_back({{"id", d.id},
                     {"position", Point(d.position)},
                     {"yaw", Round(d.yaw, 1e-4)},
                     {"width_m", Round(d.width_m)},
                     {"spaces", json::array({d.spaces[0], d.spaces[1]})}});
  }
  json edges = json::array();
  for (const mapping::TopologyEdge& e : t.edges) {
    edges.push_back({{"from", e.from}, {"to", e.to}, {"door", e.door}});
  }
  return json{{"frame", "cartomatic mission frame, metres"},
              {"version", snapshot.version},
              {"final", snapshot.final},
              {"spaces", spaces},
              {"doors", doors},
              {"edges", edges}}
      .dump();
}

}  // namespace cartomatic::gcs
