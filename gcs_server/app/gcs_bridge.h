// The ground station's DDS side (docs/protocol.md): subscribes to RobotState,
// MapTile, Keyframe, GroundTruthPose, RgbdKeyframe and ObjectDetection and feeds the
// GroundStation; publishes MissionCommand and the station's KeyframeRequests.
// It reads MissionCommand too: its durable history tells a station that starts
// late which mission runs (docs/operations.md "A station that starts late").
// Malformed samples are dropped and counted
// (shared/dds), a RobotState instance without a live writer raises "robot lost".
#ifndef CARTOMATIC_GCS_SERVER_APP_GCS_BRIDGE_H_
#define CARTOMATIC_GCS_SERVER_APP_GCS_BRIDGE_H_

#include <memory>
#include <optional>

#include "gcs_server/station/ground_station.h"
#include "shared/dds/counters.h"
#include "shared/dds/dds_loop.h"
#include "shared/dds/endpoints.h"
#include "shared/dds/entities.h"
#include "shared/dds/participant.h"

namespace cartomatic::gcs {

struct GcsBridgeOptions {
  int domain = 0;
  int max_robots = 64;  // Robot ids must be below this.
};

// Threading: Create, then station->... inputs run on the bridge's DDS thread
// after Start(). Publish may be called from any thread. Not movable.
class GcsBridge {
 public:
  static Result<std::unique_ptr<GcsBridge>> Create(const GcsBridgeOptions& options);
  GcsBridge(const GcsBridge&) = delete;
  GcsBridge& operator=(const GcsBridge&) = delete;
  ~GcsBridge();

  // `station` is borrowed and must outlive the bridge (or Stop()).
  Status Start(GroundStation* station);
  void Stop();
  Status Publish(const MissionCommand& command);
  Status Publish(const KeyframeRequest& request);  // Stamped with the wall clock.
  uint64_t dropped() const { return drops_.total(); }

 private:
  GcsBridge() = default;

  GcsBridgeOptions options_;
  dds::DropCounter drops_;
  using Endpoints = dds::Endpoints<
      dds::Reads<cartomatic_msgs_RobotState, cartomatic_msgs_MapTile, cartomatic_msgs_Keyframe,
                 cartomatic_msgs_GroundTruthPose, cartomatic_msgs_MissionCommand,
                 cartomatic_msgs_RgbdKeyframe, cartomatic_msgs_ObjectDetection>,
      dds::Writes<cartomatic_msgs_MissionCommand, cartomatic_msgs_KeyframeRequest>>;
  // Declaration order = destruction in reverse: the loop and the endpoints
  // before the participant.
  std::optional<dds::Participant> participant_;
  std::unique_ptr<Endpoints> endpoints_;
  // endpoints_'s reader and writers, by name (set in Create).
  dds::Reader<cartomatic_msgs_RobotState>* state_reader_ = nullptr;
  dds::Reader<cartomatic_msgs_MapTile>* tile_reader_ = nullptr;
  dds::Reader<cartomatic_msgs_Keyframe>* keyframe_reader_ = nullptr;
  dds::Reader<cartomatic_msgs_GroundTruthPose>* truth_reader_ = nullptr;
  dds::Writer<cartomatic_msgs_MissionCommand>* mission_writer_ = nullptr;
  dds::Reader<cartomatic_msgs_MissionCommand>* mission_reader_ = nullptr;
  std::unique_ptr<dds::DdsLoop> loop_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_APP_GCS_BRIDGE_H_
