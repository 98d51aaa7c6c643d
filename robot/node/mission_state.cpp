#include "robot/node/mission_state.h"

#include <array>
#include <utility>

namespace cartomatic::node {
namespace {

constexpr std::array<std::pair<MissionState, std::string_view>, 6> kNames = {{
    {MissionState::kIdle, "idle"},
    {MissionState::kExploring, "exploring"},
    {MissionState::kReturning, "returning"},
    {MissionState::kDone, "done"},
    {MissionState::kAborted, "aborted"},
    {MissionState::kStuck, "stuck"},
}};

}  // namespace

std::string_view MissionStateName(MissionState state) {
  for (const auto& [s, name] : kNames) {
    if (s == state) return name;
  }
  return "invalid";
}

std::optional<MissionState> MissionStateFromName(std::string_view name) {
  for (const auto& [s, n] : kNames) {
    if (n == name) return s;
  }
  return std::nullopt;
}

std::optional<MissionState> MissionStateFromWire(uint8_t value) {
  if (value >= kNames.size()) return std::nullopt;
  return static_cast<MissionState>(value);
}

}  // namespace cartomatic::node
