// The station's live output (ground_station.h LiveOutput) onto the Foxglove
// hub (docs/api.md "Foxglove WebSocket"): per robot /robotN/pose
// (foxglove.PoseInFrame), /robotN/path (foxglove.PosesInFrame),
// /robotN/state (cartomatic.RobotState) and, from its keyframes,
// /robotN/scan (foxglove.LaserScan); /fleet (cartomatic.FleetState),
// /mission (cartomatic.Mission), /events (foxglove.Log), and one
// foxglove.Grid channel per map tile, /map/tile/TX_TY, so that a map update
// sends the changed tiles only. TeeOutput feeds it beside the dashboard's hub.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_OUTPUT_H_
#define CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_OUTPUT_H_

#include <cstdint>
#include <map>
#include <mutex>
#include <tuple>
#include <vector>

#include "gcs_server/http/foxglove_hub.h"
#include "gcs_server/station/ground_station.h"

namespace cartomatic::gcs {

// Thread-safe (the hub is); never blocks on a client.
class FoxgloveOutput final : public LiveOutput {
 public:
  explicit FoxgloveOutput(FoxgloveHub& hub) : hub_(hub) {}

  void PublishFleet(const FleetState& fleet) override;
  void Publish(const LiveMessage& message) override;
  void PublishTiles(int64_t mission, const TileBatch& tiles) override;
  // A robot's keyframe (the station's scans): /robotN/scan.
  void PublishKeyframe(int robot, const Keyframe& keyframe);

  // Issue 17 (speed), fox6: a fleet or scan channel that no session
  // subscribes to is refreshed at most this often (wall time): its latest
  // message is all the hub keeps then, for a client that subscribes later (it
  // gets it on subscribing, then every update at the station's rates). The
  // fleet's channels carry the fleet state's own time (FleetState::wall) as
  // their log time, so a client can time a message from its header alone.
  static constexpr uint64_t kIdleRefreshNs = 1'000'000'000;

 private:
  FoxgloveHub& hub_;
  // The newest tile version published per (mission, tile). The station hands
  // out its outboxes outside its lock from several threads (the tick, the
  // graph's worker, DDS callbacks), so two batches holding one tile can arrive
  // here newest first. The dashboard's tile store drops the older one by its
  // version; a foxglove.Grid carries none and the hub keeps the last published
  // as the channel's latest, so here an older version is dropped instead (a
  // tile stale for good once the map stops changing, foxglove_e2e's "4 of 48
  // tiles" failure). The check and the publish hold tiles_mu_ together.
  std::mutex tiles_mu_;
  std::map<std::tuple<int64_t, int, int>, uint64_t> tile_versions_;  // Guarded.
  static constexpr size_t kMissionsKept = 2;  // The live one and the one finishing.
};

// Both outputs, in order; borrowed.
class TeeOutput final : public LiveOutput {
 public:
  explicit TeeOutput(std::vector<LiveOutput*> outputs) : outputs_(std::move(outputs)) {}
  void PublishFleet(const FleetState& fleet) override {
    for (LiveOutput* o : outputs_) o->PublishFleet(fleet);
  }
  void Publish(const LiveMessage& message) override {
    for (LiveOutput* o : outputs_) o->Publish(message);
  }
  void PublishTiles(int64_t mission, const TileBatch& tiles) override {
    for (LiveOutput* o : outputs_) o->PublishTiles(mission, tiles);
  }

 private:
  std::vector<LiveOutput*> outputs_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_OUTPUT_H_
