// The map products as files' contents (issue 15 §2–4, docs/api.md
// "walls.geojson", "topology.json"): the walls as a GeoJSON FeatureCollection
// (RFC 7946) and the topological map as JSON, both in the mission frame in
// metres. One writer for the station's downloads (gcs_server/app) and the
// `cartomatic walls` command (robot/apps): pure, strings only, no I/O.
#ifndef CARTOMATIC_SHARED_MAPPING_MAP_PRODUCTS_H_
#define CARTOMATIC_SHARED_MAPPING_MAP_PRODUCTS_H_

#include <cstdint>
#include <string>

#include "shared/mapping/topology.h"
#include "shared/mapping/walls.h"

namespace cartomatic::mapping {

// The member that says which frame the coordinates are in (GeoJSON's default
// is WGS 84; RFC 7946 §4 lets producers and consumers agree on another).
inline constexpr const char* kWallsFrame = "cartomatic mission frame, metres (not WGS 84)";

// {"type": "FeatureCollection", "frame": kWallsFrame, "features": [...]}, one
// Feature per wall: geometry LineString [[x0, y0], [x1, y1]] (m, 3 decimals),
// properties {id, type, confidence, length_m, offset_sigma_m,
// angle_sigma_rad, robots, observations, remission, pass_fraction}.
std::string WallsGeoJson(const WallsResult& walls);

// {"frame", "version", "final", "spaces": [...], "doors": [...], "edges": [...]}.
std::string TopologyJson(const Topology& topology, uint64_t version, bool final);

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_MAP_PRODUCTS_H_
