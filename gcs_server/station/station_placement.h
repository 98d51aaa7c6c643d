// Issue 17 §6, the dashboard's start dialog at the station: an operator's
// start area (a pose typed in, or a point picked on the floor plan, with a
// heading dragged) is checked here against the floor plan, sent to the fleet
// as a MissionCommand kPlace, and answered by the launcher that runs the
// fleet (`cartomatic mission`: it computes World::StartArea there and
// restarts the simulator and the nodes; robot/apps/mission_runner_place.cpp).
// The station shows the placement's state in the fleet state (docs/api.md
// "Placement").
#ifndef CARTOMATIC_GCS_SERVER_STATION_STATION_PLACEMENT_H_
#define CARTOMATIC_GCS_SERVER_STATION_STATION_PLACEMENT_H_

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/grid2d.h"
#include "shared/core/pose2.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::gcs {

// What the operator asks for (POST /api/v1/placement).
struct PlacementRequest {
  Eigen::Vector2d point{0.0, 0.0};  // The start area's centre, mission frame (m).
  std::optional<double> heading;    // The robots' heading (rad); none = the layout's own.
};

enum class PlacementState : uint8_t {
  kPlacing,  // Sent; the launcher is moving the robots.
  kPlaced,   // The robots are idle at the new starts.
  kRefused,  // Not placed: the launcher's reason, or no launcher answered.
};
std::string_view PlacementStateName(PlacementState state);  // "placing", "placed", "refused".

// One placement and what became of it.
struct PlacementInfo {
  uint32_t id = 0;  // The MissionCommand's place_id.
  PlacementState state = PlacementState::kPlacing;
  PlacementRequest request;
  std::string message;        // Why not, or the launcher's summary.
  std::vector<Pose2> starts;  // kPlaced: one per robot.
  Time requested{};           // Station clock.
  std::optional<Time> answered;
};

// A floor-plan cell at or above this occupancy percent is a wall (the
// simulator's robot/sim/world.h kWallOccupancy, ROS map_server's 0.65).
inline constexpr uint8_t kPlacementWallPercent = 65;

// kInvalidArgument naming the field and why: a coordinate or heading that is
// not finite, a heading beyond ±2π; with a floor plan (may be null) a point
// outside it, in a wall or in its unknown space.
Status CheckPlacement(const PlacementRequest& request, const Grid2D<uint8_t>* floor_plan);

struct StartPlacementsOptions {
  // Station clock: a placement the launcher has not answered by then is
  // refused ("no launcher answered"): a fleet not run by `cartomatic mission`.
  Duration answer_timeout = std::chrono::seconds(180);
};

// The station's placements: one at a time, the last one kept for the fleet
// state. Not thread-safe: guarded by the GroundStation's mutex.
class StartPlacements {
 public:
  explicit StartPlacements(const StartPlacementsOptions& options = {}) : options_(options) {}

  // A new placement (kPlacing). Ids never repeat, across station restarts
  // too: the first is the station clock's seconds. REQUIRES the request was
  // checked (CheckPlacement). kFailedPrecondition while one is placing.
  Result<PlacementInfo> Begin(const PlacementRequest& request, Time now);
  // The launcher's answer to placement `id`. kNotFound: no such placement;
  // kFailedPrecondition: it is not placing any more (answered, or expired).
  Result<PlacementInfo> Answer(uint32_t id, bool placed, std::string message,
                               std::vector<Pose2> starts, Time now);
  // A placement unanswered for answer_timeout is refused; returned once.
  std::optional<PlacementInfo> Expire(Time now);

  bool placing() const { return last_ && last_->state == PlacementState::kPlacing; }
  const std::optional<PlacementInfo>& last() const { return last_; }

 private:
  StartPlacementsOptions options_;
  uint32_t next_id_ = 0;
  std::optional<PlacementInfo> last_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_STATION_PLACEMENT_H_
