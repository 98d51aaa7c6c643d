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

  // Issue 17 (speed): with no Foxglove session connected, the fleet and scan
  // channels are refreshed at most this often (wall time): their latest
  // messages are all the hub keeps then, for a client that joins (it gets
  // them on subscribing, then every update at the station's rates).
  static constexpr uint64_t kIdleRefreshNs = 1'000'000'000;

 private:
  // Whether a message of `key` (-1 the fleet, else a robot's scan) is due at
  // `now` with no session connected; records it when it is.
  bool IdleDue(int key, uint64_t now);

  FoxgloveHub& hub_;
  std::mutex idle_mu_;
  std::map<int, uint64_t> idle_last_ns_;  // Guarded by idle_mu_.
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
