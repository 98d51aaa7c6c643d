#include "gcs_server/app/ros2_bridge.h"

#include <utility>
#include <vector>

#include "shared/dds/qos.h"
#include "shared/dds/topic_traits.h"

namespace cartomatic::gcs {
namespace {

// The QoS of rmw's defaults for the ROS 2 side: reliable, volatile, keep last
// `depth` (rclcpp's default profile); the map as map_server's (transient-local,
// keep last 1). XCDR1 is set explicitly: rmw_cyclonedds writes and reads
// plain CDR only.
dds::Qos RosQos(int depth, bool transient_local) {
  dds::Qos qos;
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_durability(qos.get(),
                      transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos.get(), 1, &xcdr1);
  return qos;
}

Result<dds_entity_t> CreateTopic(const dds::Participant& p, const dds_topic_descriptor_t* desc,
                                 const std::string& name, const dds::Qos& qos) {
  const dds_entity_t h = dds_create_topic(p.handle(), desc, name.c_str(), qos.get(), nullptr);
  if (h < 0) return dds::DdsError(h, "dds_create_topic(" + name + ")");
  return h;
}

Result<dds_entity_t> CreateWriter(const dds::Participant& p, dds_entity_t topic,
                                  const std::string& name, const dds::Qos& qos) {
  const dds_entity_t h = dds_create_writer(p.handle(), topic, qos.get(), nullptr);
  if (h < 0) return dds::DdsError(h, "dds_create_writer(" + name + ")");
  return h;
}

// Serialised XCDR1 sizes (with the 4-byte encapsulation header) for the stats.
size_t WireSize(const RosLaserScan& m) {
  return dds::CdrSize()
      .Fixed(2, 4)
      .String(m.header.frame_id)
      .Fixed(7, 4)
      .Sequence(m.ranges._length, 4, 4)
      .Sequence(m.intensities._length, 4, 4)
      .bytes();
}
size_t WireSize(const RosPoseStamped& m) {
  return dds::CdrSize().Fixed(2, 4).String(m.header.frame_id).Fixed(7, 8).bytes();
}
size_t WireSize(const RosOccupancyGrid& m) {
  return dds::CdrSize()
      .Fixed(2, 4)
      .String(m.header.frame_id)
      .Fixed(2, 4)
      .Fixed(3, 4)
      .Fixed(7, 8)
      .Sequence(m.data._length, 1, 1)
      .bytes();
}

size_t WireSize(const RosTfMessage& m) {
  dds::CdrSize size;
  size.Add(4, 4);
  for (uint32_t i = 0; i < m.transforms._length; ++i) {
    const auto& t = m.transforms._buffer[i];
    size.Fixed(2, 4).String(t.header.frame_id).String(t.child_frame_id).Fixed(7, 8);
  }
  return size.bytes();
}

}  // namespace

struct Ros2Bridge::RobotLink {
  int robot_id = 0;
  std::string scan_name, pose_name, goal_name;
  std::string scan_frame;
  dds_entity_t scan_writer = 0;
  dds_entity_t pose_writer = 0;
  dds_entity_t goal_reader = 0;
};

Ros2Bridge::Ros2Bridge(const Ros2BridgeOptions& options) : options_(options) {}

Ros2Bridge::~Ros2Bridge() {
  loop_.reset();
  endpoints_.reset();
  scan_endpoints_.clear();
  ros_.reset();  // Deletes the ROS entities.
  fleet_.reset();
}

Result<std::unique_ptr<Ros2Bridge>> Ros2Bridge::Create(const Ros2BridgeOptions& options) {
  if (options.max_robots < 0) {
    return InvalidArgumentError("ros2 bridge: max_robots " + std::to_string(options.max_robots) +
                                " is negative");
  }
  if (options.map_period.count() <= 0) {
    return InvalidArgumentError("ros2 bridge: map_period must be positive");
  }
  if (options.map_frame.empty()) return InvalidArgumentError("ros2 bridge: map_frame is empty");
  std::unique_ptr<Ros2Bridge> b(new Ros2Bridge(options));
  Result<dds::Participant> fleet =
      dds::Participant::Create(options.fleet_domain, options.fleet_participant);
  if (!fleet.ok()) return fleet.status().WithContext("fleet domain");
  b->fleet_.emplace(std::move(fleet).value());
  Result<dds::Participant> ros =
      dds::Participant::Create(options.ros_domain, options.ros_participant);
  if (!ros.ok()) return ros.status().WithContext("ROS 2 domain");
  b->ros_.emplace(std::move(ros).value());

  Result<std::unique_ptr<FleetEndpoints>> endpoints = FleetEndpoints::Create(*b->fleet_);
  if (!endpoints.ok()) return endpoints.status();
  b->endpoints_ = std::move(endpoints).value();
  dds::DdsLoopOptions loop_options;
  loop_options.limits.max_robots = options.max_robots;
  Result<std::unique_ptr<dds::DdsLoop>> loop =
      dds::DdsLoop::Create(*b->fleet_, &b->drops_, loop_options);
  if (!loop.ok()) return loop.status();
  b->loop_ = std::move(loop).value();
  Ros2Bridge* self = b.get();
  auto guard = [self](Status s) {
    if (!s.ok() && self->handler_error_.ok()) self->handler_error_ = std::move(s);
  };
  const int scan_robots =
      options.max_robots > 0 ? options.max_robots : options.scan_robots_if_unbounded;
  for (int robot = 0; robot < scan_robots; ++robot) {
    Result<std::unique_ptr<ScanEndpoints>> scans =
        ScanEndpoints::Create(*b->fleet_, dds::EndpointOptions{.robot = robot});
    if (!scans.ok()) return scans.status().WithContext("robot " + std::to_string(robot) + " scans");
    b->scan_endpoints_.push_back(std::move(scans).value());
    CARTO_RETURN_IF_ERROR(b->loop_->Subscribe(
        &b->scan_endpoints_.back()->reader<cartomatic_msgs_LaserScan>(),
        [self, guard](dds::RobotSample<LaserScan> s) { guard(self->PublishScan(s)); }));
  }
  CARTO_RETURN_IF_ERROR(b->loop_->Subscribe(
      &b->endpoints_->reader<cartomatic_msgs_RobotState>(), [self, guard](RobotStatus s) {
        guard(self->PublishPose(s));
        guard(self->PublishClock(s.stamp, /*from_simulator=*/false));
      }));
  CARTO_RETURN_IF_ERROR(b->loop_->Subscribe(
      &b->endpoints_->reader<cartomatic_msgs_SimClock>(), [self, guard](dds::SimClockState c) {
        guard(self->PublishClock(c.stamp, /*from_simulator=*/true));
      }));
  CARTO_RETURN_IF_ERROR(
      b->loop_->Subscribe(&b->endpoints_->reader<cartomatic_msgs_MapTile>(),
                          [self, guard](dds::RobotSample<MapTile> t) { guard(self->OnTile(t)); }));

  const dds::Qos map_qos = RosQos(1, /*transient_local=*/true);
  Result<dds_entity_t> topic =
      CreateTopic(*b->ros_, RosDescriptor<RosOccupancyGrid>(), "rt/map", map_qos);
  if (!topic.ok()) return topic.status();
  b->map_topic_ = *topic;
  Result<dds_entity_t> writer = CreateWriter(*b->ros_, b->map_topic_, "rt/map", map_qos);
  if (!writer.ok()) return writer.status();
  b->map_writer_ = *writer;
  // tf2's broadcaster QoS: dynamic keep last 100, static transient-local.
  const dds::Qos tf_qos = RosQos(100, /*transient_local=*/false);
  Result<dds_entity_t> tf_topic =
      CreateTopic(*b->ros_, RosDescriptor<RosTfMessage>(), "rt/tf", tf_qos);
  if (!tf_topic.ok()) return tf_topic.status();
  Result<dds_entity_t> tf_writer = CreateWriter(*b->ros_, *tf_topic, "rt/tf", tf_qos);
  if (!tf_writer.ok()) return tf_writer.status();
  b->tf_writer_ = *tf_writer;
  const dds::Qos static_qos = RosQos(1, /*transient_local=*/true);
  Result<dds_entity_t> static_topic =
      CreateTopic(*b->ros_, RosDescriptor<RosTfMessage>(), "rt/tf_static", static_qos);
  if (!static_topic.ok()) return static_topic.status();
  Result<dds_entity_t> static_writer =
      CreateWriter(*b->ros_, *static_topic, "rt/tf_static", static_qos);
  if (!static_writer.ok()) return static_writer.status();
  b->tf_static_writer_ = *static_writer;
  // /clock as rclcpp's clock publishers keep it: keep last 1, volatile;
  // reliable, so that both reliable and best-effort (rclcpp::ClockQoS)
  // subscribers match.
  const dds::Qos clock_qos = RosQos(1, /*transient_local=*/false);
  Result<dds_entity_t> clock_topic =
      CreateTopic(*b->ros_, RosDescriptor<RosClock>(), "rt/clock", clock_qos);
  if (!clock_topic.ok()) return clock_topic.status();
  Result<dds_entity_t> clock_writer = CreateWriter(*b->ros_, *clock_topic, "rt/clock", clock_qos);
  if (!clock_writer.ok()) return clock_writer.status();
  b->clock_writer_ = *clock_writer;
  return b;
}

Result<Ros2Bridge::RobotLink*> Ros2Bridge::Link(int robot_id) {
  auto it = robots_.find(robot_id);
  if (it != robots_.end()) return it->second.get();
  auto link = std::make_unique<RobotLink>();
  link->robot_id = robot_id;
  link->scan_name = RosRobotTopic(robot_id, "scan");
  link->pose_name = RosRobotTopic(robot_id, "pose");
  link->goal_name = RosRobotTopic(robot_id, "goal_pose");
  link->scan_frame = RosRobotFrame(robot_id, "laser");
  const dds::Qos qos = RosQos(10, /*transient_local=*/false);
  Result<dds_entity_t> scan_topic =
      CreateTopic(*ros_, RosDescriptor<RosLaserScan>(), link->scan_name, qos);
  if (!scan_topic.ok()) return scan_topic.status();
  Result<dds_entity_t> scan_writer = CreateWriter(*ros_, *scan_topic, link->scan_name, qos);
  if (!scan_writer.ok()) return scan_writer.status();
  link->scan_writer = *scan_writer;
  Result<dds_entity_t> pose_topic =
      CreateTopic(*ros_, RosDescriptor<RosPoseStamped>(), link->pose_name, qos);
  if (!pose_topic.ok()) return pose_topic.status();
  Result<dds_entity_t> pose_writer = CreateWriter(*ros_, *pose_topic, link->pose_name, qos);
  if (!pose_writer.ok()) return pose_writer.status();
  link->pose_writer = *pose_writer;
  Result<dds_entity_t> goal_topic =
      CreateTopic(*ros_, RosDescriptor<RosPoseStamped>(), link->goal_name, qos);
  if (!goal_topic.ok()) return goal_topic.status();
  const dds_entity_t reader = dds_create_reader(ros_->handle(), *goal_topic, qos.get(), nullptr);
  if (reader < 0) return dds::DdsError(reader, "dds_create_reader(" + link->goal_name + ")");
  link->goal_reader = reader;
  RobotLink* raw = link.get();
  robots_.emplace(robot_id, std::move(link));
  CARTO_RETURN_IF_ERROR(PublishStaticTf());
  return raw;
}

Status Ros2Bridge::PublishScan(const dds::RobotSample<LaserScan>& scan) {
  Result<RobotLink*> link = Link(scan.robot_id);
  if (!link.ok()) return link.status();
  RosSample<RosLaserScan> m = ToRosScan(scan.data, (*link)->scan_frame, options_.scan);
  const dds_return_t rc = dds_write((*link)->scan_writer, &m.get());
  if (rc < 0) return dds::DdsError(rc, "dds_write(" + (*link)->scan_name + ")");
  bytes_.Add((*link)->scan_name, WireSize(m.get()));
  return Status::Ok();
}

Status Ros2Bridge::PublishPose(const RobotStatus& status) {
  Result<RobotLink*> link = Link(status.robot);
  if (!link.ok()) return link.status();
  RosSample<RosPoseStamped> m = ToRosPose(status, options_.map_frame);
  const dds_return_t rc = dds_write((*link)->pose_writer, &m.get());
  if (rc < 0) return dds::DdsError(rc, "dds_write(" + (*link)->pose_name + ")");
  bytes_.Add((*link)->pose_name, WireSize(m.get()));
  RosSample<RosTfMessage> tf = ToRosTf(
      {{status.stamp, options_.map_frame, RosRobotFrame(status.robot, "base_link"), status.pose}});
  const dds_return_t tf_rc = dds_write(tf_writer_, &tf.get());
  if (tf_rc < 0) return dds::DdsError(tf_rc, "dds_write(rt/tf)");
  bytes_.Add("rt/tf", WireSize(tf.get()));
  return Status::Ok();
}

// One message with every robot's mount: tf_static keeps the last one only.
Status Ros2Bridge::PublishStaticTf() {
  std::vector<RosTransform> mounts;
  for (const auto& [id, link] : robots_) {
    mounts.push_back(
        {Time(), RosRobotFrame(id, "base_link"), link->scan_frame, options_.laser_in_robot});
  }
  RosSample<RosTfMessage> tf = ToRosTf(mounts);
  const dds_return_t rc = dds_write(tf_static_writer_, &tf.get());
  if (rc < 0) return dds::DdsError(rc, "dds_write(rt/tf_static)");
  bytes_.Add("rt/tf_static", WireSize(tf.get()));
  return Status::Ok();
}

Status Ros2Bridge::PublishClock(Time t, bool from_simulator) {
  if (from_simulator) {
    simulator_clock_ = true;
  } else if (simulator_clock_) {
    return Status::Ok();  // The simulator's clock rules.
  }
  if (last_clock_.has_value() && t <= *last_clock_) return Status::Ok();
  const RosClock m = ToRosClock(t);
  const dds_return_t rc = dds_write(clock_writer_, &m);
  if (rc < 0) return dds::DdsError(rc, "dds_write(rt/clock)");
  bytes_.Add("rt/clock", dds::CdrSize().Fixed(2, 4).bytes());
  last_clock_ = t;
  return Status::Ok();
}

Status Ros2Bridge::OnTile(const dds::RobotSample<MapTile>& tile) {
  Result<RobotLink*> link = Link(tile.robot_id);  // Its goal topic exists from now on.
  if (!link.ok()) return link.status();
  Result<bool> changed = mosaic_.Update(tile.robot_id, tile.data);
  if (!changed.ok()) {
    drops_.Count("cartomatic/MapTile", changed.status());
    return Status::Ok();  // One robot's bad tile does not stop the bridge.
  }
  map_dirty_ = map_dirty_ || *changed;
  return Status::Ok();
}

Status Ros2Bridge::TakeGoals(RobotLink* link) {
  constexpr int kMax = 16;
  void* samples[kMax] = {};
  dds_sample_info_t infos[kMax];
  const dds_return_t n = dds_take(link->goal_reader, samples, infos, kMax, kMax);
  if (n < 0) return dds::DdsError(n, "dds_take(" + link->goal_name + ")");
  Status status;
  for (int i = 0; i < n; ++i) {
    if (!infos[i].valid_data) continue;
    const auto& msg = *static_cast<const RosPoseStamped*>(samples[i]);
    Result<RosGoal> goal = FromRosGoal(msg, options_.map_frame);
    if (!goal.ok()) {
      ++goals_rejected_;
      last_goal_error_ = link->goal_name + ": " + goal.status().message();
      continue;
    }
    cartomatic_msgs_GoalCommand cmd{};
    cmd.robot_id = link->robot_id;
    cmd.stamp = goal->stamp.time_since_epoch().count();
    cmd.x = goal->pose.x();
    cmd.y = goal->pose.y();
    cmd.theta = goal->pose.theta();
    Status s = endpoints_->writer<cartomatic_msgs_GoalCommand>().Write(cmd);
    if (!s.ok() && status.ok()) status = s;
    if (s.ok()) ++goals_forwarded_;
  }
  dds_return_loan(link->goal_reader, samples, n);
  return status;
}

Status Ros2Bridge::PublishMap() {
  RosSample<RosOccupancyGrid> m =
      mosaic_.ToRosGrid(Time(Duration(dds_time() / 1000)), options_.map_frame);
  const dds_return_t rc = dds_write(map_writer_, &m.get());
  if (rc < 0) return dds::DdsError(rc, "dds_write(rt/map)");
  bytes_.Add("rt/map", WireSize(m.get()));
  map_dirty_ = false;
  last_map_ = std::chrono::steady_clock::now();
  return Status::Ok();
}

Status Ros2Bridge::RunOnce(std::chrono::milliseconds timeout) {
  Result<int> handled = loop_->RunOnce(timeout);
  if (!handled.ok()) return handled.status();
  if (!handler_error_.ok()) return std::exchange(handler_error_, Status::Ok());
  for (auto& [id, link] : robots_) CARTO_RETURN_IF_ERROR(TakeGoals(link.get()));
  if (map_dirty_ && std::chrono::steady_clock::now() - last_map_ >= options_.map_period) {
    CARTO_RETURN_IF_ERROR(PublishMap());
  }
  return Status::Ok();
}

Status Ros2Bridge::Run(const std::function<bool()>& stop) {
  while (!stop()) CARTO_RETURN_IF_ERROR(RunOnce(std::chrono::milliseconds(20)));
  return Status::Ok();
}

Ros2BridgeStats Ros2Bridge::stats() const {
  Ros2BridgeStats s;
  s.topics = bytes_.Snapshot();
  s.goals_forwarded = goals_forwarded_;
  s.goals_rejected = goals_rejected_;
  s.last_goal_error = last_goal_error_;
  s.fleet_drops = drops_.total();
  s.robots = static_cast<int>(robots_.size());
  return s;
}

}  // namespace cartomatic::gcs
