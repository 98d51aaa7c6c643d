#include "gcs_server/app/gcs_bridge.h"

#include "shared/dds/conversions.h"

namespace cartomatic::gcs {
namespace {

RobotSnapshot ToSnapshot(const RobotStatus& s) {
  RobotSnapshot out;
  out.id = s.robot;
  out.t = ToSeconds(s.stamp);
  out.pose = s.pose;
  out.v = s.linear_velocity;
  out.w = s.angular_velocity;
  out.battery = s.state_of_charge;
  out.mode = s.mode;
  out.target = s.target;
  out.path = s.path;
  out.distance = s.distance;
  out.frontiers = static_cast<uint32_t>(std::max(0, s.frontiers));
  out.detail = s.detail;
  return out;
}

}  // namespace

Result<std::unique_ptr<GcsBridge>> GcsBridge::Create(const GcsBridgeOptions& options) {
  std::unique_ptr<GcsBridge> b(new GcsBridge());
  b->options_ = options;
  Result<dds::Participant> participant = dds::Participant::Create(options.domain);
  if (!participant.ok()) return participant.status();
  b->participant_.emplace(std::move(participant).value());
  Result<std::unique_ptr<Endpoints>> endpoints = Endpoints::Create(*b->participant_);
  if (!endpoints.ok()) return endpoints.status();
  b->endpoints_ = std::move(endpoints).value();
  b->state_reader_ = &b->endpoints_->reader<cartomatic_msgs_RobotState>();
  b->tile_reader_ = &b->endpoints_->reader<cartomatic_msgs_MapTile>();
  b->keyframe_reader_ = &b->endpoints_->reader<cartomatic_msgs_Keyframe>();
  b->truth_reader_ = &b->endpoints_->reader<cartomatic_msgs_GroundTruthPose>();
  b->mission_writer_ = &b->endpoints_->writer<cartomatic_msgs_MissionCommand>();
  dds::DdsLoopOptions loop_options;
  loop_options.limits.max_robots = options.max_robots;
  Result<std::unique_ptr<dds::DdsLoop>> loop =
      dds::DdsLoop::Create(*b->participant_, &b->drops_, loop_options);
  if (!loop.ok()) return loop.status();
  b->loop_ = std::move(loop).value();
  return b;
}

GcsBridge::~GcsBridge() { Stop(); }

Status GcsBridge::Start(GroundStation* station) {
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(
      &*state_reader_,
      [this, station](RobotStatus s) {
        station->OnRobotState(ToSnapshot(s));
        station->SetDroppedSamples(drops_.total());
      },
      [station](const dds::InstanceChange& change) {
        if (!change.robot_id) return;
        station->OnRobotLost(*change.robot_id, change.state == dds::InstanceState::kDisposed
                                                   ? "RobotState disposed (node stopped)"
                                                   : "RobotState has no live writer (node gone)");
      }));
  CARTO_RETURN_IF_ERROR(
      loop_->Subscribe(&*keyframe_reader_, [station](dds::RobotSample<Keyframe> k) {
        station->OnKeyframe(k.robot_id, k.data.seq, ToSeconds(k.data.scan.stamp), k.data.pose,
                            k.data.scan);
      }));
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(&*tile_reader_, [station](dds::RobotSample<MapTile> t) {
    station->OnRobotTile(t.robot_id, t.data, station->now_t());
  }));
  CARTO_RETURN_IF_ERROR(
      loop_->Subscribe(&*truth_reader_, [station](dds::RobotSample<dds::StampedPose> p) {
        station->OnGroundTruth(p.robot_id, ToSeconds(p.data.stamp), p.data.pose);
      }));
  loop_->Start();
  return Status::Ok();
}

void GcsBridge::Stop() {
  if (loop_) loop_->Stop();
}

Status GcsBridge::Publish(const OutgoingCommand& command) {
  MissionCommand m;
  m.mission_id = command.mission_id;
  switch (command.kind) {
    case OutgoingCommand::Kind::kStart:
      m.kind = MissionCommandKind::kStart;
      break;
    case OutgoingCommand::Kind::kAbort:
      m.kind = MissionCommandKind::kAbort;
      break;
    case OutgoingCommand::Kind::kStopRobot:
      m.kind = MissionCommandKind::kStopRobot;
      break;
  }
  m.robot = command.robot < 0 ? kAllRobots : command.robot;
  if (command.time_limit_s > 0.0) m.time_limit = FromSeconds(command.time_limit_s);
  if (!command.strategy.empty()) m.strategy = command.strategy;
  m.stamp = Time();  // The robots act on arrival; the stamp is informative.
  return mission_writer_->Write(dds::ToMessage(m));
}

}  // namespace cartomatic::gcs
