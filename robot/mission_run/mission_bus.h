// The mission's DDS side (docs/operations.md, "Missions"): one participant
// that reads SimClock, RobotState, MapTile, GroundTruthPose and MissionCommand
// into a MissionSupervisor as core types, counts what each robot sends, and
// publishes the supervisor's MissionCommands.
#ifndef CARTOMATIC_ROBOT_MISSION_RUN_MISSION_BUS_H_
#define CARTOMATIC_ROBOT_MISSION_RUN_MISSION_BUS_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "robot/mission/mission_supervisor.h"
#include "robot/mission_run/mission_report.h"
#include "shared/core/fleet.h"
#include "shared/core/status.h"
#include "shared/dds/counters.h"
#include "shared/dds/dds_loop.h"
#include "shared/dds/endpoints.h"
#include "shared/dds/participant.h"

namespace cartomatic::mission_run {

// Not thread-safe: the supervisor's thread drives it with RunOnce, and the
// samples reach the supervisor on that thread. `supervisor` is borrowed and
// must outlive the bus.
class MissionBus {
 public:
  // Robot ids 0..robots-1; samples of others are dropped and counted.
  static Result<std::unique_ptr<MissionBus>> Create(uint32_t domain, int robots,
                                                    mission::MissionSupervisor* supervisor);
  MissionBus(const MissionBus&) = delete;
  MissionBus& operator=(const MissionBus&) = delete;

  // Waits up to `timeout` for samples and hands them to the supervisor.
  Result<int> RunOnce(std::chrono::milliseconds timeout);
  Status Publish(const MissionCommand& command);

  // What each robot sent the mission (RobotState and MapTile), by robot id.
  const std::vector<ReceivedBytes>& received() const { return received_; }
  // Malformed samples and samples the supervisor refused.
  const dds::DropCounter& drops() const { return drops_; }

 private:
  using Endpoints = dds::Endpoints<
      dds::Reads<cartomatic_msgs_SimClock, cartomatic_msgs_RobotState, cartomatic_msgs_MapTile,
                 cartomatic_msgs_GroundTruthPose, cartomatic_msgs_MissionCommand>,
      dds::Writes<cartomatic_msgs_MissionCommand>>;

  MissionBus(int robots, mission::MissionSupervisor* supervisor);
  Status Subscribe();
  void OnRobotState(const cartomatic_msgs_RobotState& m, const dds::SampleInfo& info);
  void OnMapTile(const cartomatic_msgs_MapTile& m, const dds::SampleInfo& info);

  mission::MissionSupervisor* supervisor_;
  dds::MessageLimits limits_;
  std::vector<ReceivedBytes> received_;
  dds::DropCounter drops_;
  // Declaration order = destruction in reverse: the loop and the endpoints
  // before the participant.
  std::optional<dds::Participant> participant_;
  std::unique_ptr<Endpoints> endpoints_;
  std::unique_ptr<dds::DdsLoop> loop_;
};

}  // namespace cartomatic::mission_run

#endif  // CARTOMATIC_ROBOT_MISSION_RUN_MISSION_BUS_H_
