#include "shared/core/fleet.h"

#include <array>

#include "shared/core/enum_names.h"

namespace cartomatic {
namespace {

constexpr std::array<std::string_view, kRobotModeCount> kModeNames = {
    "idle", "exploring", "returning", "done", "aborted", "stuck", "failed"};

constexpr std::array<std::string_view, kMissionCommandKindCount> kCommandNames = {
    "start", "abort", "stop_robot", "return_home", "place"};

constexpr std::array<std::string_view, kLocalisationStateCount> kLocalisationNames = {
    "ok", "degraded", "lost"};

constexpr std::array<std::string_view, kCalibrationStateCount> kCalibrationNames = {
    "none", "running", "ok", "refused"};

constexpr std::array<std::string_view, 5> kEndNames = {"all_finished", "time_limit", "aborted",
                                                       "interrupted", "server_restart"};
static_assert(static_cast<size_t>(MissionEnd::kServerRestart) + 1 == kEndNames.size());

}  // namespace

std::string_view RobotModeName(RobotMode mode) { return EnumName(kModeNames, mode); }

std::optional<RobotMode> RobotModeFromName(std::string_view name) {
  return EnumFromName<RobotMode>(kModeNames, name);
}

std::optional<RobotMode> RobotModeFromWire(uint8_t value) {
  if (value >= kRobotModeCount) return std::nullopt;
  return static_cast<RobotMode>(value);
}

std::string_view LocalisationStateName(LocalisationState state) {
  return EnumName(kLocalisationNames, state);
}

std::optional<LocalisationState> LocalisationStateFromName(std::string_view name) {
  return EnumFromName<LocalisationState>(kLocalisationNames, name);
}

std::optional<LocalisationState> LocalisationStateFromWire(uint8_t value) {
  if (value >= kLocalisationStateCount) return std::nullopt;
  return static_cast<LocalisationState>(value);
}

std::string_view CalibrationStateName(CalibrationState state) {
  return EnumName(kCalibrationNames, state);
}

std::optional<CalibrationState> CalibrationStateFromWire(uint8_t value) {
  if (value >= kCalibrationStateCount) return std::nullopt;
  return static_cast<CalibrationState>(value);
}

std::string_view MissionCommandKindName(MissionCommandKind kind) {
  return EnumName(kCommandNames, kind);
}

std::optional<MissionCommandKind> MissionCommandKindFromWire(uint8_t value) {
  if (value >= kMissionCommandKindCount) return std::nullopt;
  return static_cast<MissionCommandKind>(value);
}

std::string_view MissionEndName(MissionEnd end) { return EnumName(kEndNames, end); }

std::optional<MissionEnd> MissionEndFromName(std::string_view name) {
  return EnumFromName<MissionEnd>(kEndNames, name);
}

}  // namespace cartomatic
