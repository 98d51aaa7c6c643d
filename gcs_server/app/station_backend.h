// The HTTP layer's Backend (gcs_server/http/backend.h) over the ground
// station: queries and commands go to the station as they are, downloads to
// mission_exports. No JSON here; the HTTP layer's views make it.
#ifndef CARTOMATIC_GCS_SERVER_APP_STATION_BACKEND_H_
#define CARTOMATIC_GCS_SERVER_APP_STATION_BACKEND_H_

#include <memory>

#include "gcs_server/http/backend.h"
#include "gcs_server/station/ground_station.h"

namespace cartomatic::gcs {

// `station` is borrowed and must outlive the backend. Safe for concurrent use
// (the station is).
std::unique_ptr<Backend> NewStationBackend(GroundStation& station);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_APP_STATION_BACKEND_H_
