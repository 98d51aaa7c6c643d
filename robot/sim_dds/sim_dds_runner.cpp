#include "robot/sim_dds/sim_dds_runner.h"

#include <algorithm>
#include <cstdio>
#include <thread>
#include <utility>
#include <variant>

#include "robot/sim/real_time_pacer.h"

namespace cartomatic::sim_dds {
namespace {

using Steady = std::chrono::steady_clock;

sim::SimulatorOptions SimulatorOptionsFor(const sim::Scenario& scenario) {
  sim::SimulatorOptions options;
  options.seed = scenario.seed;
  // The simulated Kinect (scenario key rgbd; off unless enabled).
  options.kinect_enabled = scenario.rgbd.enabled;
  options.kinect.width = scenario.rgbd.width;
  options.kinect.height = scenario.rgbd.height;
  options.kinect.noise = scenario.rgbd.noise;
  options.kinect_period = FromSeconds(1.0 / scenario.rgbd.rate_hz);
  return options;
}

std::string Seconds(Time t) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f s", ToSeconds(t));
  return buf;
}

}  // namespace

SimDdsRunner::SimDdsRunner(LoadedScenario world, const SimRunOptions& options,
                           const process::ShutdownSignal* shutdown)
    : scenario_(std::move(world.scenario)),
      source_(std::move(world.source)),
      options_(options),
      shutdown_(shutdown),
      simulator_(sim::World(std::move(world.occupancy)), SimulatorOptionsFor(scenario_)) {
  if (world.world3d != nullptr) simulator_.AttachWorld3D(std::move(world.world3d));
}

SimDdsRunner::~SimDdsRunner() = default;

Result<std::unique_ptr<SimDdsRunner>> SimDdsRunner::Create(
    LoadedScenario world, const SimRunOptions& options, const process::ShutdownSignal* shutdown) {
  CARTO_CHECK(shutdown != nullptr);
  if (options.control_period <= Duration::zero() ||
      options.ground_truth_period <= Duration::zero()) {
    return InvalidArgumentError("control and ground-truth periods must be positive");
  }
  std::vector<Pose2> starts = world.starts;
  std::unique_ptr<SimDdsRunner> runner(new SimDdsRunner(std::move(world), options, shutdown));
  for (size_t k = 0; k < starts.size(); ++k) {
    Result<int> id = runner->simulator_.AddRobot(starts[k]);
    if (!id.ok()) return id.status().WithContext("robot " + std::to_string(k));
  }
  for (const sim::KidnapFault& f : runner->scenario_.kidnaps) {
    CARTO_RETURN_IF_ERROR(runner->simulator_.ScheduleKidnap(f.robot, Time() + f.at, f.to));
  }
  if (runner->scenario_.rgbd.enabled && runner->simulator_.world3d() == nullptr) {
    return FailedPreconditionError("rgbd is enabled but the scenario has no 3D world");
  }
  const std::vector<sim::CameraMountSpec>& mounts = runner->scenario_.rgbd.mounts;
  for (size_t k = 0; k < mounts.size() && k < starts.size(); ++k) {
    runner->simulator_.SetCameraMount(static_cast<int>(k), mounts[k].CameraInRobot());
  }
  runner->links_.resize(starts.size());
  CARTO_RETURN_IF_ERROR(runner->Wire());
  return runner;
}

Status SimDdsRunner::Wire() {
  Result<dds::Participant> participant = dds::Participant::Create(options_.domain_id);
  if (!participant.ok()) return participant.status();
  participant_.emplace(std::move(participant).value());
  const dds::Participant& p = *participant_;

  Result<std::unique_ptr<Endpoints>> endpoints = Endpoints::Create(p, {.bytes = &bytes_});
  if (!endpoints.ok()) return endpoints.status();
  endpoints_ = std::move(endpoints).value();
  for (int r = 0; r < simulator_.num_robots(); ++r) {
    Result<std::unique_ptr<SensorEndpoints>> sensors =
        SensorEndpoints::Create(p, {.bytes = &bytes_, .robot = r});
    if (!sensors.ok()) return sensors.status().WithContext("robot " + std::to_string(r));
    sensors_.push_back(std::move(sensors).value());
  }

  dds::DdsLoopOptions loop_options;
  loop_options.limits.max_robots = simulator_.num_robots();  // Unknown robot ids are dropped.
  Result<std::unique_ptr<dds::DdsLoop>> loop = dds::DdsLoop::Create(p, &drops_, loop_options);
  if (!loop.ok()) return loop.status();
  loop_ = std::move(loop).value();
  final_at_.assign(static_cast<size_t>(simulator_.num_robots()), std::nullopt);
  start_addressed_.assign(static_cast<size_t>(simulator_.num_robots()), false);
  started_.assign(static_cast<size_t>(simulator_.num_robots()), false);
  CARTO_RETURN_IF_ERROR(
      loop_->Subscribe(&endpoints_->reader<cartomatic_msgs_RobotState>(), [this](RobotStatus s) {
        std::optional<Time>& at = final_at_[static_cast<size_t>(s.robot)];
        if (IsFinal(s.mode) && !at) at = s.stamp;
        if (s.mode != RobotMode::kIdle) started_[static_cast<size_t>(s.robot)] = true;
      }));
  CARTO_RETURN_IF_ERROR(loop_->Subscribe(&endpoints_->reader<cartomatic_msgs_MissionCommand>(),
                                         [this](const MissionCommand& c) {
                                           if (c.kind == MissionCommandKind::kStart) {
                                             start_seen_ = true;
                                             for (size_t r = 0; r < start_addressed_.size(); ++r) {
                                               if (c.Addresses(static_cast<int>(r))) {
                                                 start_addressed_[r] = true;
                                               }
                                             }
                                           }
                                           // The runner watches an abort settle for
                                           // longer: no end hold then.
                                           if (c.kind == MissionCommandKind::kAbort) {
                                             abort_seen_ = true;
                                           }
                                         }));
  return loop_->Subscribe(&endpoints_->reader<cartomatic_msgs_TrackCommand>(),
                          [this](const dds::RobotSample<dds::TrackCommand>& c) { OnCommand(c); });
}

void SimDdsRunner::OnCommand(const dds::RobotSample<dds::TrackCommand>& command) {
  // A command from the future (a node still on the clock of a simulator that
  // was restarted) would keep the watchdog quiet for that long: drop it.
  const Time now = simulator_.now();
  if (command.data.stamp > now + simulator_.options().command_deadline) {
    drops_.Count(dds::TopicTraits<cartomatic_msgs_TrackCommand>::kName,
                 OutOfRangeError("TrackCommand robot " + std::to_string(command.robot_id) +
                                 ": stamp " + Seconds(command.data.stamp) +
                                 " is ahead of the simulator clock " + Seconds(now)));
    return;
  }
  RobotLink& link = links_[static_cast<size_t>(command.robot_id)];
  simulator_.SetTrackCommand(command.robot_id, command.data.left_speed, command.data.right_speed,
                             command.data.stamp);
  link.answered = std::max(link.answered, command.data.stamp);
  ++link.commands;
  if (!link.attached) {
    link.attached = true;
    if (options_.log) {
      std::fprintf(stderr, "cartomatic-sim: robot %d attached at %s\n", command.robot_id,
                   Seconds(now).c_str());
    }
  }
}

template <typename T>
void SimDdsRunner::Write(const dds::Sample<T>& sample) {
  if (Status s = endpoints_->writer<T>().Write(sample); !s.ok()) {
    ++write_errors_;
    last_write_error_ = s.ToString();
  }
}

template <typename T>
void SimDdsRunner::WriteSensor(int robot, const dds::Sample<T>& sample) {
  if (Status s = sensors_[static_cast<size_t>(robot)]->writer<T>().Write(sample); !s.ok()) {
    ++write_errors_;
    last_write_error_ = s.ToString();
  }
}

int SimDdsRunner::AttachedCount() const {
  return static_cast<int>(
      std::count_if(links_.begin(), links_.end(), [](const RobotLink& l) { return l.attached; }));
}

Duration SimDdsRunner::WallSince(Steady::time_point t) const {
  return std::chrono::duration_cast<Duration>(Steady::now() - t);
}

void SimDdsRunner::PublishClock(bool paused) {
  Write(dds::ToMessage(dds::SimClockState{simulator_.now(), scenario_.speed, paused}));
}

void SimDdsRunner::PublishPeriod() {
  const sim::SonarOptions& sonar = simulator_.options().sonar;
  for (sim::SensorEvent& e : simulator_.TakeAllEvents()) {
    RobotLink& link = links_[static_cast<size_t>(e.robot)];
    std::visit(
        [&](const auto& r) {
          using R = std::decay_t<decltype(r)>;
          if constexpr (std::is_same_v<R, LaserScan>) {
            WriteSensor(e.robot, dds::ToMessage(e.robot, r));
          } else if constexpr (std::is_same_v<R, TrackOdometry>) {
            WriteSensor(e.robot, dds::ToMessage(e.robot, r));
          } else if constexpr (std::is_same_v<R, BatteryState>) {
            WriteSensor(e.robot, dds::ToMessage(e.robot, r));
          } else if constexpr (std::is_same_v<R, RgbdFrame>) {
            WriteSensor(e.robot, dds::ToMessage(e.robot, r));
          } else {
            // Proximity = the sonar ring and the bumper: a sonar reading, or at
            // once on a bumper change with the latest sonar ranges.
            dds::ProximityReading p;
            p.stamp = r.stamp;
            p.range_min = sonar.range_min;
            p.range_max = sonar.range_max;
            if constexpr (std::is_same_v<R, sim::SonarReading>) {
              link.sonar_ranges = r.ranges;
            } else {
              link.bumper_pressed = r.pressed;
            }
            p.sonar_ranges = link.sonar_ranges;
            p.bumper_pressed = link.bumper_pressed;
            WriteSensor(e.robot, dds::ToMessage(e.robot, p));
          }
        },
        e.reading);
  }
  const Time now = simulator_.now();
  if (now >= next_ground_truth_) {
    for (int r = 0; r < simulator_.num_robots(); ++r) {
      Write(dds::ToMessage(r, dds::StampedPose{now, simulator_.TruePose(r)}));
    }
    while (next_ground_truth_ <= now) next_ground_truth_ += options_.ground_truth_period;
  }
  PublishClock(/*paused=*/false);
}

Status SimDdsRunner::Hold() {
  const int wanted = std::min(options_.wait_robots, simulator_.num_robots());
  const bool for_start = options_.mission_holds && scenario_.speed == 0.0;
  if (wanted <= 0 && !for_start) return Status::Ok();
  if (options_.log) {
    std::fprintf(stderr, "cartomatic-sim: holding at t = 0 for %d robot(s)%s (up to %.0f s)\n",
                 wanted, for_start ? " and the mission's start" : "",
                 options_.attach_timeout.count() / 1000.0);
  }
  const Steady::time_point start = Steady::now();
  const Steady::time_point deadline = start + options_.attach_timeout;
  Steady::time_point next_clock = start;
  while ((AttachedCount() < wanted || (for_start && !EveryAddressedRobotStarted())) &&
         !shutdown_->requested()) {
    const Steady::time_point now = Steady::now();
    if (now >= deadline) break;
    if (now >= next_clock) {
      PublishClock(/*paused=*/true);
      next_clock = now + options_.clock_repeat;
    }
    const auto wait = std::min({next_clock, deadline, now + std::chrono::milliseconds(20)}) - now;
    Result<int> handled = loop_->RunOnce(std::max(wait, Steady::duration::zero()));
    if (!handled.ok()) return handled.status();
  }
  hold_wall_s_ = std::chrono::duration<double>(Steady::now() - start).count();
  if (options_.log && !shutdown_->requested()) {
    std::fprintf(stderr, "cartomatic-sim: %d of %d robot(s) attached after %.1f s%s; running\n",
                 AttachedCount(), simulator_.num_robots(), hold_wall_s_,
                 !for_start                     ? ""
                 : EveryAddressedRobotStarted() ? ", start seen and taken"
                 : start_seen_                  ? ", start seen, not every robot started"
                                                : ", no start seen");
  }
  return Status::Ok();
}

bool SimDdsRunner::EveryAddressedRobotStarted() const {
  if (!start_seen_) return false;
  for (size_t r = 0; r < links_.size(); ++r) {
    if (links_[r].attached && start_addressed_[r] && !started_[r]) return false;
  }
  return true;
}

Status SimDdsRunner::WaitForAnswers() {
  const Time now = simulator_.now();
  const Steady::time_point start = Steady::now();
  const Steady::time_point deadline = start + options_.lockstep_timeout;
  Steady::time_point next_clock = start + options_.clock_repeat;
  // Take what has arrived before deciding (RunOnce(0) does not block).
  Result<int> handled = loop_->RunOnce(Steady::duration::zero());
  if (!handled.ok()) return handled.status();
  for (;;) {
    bool pending = false;
    for (const RobotLink& l : links_) pending = pending || (l.attached && l.answered < now);
    if (!pending || shutdown_->requested()) return Status::Ok();
    const Steady::time_point wall = Steady::now();
    if (wall >= deadline) {
      for (size_t r = 0; r < links_.size(); ++r) {
        RobotLink& l = links_[r];
        if (!l.attached || l.answered >= now) continue;
        l.attached = false;
        ++l.detached_count;
        if (options_.log) {
          std::fprintf(stderr,
                       "cartomatic-sim: robot %zu did not answer SimClock %s within %.1f s: "
                       "detached (it re-attaches with its next TrackCommand)\n",
                       r, Seconds(now).c_str(), options_.lockstep_timeout.count() / 1000.0);
        }
      }
      return Status::Ok();
    }
    if (wall >= next_clock) {
      PublishClock(/*paused=*/false);  // The same stamp again: a best-effort sample may be lost.
      next_clock = wall + options_.clock_repeat;
    }
    handled = loop_->RunOnce(
        std::min({next_clock, deadline, wall + std::chrono::milliseconds(20)}) - wall);
    if (!handled.ok()) return handled.status();
  }
}

bool SimDdsRunner::EndHoldDue() const {
  if (!options_.mission_holds || scenario_.speed != 0.0 || !start_seen_ || abort_seen_) {
    return false;
  }
  std::optional<Time> last;
  for (size_t r = 0; r < links_.size(); ++r) {
    if (!links_[r].attached) continue;
    if (!final_at_[r]) return false;
    if (!last || *final_at_[r] > *last) last = final_at_[r];
  }
  return last && simulator_.now() >= *last + options_.end_hold_delay;
}

Status SimDdsRunner::HoldAtEnd() {
  if (options_.log) {
    std::fprintf(stderr, "cartomatic-sim: every robot is final: holding at %s\n",
                 Seconds(simulator_.now()).c_str());
  }
  Steady::time_point next_clock = Steady::now();
  while (!shutdown_->requested()) {
    // ddspath2: a robot detached for missing --lockstep-timeout on a loaded
    // machine re-attaches with its next answer; it is not final, so the hold
    // ends and the simulation steps on (else the mission waited on it forever).
    if (!EndHoldDue()) {
      if (options_.log) {
        std::fprintf(stderr, "cartomatic-sim: a robot that is not final attached: running on\n");
      }
      return Status::Ok();
    }
    const Steady::time_point now = Steady::now();
    if (now >= next_clock) {
      PublishClock(/*paused=*/true);
      next_clock = now + options_.clock_repeat;
    }
    Result<int> handled =
        loop_->RunOnce(std::min(next_clock - now, Steady::duration(std::chrono::milliseconds(20))));
    if (!handled.ok()) return handled.status();
  }
  return Status::Ok();
}

Status SimDdsRunner::PaceFreeRun(Steady::time_point run_start) {
  const sim::RealTimePacer pacer(scenario_.speed);
  const Duration sim_elapsed = simulator_.now().time_since_epoch();
  Duration sleep = pacer.SleepFor(sim_elapsed, WallSince(run_start));
  do {
    const Duration chunk = std::min<Duration>(sleep, std::chrono::milliseconds(20));
    Result<int> handled = loop_->RunOnce(chunk);
    if (!handled.ok()) return handled.status();
    sleep = pacer.SleepFor(sim_elapsed, WallSince(run_start));
  } while (sleep > Duration::zero() && !shutdown_->requested());
  return Status::Ok();
}

Status SimDdsRunner::Run() {
  const bool lockstep = scenario_.speed == 0.0;
  if (options_.wait_robots < 0) options_.wait_robots = lockstep ? simulator_.num_robots() : 0;
  const Duration limit =
      options_.duration ? std::min(*options_.duration, scenario_.time_limit) : scenario_.time_limit;
  const Time end = Time() + limit;
  if (options_.log) {
    char mode[64] = "lockstep";
    if (!lockstep) std::snprintf(mode, sizeof(mode), "free run at %gx", scenario_.speed);
    std::fprintf(stderr, "cartomatic-sim: %d robot(s) in %s, domain %u, %s, until %s\n",
                 simulator_.num_robots(), source_.c_str(), options_.domain_id, mode,
                 Seconds(end).c_str());
  }
  CARTO_RETURN_IF_ERROR(Hold());
  const Steady::time_point run_start = Steady::now();
  next_ground_truth_ = Time();
  double next_progress = 60.0;
  stop_reason_ = "signal";
  while (!shutdown_->requested()) {
    if (simulator_.now() >= end) {
      stop_reason_ = options_.duration && *options_.duration < scenario_.time_limit ? "duration"
                                                                                    : "time_limit";
      break;
    }
    if (EndHoldDue()) {
      CARTO_RETURN_IF_ERROR(HoldAtEnd());
      // A robot detached for a late answer came back and is not final: step on.
      if (!shutdown_->requested() && !EndHoldDue()) continue;
      stop_reason_ = "robots_final";
      break;
    }
    simulator_.Step(options_.control_period);
    PublishPeriod();
    if (lockstep) {
      CARTO_RETURN_IF_ERROR(WaitForAnswers());
    } else {
      CARTO_RETURN_IF_ERROR(PaceFreeRun(run_start));
    }
    if (options_.log && ToSeconds(simulator_.now()) >= next_progress) {
      const double wall = ToSeconds(WallSince(run_start));
      std::fprintf(stderr, "  %.0f s simulated, %.1fx real time, %d attached\n",
                   ToSeconds(simulator_.now()), wall > 0 ? ToSeconds(simulator_.now()) / wall : 0.0,
                   AttachedCount());
      next_progress += 60.0;
    }
  }
  run_wall_s_ = std::chrono::duration<double>(Steady::now() - run_start).count();
  // Stop every robot for whoever still listens (a hardware driver going down
  // does the same), and leave one last clock.
  PublishClock(/*paused=*/true);
  if (options_.log) {
    std::fprintf(stderr, "cartomatic-sim: stopped (%s) at %s after %.1f wall s (%.1fx real time)\n",
                 stop_reason_.c_str(), Seconds(simulator_.now()).c_str(), run_wall_s_,
                 run_wall_s_ > 0 ? ToSeconds(simulator_.now()) / run_wall_s_ : 0.0);
    if (drops_.total() > 0) std::fprintf(stderr, "  dropped: %s\n", drops_.Summary().c_str());
  }
  return Status::Ok();
}

nlohmann::json SimDdsRunner::Stats() const {
  using nlohmann::json;
  const double sim_s = ToSeconds(simulator_.now());
  json robots = json::array();
  for (int r = 0; r < simulator_.num_robots(); ++r) {
    const Pose2 p = simulator_.TruePose(r);
    const RobotLink& l = links_[static_cast<size_t>(r)];
    robots.push_back({{"robot", r},
                      {"distance_m", simulator_.DistanceTravelled(r)},
                      {"final_pose", {p.x(), p.y(), p.theta()}},
                      {"attached", l.attached},
                      {"commands", l.commands},
                      {"lockstep_timeouts", l.detached_count},
                      {"battery_soc", simulator_.BatteryOf(r).state_of_charge()}});
  }
  json dropped = json::object();
  for (const auto& [topic, entry] : drops_.Snapshot()) {
    dropped[topic] = {{"count", entry.count}, {"last_error", entry.last_error}};
  }
  json written = json::object();
  for (const auto& [topic, entry] : bytes_.Snapshot()) {
    written[topic] = {{"samples", entry.samples}, {"bytes", entry.bytes}};
  }
  return {{"mode", scenario_.speed == 0.0 ? "lockstep" : "free_run"},
          {"speed", scenario_.speed},
          {"world", source_},
          {"seed", scenario_.seed},
          {"stop_reason", stop_reason_},
          {"simulated_s", sim_s},
          {"wall_s", run_wall_s_},
          {"hold_wall_s", hold_wall_s_},
          {"real_time_factor", run_wall_s_ > 0 ? sim_s / run_wall_s_ : 0.0},
          {"robots", robots},
          {"dropped_samples", dropped},
          {"dropped_total", drops_.total()},
          {"bytes_written", written},
          {"write_errors", write_errors_},
          {"last_write_error", last_write_error_},
          {"sim_dropped_events", simulator_.dropped_events()}};
}

}  // namespace cartomatic::sim_dds
