// The station's live output (ground_station.h LiveOutput) onto the HTTP
// layer's hub: each typed message through its JSON view, each tile batch as
// one binary frame (docs/api.md "WebSocket").
#ifndef CARTOMATIC_GCS_SERVER_HTTP_HUB_OUTPUT_H_
#define CARTOMATIC_GCS_SERVER_HTTP_HUB_OUTPUT_H_

#include <cstdint>

#include "gcs_server/http/live_hub.h"
#include "gcs_server/station/ground_station.h"

namespace cartomatic::gcs {

// Thread-safe (the hub is); never blocks.
class HubOutput final : public LiveOutput {
 public:
  // `hub` is borrowed and must outlive this.
  explicit HubOutput(LiveHub& hub) : hub_(hub) {}

  void PublishFleet(const FleetState& fleet) override;
  void Publish(const LiveMessage& message) override;
  void PublishTiles(int64_t mission, const TileBatch& tiles) override;

 private:
  LiveHub& hub_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_HUB_OUTPUT_H_
