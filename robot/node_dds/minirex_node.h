// The node's DDS adapter: one RobotNode (robot/node) on Cyclone DDS
// (docs/protocol.md, docs/node.md), what `minirex-node` runs. It takes this
// robot's sensors, the simulator's clock, the fleet's states and tiles and the
// mission's commands, and answers every SimClock with a TrackCommand, a
// RobotState every state_period and the tiles and keyframes the node has ready.
#ifndef CARTOMATIC_ROBOT_NODE_DDS_MINIREX_NODE_H_
#define CARTOMATIC_ROBOT_NODE_DDS_MINIREX_NODE_H_

#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robot/node/keyframe_uploader.h"
#include "robot/node/robot_node.h"
#include "robot/perception/object_classifier.h"
#include "shared/core/status.h"
#include "shared/dds/counters.h"
#include "shared/dds/dds_loop.h"
#include "shared/dds/endpoints.h"
#include "shared/dds/participant.h"
#include "shared/io/keyframe_journal.h"
#include "shared/io/trajectory_file.h"
#include "shared/process/shutdown_signal.h"

namespace cartomatic::node_dds {

struct MinirexNodeOptions {
  int robot = 0;                // This robot's id (the topics' robot_id key).
  Pose2 start;                  // Known start pose in the mission frame.
  node::RobotNodeOptions node;  // SLAM, exploration, planning, control.
  uint32_t domain = 0;          // DDS domain id.
  int max_robots = 16;          // Samples of robot ids outside 0..max_robots-1 are dropped.
  std::string out_dir;          // If set: map, trajectory and stats written here at exit.
  double state_period = 0.2;    // RobotState every this many simulated seconds.
  // The keyframe journal's folder (docs/node.md "Keeping the keyframes"):
  // DIR/keyframes.kfj. Empty: out_dir/robot_N when out_dir is set, else none
  // (the keyframes are then only published, and requests go unanswered).
  std::string journal_dir;
  node::KeyframeUploaderOptions upload;  // Re-sending what the station asks for (wall time).
  // Fault hook (issue 18 §6, docs/operations.md "DDS faults"): the robot's
  // radio is off from `first` to `first + second` simulated seconds after the
  // mission's start command: no fleet traffic either way (RobotState, MapTile,
  // Keyframe, RgbdKeyframe out; peers' states and tiles, commands and
  // keyframe requests in), while its on-board link to the simulator (sensors,
  // clock, TrackCommand) stays up. Keyframes are journalled meanwhile and
  // re-sent when the station asks; tiles wait and go out when it is back.
  std::optional<std::pair<double, double>> radio_cut;
  // Issue 16: the object classifier (minirex-node --object-model); null: no
  // object detection.
  std::shared_ptr<const perception::ObjectClassifier> object_classifier;
  // Issue 17 §3 (docs/node.md "Inputs in simulated-time order"): in lockstep
  // (a SimClock with speed_factor 0, not paused) a fleet input (a peer's
  // RobotState or MapTile, a MissionCommand) stamped s is applied at the first
  // clock >= s + fleet_delay, so when it is applied does not depend on when it
  // arrived. Simulated seconds, >= 0; in free run fleet inputs apply at the
  // next clock.
  double fleet_delay = 0.5;
};

// Threading: not thread-safe. Everything runs on the caller's thread: Run (or
// RunOnce) drives the DDS loop there, so RobotNode stays single-threaded and
// needs no lock.
class MinirexNode {
 public:
  static Result<std::unique_ptr<MinirexNode>> Create(const MinirexNodeOptions& options);
  MinirexNode(const MinirexNode&) = delete;
  MinirexNode& operator=(const MinirexNode&) = delete;
  ~MinirexNode();

  // Runs until `shutdown` is requested, then Stop().
  Status Run(const process::ShutdownSignal& shutdown);

  // One wait-and-dispatch round: waits up to `timeout` for samples and handles
  // them (Run's loop; tests drive the node with it). Returns the conditions handled.
  Result<int> RunOnce(std::chrono::milliseconds timeout);
  // Disposes the robot's state (the others drop it from their ranks at once)
  // and writes the out_dir files.
  Status Stop();

  const node::RobotNode& node() const { return node_; }

 private:
  using Endpoints = dds::Endpoints<
      dds::Reads<cartomatic_msgs_SimClock, cartomatic_msgs_LaserScan, cartomatic_msgs_BatteryState,
                 cartomatic_msgs_TrackOdometry, cartomatic_msgs_Proximity,
                 cartomatic_msgs_RobotState, cartomatic_msgs_MapTile,
                 cartomatic_msgs_MissionCommand, cartomatic_msgs_KeyframeRequest,
                 cartomatic_msgs_RgbdImage, cartomatic_msgs_GoalCommand>,
      dds::Writes<cartomatic_msgs_TrackCommand, cartomatic_msgs_RobotState, cartomatic_msgs_MapTile,
                  cartomatic_msgs_Keyframe, cartomatic_msgs_RgbdKeyframe,
                  cartomatic_msgs_ObjectDetection>>;

  explicit MinirexNode(const MinirexNodeOptions& options);
  Status Subscribe();
  // Issue 17 §3: an input held until the clock reaches `stamp`.
  enum class InputKind {
    kOdometry,
    kBattery,
    kProximity,
    kScan,
    kRgbd,
    kPeerState,
    kTile,
    kCommand,
    kPeerLost
  };
  void Hold(Time stamp, InputKind kind, int robot, std::function<void()> apply);
  // The clock the last DDS round brought, once everything that arrived with it
  // was taken: the held inputs due by then, in (stamp, kind, robot, arrival)
  // order, then OnClock.
  void ProcessClock(Time stamp);
  void OnClock(Time stamp);
  void PublishState(Time now);
  // Journals and publishes the keyframes SLAM inserted since the last clock.
  void PublishKeyframes();
  // After every DDS round: in a final mode (the node records no more), the
  // outbox and a RobotState with the final keyframes_recorded go out at once,
  // without waiting for a SimClock (docs/node.md "Keeping the keyframes").
  void AnnounceFinalCount();
  // Publishes the RGB-D keyframes selected since the last clock (issue 14 §4).
  void PublishRgbdKeyframes(Time now);
  void PumpRgbdUpload();  // Issue 14 §4: the end-of-run RGB-D flush.
  // Publishes the detections queued since the last clock (issue 16 §4).
  void PublishObjectDetections(Time now);
  // Re-sends the requested keyframes the upload rate allows now (wall time).
  void PumpUploads();
  Status WriteOutputs() const;
  // Whether the radio_cut fault holds at the last clock.
  bool RadioOff() const;

  MinirexNodeOptions options_;
  node::RobotNode node_;
  dds::DropCounter drops_;
  dds::BytesCounter bytes_;
  // Declaration order = destruction in reverse: the loop and the endpoints
  // before the participant.
  std::optional<dds::Participant> participant_;
  std::unique_ptr<Endpoints> endpoints_;
  std::unique_ptr<dds::DdsLoop> loop_;
  std::unique_ptr<io::KeyframeJournal> journal_;  // Null without a journal.
  node::KeyframeUploader uploader_;

  // Issue 17 §3: inputs waiting for their clock, the newest clock not yet
  // processed, and whether the simulator runs in lockstep.
  struct HeldInput {
    Time due;
    InputKind kind;
    int robot;
    uint64_t arrival;
    std::function<void()> apply;
  };
  std::vector<HeldInput> held_;
  uint64_t arrivals_ = 0;
  std::optional<Time> pending_clock_;
  bool lockstep_ = false;
  bool clock_paused_ = false;  // The newest clock was a simulator's hold.
  int64_t late_inputs_ = 0;    // Inputs that arrived after their clock had passed.

  std::optional<std::chrono::steady_clock::time_point> wall_start_;
  std::optional<Time> last_clock_;
  Time last_state_{};
  std::vector<io::TrajectoryPose> trajectory_;
  int64_t scans_ = 0;
  int64_t clock_regressions_ = 0;
  int64_t write_errors_ = 0;
  uint32_t seq_base_ = 0;            // The journal's next seq at start: numbering continues.
  uint32_t keyframes_recorded_ = 0;  // One past the last seq recorded.
  // A RobotState in a final mode went out with this count (AnnounceFinalCount).
  bool announced_final_ = false;
  uint32_t announced_recorded_ = 0;
  int64_t journal_errors_ = 0;
  int64_t requests_ = 0;          // KeyframeRequests for this robot.
  int64_t uploaded_ = 0;          // Keyframes re-sent from the journal.
  int64_t upload_errors_ = 0;     // Requested keyframes the journal could not give.
  int64_t requested_beyond_ = 0;  // Requested seqs this robot never recorded.
  uint32_t last_mission_id_ = 0;
  double wall_seconds_ = 0.0;
  // RGB-D keyframes out (issue 14 §4): count, bytes and the peak bytes in any
  // 1 s of mission time (the bandwidth budget, docs/protocol.md).
  int64_t rgbd_sent_ = 0;
  int64_t rgbd_bytes_ = 0;
  int64_t rgbd_peak_bytes_per_s_ = 0;
  std::deque<std::pair<Time, int64_t>> rgbd_window_;
  int64_t rgbd_flushed_ = 0;  // Full-resolution keyframes sent at the end.
  int64_t rgbd_flushed_bytes_ = 0;
  // The radio_cut fault: the start command's clock, and what it held back.
  std::optional<Time> mission_start_;
  int64_t radio_dropped_in_ = 0;      // Fleet samples ignored while off.
  int64_t radio_keyframes_held_ = 0;  // Keyframes journalled but not sent while off.
  // Detections out (issue 16 §4): count, bytes, crops and the peak bytes in
  // any 1 s of mission time (the bandwidth budget, docs/protocol.md).
  int64_t objects_sent_ = 0;
  int64_t objects_bytes_ = 0;
  int64_t objects_crops_sent_ = 0;
  int64_t objects_peak_bytes_per_s_ = 0;
  std::deque<std::pair<Time, int64_t>> objects_window_;
  // The detector's cost on the robot (objects4): RGB-D frames it ran on and
  // the thread CPU time of the keyframe hand-over that ran it.
  int64_t objects_frames_ = 0;
  double objects_cpu_s_ = 0.0;
};

}  // namespace cartomatic::node_dds

#endif  // CARTOMATIC_ROBOT_NODE_DDS_MINIREX_NODE_H_
