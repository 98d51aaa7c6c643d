#include "robot/node_dds/minirex_node.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <nlohmann/json.hpp>

#include "shared/dds/object_conversions.h"
#include "shared/dds/rgbd_keyframe_conversions.h"
#include "shared/dds/topic_traits.h"
#include "shared/io/file_util.h"
#include "shared/io/ros_map.h"

namespace cartomatic::node_dds {
namespace {

// The protocol's front sonar is the first mount (docs/protocol.md, Proximity).
constexpr size_t kFrontSonar = 0;

}  // namespace

Result<std::unique_ptr<MinirexNode>> MinirexNode::Create(const MinirexNodeOptions& options) {
  CARTO_RETURN_IF_ERROR(node::ValidateRobotNodeOptions(options.node));
  if (options.robot < 0 || options.robot >= options.max_robots) {
    return InvalidArgumentError("robot id " + std::to_string(options.robot) + " outside 0.." +
                                std::to_string(options.max_robots - 1));
  }
  CARTO_RETURN_IF_ERROR(node::ValidateKeyframeUploaderOptions(options.upload));
  std::unique_ptr<MinirexNode> n(new MinirexNode(options));
  // Issue 16: object detection on the RGB-D keyframes.
  if (options.object_classifier) n->node_.SetObjectClassifier(options.object_classifier);
  std::string journal_dir = options.journal_dir;
  if (journal_dir.empty() && !options.out_dir.empty()) {
    journal_dir = options.out_dir + "/robot_" + std::to_string(options.robot);
  }
  if (!journal_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(journal_dir, ec);
    if (ec) return UnavailableError("cannot create " + journal_dir + ": " + ec.message());
    Result<std::unique_ptr<io::KeyframeJournal>> journal =
        io::KeyframeJournal::Open(journal_dir + "/keyframes.kfj");
    if (!journal.ok()) return journal.status();
    n->journal_ = std::move(journal).value();
    n->seq_base_ = n->keyframes_recorded_ = n->journal_->next_seq();
    const io::JournalRecovery& r = n->journal_->recovery();
    std::fprintf(stderr, "minirex-node %d: keyframe journal %s: %zu keyframes%s%s\n", options.robot,
                 n->journal_->path().c_str(), r.records, r.damaged() ? "; damaged: " : "",
                 r.detail.c_str());
  }
  Result<dds::Participant> participant = dds::Participant::Create(options.domain);
  if (!participant.ok()) return participant.status();
  n->participant_.emplace(std::move(participant).value());
  CARTO_RETURN_IF_ERROR(n->Subscribe());
  return n;
}

namespace {

// The node's options, with the candidates' records kept when there is an
// output folder for objects.jsonl.
node::RobotNodeOptions WithRecords(const MinirexNodeOptions& options) {
  node::RobotNodeOptions o = options.node;
  o.objects.keep_records = !options.out_dir.empty();
  return o;
}

}  // namespace

MinirexNode::MinirexNode(const MinirexNodeOptions& options)
    : options_(options),
      node_(options.robot, options.start, WithRecords(options)),
      uploader_(options.upload) {}

MinirexNode::~MinirexNode() = default;

Status MinirexNode::Subscribe() {
  const dds::Participant& p = *participant_;
  using namespace dds;
  // Issue 17 §1: the sensor topics are this robot's own (topic_names.h).
  // Issue 17 §3: deep enough sensor readers that no sample of a lockstep
  // period is overwritten before the node takes it (odometry comes 2-3 a
  // period; keep-last 2 lost one when the node was slow to take).
  Result<std::unique_ptr<Endpoints>> endpoints = Endpoints::Create(
      p, {.bytes = &bytes_, .qos = {.sensor_depth = 16}, .robot = options_.robot});
  if (!endpoints.ok()) return endpoints.status();
  endpoints_ = std::move(endpoints).value();
  Endpoints& e = *endpoints_;

  DdsLoopOptions loop_options;
  loop_options.limits.max_robots = options_.max_robots;
  loop_options.wait_timeout = std::chrono::milliseconds(100);
  Result<std::unique_ptr<DdsLoop>> loop = DdsLoop::Create(p, &drops_, loop_options);
  if (!loop.ok()) return loop.status();
  loop_ = std::move(loop).value();
  const int self = options_.robot;

  // Sensors: this robot's own topics (issue 17 §1), held until their clock
  // (issue 17 §3: inputs in simulated-time order).
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(
      &e.reader<cartomatic_msgs_LaserScan>(), [this, self](RobotSample<LaserScan> s) {
        if (s.robot_id != self) return;
        const Time stamp = s.data.stamp;
        Hold(stamp, InputKind::kScan, self, [this, scan = std::move(s.data)] {
          node_.OnScan(scan);
          ++scans_;
          trajectory_.push_back(io::TrajectoryPose{ToSeconds(scan.stamp), node_.pose()});
        });
      }));
  // RGB-D (issue 14): the Kinect frames, for calibration and the 3D map.
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(
      &e.reader<cartomatic_msgs_RgbdImage>(), [this, self](RobotSample<RgbdFrame> s) {
        if (s.robot_id != self) return;
        const Time stamp = s.data.stamp;
        Hold(stamp, InputKind::kRgbd, self,
             [this, frame = std::move(s.data)] { node_.OnRgbdFrame(frame); });
      }));
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(
      &e.reader<cartomatic_msgs_TrackOdometry>(), [this, self](RobotSample<TrackOdometry> s) {
        if (s.robot_id != self) return;
        Hold(s.data.stamp, InputKind::kOdometry, self,
             [this, odometry = s.data] { node_.OnOdometry(odometry); });
      }));
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(
      &e.reader<cartomatic_msgs_BatteryState>(), [this, self](RobotSample<BatteryState> s) {
        if (s.robot_id != self) return;
        Hold(s.data.stamp, InputKind::kBattery, self,
             [this, battery = s.data] { node_.OnBattery(battery); });
      }));
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(
      &e.reader<cartomatic_msgs_Proximity>(), [this, self](RobotSample<ProximityReading> s) {
        if (s.robot_id != self) return;
        std::optional<double> front;
        if (s.data.sonar_ranges.size() > kFrontSonar &&
            s.data.sonar_ranges[kFrontSonar] < s.data.range_max) {
          front = s.data.sonar_ranges[kFrontSonar];
        }
        Hold(s.data.stamp, InputKind::kProximity, self,
             [this, front, bumper = s.data.bumper_pressed] { node_.OnProximity(front, bumper); });
      }));
  // The simulator's clock drives control (lockstep: one answer per clock).
  // RunOnce processes it once the round's other samples are taken.
  CARTO_RETURN_IF_ERROR(
      loop_->Subscribe(&e.reader<cartomatic_msgs_SimClock>(), [this](SimClockState c) {
        lockstep_ = c.speed_factor == 0.0;
        clock_paused_ = c.paused;
        pending_clock_ = c.stamp;
      }));

  // The fleet, held until stamp + fleet_delay in lockstep (issue 17 §3).
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(
      &e.reader<cartomatic_msgs_RobotState>(),
      [this, self](RobotStatus s) {
        if (s.robot == self) return;
        Hold(s.stamp, InputKind::kPeerState, s.robot, [this, s] {
          if (RadioOff()) {
            ++radio_dropped_in_;
            return;
          }
          if (s.mode == RobotMode::kFailed) return;  // Not a robot to rank against.
          node_.OnPeerState(node::PeerState{s.robot, s.stamp, s.pose, s.mode, s.linear_velocity,
                                            s.angular_velocity});
        });
      },
      [this, self](const InstanceChange& change) {
        if (change.robot_id && *change.robot_id != self) {
          std::fprintf(stderr, "minirex-node %d: robot %d is gone (%s)\n", self, *change.robot_id,
                       change.state == InstanceState::kDisposed ? "stopped" : "no writer");
          // Issue 17 §3: at a clock too (a peer stopped at the mission's end
          // must not change this node's last clock).
          const int peer = *change.robot_id;
          Hold(last_clock_.value_or(Time()), InputKind::kPeerLost, peer,
               [this, peer] { node_.OnPeerLost(peer); });
        }
      }));
  CARTO_RETURN_IF_ERROR(
      loop_->Subscribe(&e.reader<cartomatic_msgs_MapTile>(), [this, self](RobotSample<MapTile> t) {
        if (t.robot_id == self) return;
        const Time stamp = t.data.stamp;
        const int robot = t.robot_id;
        Hold(stamp, InputKind::kTile, robot, [this, robot, tile = std::move(t.data)] {
          if (RadioOff()) {
            ++radio_dropped_in_;
            return;
          }
          if (Status s = node_.OnPeerTile(robot, tile); !s.ok()) drops_.Count("MapTile", s);
        });
      }));
  CARTO_RETURN_IF_ERROR(
      loop_->Subscribe(&e.reader<cartomatic_msgs_MissionCommand>(), [this, self](MissionCommand c) {
        // Issue 17 §6: a placement is for the launcher that runs the fleet.
        if (!c.Addresses(self) || c.kind == MissionCommandKind::kPlace) return;
        Hold(c.stamp, InputKind::kCommand, -1, [this, self, c] {
          if (RadioOff()) {
            ++radio_dropped_in_;
            return;
          }
          // Transient-local history: a late or restarted node receives the
          // mission's earlier commands again; act on each mission's newest only once.
          if (c.mission_id < last_mission_id_) return;
          last_mission_id_ = c.mission_id;
          if (c.kind == MissionCommandKind::kStart && !mission_start_) {
            mission_start_ = last_clock_.value_or(c.stamp);
          }
          const Status s = node_.OnCommand(c, last_clock_.value_or(c.stamp));
          std::fprintf(stderr, "minirex-node %d: mission %u command %s at t = %.3f s: %s\n", self,
                       c.mission_id, std::string(MissionCommandKindName(c.kind)).c_str(),
                       ToSeconds(last_clock_.value_or(c.stamp)),
                       s.ok() ? "ok" : s.ToString().c_str());
          // Issue 17 §3: in lockstep the simulator holds (paused clocks) until
          // every robot's state says it has taken the start; say so at once
          // rather than at the next clock, which comes only after the hold.
          if (c.kind == MissionCommandKind::kStart && lockstep_ && clock_paused_ && last_clock_) {
            PublishState(*last_clock_);
          }
        });
      }));
  // Issue 19: an operator's goal (the ROS 2 bridge forwards rt/robotN/goal_pose
  // as a GoalCommand; docs/node.md "Operator goals"), applied at the last clock.
  CARTO_RETURN_IF_ERROR(loop_->SubscribeRaw<cartomatic_msgs_GoalCommand>(
      &e.reader<cartomatic_msgs_GoalCommand>(),
      [this, self](const cartomatic_msgs_GoalCommand& g, const dds::SampleInfo& info) {
        if (!info.valid_data || g.robot_id != self) return;
        if (RadioOff()) {
          ++radio_dropped_in_;
          return;
        }
        const Status s = node_.OnGoal(Eigen::Vector2d(g.x, g.y), last_clock_.value_or(Time()));
        std::fprintf(stderr, "minirex-node %d: goal (%.2f, %.2f): %s\n", self, g.x, g.y,
                     s.ok() ? "accepted" : s.ToString().c_str());
      }));
  // The station's requests for keyframes it lacks.
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(
      &e.reader<cartomatic_msgs_KeyframeRequest>(), [this, self](KeyframeRequest request) {
        if (request.robot != self) return;
        if (RadioOff()) {
          ++radio_dropped_in_;
          return;
        }
        ++requests_;
        if (!journal_) {
          upload_errors_ += static_cast<int64_t>(request.ranges.size());
          return;
        }
        const node::RequestOutcome o = uploader_.OnRequest(request.ranges, keyframes_recorded_);
        requested_beyond_ += static_cast<int64_t>(o.beyond);
      }));
  return Status::Ok();
}

void MinirexNode::Hold(Time stamp, InputKind kind, int robot, std::function<void()> apply) {
  const bool fleet = kind >= InputKind::kPeerState;
  // Free run (a clock said so), and sensors before any clock: at once, as they
  // come (a final abort or a frame needs no further clock). Only lockstep holds.
  // Mission commands too: an abort after the last clock must still act (docs/node.md
  // "Keeping the keyframes"); in lockstep the start comes while the simulator holds.
  if ((last_clock_ && !lockstep_) || kind == InputKind::kCommand ||
      (!last_clock_ && kind != InputKind::kPeerState && kind != InputKind::kTile)) {
    apply();
    return;
  }
  Time due = stamp;
  if (fleet) {
    // Free run: at the next clock. Lockstep: stamp + fleet_delay, unless the
    // stamp is not on this clock (another time base, or none): then the next
    // clock + fleet_delay.
    const Duration delay = FromSeconds(options_.fleet_delay);
    due = Time::min();
    if (!last_clock_) {
      // Before the first clock, lockstep or not is unknown: as in lockstep
      // (the peers' first states come before some nodes' first clock).
      due = std::max(stamp, Time()) + delay;
    } else if (lockstep_) {
      const bool on_clock = stamp >= Time() && stamp <= *last_clock_ + std::chrono::seconds(5) &&
                            stamp >= *last_clock_ - std::chrono::seconds(60);
      due = (on_clock ? stamp : *last_clock_) + delay;
    }
  }
  if (last_clock_ && due != Time::min() && due <= *last_clock_ && (fleet || due < *last_clock_)) {
    ++late_inputs_;  // Its clock has passed: it goes with the next one.
  }
  held_.push_back(HeldInput{due, kind, robot, arrivals_++, std::move(apply)});
}

void MinirexNode::ProcessClock(Time stamp) {
  const bool regressed = last_clock_ && stamp < *last_clock_ - std::chrono::seconds(1);
  if (last_clock_ && stamp <= *last_clock_ && !regressed) return;  // A repeated clock.
  // (due, kind, robot, arrival): the arrival only orders samples of one writer,
  // which DDS delivers in order.
  std::stable_sort(held_.begin(), held_.end(), [](const HeldInput& a, const HeldInput& b) {
    if (a.due != b.due) return a.due < b.due;
    if (a.kind != b.kind) return a.kind < b.kind;
    if (a.robot != b.robot) return a.robot < b.robot;
    return a.arrival < b.arrival;
  });
  // After a simulator restart everything held goes now (its time base is gone).
  const auto end = regressed
                       ? held_.end()
                       : std::upper_bound(held_.begin(), held_.end(), stamp,
                                          [](Time t, const HeldInput& h) { return t < h.due; });
  std::vector<HeldInput> due(std::make_move_iterator(held_.begin()), std::make_move_iterator(end));
  held_.erase(held_.begin(), end);
  for (HeldInput& h : due) h.apply();
  OnClock(stamp);
}

void MinirexNode::OnClock(Time stamp) {
  if (last_clock_ && stamp <= *last_clock_) {
    if (stamp < *last_clock_ - std::chrono::seconds(1)) {
      // The simulator restarted: its world starts again at t = 0. Keep the map
      // and the mission; follow the new time base.
      ++clock_regressions_;
      std::fprintf(stderr, "minirex-node %d: simulated time went back from %.2f to %.2f s\n",
                   options_.robot, ToSeconds(*last_clock_), ToSeconds(stamp));
    } else {
      return;  // A repeated clock (the sim re-publishes while it waits).
    }
  }
  last_clock_ = stamp;
  const control::TrackCommand cmd = node_.Tick(stamp);

  // The keyframes first: a RobotState never counts one still in the outbox.
  PublishKeyframes();
  if (!RadioOff()) {  // Tiles and RGB-D keyframes wait for the radio.
    if (last_state_ == Time() || stamp - last_state_ >= FromSeconds(options_.state_period) ||
        stamp < last_state_) {
      PublishState(stamp);
    }
    for (MapTile& tile : node_.TakeTiles(stamp)) {
      tile.stamp = stamp;  // Issue 17 §3: peers apply it at this time.
      if (!endpoints_->writer<cartomatic_msgs_MapTile>()
               .Write(dds::ToMessage(options_.robot, tile))
               .ok())
        ++write_errors_;
    }
    PublishRgbdKeyframes(stamp);
    PublishObjectDetections(stamp);
  }
  // The answer last (issue 17 §3): in lockstep the simulator steps on once
  // every robot answered, so this clock's fleet samples are out before then.
  dds::TrackCommand command{stamp, cmd.left, cmd.right};
  if (!endpoints_->writer<cartomatic_msgs_TrackCommand>()
           .Write(dds::ToMessage(options_.robot, command))
           .ok())
    ++write_errors_;
}

void MinirexNode::AnnounceFinalCount() {
  if (node_.recording_keyframes()) {
    announced_final_ = false;
    return;
  }
  // A final mode (reached on a clock or on a command): the node records no
  // more, so its outbox and the count are final. Out now, on wall time: the
  // simulator's clock may never move again (the mission is over).
  PublishKeyframes();
  if (!last_clock_ || (announced_final_ && announced_recorded_ == keyframes_recorded_)) return;
  PublishState(*last_clock_);
}

namespace {

// One line of objects.jsonl: a classified candidate, what became of it, its
// footprint also in the mission frame at the robot's SLAM pose (the station
// re-places it at the corrected pose; this is the robot's own view).
std::string CandidateLine(const node::ObjectCandidateRecord& r) {
  const ObjectDetection& d = r.detection;
  const Pose2& pose = r.robot_pose;
  const Eigen::Vector2d centre = pose * d.footprint_centre;
  nlohmann::json probabilities = nlohmann::json::object();
  for (int k = 0; k < kNumObjectClasses; ++k) {
    probabilities[std::string(kObjectClassNames[static_cast<size_t>(k)])] =
        d.class_probabilities[static_cast<size_t>(k)];
  }
  const nlohmann::json line = {
      {"stamp", ToSeconds(r.stamp)},
      {"outcome", r.outcome},
      {"robot_pose", {pose.x(), pose.y(), pose.theta()}},
      {"centre", {centre.x(), centre.y()}},
      {"centre_robot", {d.footprint_centre.x(), d.footprint_centre.y()}},
      {"half", {d.footprint_half.x(), d.footprint_half.y()}},
      {"seen_half", {r.seen_half.x(), r.seen_half.y()}},
      {"yaw", pose.theta() + d.footprint_yaw},
      {"height", d.height},
      {"sigma", d.position_sigma},
      {"objectness", d.objectness},
      {"class", std::string(kObjectClassNames[static_cast<size_t>(d.best_class())])},
      {"class_probabilities", probabilities},
      {"points", d.num_points},
      {"truncated", d.truncated},
      {"cut_top", r.cut_top},
      {"top_hidden", d.top_hidden},
      {"range", r.range},
      {"image_box", r.image_box},
      {"lidar_beams_through", r.lidar_beams_through},
      {"lidar_wall_extent", r.lidar_wall_extent}};
  return line.dump();
}

}  // namespace

void MinirexNode::PublishKeyframes() {
  for (Keyframe& keyframe : node_.TakeKeyframes()) {
    keyframe.seq += seq_base_;
    keyframes_recorded_ = keyframe.seq + 1;
    if (journal_) {
      if (Status s = journal_->Append(keyframe); !s.ok()) {
        if (journal_errors_++ == 0) {
          std::fprintf(stderr, "minirex-node %d: %s\n", options_.robot, s.ToString().c_str());
        }
      }
    }
    if (RadioOff()) {
      ++radio_keyframes_held_;  // The station asks for it when the robot is back.
      continue;
    }
    if (!endpoints_->writer<cartomatic_msgs_Keyframe>()
             .Write(dds::ToMessage(options_.robot, keyframe))
             .ok())
      ++write_errors_;
  }
}

bool MinirexNode::RadioOff() const {
  if (!options_.radio_cut || !mission_start_ || !last_clock_) return false;
  const Time from = *mission_start_ + FromSeconds(options_.radio_cut->first);
  return *last_clock_ >= from && *last_clock_ < from + FromSeconds(options_.radio_cut->second);
}

void MinirexNode::PumpUploads() {
  if (!journal_ || uploader_.queued() == 0 || RadioOff()) return;
  const Time now(
      std::chrono::duration_cast<Duration>(std::chrono::steady_clock::now().time_since_epoch()));
  for (uint32_t seq : uploader_.Take(now)) {
    Result<Keyframe> keyframe = journal_->Read(seq);
    if (!keyframe.ok()) {
      ++upload_errors_;
      continue;
    }
    if (endpoints_->writer<cartomatic_msgs_Keyframe>()
            .Write(dds::ToMessage(options_.robot, *keyframe))
            .ok()) {
      ++uploaded_;
    } else {
      ++write_errors_;
    }
  }
}

void MinirexNode::PublishState(Time now) {
  if (RadioOff()) return;
  last_state_ = now;
  RobotStatus m = node_.status();
  m.stamp = now;
  m.dropped_samples = static_cast<uint32_t>(drops_.total());
  m.keyframes_recorded = keyframes_recorded_;
  if (!endpoints_->writer<cartomatic_msgs_RobotState>().Write(dds::ToMessage(m)).ok()) {
    ++write_errors_;
    return;
  }
  if (IsFinal(m.mode)) {
    announced_final_ = true;
    announced_recorded_ = keyframes_recorded_;
  }
}

Status MinirexNode::Run(const process::ShutdownSignal& shutdown) {
  std::fprintf(stderr, "minirex-node %d: up on DDS domain %u, start %s\n", options_.robot,
               options_.domain, options_.start.DebugString().c_str());
  while (!shutdown.requested()) {
    Result<int> handled = RunOnce(std::chrono::milliseconds(100));
    if (!handled.ok()) return handled.status();
  }
  return Stop();
}

Result<int> MinirexNode::RunOnce(std::chrono::milliseconds timeout) {
  if (!wall_start_) wall_start_ = std::chrono::steady_clock::now();
  Result<int> handled = loop_->RunOnce(timeout);
  if (handled.ok() && pending_clock_) {
    // Issue 17 §3: take what came with the clock (other readers of the round,
    // or just behind it) before acting on it.
    Result<int> more = loop_->RunOnce(std::chrono::milliseconds(0));
    if (!more.ok()) return more.status();
    const Time clock = *pending_clock_;
    pending_clock_.reset();
    ProcessClock(clock);
  }
  AnnounceFinalCount();
  PumpUploads();
  PumpRgbdUpload();
  return handled;
}

Status MinirexNode::Stop() {
  if (wall_start_) {
    wall_seconds_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - *wall_start_).count();
  }
  // Tell the others at once rather than after the liveliness lease.
  if (last_clock_) PublishState(*last_clock_);
  cartomatic_msgs_RobotState key{};
  key.robot_id = options_.robot;
  if (!endpoints_->writer<cartomatic_msgs_RobotState>().Dispose(key).ok()) ++write_errors_;
  return WriteOutputs();
}

Status MinirexNode::WriteOutputs() const {
  if (options_.out_dir.empty()) return Status::Ok();
  const std::string dir = options_.out_dir + "/robot_" + std::to_string(options_.robot);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return UnavailableError("cannot create " + dir + ": " + ec.message());
  const Grid2D<uint8_t> map = node_.slam().grid().Encode();
  CARTO_RETURN_IF_ERROR(io::WriteRosMap(dir, "map", map));
  CARTO_RETURN_IF_ERROR(io::WritePng(dir + "/map.png", map));
  CARTO_RETURN_IF_ERROR(io::WriteTrajectory(dir + "/trajectory.txt", trajectory_));

  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double cpu = usage.ru_utime.tv_sec + usage.ru_utime.tv_usec * 1e-6 + usage.ru_stime.tv_sec +
                     usage.ru_stime.tv_usec * 1e-6;
  nlohmann::json bytes = nlohmann::json::object();
  for (const auto& [topic, count] : bytes_.Snapshot()) {
    bytes[topic] = {{"samples", count.samples}, {"bytes", count.bytes}};
  }
  nlohmann::json dropped = nlohmann::json::object();
  for (const auto& [topic, entry] : drops_.Snapshot()) {
    dropped[topic] = {{"count", entry.count}, {"last_error", entry.last_error}};
  }
  const RobotStatus s = node_.status();
  const node::NodeDiagnostics d = node_.diagnostics();
  const nlohmann::json stats = {
      {"robot", options_.robot},
      {"state", RobotModeName(s.mode)},
      {"detail", s.detail},
      {"simulated_seconds", last_clock_ ? ToSeconds(*last_clock_) : 0.0},
      {"wall_seconds", wall_seconds_},
      {"cpu_seconds", cpu},
      {"peak_memory_mb", usage.ru_maxrss / 1024.0},
      {"scans", scans_},
      {"keyframes", node_.slam().keyframes()},
      {"keyframes_recorded", keyframes_recorded_},
      {"journal",
       {{"path", journal_ ? journal_->path() : ""},
        {"stored", journal_ ? journal_->size() : 0},
        {"recovered", journal_ ? journal_->recovery().records : 0},
        {"damage", journal_ ? journal_->recovery().detail : ""},
        {"errors", journal_errors_}}},
      {"upload",
       {{"requests", requests_},
        {"sent", uploaded_},
        {"errors", upload_errors_},
        {"requested_beyond_recorded", requested_beyond_}}},
      {"radio_cut", {{"dropped_in", radio_dropped_in_}, {"keyframes_held", radio_keyframes_held_}}},
      {"distance", s.distance},
      {"goals_reached", d.goals_reached},
      {"goals_failed", d.goals_failed},
      {"recoveries", d.recoveries},
      {"plans", d.plans},
      {"paths_kept", d.paths_kept},
      {"clock_regressions", clock_regressions_},
      {"late_inputs", late_inputs_},  // Issue 17 §3.
      {"write_errors", write_errors_},
      {"dds_bytes_written", bytes},
      {"dds_bytes_written_total", bytes_.Total().bytes},
      {"dropped_samples", dropped},
      // Issue 14 §4.
      {"rgbd_keyframes",
       {{"frames", node_.rgbd_keyframe_stats().frames},
        {"selected", node_.rgbd_keyframe_stats().keyframes},
        {"too_fast", node_.rgbd_keyframe_stats().too_fast},
        {"unbracketed", node_.rgbd_keyframe_stats().unbracketed},
        {"sent", rgbd_sent_},
        {"bytes", rgbd_bytes_},
        {"average_bytes_per_s",
         last_clock_ && ToSeconds(*last_clock_) > 0 ? rgbd_bytes_ / ToSeconds(*last_clock_) : 0.0},
        {"peak_bytes_per_s", rgbd_peak_bytes_per_s_},
        // The end-of-run flush (rgbd_journal.h).
        {"journaled", node_.rgbd_journal_stats().kept},
        {"journal_dropped", node_.rgbd_journal_stats().dropped},
        {"journal_held", node_.rgbd_journal_stats().held},
        {"flushed", rgbd_flushed_},
        {"flushed_bytes", rgbd_flushed_bytes_}}},
      // Issue 16 §4.
      {"objects",
       {{"queued", node_.object_outbox_stats().pushed},
        {"dropped", node_.object_outbox_stats().dropped},
        {"crops_stripped", node_.object_outbox_stats().crops_stripped},
        {"sent", objects_sent_},
        {"crops_sent", objects_crops_sent_},
        {"bytes", objects_bytes_},
        {"average_bytes_per_s", last_clock_ && ToSeconds(*last_clock_) > 0
                                    ? objects_bytes_ / ToSeconds(*last_clock_)
                                    : 0.0},
        {"peak_bytes_per_s", objects_peak_bytes_per_s_},
        {"frames", objects_frames_},
        {"candidates", node_.object_stats().candidates},
        {"rejected", node_.object_stats().rejected},
        {"lidar_vetoed", node_.object_stats().vetoed},
        {"wall_vetoed", node_.object_stats().wall_vetoed},
        {"fragments", node_.object_stats().fragments},
        {"slivers", node_.object_stats().slivers},
        {"undersized", node_.object_stats().undersized},
        {"records_dropped", node_.object_stats().records_dropped},
        {"cpu_ms_per_frame", objects_frames_ > 0 ? 1e3 * objects_cpu_s_ / objects_frames_ : 0.0}}},
  };
  std::string log;
  for (const node::ObjectCandidateRecord& r : node_.object_records())
    log += CandidateLine(r) + "\n";
  CARTO_RETURN_IF_ERROR(io::WriteFileAtomically(dir + "/objects.jsonl", log));
  return io::WriteFileAtomically(dir + "/stats.json", stats.dump(2) + "\n");
}

}  // namespace cartomatic::node_dds
