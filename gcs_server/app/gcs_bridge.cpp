#include "gcs_server/app/gcs_bridge.h"

#include "shared/dds/conversions.h"
#include "shared/dds/object_conversions.h"
#include "shared/dds/rgbd_keyframe_conversions.h"

namespace cartomatic::gcs {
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
  b->mission_reader_ = &b->endpoints_->reader<cartomatic_msgs_MissionCommand>();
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
  station->SetRequestSink([this](const KeyframeRequest& r) { return Publish(r); });
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(
      &*state_reader_,
      [this, station](RobotStatus s) {
        station->OnRobotState(s);
        station->SetDroppedSamples(drops_.total());
      },
      [station](const dds::InstanceChange& change) {
        if (!change.robot_id) return;
        station->OnRobotLost(*change.robot_id, change.state == dds::InstanceState::kDisposed
                                                   ? "RobotState disposed (node stopped)"
                                                   : "RobotState has no live writer (node gone)");
      }));
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(
      &*keyframe_reader_,
      [station](dds::RobotSample<Keyframe> k) { station->OnKeyframe(k.robot_id, k.data); }));
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(&*tile_reader_, [station](dds::RobotSample<MapTile> t) {
    station->OnRobotTile(t.robot_id, t.data);
  }));
  CARTO_RETURN_IF_ERROR(
      loop_->Subscribe(&*truth_reader_, [station](dds::RobotSample<dds::StampedPose> p) {
        station->OnGroundTruth(p.robot_id, p.data.pose);
      }));
  // Its own commands come back too; the station knows their missions.
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(
      &*mission_reader_, [station](MissionCommand c) { station->OnMissionCommand(c); }));
  // Issue 14 §4: RGB-D keyframes into the mission's 3D map.
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(&endpoints_->reader<cartomatic_msgs_RgbdKeyframe>(),
                                         [station](dds::RobotSample<RgbdKeyframe> k) {
                                           station->OnRgbdKeyframe(k.robot_id, k.data);
                                         }));
  // Issue 16 §4: detections into the mission's objects.
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(&endpoints_->reader<cartomatic_msgs_ObjectDetection>(),
                                         [station](dds::RobotSample<ObjectDetection> d) {
                                           station->OnObjectDetection(d.robot_id, d.data);
                                         }));
  loop_->Start();
  return Status::Ok();
}

void GcsBridge::Stop() {
  if (loop_) loop_->Stop();
}

Status GcsBridge::Publish(const MissionCommand& command) {
  // The robots act on arrival; the stamp is informative.
  return mission_writer_->Write(dds::ToMessage(command));
}

Status GcsBridge::Publish(const KeyframeRequest& request) {
  const Time now(
      std::chrono::duration_cast<Duration>(std::chrono::system_clock::now().time_since_epoch()));
  return endpoints_->writer<cartomatic_msgs_KeyframeRequest>().Write(dds::ToMessage(request, now));
}

}  // namespace cartomatic::gcs
