#include "gcs_server/http/hub_output.h"

#include "gcs_server/http/json_views.h"

namespace cartomatic::gcs {

void HubOutput::PublishFleet(const FleetState& fleet) { hub_.PublishFleet(FleetMessage(fleet)); }

void HubOutput::Publish(const LiveMessage& message) { hub_.PublishText(LiveMessageText(message)); }

void HubOutput::PublishTiles(int64_t mission, const TileBatch& tiles) {
  hub_.PublishTiles(mission, TileFrame(mission, tiles));
}

}  // namespace cartomatic::gcs
