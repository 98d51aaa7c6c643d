// What `cartomatic mission` leaves in its output folder (docs/operations.md,
// "Outputs in DIR"): summary.json, the merged map and its accuracy against the
// floor plan, each robot's estimated and true trajectory, coverage over time
// (CSV and PNG) and how much the robots' own maps agree.
#ifndef CARTOMATIC_ROBOT_MISSION_RUN_MISSION_REPORT_H_
#define CARTOMATIC_ROBOT_MISSION_RUN_MISSION_REPORT_H_

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "robot/mission/mission_supervisor.h"
#include "robot/mission_run/fleet_launcher.h"
#include "robot/sim_dds/scenario_loading.h"
#include "shared/core/status.h"
#include "shared/dds/counters.h"

namespace cartomatic::mission_run {

// Bytes the mission received from one robot (estimated payload,
// TopicTraits::WireSize): the robot's DDS figures when its own stats.json is missing.
struct ReceivedBytes {
  std::map<std::string, dds::BytesCounter::Entry, std::less<>> topics;
  void Add(std::string_view topic, size_t bytes);
};

// The station's part of the summary (with a ground station).
struct StationReport {
  std::string url;       // "http://127.0.0.1:8080/".
  std::string data_dir;  // Its SQLite store.
  std::string bundle;    // The downloaded archive; empty if none.
  // The station's keyframes per robot at the end: recorded (as the robot
  // reports) vs stored; empty if the station did not say.
  std::vector<gcs_client::StationMission::Keyframes> keyframes;
  // Every robot's recorded keyframes stored, and for each robot that ended in
  // a final mode the count it announced then (final_recorded) among them.
  bool keyframes_complete = false;
  int keyframes_in_map = 0;
  int keyframes_refused = 0;  // Refused by the station's map (issue 18 §2).
  // Per robot that reached a final mode: the keyframes_recorded of its final
  // RobotState (it records no more then; docs/node.md "Keeping the keyframes").
  std::map<int, uint32_t> final_recorded;
  bool final_map = false;  // The station's final map holds every keyframe (docs/api.md).
  int restarts = 0;        // Times the station was started again (a crash, or the test hook).
  int crashes = 0;         // Times it exited on its own during the mission (issue 18 §3).
  // --station-late: the station came up after the start and adopted the mission.
  struct Late {
    double started_s = 0.0;                  // Simulated s after the start.
    std::optional<double> adopted_t;         // Mission clock of the adoption, as the station says.
    std::optional<double> caught_up_s;       // Simulated s after started_s: every keyframe held.
    std::optional<double> caught_up_wall_s;  // The same in wall seconds.
  };
  std::optional<Late> late;
};

// Everything the report is made of; pointers are borrowed for the call.
struct MissionReportInput {
  const sim_dds::LoadedScenario* world = nullptr;
  std::string out_dir;
  uint32_t domain = 0;
  const mission::MissionSupervisor* supervisor = nullptr;
  std::string failure;  // Why the run failed (the supervisor's, or later); empty if it did not.
  std::vector<const ChildRecord*> processes;             // FleetLauncher::children().
  const std::vector<ReceivedBytes>* received = nullptr;  // One per robot.
  const dds::DropCounter* drops = nullptr;               // Malformed samples the mission dropped.
  double wall_seconds = 0.0;                             // Since the launcher started.
  double reachable_m2 = 0.0;
  std::optional<StationReport> station;
};

// summary.json's figures that need no files (also what a mission that never
// started leaves).
nlohmann::json MissionSummary(const MissionReportInput& input);

struct ReportResult {
  bool merged_map = false;                       // At least one map tile arrived.
  std::vector<std::string> missing_robot_files;  // Node outputs that are not there.
};

// Writes every output of a started mission, summary.json last.
// REQUIRES: the supervisor's monitor started.
Result<ReportResult> WriteMissionReport(const MissionReportInput& input);

}  // namespace cartomatic::mission_run

#endif  // CARTOMATIC_ROBOT_MISSION_RUN_MISSION_REPORT_H_
