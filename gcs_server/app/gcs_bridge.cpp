#include "gcs_server/app/gcs_bridge.h"

#include "shared/dds/conversions.h"

namespace cartomatic::gcs {
Result<std::unique_ptr<GcsBridge>> GcsBridge::Create(const GcsBridgeOptions& options) {
  std::unique_ptr<GcsBridge> b(new GcsBridge());
  b->options_ = options;
  Result<dds::Participant> participant = dds::Participant::Create(options.domain);
  if (!participant.ok()) return participant.status();
  b->participant_.emplace(std::move(participant).value());
  auto topic = [&](auto& slot, auto tag) -> Status {
    using T = decltype(tag);
    Result<dds::Topic<T>> t = dds::Topic<T>::Create(*b->participant_);
    if (!t.ok()) return t.status();
    slot.emplace(std::move(t).value());
    return Status::Ok();
  };
  CARTO_RETURN_IF_ERROR(topic(b->state_topic_, cartomatic_msgs_RobotState{}));
  CARTO_RETURN_IF_ERROR(topic(b->tile_topic_, cartomatic_msgs_MapTile{}));
  CARTO_RETURN_IF_ERROR(topic(b->keyframe_topic_, cartomatic_msgs_Keyframe{}));
  CARTO_RETURN_IF_ERROR(topic(b->truth_topic_, cartomatic_msgs_GroundTruthPose{}));
  CARTO_RETURN_IF_ERROR(topic(b->mission_topic_, cartomatic_msgs_MissionCommand{}));
  auto reader = [&](auto& slot, const auto& t) -> Status {
    auto r = std::remove_reference_t<decltype(*slot)>::Create(*b->participant_, *t);
    if (!r.ok()) return r.status();
    slot.emplace(std::move(r).value());
    return Status::Ok();
  };
  CARTO_RETURN_IF_ERROR(reader(b->state_reader_, b->state_topic_));
  CARTO_RETURN_IF_ERROR(reader(b->tile_reader_, b->tile_topic_));
  CARTO_RETURN_IF_ERROR(reader(b->keyframe_reader_, b->keyframe_topic_));
  CARTO_RETURN_IF_ERROR(reader(b->truth_reader_, b->truth_topic_));
  Result<dds::Writer<cartomatic_msgs_MissionCommand>> writer =
      dds::Writer<cartomatic_msgs_MissionCommand>::Create(*b->participant_, *b->mission_topic_);
  if (!writer.ok()) return writer.status();
  b->mission_writer_.emplace(std::move(writer).value());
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

}  // namespace cartomatic::gcs
