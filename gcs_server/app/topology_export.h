// topology.json (issue 15 §3–4, docs/api.md "topology.json"): the mission's
// rooms, corridors, doors and graph as the station has them
// (GroundStation::MissionTopology), in the mission frame in metres.
#ifndef CARTOMATIC_GCS_SERVER_APP_TOPOLOGY_EXPORT_H_
#define CARTOMATIC_GCS_SERVER_APP_TOPOLOGY_EXPORT_H_

#include <string>

#include "gcs_server/station/station_topology.h"

namespace cartomatic::gcs {

// {"frame", "version", "final", "spaces": [...], "doors": [...], "edges": [...]}.
std::string TopologyJson(const TopologySnapshot& snapshot);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_APP_TOPOLOGY_EXPORT_H_
