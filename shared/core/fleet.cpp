#include "shared/core/fleet.h"

#include <array>
#include <utility>

namespace cartomatic {
namespace {

constexpr std::array<std::string_view, kRobotModeCount> kModeNames = {
    "idle", "exploring", "returning", "done", "aborted", "stuck", "failed"};

constexpr std::array<std::string_view, kMissionCommandKindCount> kCommandNames = {
    "start", "abort", "stop_robot", "return_home"};

constexpr std::array<std::pair<MissionEnd, std::string_view>, 5> kEndNames = {{
    {MissionEnd::kAllFinished, "all_finished"},
    {MissionEnd::kTimeLimit, "time_limit"},
    {MissionEnd::kAborted, "aborted"},
    {MissionEnd::kInterrupted, "interrupted"},
    {MissionEnd::kServerRestart, "server_restart"},
}};

}  // namespace

std::string_view RobotModeName(RobotMode mode) {
  const auto k = static_cast<size_t>(mode);
  return k < kModeNames.size() ? kModeNames[k] : "invalid";
}

std::optional<RobotMode> RobotModeFromName(std::string_view name) {
  for (size_t k = 0; k < kModeNames.size(); ++k) {
    if (kModeNames[k] == name) return static_cast<RobotMode>(k);
  }
  return std::nullopt;
}

std::optional<RobotMode> RobotModeFromWire(uint8_t value) {
  if (value >= kRobotModeCount) return std::nullopt;
  return static_cast<RobotMode>(value);
}

std::string_view MissionCommandKindName(MissionCommandKind kind) {
  const auto k = static_cast<size_t>(kind);
  return k < kCommandNames.size() ? kCommandNames[k] : "invalid";
}

std::optional<MissionCommandKind> MissionCommandKindFromWire(uint8_t value) {
  if (value >= kMissionCommandKindCount) return std::nullopt;
  return static_cast<MissionCommandKind>(value);
}

std::string_view MissionEndName(MissionEnd end) {
  for (const auto& [e, name] : kEndNames) {
    if (e == end) return name;
  }
  return "invalid";
}

std::optional<MissionEnd> MissionEndFromName(std::string_view name) {
  for (const auto& [e, n] : kEndNames) {
    if (n == name) return e;
  }
  return std::nullopt;
}

}  // namespace cartomatic
