#include "gcs_server/station/station_placement.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "shared/core/map_tiles.h"
#include "shared/core/text_format.h"

namespace cartomatic::gcs {

std::string_view PlacementStateName(PlacementState state) {
  switch (state) {
    case PlacementState::kPlacing:
      return "placing";
    case PlacementState::kPlaced:
      return "placed";
    case PlacementState::kRefused:
      return "refused";
  }
  return "invalid";
}

Status CheckPlacement(const PlacementRequest& request, const Grid2D<uint8_t>* floor_plan) {
  const Eigen::Vector2d& p = request.point;
  if (!std::isfinite(p.x())) return InvalidArgumentError("field 'x': must be a finite number");
  if (!std::isfinite(p.y())) return InvalidArgumentError("field 'y': must be a finite number");
  if (request.heading &&
      (!std::isfinite(*request.heading) || std::abs(*request.heading) > 2.0 * std::numbers::pi)) {
    return InvalidArgumentError("field 'theta': must be a finite number in -2π..2π rad");
  }
  if (floor_plan == nullptr) return Status::Ok();  // The launcher checks it on its own plan.
  const MapLimits& limits = floor_plan->limits();
  const std::string where = FormatPoint2(p);
  if (!limits.Contains(p)) {
    return InvalidArgumentError(
        "the start " + where + " is outside the floor plan (x " +
        FormatFixed2(limits.origin().x()) + ".." + FormatFixed2(limits.max().x()) + ", y " +
        FormatFixed2(limits.origin().y()) + ".." + FormatFixed2(limits.max().y()) + " m)");
  }
  const uint8_t cell = floor_plan->at(limits.WorldToCell(p));
  if (cell == kUnknownCell) {
    return InvalidArgumentError("the start " + where + " is in the floor plan's unknown space");
  }
  if (cell >= kPlacementWallPercent) {
    return InvalidArgumentError("the start " + where + " is in a wall");
  }
  return Status::Ok();
}

Result<PlacementInfo> StartPlacements::Begin(const PlacementRequest& request, Time now) {
  if (placing()) {
    return FailedPreconditionError("placement " + std::to_string(last_->id) +
                                   " is still under way; wait for its outcome");
  }
  const double seconds = std::max(0.0, ToSeconds(now.time_since_epoch()));
  next_id_ = std::max<uint32_t>(next_id_ + 1, static_cast<uint32_t>(std::min(seconds, 4.0e9)));
  PlacementInfo info;
  info.id = next_id_;
  info.request = request;
  info.requested = now;
  last_ = info;
  return info;
}

Result<PlacementInfo> StartPlacements::Answer(uint32_t id, bool placed, std::string message,
                                              std::vector<Pose2> starts, Time now) {
  if (!last_ || last_->id != id) {
    return NotFoundError("no placement " + std::to_string(id));
  }
  if (!placing()) {
    return FailedPreconditionError("placement " + std::to_string(id) + " is " +
                                   std::string(PlacementStateName(last_->state)) + " already");
  }
  last_->state = placed ? PlacementState::kPlaced : PlacementState::kRefused;
  last_->message = std::move(message);
  last_->starts = placed ? std::move(starts) : std::vector<Pose2>{};
  last_->answered = now;
  return *last_;
}

std::optional<PlacementInfo> StartPlacements::Expire(Time now) {
  if (!placing() || now - last_->requested < options_.answer_timeout) return std::nullopt;
  last_->state = PlacementState::kRefused;
  last_->message = "no launcher answered within " +
                   FormatFixed2(ToSeconds(options_.answer_timeout)) +
                   " s (is the fleet run by cartomatic mission --operator?)";
  last_->answered = now;
  return *last_;
}

}  // namespace cartomatic::gcs
