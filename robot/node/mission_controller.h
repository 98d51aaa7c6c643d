// The robot's mission state machine (paper §VII: explore, then return to the
// start area; docs/node.md "Mission state machine"):
//
//   idle --start--> exploring --(no frontier for no_frontier_grace | map stale
//        | time nearly up | battery low | return commanded)--> returning
//   returning --(within home_tolerance of the start, or of the place it parks
//                at instead when parked peers wall the start in)--> done
//   any --abort / stop_robot--> aborted
//   exploring --(max_failures goals given up in a row)--> returning
//   returning --(max_failures tries of the way home failed)--> stuck
//
// An operator goal (issue 19: a ROS 2 goal pose forwarded as a GoalCommand,
// docs/node.md "Operator goals") replaces the frontier goal while exploring:
// no allocation until the robot is within home_tolerance of it (reached) or
// gives it up; either way it explores again. It does not count towards
// max_failures nor blacklist anything.
//
// It decides, the node acts: the controller holds the mode, the goal and the
// rules; RobotNode runs the allocator and the planner, reports what they found,
// and plans whenever a call here sets a new goal.
#ifndef CARTOMATIC_ROBOT_NODE_MISSION_CONTROLLER_H_
#define CARTOMATIC_ROBOT_NODE_MISSION_CONTROLLER_H_

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "robot/exploration/frontier_blacklist.h"
#include "shared/core/fleet.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::node {

struct MissionControllerOptions {
  // Check or re-plan the path this often; after a failure, wait this (s).
  double replan_period = 2.0;
  // Issue 17: at the replan period keep the current path while it provably
  // holds (path_check.h) instead of planning afresh. Off: the kidnap test's
  // relocalisation failed with it on (docs/benchmarks.md "cpu8").
  bool keep_clear_path = false;
  double reselect_period = 6.0;      // Re-run the allocator this often even if not arrived (s).
  double progress_timeout = 12.0;    // No progress towards the goal for this long: give it up (s).
  double progress_distance = 0.25;   // Getting this much closer to the goal is progress (m).
  int max_failures = 6;              // Consecutive goals given up before the robot is stuck.
  double no_frontier_grace = 4.0;    // No frontier for this long before going home (s).
  double home_tolerance = 0.35;      // Back at the start within this distance (m).
  double battery_return_soc = 0.15;  // Go home below this state of charge.
  double return_speed = 0.25;        // Assumed mean speed home, for the time limit (m/s).
  double return_margin = 30.0;       // Leave for home this long before the time is up (s).
  double stale_timeout = 120.0;      // The fleet's map grew by less than the larger of growth_area
  double growth_area = 2.0;        // (m²) and growth_fraction of its known area for this long: go
  double growth_fraction = 0.005;  // home, whatever frontiers are left (edge noise keeps growing).
  // Issue 17 §4: how long in all a robot waits on one goal for peers that
  // stand in its way (Hold) before it gives the goal up (s).
  double max_hold = 30.0;
  Duration default_time_limit = std::chrono::minutes(30);  // Contest rule, if the command has none.
};

// Where the robot is going.
struct MissionGoal {
  Eigen::Vector2d point;  // Mission frame (m).
  bool home = false;      // The start, not a frontier.
  Time since{};           // When it was chosen.
  Time last_progress{};   // Last time the distance to it shrank by progress_distance.
  double best_distance = std::numeric_limits<double>::infinity();  // Straight line (m).
  bool operator_goal = false;  // An operator's (SetOperatorGoal), not a frontier.
  // The shortest distance along the planned way the node has reported
  // (OnPathDistance, m): shrinking by progress_distance is progress too.
  double best_path = std::numeric_limits<double>::infinity();
  double held = 0.0;  // Time held for peers standing in the way (Hold, s)...
  Time hold_until{};  // ...and until when the robot stands still now.
  // A home goal moved off the start (ParkInstead): where the robot parks.
  bool parking_spot = false;
};

// What giving up a goal led to.
enum class GiveUpOutcome {
  kNoGoal,      // There was none: nothing changed.
  kRetryLater,  // No goal until retry_after (the map changes, a robot in a doorway moves on).
  kGoingHome,   // max_failures frontiers in a row: a new home goal, plan to it.
  kStuck,       // max_failures tries of the way home: the mission is over for this robot.
};

// How the robot is doing on its goal.
enum class GoalProgress {
  kOnTheWay,             // Keep following the path.
  kHome,                 // Within home_tolerance of the start: done.
  kNoProgress,           // No progress_distance closer for progress_timeout: give the goal up.
  kOperatorGoalReached,  // Within home_tolerance of an operator goal: exploring again.
};

// Pure bookkeeping: time and positions are passed in. Not thread-safe; owned by
// the node's thread.
class MissionController {
 public:
  // `home` is the robot's start pose in the mission frame.
  // REQUIRES: the periods, home_tolerance, return_speed and default_time_limit
  // positive, max_failures >= 1 (ValidateRobotNodeOptions).
  MissionController(int robot, const Pose2& home, const MissionControllerOptions& options,
                    const exploration::FrontierBlacklistOptions& blacklist = {});

  // --- commands (for this robot or every robot; others are ignored) ---
  // Start: exploring, with the command's time limit or default_time_limit;
  // FailedPrecondition while exploring or returning, InvalidArgument for a
  // time limit that is not positive. Abort and stop_robot: aborted, from any
  // mode. Return home: returning, with a home goal to plan to; FailedPrecondition
  // unless exploring.
  Status OnCommand(const MissionCommand& command, Time now);

  // An operator goal: the robot drives to `point` (mission frame) instead of
  // its frontier. FailedPrecondition unless exploring; InvalidArgument for a
  // point that is not finite. The node plans to it at once (RobotNode::OnGoal).
  Status SetOperatorGoal(Time now, const Eigen::Vector2d& point);
  // At an operator goal (the follower arrived, or TrackGoal found it within
  // home_tolerance): counted as reached, no goal, exploring again.
  // REQUIRES: goal() and goal()->operator_goal.
  void OnOperatorGoalReached(Time now, const Eigen::Vector2d& position);

  // --- every control step ---
  // Exploring or returning: the robot drives.
  bool on_mission() const {
    return mode_ == RobotMode::kExploring || mode_ == RobotMode::kReturning;
  }
  // No goal since one was given up, and not yet time to choose the next.
  bool Waiting(Time now) const { return !goal_ && now < retry_after_; }
  // Held (Hold): keep the goal and stand still until then.
  bool Held(Time now) const { return goal_.has_value() && now < goal_->hold_until; }
  // Why the robot is held (the last Hold's `why`); the detail stays the
  // mode's reason (a transition's event keeps it), the node adds this to it
  // while Held.
  const std::string& hold_note() const { return hold_note_; }
  // While exploring: why to leave for home now ("battery low", "time nearly
  // up": elapsed + 1.5 x the straight line home / return_speed + the margin
  // reach the time limit), or nullopt.
  std::optional<std::string> ReasonToGoHome(Time now, const Eigen::Vector2d& position,
                                            double state_of_charge) const;
  // Time to run the allocator: no goal, or reselect_period since the last run.
  bool SelectionDue(Time now) const;
  // Tracks progress towards the goal from `position`; kHome also ends the
  // mission (done). REQUIRES: goal().
  GoalProgress TrackGoal(Time now, const Eigen::Vector2d& position);
  // The node planned: the goal is `metres` away along the way it found.
  // Progress is the straight-line distance or this one shrinking by
  // progress_distance: in a large building the way to a goal can lead away
  // from it for longer than progress_timeout (a wing's corridor), which is
  // no reason to give the goal up. No-op without a goal or for a non-finite
  // or negative distance.
  void OnPathDistance(Time now, double metres);

  // --- what the allocator found ---
  // The allocator runs now (selection_due counts from here).
  void MarkSelection(Time now) { last_select_ = now; }
  // The fleet's merged map knows `known_cells` cells of `cell_area` m². Why to
  // go home when it has not grown enough for stale_timeout, or nullopt.
  std::optional<std::string> ObserveMappedArea(int64_t known_cells, double cell_area, Time now);
  // No frontier to go to (`why`: the allocator's message). Why to go home once
  // there has been none for no_frontier_grace, or nullopt.
  std::optional<std::string> OnNoFrontier(Time now, const std::string& why);
  // The allocator's choice among `frontiers_seen`. True when it is a new goal
  // (plan to it); false when it is the current one.
  bool OnFrontier(Time now, const Eigen::Vector2d& target, int rank, int frontiers_seen);

  // --- what became of the goal ---
  // Heads home (returning) with a new home goal: plan to it.
  void GoHome(Time now, std::string why);
  // Issue 17 §4: no way to the goal while peers stand in it (a fleet leaving
  // its start block, two robots meeting head-on): keep the goal, stand still
  // for `seconds` and plan again, without counting a failure or a lack of
  // progress. False (nothing held) without a goal or once the goal has been
  // held for max_hold in all: then the node gives it up as usual. `why` is
  // hold_note(), not the detail.
  bool Hold(Time now, double seconds, std::string why);
  // Issue 17 §4: the start is walled in by parked peers: the home goal moves
  // to `spot` (the nearest free place of the start area); at it the robot is
  // done, with `why` in its detail. REQUIRES: goal() and goal()->home.
  void ParkInstead(Time now, const Eigen::Vector2d& spot, std::string why);
  // Gives up the goal (planning failed, no progress); a frontier is blacklisted.
  GiveUpOutcome GiveUpGoal(Time now, const std::string& why);
  // Arrived at the frontier goal, standing at `position`: if it is still a
  // frontier it cannot be seen from here, so it is blacklisted too.
  // REQUIRES: goal() and not goal()->home.
  void OnFrontierReached(Time now, const Eigen::Vector2d& position);
  // The robot cannot go on (a fault of its own, e.g. lost for too long):
  // failed, with `why` as the detail. No-op in a final mode.
  void Fail(std::string why);
  // Replaces the detail (why the robot does what it does) without a transition.
  void Note(std::string detail) { detail_ = std::move(detail); }

  // Moves every deadline by `shift` (the own clock restarted).
  void RebaseTime(Duration shift);

  RobotMode mode() const { return mode_; }
  const Pose2& home() const { return home_; }
  const std::string& detail() const { return detail_; }
  const std::optional<MissionGoal>& goal() const { return goal_; }
  const exploration::FrontierBlacklist& blacklist() const { return blacklist_; }
  int frontiers_seen() const { return frontiers_seen_; }  // At the last allocation.
  int goals_reached() const { return goals_reached_; }
  int goals_failed() const { return goals_failed_; }

 private:
  void Transition(RobotMode next, std::string why);
  bool TimeToGoHome(Time now, const Eigen::Vector2d& position) const;

  int robot_;
  Pose2 home_;
  MissionControllerOptions options_;
  exploration::FrontierBlacklist blacklist_;
  RobotMode mode_ = RobotMode::kIdle;
  std::string detail_ = "waiting for a start command";
  Time mission_start_{};
  Duration time_limit_{};
  std::optional<MissionGoal> goal_;
  Time last_select_{};
  std::optional<Time> no_frontier_since_;
  Time retry_after_{};        // After a failed goal, no new one before this.
  std::string parking_note_;  // Why the robot parks off its start (ParkInstead).
  std::string hold_note_;     // Why it is held (Hold).
  int consecutive_failures_ = 0;
  int goals_reached_ = 0;
  int goals_failed_ = 0;
  int frontiers_seen_ = 0;
  int64_t known_anchor_ = 0;   // Known cells of the fleet's map when it last grew...
  Time known_anchor_stamp_{};  // ...and when.
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_MISSION_CONTROLLER_H_
