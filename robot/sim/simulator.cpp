#include "robot/sim/simulator.h"

#include <algorithm>
#include <string>

#include "robot/sim/geometry.h"

namespace cartomatic::sim {
namespace {

std::mt19937_64 RobotRng(uint64_t seed, int id) {
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32),
                    static_cast<uint32_t>(id)};
  return std::mt19937_64(seq);
}

}  // namespace

Simulator::RobotState::RobotState(int id, const Pose2& start, const SimulatorOptions& options)
    : id(id),
      body(start, options.body),
      rng(RobotRng(options.seed, id)),
      encoders(options.encoders),
      battery(options.battery),
      next_scan(Time() + options.lidar.period),
      next_odometry(Time() + options.encoders.period),
      next_sonar(Time() + options.sonar.period),
      next_battery(Time() + options.battery.period),
      next_rgbd(Time() + options.kinect_period) {}

Simulator::Simulator(World world, const SimulatorOptions& options)
    : world_(std::move(world)), options_(options) {
  CARTO_CHECK(options.physics_step > Duration::zero());
  CARTO_CHECK(options.lidar.period > Duration::zero() &&
              options.encoders.period > Duration::zero());
  CARTO_CHECK(options.sonar.period > Duration::zero() && options.battery.period > Duration::zero());
  CARTO_CHECK(!options.kinect_enabled ||
              (options.kinect_period > Duration::zero() && options.kinect.Validate().ok()));
}

void Simulator::AttachWorld3D(std::shared_ptr<const World3D> world3d) {
  CARTO_CHECK(world3d != nullptr && world3d->limits() == world_.limits());
  world3d_ = std::move(world3d);
}

void Simulator::SetCameraMount(int robot, const Eigen::Isometry3d& camera_in_robot) {
  CARTO_CHECK(robot >= 0 && robot < num_robots());
  robots_[static_cast<size_t>(robot)].camera_mount = camera_in_robot;
}

const Simulator::RobotState& Simulator::Robot(int robot) const {
  CARTO_CHECK(robot >= 0 && robot < num_robots());
  return robots_[static_cast<size_t>(robot)];
}

Result<int> Simulator::AddRobot(const Pose2& start) {
  const int id = num_robots();
  if (world_.SquareHitsWall(start, options_.body.body_side) || Collides(id, start)) {
    return FailedPreconditionError("robot " + std::to_string(id) + " start pose " +
                                   start.DebugString() + " overlaps a wall or another robot");
  }
  RobotState& robot = robots_.emplace_back(id, start, options_);
  // Readings fall due on the global grid of periods, whenever the robot joins.
  for (Time* due : {&robot.next_scan, &robot.next_odometry, &robot.next_sonar, &robot.next_battery,
                    &robot.next_rgbd}) {
    const Duration period = *due - Time();
    while (*due <= now_) *due += period;
  }
  robot.command_expiry = now_;
  return id;
}

void Simulator::SetTrackCommand(int robot, double left_mps, double right_mps, Time stamp) {
  CARTO_CHECK(robot >= 0 && robot < num_robots());
  RobotState& r = robots_[static_cast<size_t>(robot)];
  r.body.SetTarget(TrackSpeeds{left_mps, right_mps});
  r.command_expiry = stamp + options_.command_deadline;
}

Status Simulator::ScheduleKidnap(int robot, Time at, const Pose2& to) {
  CARTO_CHECK(robot >= 0 && robot < num_robots());
  if (world_.SquareHitsWall(to, options_.body.body_side)) {
    return FailedPreconditionError("kidnap of robot " + std::to_string(robot) + ": target " +
                                   to.DebugString() + " overlaps a wall");
  }
  kidnaps_.push_back({robot, at, to});
  return Status::Ok();
}

void Simulator::Step(Duration dt) {
  CARTO_CHECK(dt >= Duration::zero());
  target_ += dt;
  while (now_ + options_.physics_step <= target_) PhysicsStep();
}

std::vector<Pose2> Simulator::OtherBodies(int robot) const {
  std::vector<Pose2> others;
  others.reserve(robots_.size());
  for (const RobotState& r : robots_) {
    if (r.id != robot) others.push_back(r.body.pose());
  }
  return others;
}

bool Simulator::Collides(int robot, const Pose2& pose) const {
  const double side = options_.body.body_side;
  if (world_.SquareHitsWall(pose, side)) return true;
  return std::any_of(robots_.begin(), robots_.end(), [&](const RobotState& r) {
    return r.id != robot && SquaresOverlap(pose, side, r.body.pose(), side);
  });
}

void Simulator::PhysicsStep() {
  for (auto it = kidnaps_.begin(); it != kidnaps_.end();) {
    if (now_ < it->at) {
      ++it;
      continue;
    }
    if (Collides(it->robot, it->to)) {
      ++kidnaps_skipped_;
    } else {
      robots_[it->robot].body.Teleport(it->to);
      ++kidnaps_done_;
    }
    it = kidnaps_.erase(it);
  }
  // Half a cell: no footprint point jumps over a one-pixel wall.
  const double max_check_step = 0.5 * world_.limits().resolution();
  for (RobotState& r : robots_) {
    if (now_ >= r.command_expiry || r.battery.empty()) r.body.SetTarget(TrackSpeeds{});
    r.body.Step(
        options_.physics_step, max_check_step,
        [&](const Pose2& pose) { return Collides(r.id, pose); }, r.rng);
    r.battery.Discharge(MotorPower(r.body.track_speeds(), r.body.track_acceleration(),
                                   options_.body, options_.battery),
                        options_.physics_step);
  }
  now_ += options_.physics_step;
  for (RobotState& r : robots_) {
    // An empty battery switches the robot off: no more readings.
    if (!r.battery.empty()) ProduceReadings(r);
  }
}

void Simulator::ProduceReadings(RobotState& r) {
  if (r.body.bumper_pressed() != r.reported_bumper) {
    r.reported_bumper = r.body.bumper_pressed();
    Push(r, BumperEvent{now_, r.reported_bumper});
  }
  if (now_ >= r.next_odometry) {
    r.next_odometry += options_.encoders.period;
    Push(r, r.encoders.Read(r.body.left_track_travel(), r.body.right_track_travel(), now_));
  }
  if (now_ >= r.next_scan) {
    r.next_scan += options_.lidar.period;
    const std::vector<Pose2> others = OtherBodies(r.id);
    Push(r,
         SimulateLaserScan(world_, r.body.pose() * options_.lidar.mount, others,
                           options_.body.body_side, options_.lidar, r.rng, now_, world3d_.get()));
  }
  if (now_ >= r.next_sonar) {
    r.next_sonar += options_.sonar.period;
    const std::vector<Pose2> others = OtherBodies(r.id);
    Push(r, SimulateSonar(world_, r.body.pose(), others, options_.body.body_side, options_.sonar,
                          r.rng, now_));
  }
  if (options_.kinect_enabled && world3d_ != nullptr && now_ >= r.next_rgbd) {
    r.next_rgbd += options_.kinect_period;
    Push(r, RenderRgbd(*world3d_, r.body.pose(), r.camera_mount, options_.kinect,
                       options_.kinect.noise ? &r.rng : nullptr, now_));
  }
  if (now_ >= r.next_battery) {
    r.next_battery += options_.battery.period;
    Push(r, r.battery.Read(now_, r.rng));
  }
}

void Simulator::Push(RobotState& robot, SensorReading reading) {
  robot.outbox.push_back(SensorEvent{robot.id, std::move(reading)});
  while (robot.outbox.size() > options_.outbox_capacity) {
    robot.outbox.pop_front();
    ++dropped_events_;
  }
}

std::vector<SensorEvent> Simulator::TakeEvents(int robot) {
  CARTO_CHECK(robot >= 0 && robot < num_robots());
  std::deque<SensorEvent>& outbox = robots_[static_cast<size_t>(robot)].outbox;
  std::vector<SensorEvent> events(std::make_move_iterator(outbox.begin()),
                                  std::make_move_iterator(outbox.end()));
  outbox.clear();
  return events;
}

std::vector<SensorEvent> Simulator::TakeAllEvents() {
  std::vector<SensorEvent> events;
  for (int id = 0; id < num_robots(); ++id) {
    std::vector<SensorEvent> mine = TakeEvents(id);
    events.insert(events.end(), std::make_move_iterator(mine.begin()),
                  std::make_move_iterator(mine.end()));
  }
  std::stable_sort(events.begin(), events.end(), [](const SensorEvent& a, const SensorEvent& b) {
    return a.stamp() < b.stamp();
  });
  return events;
}

}  // namespace cartomatic::sim
