#include "gcs_server/app/topology_export.h"

#include "shared/mapping/map_products.h"

namespace cartomatic::gcs {

std::string TopologyJson(const TopologySnapshot& snapshot) {
  return mapping::TopologyJson(snapshot.topology, snapshot.version, snapshot.final);
}

}  // namespace cartomatic::gcs
