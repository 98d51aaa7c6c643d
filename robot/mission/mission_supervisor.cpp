#include "robot/mission/mission_supervisor.h"

#include <algorithm>
#include <cstdio>

namespace cartomatic::mission {
namespace {

std::string RobotName(int robot) { return "robot_" + std::to_string(robot); }

std::string Format(const char* format, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof(buf), format, args...);
  return buf;
}

}  // namespace

std::string_view MissionOutcomeName(const MissionOutcome& outcome) {
  if (const MissionEnd* end = std::get_if<MissionEnd>(&outcome)) return MissionEndName(*end);
  switch (std::get<RunStop>(outcome)) {
    case RunStop::kSimulatorEnded:
      return "sim_ended";
    case RunStop::kSimulatorCrashed:
      return "sim_crashed";
    case RunStop::kStationCrashed:
      return "gcs_crashed";
    case RunStop::kStartupFailed:
      return "startup_failed";
    case RunStop::kFailed:
      return "failed";
  }
  return "invalid";
}

MissionSupervisor::MissionSupervisor(Grid2D<uint8_t> reachable,
                                     const MissionSupervisorOptions& options,
                                     SupervisorActions* actions, const Clock* wall)
    : options_(options),
      actions_(actions),
      wall_(wall),
      monitor_(std::make_unique<MissionMonitor>(std::move(reachable), options.monitor)) {
  CARTO_CHECK(actions != nullptr && wall != nullptr);
  wall_start_ = wall_->Now();
  next_wait_note_ = wall_start_ + options_.wait_note_period;
}

// --- the fleet ---

void MissionSupervisor::OnClock(Time now) {
  if (!clock_ || now > *clock_) clock_ = now;
  monitor_->OnClock(now);
}

Status MissionSupervisor::OnRobotReport(const RobotReport& report) {
  return monitor_->OnRobotReport(report);
}

Status MissionSupervisor::OnMapTile(int robot, const MapTile& tile) {
  return monitor_->OnMapTile(robot, tile);
}

Status MissionSupervisor::OnGroundTruth(int robot, const StampedPose2& pose) {
  return monitor_->OnGroundTruth(robot, pose);
}

void MissionSupervisor::OnRobotLost(int robot, std::string reason) {
  if (over() || robot < 0 || robot >= monitor_->num_robots()) return;
  monitor_->OnRobotLost(robot, std::move(reason));
}

void MissionSupervisor::OnRobotSilent(int robot, std::string reason) {
  if (over() || robot < 0 || robot >= monitor_->num_robots()) return;
  monitor_->OnRobotSilent(robot, std::move(reason));
}

void MissionSupervisor::OnCommandObserved(const MissionCommand& c) {
  if (options_.station_late) {
    // The start is ours; the late station's abort of it is followed.
    if (c.kind == MissionCommandKind::kAbort && stage_ == Stage::kRunning &&
        c.mission_id == mission_id_) {
      observed_abort_ = true;
    }
    return;
  }
  if (!options_.via_station) return;
  if (c.kind == MissionCommandKind::kPlace && c.place) {
    // Issue 17 §6: the launcher moves the start area, before the start only.
    if (placed_ids_.count(c.place->id) != 0) return;  // Seen (the history again).
    placed_ids_.insert(c.place->id);
    if (stage_ == Stage::kStartup && !observed_start_) {
      pending_place_ = *c.place;
    } else {
      refused_place_ = std::make_pair(*c.place, std::string("a mission is running"));
    }
    return;
  }
  if (c.kind == MissionCommandKind::kStart) {
    if (observed_start_ && c.mission_id < observed_start_->mission_id) return;  // History.
    if (!observed_start_ || c.mission_id != observed_start_->mission_id) {
      observed_start_ = ObservedStart{c.mission_id, {}, wall_->Now()};
    }
    if (c.robot != kAllRobots) observed_start_->robots.push_back(c.robot);
  } else if (c.kind == MissionCommandKind::kAbort && observed_start_ &&
             c.mission_id == observed_start_->mission_id) {
    observed_abort_ = true;
  }
}

std::optional<StartPlacement> MissionSupervisor::TakePlacement() {
  std::optional<StartPlacement> place = std::move(pending_place_);
  pending_place_.reset();
  return place;
}

std::optional<std::pair<StartPlacement, std::string>> MissionSupervisor::TakeRefusedPlacement() {
  std::optional<std::pair<StartPlacement, std::string>> refused = std::move(refused_place_);
  refused_place_.reset();
  return refused;
}

void MissionSupervisor::RestartStartup(Grid2D<uint8_t> reachable) {
  CARTO_CHECK(stage_ == Stage::kStartup);
  monitor_ = std::make_unique<MissionMonitor>(std::move(reachable), options_.monitor);
  clock_.reset();
  paused_at_.reset();
  wall_start_ = wall_->Now();
  next_wait_note_ = wall_start_ + options_.wait_note_period;
}

// --- the run ---

void MissionSupervisor::OnRobotProcessExit(int robot, std::string description) {
  if (over()) return;
  monitor_->OnRobotLost(robot, std::move(description));
}

void MissionSupervisor::OnSimulatorExit(bool clean, std::string description) {
  if (over()) return;
  if (!clean) failure_ = "the simulator crashed: " + description;
  Finish(clean ? RunStop::kSimulatorEnded : RunStop::kSimulatorCrashed);
}

void MissionSupervisor::OnStationExit(std::string description) {
  if (over()) return;
  failure_ = "the ground station stopped: " + description;
  Finish(RunStop::kStationCrashed);
}

void MissionSupervisor::OnTransportFailure(const Status& status) {
  if (over()) return;
  failure_ = "DDS: " + status.ToString();
  Finish(RunStop::kFailed);
}

void MissionSupervisor::OnInterrupt(int signal) {
  if (interrupted_by_ != 0 || over()) return;
  interrupted_by_ = signal;
  if (stage_ == Stage::kRunning) {
    BeginAbort(MissionEnd::kInterrupted);
  } else if (stage_ == Stage::kStartup) {
    Finish(MissionEnd::kInterrupted);
  }
}

void MissionSupervisor::Step() {
  switch (stage_) {
    case Stage::kStartup:
      StepStartup();
      break;
    case Stage::kRunning:
      StepRunning();
      break;
    case Stage::kAborting:
      StepAborting();
      break;
    case Stage::kOver:
      return;
  }
  if (stage_ != Stage::kStartup && monitor_->started() && monitor_->now() >= next_progress_) {
    Note(ProgressLine());
    next_progress_ += options_.progress_period;
  }
}

void MissionSupervisor::StepStartup() {
  if (options_.via_station && clock_ && (observed_start_ || ReadyToStart())) {
    FollowStationStart();
  } else if (ReadyToStart()) {
    StartMission();
  } else if (wall_->Now() - wall_start_ > options_.startup_timeout) {
    StartTimeout();
  } else if (wall_->Now() >= next_wait_note_) {
    Note(Format("waiting for the processes: %d of %d robots reported%s", monitor_->robots_seen(),
                monitor_->num_robots(), clock_ ? "" : ", no SimClock yet"));
    next_wait_note_ += options_.wait_note_period;
  }
}

void MissionSupervisor::StartTimeout() {
  std::string missing;
  for (int r = 0; r < monitor_->num_robots(); ++r) {
    const RobotRecord& rec = monitor_->robot(r);
    if (!rec.lost && (!rec.seen || rec.mode != RobotMode::kIdle)) {
      missing += ' ';
      missing += RobotName(r);
      missing += rec.seen ? " (not idle)" : " (silent)";
    }
  }
  if (!clock_) missing += " sim (no SimClock)";
  if (options_.keep_going && clock_) {
    Note("starting without" + missing);
    for (int r = 0; r < monitor_->num_robots(); ++r) {
      if (!monitor_->robot(r).seen) monitor_->OnRobotLost(r, "never reported");
    }
    if (ReadyToStart()) StartMission();
  }
  if (stage_ == Stage::kStartup) {
    failure_ = Format("startup: no start after %g s (wall), waiting for",
                      ToSeconds(options_.startup_timeout)) +
               missing + (options_.logs.empty() ? "" : "; see " + options_.logs);
    Finish(RunStop::kStartupFailed);
  }
}

bool MissionSupervisor::ReadyToStart() const {
  if (!clock_) return false;
  int up = 0;
  for (int r = 0; r < monitor_->num_robots(); ++r) {
    const RobotRecord& rec = monitor_->robot(r);
    if (rec.lost) continue;
    if (!rec.seen || rec.mode != RobotMode::kIdle) return false;
    ++up;
  }
  return up > 0;
}

// With a station: ask it to start (or wait for the operator), then follow the
// start it publishes.
void MissionSupervisor::FollowStationStart() {
  const Time wall = wall_->Now();
  if (observed_start_) {
    // Addressed starts come one per robot: give the last ones a moment.
    if (!observed_start_->robots.empty() &&
        wall - observed_start_->first_seen < options_.addressed_start_grace) {
      return;
    }
    mission_id_ = observed_start_->mission_id;
    if (!observed_start_->robots.empty()) {
      const std::vector<int>& in = observed_start_->robots;
      for (int r = 0; r < monitor_->num_robots(); ++r) {
        if (std::find(in.begin(), in.end(), r) == in.end()) {
          monitor_->OnRobotLost(r, "not in the mission");
        }
      }
    }
    BeginRunning();
    Note(Format("mission %u started through the ground station at t = %.1f s", mission_id_,
                ToSeconds(*clock_)));
    return;
  }
  if (options_.operator_start) {
    if (!operator_prompted_) {
      operator_prompted_ = true;
      actions_->PromptOperator();
    }
    return;
  }
  if (start_requested_ || wall < next_start_try_) return;
  const Status s =
      actions_->RequestStart(Command(MissionCommandKind::kStart), monitor_->num_robots());
  if (s.ok()) {
    start_requested_ = true;
    return;
  }
  // The station may not have heard from every robot yet: try again for a while.
  if (!first_start_try_) first_start_try_ = wall;
  if (s.code() == StatusCode::kUnavailable &&
      wall - *first_start_try_ < options_.start_retry_window) {
    next_start_try_ = wall + options_.start_retry_period;
    return;
  }
  failure_ = "the ground station refused the start: " + s.ToString();
  Finish(RunStop::kFailed);
}

void MissionSupervisor::StartMission() {
  if (Status s = actions_->Publish(Command(MissionCommandKind::kStart)); !s.ok()) {
    failure_ = "cannot publish the start command: " + s.ToString();
    Finish(RunStop::kFailed);
    return;
  }
  BeginRunning();
  Note(Format("started at t = %.1f s (simulated), %d robots, strategy %s", ToSeconds(*clock_),
              monitor_->num_robots(), options_.strategy.c_str()));
}

void MissionSupervisor::BeginRunning() {
  monitor_->Start(*clock_);
  wall_mission_start_ = wall_->Now();
  next_progress_ = *clock_ + options_.progress_period;
  stage_ = Stage::kRunning;
}

void MissionSupervisor::StepRunning() {
  const Duration elapsed = monitor_->now() - *monitor_->start_time();
  if (options_.kill_robot_after && !kill_done_ && elapsed >= options_.kill_robot_after->second) {
    kill_done_ = true;
    actions_->KillRobot(options_.kill_robot_after->first);
  }
  if (observed_abort_) {
    Note("aborted from the ground station");
    BeginAbort(MissionEnd::kAborted);
  } else if (options_.abort_after && elapsed >= *options_.abort_after) {
    BeginAbort(MissionEnd::kAborted);
  } else if (std::optional<MissionEnd> done = monitor_->Done()) {
    // Issue 17 §3: end at the settle time (the simulator holds there in
    // lockstep), so the outcome is the same on every run; bounded in wall
    // time for a simulator that does not hold.
    if (!wall_done_) wall_done_ = wall_->Now();
    const Time settle = monitor_->SettleTime();
    const bool settled = settle == Time() || (paused_at_ && *paused_at_ >= settle);
    if (settled || wall_->Now() - *wall_done_ > options_.settle_wall_timeout) {
      Finish(*done);
    }
  }
}

void MissionSupervisor::BeginAbort(MissionEnd why) {
  bool sent = false;
  if ((options_.via_station || options_.station_late) && !observed_abort_) {
    const Status s = actions_->RequestAbort(mission_id_);
    sent = s.ok();
    if (!sent)
      Note("the ground station did not take the abort (" + s.ToString() + "): publishing it");
  }
  if (!sent && !observed_abort_) {
    if (Status s = actions_->Publish(Command(MissionCommandKind::kAbort)); !s.ok()) {
      Note("cannot publish the abort: " + s.ToString());
    }
  }
  monitor_->MarkAborted(monitor_->now());
  wall_abort_ = wall_->Now();
  pending_end_ = why;
  stage_ = Stage::kAborting;
  Note(Format("abort (%s) at %.1f s of the mission", std::string(MissionEndName(why)).c_str(),
              monitor_->elapsed_s()));
}

void MissionSupervisor::StepAborting() {
  const bool settled =
      monitor_->AllFinished() && monitor_->now() >= *monitor_->abort_time() + options_.abort_settle;
  if (settled) {
    Finish(pending_end_);
  } else if (wall_->Now() - *wall_abort_ > options_.abort_wall_timeout) {
    Note(Format("the robots did not all stop within %.0f s (wall)",
                ToSeconds(options_.abort_wall_timeout)));
    Finish(pending_end_);
  }
}

void MissionSupervisor::Finish(MissionOutcome outcome) {
  if (over()) return;
  outcome_ = outcome;
  stage_ = Stage::kOver;
  wall_over_ = wall_->Now();
}

MissionCommand MissionSupervisor::Command(MissionCommandKind kind) const {
  MissionCommand c = MissionCommand::Of(kind);
  c.mission_id = mission_id_;
  const Duration limit = options_.monitor.time_limit;
  if (limit > Duration::zero()) c.time_limit = limit;
  if (!options_.strategy.empty()) c.strategy = options_.strategy;
  c.stamp = clock_.value_or(Time());
  return c;
}

double MissionSupervisor::mission_wall_seconds() const {
  if (!wall_mission_start_) return 0.0;
  return ToSeconds(wall_over_.value_or(wall_->Now()) - *wall_mission_start_);
}

std::string MissionSupervisor::ProgressLine() const {
  std::string states;
  for (int r = 0; r < monitor_->num_robots(); ++r) {
    const RobotRecord& rec = monitor_->robot(r);
    if (!states.empty()) states += ' ';
    states += rec.lost ? "lost" : std::string(RobotModeName(rec.mode));
  }
  const double wall = wall_mission_start_ ? ToSeconds(wall_->Now() - *wall_mission_start_) : 0.0;
  return Format("%6.0f s  coverage %5.1f %%  [%s]  x%.2f real time", monitor_->elapsed_s(),
                100.0 * monitor_->last_coverage(), states.c_str(),
                wall > 0 ? monitor_->elapsed_s() / wall : 0.0);
}

}  // namespace cartomatic::mission
