// The robot's mission state machine (paper §VII: robots explore until nothing is
// left to explore or time is nearly up, then return to the start area).
//
//   idle --start--> exploring --(no frontier left | time nearly up | battery low)--> returning
//   returning --(at the start)--> done
//   any --abort--> aborted            exploring/returning --(keeps failing)--> stuck
#ifndef CARTOMATIC_ROBOT_NODE_MISSION_STATE_H_
#define CARTOMATIC_ROBOT_NODE_MISSION_STATE_H_

#include <cstdint>
#include <optional>
#include <string_view>

namespace cartomatic::node {

// Values are the wire values of RobotState.state (docs/protocol.md): append only.
enum class MissionState : uint8_t {
  kIdle = 0,       // Waiting for a start command; tracks stopped.
  kExploring = 1,  // Driving to frontiers chosen by the allocator.
  kReturning = 2,  // Driving back to its start pose.
  kDone = 3,       // Back at the start (or nothing to do); tracks stopped.
  kAborted = 4,    // Stopped by an operator command; tracks stopped.
  kStuck = 5,      // Could not make progress after repeated replanning; tracks stopped.
};

std::string_view MissionStateName(MissionState state);
std::optional<MissionState> MissionStateFromName(std::string_view name);
std::optional<MissionState> MissionStateFromWire(uint8_t value);

// True for the states in which the robot no longer moves on its own.
inline bool IsFinal(MissionState s) {
  return s == MissionState::kDone || s == MissionState::kAborted || s == MissionState::kStuck;
}

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_MISSION_STATE_H_
