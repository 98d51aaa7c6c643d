#include "robot/node/mission_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace cartomatic::node {
namespace {

constexpr double kArrivalBlacklist = 1.0;  // A frontier at a reached goal is unobservable (m).
constexpr double kSameGoal = 0.3;          // A choice this close to the current goal is it (m).

// "(1.20, -3.40)": a point in the details.
std::string PointText(const Eigen::Vector2d& p) {
  char text[64];
  std::snprintf(text, sizeof text, "(%.2f, %.2f)", p.x(), p.y());
  return text;
}

}  // namespace

MissionController::MissionController(int robot, const Pose2& home,
                                     const MissionControllerOptions& options,
                                     const exploration::FrontierBlacklistOptions& blacklist)
    : robot_(robot),
      home_(home),
      options_(options),
      blacklist_(blacklist),
      time_limit_(options.default_time_limit) {
  CARTO_CHECK(options_.max_failures >= 1 && options_.default_time_limit > Duration::zero());
}

Status MissionController::OnCommand(const MissionCommand& command, Time now) {
  if (!command.Addresses(robot_)) return Status::Ok();
  switch (command.kind) {
    case MissionCommandKind::kStart:
      if (on_mission()) {
        return FailedPreconditionError("robot " + std::to_string(robot_) +
                                       " is already on a mission");
      }
      if (command.time_limit && *command.time_limit <= Duration::zero()) {
        return InvalidArgumentError("mission time limit must be positive");
      }
      time_limit_ = command.time_limit.value_or(options_.default_time_limit);
      mission_start_ = now;
      goal_.reset();
      consecutive_failures_ = 0;
      no_frontier_since_.reset();
      last_select_ = Time();
      known_anchor_stamp_ = Time();
      Transition(RobotMode::kExploring, "mission started");
      return Status::Ok();
    case MissionCommandKind::kAbort:
    case MissionCommandKind::kStopRobot:  // An abort addressed to this robot.
      goal_.reset();
      Transition(RobotMode::kAborted, "aborted by command");
      return Status::Ok();
    case MissionCommandKind::kReturnHome:
      if (mode_ != RobotMode::kExploring) {
        return FailedPreconditionError("robot " + std::to_string(robot_) + " is " +
                                       std::string(RobotModeName(mode_)) + ", not exploring");
      }
      GoHome(now, "return commanded");
      return Status::Ok();
    case MissionCommandKind::kPlace:  // For the launcher (issue 17 §6), not the robot.
      return Status::Ok();
  }
  return InternalError("unknown mission command");
}

void MissionController::Fail(std::string why) {
  if (IsFinal(mode_)) return;
  Transition(RobotMode::kFailed, std::move(why));
}

void MissionController::Transition(RobotMode next, std::string why) {
  mode_ = next;
  detail_ = std::move(why);
}

bool MissionController::TimeToGoHome(Time now, const Eigen::Vector2d& position) const {
  const double elapsed = ToSeconds(now) - ToSeconds(mission_start_);
  // Path length home is not known without planning; 1.5 x the straight line
  // is a fair guess in an office (checked again as the robot drives).
  const double home = 1.5 * (position - home_.translation()).norm();
  // The margin is at most a tenth of the mission, so that short missions explore at all.
  const double margin = std::min(options_.return_margin, 0.1 * ToSeconds(time_limit_));
  return elapsed + home / options_.return_speed + margin >= ToSeconds(time_limit_);
}

std::optional<std::string> MissionController::ReasonToGoHome(Time now,
                                                             const Eigen::Vector2d& position,
                                                             double state_of_charge) const {
  if (state_of_charge < options_.battery_return_soc) return "battery low";
  if (TimeToGoHome(now, position)) return "time nearly up";
  return std::nullopt;
}

Status MissionController::SetOperatorGoal(Time now, const Eigen::Vector2d& point) {
  if (!std::isfinite(point.x()) || !std::isfinite(point.y())) {
    return InvalidArgumentError("operator goal is not a finite point");
  }
  if (mode_ != RobotMode::kExploring) {
    return FailedPreconditionError("robot " + std::to_string(robot_) + " is " +
                                   std::string(RobotModeName(mode_)) +
                                   ": an operator goal is taken only while exploring");
  }
  MissionGoal goal;
  goal.point = point;
  goal.operator_goal = true;
  goal.since = now;
  goal.last_progress = now;
  goal_ = goal;
  retry_after_ = Time();
  detail_ = "operator goal " + PointText(point) + ": driving there";
  return Status::Ok();
}

void MissionController::OnOperatorGoalReached(Time now, const Eigen::Vector2d& position) {
  CARTO_CHECK(goal_.has_value() && goal_->operator_goal);
  ++goals_reached_;
  detail_ = "operator goal " + PointText(goal_->point) + " reached (" + PointText(position) +
            "); exploring again";
  goal_.reset();
  last_select_ = now - FromSeconds(options_.reselect_period);  // Allocate at once.
}

bool MissionController::SelectionDue(Time now) const {
  if (goal_ && goal_->operator_goal) return false;  // Until reached or given up.
  return !goal_ || ToSeconds(now) - ToSeconds(last_select_) >= options_.reselect_period;
}

GoalProgress MissionController::TrackGoal(Time now, const Eigen::Vector2d& position) {
  CARTO_CHECK(goal_.has_value());
  const double to_goal = (position - goal_->point).norm();
  if (goal_->operator_goal && to_goal < options_.home_tolerance) {
    OnOperatorGoalReached(now, position);
    return GoalProgress::kOperatorGoalReached;
  }
  if (goal_->home && to_goal < options_.home_tolerance) {
    Transition(RobotMode::kDone, goal_->parking_spot ? parking_note_ : "back at the start");
    goal_.reset();
    return GoalProgress::kHome;
  }
  if (to_goal < goal_->best_distance - options_.progress_distance) {
    goal_->best_distance = to_goal;
    goal_->last_progress = now;
  }
  if (ToSeconds(now) - ToSeconds(goal_->last_progress) > options_.progress_timeout) {
    return GoalProgress::kNoProgress;
  }
  return GoalProgress::kOnTheWay;
}

void MissionController::OnPathDistance(Time now, double metres) {
  if (!goal_ || !std::isfinite(metres) || metres < 0.0) return;
  if (metres < goal_->best_path - options_.progress_distance) {
    // The first report (best_path infinite) only sets the mark; the
    // straight-line test of TrackGoal goes on beside this one.
    if (std::isfinite(goal_->best_path)) goal_->last_progress = now;
    goal_->best_path = metres;
  }
}

std::optional<std::string> MissionController::ObserveMappedArea(int64_t known_cells,
                                                                double cell_area, Time now) {
  // Frontiers that no robot can resolve (pockets seen only through gaps, noise
  // at wall edges) would keep the fleet exploring forever: when the fleet's map
  // has not grown by growth_area for stale_timeout, what can be explored is.
  const double growth =
      std::max(options_.growth_area,
               options_.growth_fraction * static_cast<double>(known_cells) * cell_area);
  if (known_anchor_stamp_ == Time() ||
      static_cast<double>(known_cells - known_anchor_) * cell_area >= growth) {
    known_anchor_ = known_cells;
    known_anchor_stamp_ = now;
  } else if (ToSeconds(now) - ToSeconds(known_anchor_stamp_) >= options_.stale_timeout) {
    return "no new area mapped for " + std::to_string(static_cast<int>(options_.stale_timeout)) +
           " s";
  }
  return std::nullopt;
}

std::optional<std::string> MissionController::OnNoFrontier(Time now, const std::string& why) {
  frontiers_seen_ = 0;
  if (!no_frontier_since_) no_frontier_since_ = now;
  if (ToSeconds(now) - ToSeconds(*no_frontier_since_) >= options_.no_frontier_grace) {
    return "no frontier left";
  }
  detail_ = why;
  return std::nullopt;
}

bool MissionController::OnFrontier(Time now, const Eigen::Vector2d& target, int rank,
                                   int frontiers_seen) {
  no_frontier_since_.reset();
  frontiers_seen_ = frontiers_seen;
  if (goal_ && !goal_->home && (goal_->point - target).norm() < kSameGoal) return false;
  goal_ = MissionGoal{target, false, now, now, std::numeric_limits<double>::infinity()};
  detail_ = "frontier at (" + std::to_string(target.x()) + ", " + std::to_string(target.y()) +
            "), rank " + std::to_string(rank);
  return true;
}

void MissionController::GoHome(Time now, std::string why) {
  goal_ = MissionGoal{home_.translation(), true, now, now, std::numeric_limits<double>::infinity()};
  Transition(RobotMode::kReturning, std::move(why));
}

bool MissionController::Hold(Time now, double seconds, std::string why) {
  if (!goal_ || goal_->held + seconds > options_.max_hold) return false;
  goal_->held += seconds;
  goal_->hold_until = now + FromSeconds(seconds);
  // Standing still for peers is not a lack of progress.
  goal_->last_progress = std::max(goal_->last_progress, goal_->hold_until);
  hold_note_ = std::move(why);
  return true;
}

void MissionController::ParkInstead(Time now, const Eigen::Vector2d& spot, std::string why) {
  CARTO_CHECK(goal_.has_value() && goal_->home);
  goal_->point = spot;
  goal_->parking_spot = true;
  goal_->best_distance = std::numeric_limits<double>::infinity();
  goal_->best_path = std::numeric_limits<double>::infinity();
  goal_->last_progress = now;
  char text[96];
  std::snprintf(text, sizeof text, "parked at %s, %.2f m from its start: ", PointText(spot).c_str(),
                (spot - home_.translation()).norm());
  parking_note_ = text + why;
  detail_ = "parking at " + PointText(spot) + " instead of the start: " + why;
}

GiveUpOutcome MissionController::GiveUpGoal(Time now, const std::string& why) {
  if (!goal_) return GiveUpOutcome::kNoGoal;
  if (goal_->operator_goal) {
    // Not the fleet's frontier: no blacklist, no failure streak; explore again.
    ++goals_failed_;
    detail_ =
        "operator goal " + PointText(goal_->point) + " given up: " + why + "; exploring again";
    goal_.reset();
    retry_after_ = Time();
    return GiveUpOutcome::kRetryLater;
  }
  if (!goal_->home) blacklist_.Add(goal_->point, now);
  ++goals_failed_;
  ++consecutive_failures_;
  detail_ = why;
  const bool home = goal_->home;
  goal_.reset();
  if (consecutive_failures_ >= options_.max_failures) {
    const std::string summary =
        why + "; " + std::to_string(consecutive_failures_) + " goals failed in a row";
    if (home) {
      Transition(RobotMode::kStuck, summary);
      return GiveUpOutcome::kStuck;
    }
    // The frontiers left are out of reach (behind glass, too narrow, or the
    // robot keeps getting wedged on the way): what could be explored is.
    consecutive_failures_ = 0;
    GoHome(now, summary + ", going home");
    return GiveUpOutcome::kGoingHome;
  }
  // Try again once the map has had time to change (a robot in a doorway moves on).
  retry_after_ = now + FromSeconds(options_.replan_period);
  if (home) detail_ = why + "; will retry the way home";
  return GiveUpOutcome::kRetryLater;
}

void MissionController::OnFrontierReached(Time now, const Eigen::Vector2d& position) {
  CARTO_CHECK(goal_.has_value() && !goal_->home);
  ++goals_reached_;
  consecutive_failures_ = 0;
  // We stood on this frontier: if it is still a frontier it cannot be seen
  // from here, so do not pick it again for a while.
  if ((position - goal_->point).norm() < kArrivalBlacklist) blacklist_.Add(goal_->point, now);
  goal_.reset();
}

void MissionController::RebaseTime(Duration shift) {
  for (Time* t : {&mission_start_, &last_select_, &retry_after_, &known_anchor_stamp_}) {
    if (*t != Time()) *t += shift;
  }
  if (goal_) {
    goal_->since += shift;
    goal_->last_progress += shift;
    if (goal_->hold_until != Time()) goal_->hold_until += shift;
  }
  if (no_frontier_since_) *no_frontier_since_ += shift;
}

}  // namespace cartomatic::node
