#include "robot/mission_run/mission_bus.h"

#include "shared/dds/conversions.h"

namespace cartomatic::mission_run {

MissionBus::MissionBus(int robots, mission::MissionSupervisor* supervisor)
    : supervisor_(supervisor), received_(static_cast<size_t>(robots)) {
  limits_.max_robots = robots;
}

Result<std::unique_ptr<MissionBus>> MissionBus::Create(uint32_t domain, int robots,
                                                       mission::MissionSupervisor* supervisor) {
  CARTO_CHECK(supervisor != nullptr && robots >= 1);
  std::unique_ptr<MissionBus> bus(new MissionBus(robots, supervisor));
  Result<dds::Participant> participant = dds::Participant::Create(domain);
  if (!participant.ok()) return participant.status();
  bus->participant_.emplace(std::move(participant).value());
  // Issue 17 §3: every state, tile and true pose, however late the runner takes them.
  Result<std::unique_ptr<Endpoints>> endpoints =
      Endpoints::Create(*bus->participant_, {.qos = {.observer_depth = 64}});
  if (!endpoints.ok()) return endpoints.status();
  bus->endpoints_ = std::move(endpoints).value();
  dds::DdsLoopOptions loop_options;
  loop_options.limits = bus->limits_;
  Result<std::unique_ptr<dds::DdsLoop>> loop =
      dds::DdsLoop::Create(*bus->participant_, &bus->drops_, loop_options);
  if (!loop.ok()) return loop.status();
  bus->loop_ = std::move(loop).value();
  CARTO_RETURN_IF_ERROR(bus->Subscribe());
  return bus;
}

Status MissionBus::Subscribe() {
  Endpoints& e = *endpoints_;
  mission::MissionSupervisor& supervisor = *supervisor_;
  CARTO_RETURN_IF_ERROR(
      loop_->Subscribe(&e.reader<cartomatic_msgs_MissionCommand>(),
                       [&supervisor](MissionCommand c) { supervisor.OnCommandObserved(c); }));
  CARTO_RETURN_IF_ERROR(
      loop_->Subscribe(&e.reader<cartomatic_msgs_SimClock>(), [&supervisor](dds::SimClockState c) {
        supervisor.OnClock(c.stamp);
        if (c.paused) supervisor.OnClockPaused(c.stamp);  // Issue 17 §3.
      }));
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(
      &e.reader<cartomatic_msgs_GroundTruthPose>(), [this](dds::RobotSample<dds::StampedPose> s) {
        if (Status st = supervisor_->OnGroundTruth(s.robot_id, {s.data.stamp, s.data.pose});
            !st.ok()) {
          drops_.Count(dds::TopicTraits<cartomatic_msgs_GroundTruthPose>::kName, st);
        }
      }));
  // RobotState and MapTile raw: the mission also counts what each robot sends.
  CARTO_RETURN_IF_ERROR(loop_->SubscribeRaw<cartomatic_msgs_RobotState>(
      &e.reader<cartomatic_msgs_RobotState>(),
      [this](const cartomatic_msgs_RobotState& m, const dds::SampleInfo& info) {
        OnRobotState(m, info);
      }));
  return loop_->SubscribeRaw<cartomatic_msgs_MapTile>(
      &e.reader<cartomatic_msgs_MapTile>(),
      [this](const cartomatic_msgs_MapTile& m, const dds::SampleInfo& info) {
        OnMapTile(m, info);
      });
}

void MissionBus::OnRobotState(const cartomatic_msgs_RobotState& m, const dds::SampleInfo& info) {
  using Traits = dds::TopicTraits<cartomatic_msgs_RobotState>;
  if (info.valid_data) {
    Result<RobotStatus> s = dds::FromMessage(m, limits_);
    if (!s.ok()) {
      drops_.Count(Traits::kName, s.status());
    } else {
      received_[s->robot].Add(Traits::kName, Traits::WireSize(m));
      mission::RobotReport report;
      report.robot = s->robot;
      report.stamp = s->stamp;
      report.pose = s->pose;
      report.mode = s->mode;
      report.distance = s->distance;
      report.detail = s->detail;
      report.localisation = s->localisation;
      report.localisation_quality = s->localisation_quality;
      report.keyframes_recorded = s->keyframes_recorded;
      report.calibration = s->calibration;
      report.calibration_residual = s->calibration_residual;
      if (Status st = supervisor_->OnRobotReport(report); !st.ok()) drops_.Count(Traits::kName, st);
    }
  }
  // The end of an instance rides on its last sample, or comes key-only.
  if (info.instance_state == dds::InstanceState::kDisposed) {
    supervisor_->OnRobotLost(m.robot_id, "RobotState disposed (node stopped)");
  } else if (info.instance_state != dds::InstanceState::kAlive) {
    // A lapsed liveliness lease (wall clock) is a silence until it lasts.
    supervisor_->OnRobotSilent(m.robot_id, "RobotState has no writer (node gone or stalled)");
  }
}

void MissionBus::OnMapTile(const cartomatic_msgs_MapTile& m, const dds::SampleInfo& info) {
  using Traits = dds::TopicTraits<cartomatic_msgs_MapTile>;
  if (!info.valid_data) return;
  Result<dds::RobotSample<MapTile>> t = dds::FromMessage(m, limits_);
  if (!t.ok()) {
    drops_.Count(Traits::kName, t.status());
    return;
  }
  received_[t->robot_id].Add(Traits::kName, Traits::WireSize(m));
  if (Status st = supervisor_->OnMapTile(t->robot_id, t->data); !st.ok()) {
    drops_.Count(Traits::kName, st);
  }
}

Result<int> MissionBus::RunOnce(std::chrono::milliseconds timeout) {
  return loop_->RunOnce(timeout);
}

Status MissionBus::Publish(const MissionCommand& command) {
  return endpoints_->writer<cartomatic_msgs_MissionCommand>().Write(dds::ToMessage(command));
}

}  // namespace cartomatic::mission_run
