#include "gcs_server/app/station_backend.h"

#include "gcs_server/app/mission_exports.h"
#include "gcs_server/app/objects_export.h"
#include "shared/io/ros_map.h"

namespace cartomatic::gcs {
namespace {

class StationBackend final : public Backend {
 public:
  explicit StationBackend(GroundStation& station) : station_(station) {}

  FleetState Fleet() const override { return station_.Fleet(); }
  Result<std::vector<MissionInfo>> Missions() const override { return station_.Missions(); }
  Result<MissionInfo> Mission(int64_t id) const override { return station_.Mission(id); }
  Result<MissionInfo> StartMission(const StartMissionRequest& request,
                                   const std::string& who) override {
    return station_.StartMission(request, who);
  }
  Result<MissionInfo> AbortMission(int64_t id, const std::string& who) override {
    return station_.AbortMission(id, who);
  }
  Status StopRobot(int robot, const std::string& who) override {
    return station_.StopRobot(robot, who);
  }
  Result<Download> GetDownload(int64_t mission, std::string_view name) const override {
    Result<MissionFile> file = ExportMissionFile(station_, mission, name);
    if (!file.ok()) return file.status();
    return Download{std::move(file->media_type), std::move(file->filename), std::move(file->body)};
  }
  Result<std::vector<mapping::VersionedTile>> Tiles(int64_t mission,
                                                    std::optional<Time> until) const override {
    return station_.Tiles(mission, until);
  }
  Result<SubscriptionState> SubscriptionFor(std::optional<int64_t> mission,
                                            uint64_t tiles_since) const override {
    return station_.SubscriptionFor(mission, tiles_since);
  }
  void RecordSecurityEvent(const std::string& message) override {
    station_.RecordSecurityEvent(message);
  }
  // Issue 17 §6.
  Result<PlacementInfo> PlaceStart(const PlacementRequest& request,
                                   const std::string& who) override {
    return station_.PlaceStart(request, who);
  }
  Result<PlacementInfo> AnswerPlacement(uint32_t id, bool placed, std::string message,
                                        std::vector<Pose2> starts,
                                        const std::string& who) override {
    return station_.AnswerPlacement(id, placed, std::move(message), std::move(starts), who);
  }
  std::optional<PlacementInfo> Placement() const override { return station_.Placement(); }
  std::shared_ptr<const Grid2D<uint8_t>> FloorPlan() const override { return station_.FloorPlan(); }
  Result<Download> FloorPlanPng() const override {
    const std::shared_ptr<const Grid2D<uint8_t>>& plan = station_.FloorPlan();
    if (!plan) return Backend::FloorPlanPng();
    Result<std::string> png = io::EncodePng(*plan);
    if (!png.ok()) return png.status();
    return Download{"image/png", "floor_plan.png", std::move(png).value()};
  }
  // Issue 16 §4.
  Result<std::string> ObjectsPoll(int64_t mission, std::optional<uint64_t> since) const override {
    return gcs::ObjectsPoll(station_, mission, since);
  }

 private:
  GroundStation& station_;
};

}  // namespace

std::unique_ptr<Backend> NewStationBackend(GroundStation& station) {
  return std::make_unique<StationBackend>(station);
}

}  // namespace cartomatic::gcs
