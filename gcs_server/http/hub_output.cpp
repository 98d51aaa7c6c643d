#include "gcs_server/http/hub_output.h"

#include "gcs_server/http/json_views.h"

namespace cartomatic::gcs {

void HubOutput::PublishFleet(const FleetState& fleet) {
  // Issue 17 (speed): the hub keeps no fleet text for later sessions, so with
  // none connected there is nobody to build one for (the station sends the
  // whole fleet at least at its tick rate).
  if (hub_.session_count() == 0) return;
  hub_.PublishFleet(FleetMessage(fleet));
}

void HubOutput::Publish(const LiveMessage& message) { hub_.PublishText(LiveMessageText(message)); }

void HubOutput::PublishTiles(int64_t mission, const TileBatch& tiles) {
  hub_.PublishTiles(mission, TileFrame(mission, tiles));
}

}  // namespace cartomatic::gcs
