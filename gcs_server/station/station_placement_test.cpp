// Issue 17 §6: the start dialog's placements — checked against the floor
// plan, numbered, sent as a MissionCommand kPlace, answered or expired — and
// the station's rules around them (none while a mission runs, no start while
// one is under way).
#include "gcs_server/station/station_placement.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/testing/robot_state.h"
#include "gcs_server/storage/mission_store.h"
#include "shared/core/map_tiles.h"
#include "shared/testing/matchers.h"

namespace cartomatic::gcs {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

Time T(double seconds) { return TimeFromSeconds(seconds); }

// A 4 m x 3 m room at 0.05 m (origin (-1, -1)): walls on its border, a
// pillar around (1, 1), unknown space in the top-right corner cell block.
std::shared_ptr<const Grid2D<uint8_t>> Room() {
  const MapLimits limits = MapLimits(0.05, Eigen::Vector2d(-1.0, -1.0), 80, 60);
  auto grid = std::make_shared<Grid2D<uint8_t>>(limits, 0);
  for (int i = 0; i < 80; ++i) {
    for (int j = 0; j < 60; ++j) {
      const bool border = i == 0 || j == 0 || i == 79 || j == 59;
      const bool pillar = std::abs(i - 40) <= 2 && std::abs(j - 40) <= 2;  // Around (1, 1).
      if (border || pillar) grid->at(CellIndex(i, j)) = 100;
      if (i >= 70 && j >= 50 && !border) grid->at(CellIndex(i, j)) = kUnknownCell;
    }
  }
  return grid;
}

PlacementRequest At(double x, double y, std::optional<double> heading = std::nullopt) {
  PlacementRequest r;
  r.point = Eigen::Vector2d(x, y);
  r.heading = heading;
  return r;
}

TEST(CheckPlacementTest, RefusesWhatNoLauncherCouldPlace) {
  const auto room = Room();
  EXPECT_THAT(CheckPlacement(At(0.5, 0.5, 1.0), room.get()), IsOk());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(CheckPlacement(At(nan, 0.5), room.get()),
              StatusIs(StatusCode::kInvalidArgument, "field 'x': must be a finite number"));
  EXPECT_THAT(CheckPlacement(At(0.5, std::numeric_limits<double>::infinity()), room.get()),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("field 'y'")));
  EXPECT_THAT(CheckPlacement(At(0.5, 0.5, 7.0), room.get()),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("field 'theta'")));
  EXPECT_THAT(CheckPlacement(At(9.0, 0.5), room.get()),
              StatusIs(StatusCode::kInvalidArgument,
                       "the start (9.00, 0.50) is outside the floor plan (x -1.00..3.00, y "
                       "-1.00..2.00 m)"));
  EXPECT_THAT(CheckPlacement(At(1.0, 1.0), room.get()),
              StatusIs(StatusCode::kInvalidArgument, "the start (1.00, 1.00) is in a wall"));
  EXPECT_THAT(CheckPlacement(At(2.7, 1.7), room.get()),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("unknown space")));
  // Without a floor plan only the numbers are checked (the launcher checks its own).
  EXPECT_THAT(CheckPlacement(At(9.0, 0.5), nullptr), IsOk());
  EXPECT_THAT(CheckPlacement(At(nan, 0.5), nullptr),
              StatusIs(StatusCode::kInvalidArgument, ::testing::_));
}

TEST(StartPlacementsTest, OneAtATimeAnsweredOnceIdsNeverRepeat) {
  StartPlacements placements(StartPlacementsOptions{std::chrono::seconds(30)});
  const auto first = placements.Begin(At(0.5, 0.5), T(1.77e9));
  ASSERT_THAT(first, IsOk());
  EXPECT_EQ(first->id, 1770000000u);  // The station clock's seconds: a restart cannot repeat one.
  EXPECT_THAT(placements.Begin(At(0.6, 0.5), T(1.77e9 + 1)),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("still under way")));
  EXPECT_THAT(placements.Answer(first->id + 1, true, "", {}, T(1.77e9 + 2)),
              StatusIs(StatusCode::kNotFound, ::testing::_));
  const auto placed = placements.Answer(first->id, true, "2 robots ready",
                                        {Pose2(0.5, 0.2, 0), Pose2(0.5, 0.8, 0)}, T(1.77e9 + 2));
  ASSERT_THAT(placed, IsOk());
  EXPECT_EQ(placed->state, PlacementState::kPlaced);
  EXPECT_EQ(placed->starts.size(), 2u);
  EXPECT_THAT(placements.Answer(first->id, false, "late", {}, T(1.77e9 + 3)),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("placed already")));

  // The next one in the same second still gets a new id; unanswered, it expires.
  const auto second = placements.Begin(At(0.6, 0.5), T(1.77e9 + 0.5));
  ASSERT_THAT(second, IsOk());
  EXPECT_EQ(second->id, first->id + 1);
  EXPECT_FALSE(placements.Expire(T(1.77e9 + 30)).has_value());
  const auto expired = placements.Expire(T(1.77e9 + 31));
  ASSERT_TRUE(expired.has_value());
  EXPECT_EQ(expired->state, PlacementState::kRefused);
  EXPECT_THAT(expired->message, HasSubstr("no launcher answered within 30.00 s"));
  EXPECT_FALSE(placements.Expire(T(1.77e9 + 40)).has_value());  // Once.
  EXPECT_FALSE(placements.placing());
}

class StationPlacementTest : public ::testing::Test {
 protected:
  StationPlacementTest()
      : station_(
            NewMemoryMissionStore(),
            [this](const MissionCommand& c) {
              commands_.push_back(c);
              return Status::Ok();
            },
            &clock_, Options()) {}
  static GroundStationOptions Options() {
    GroundStationOptions o;
    o.floor_plan = Room();
    o.placement.answer_timeout = std::chrono::seconds(60);
    return o;
  }

  ManualClock clock_{T(1.77e9)};
  std::vector<MissionCommand> commands_;
  GroundStation station_;
};

TEST_F(StationPlacementTest, SendsAPlaceCommandAndShowsTheOutcomeInTheFleetState) {
  station_.OnRobotState(testing::RobotState(0, "idle", 0.0, 0.5));
  const auto placement = station_.PlaceStart(At(0.5, 0.5, 1.5), "session 1");
  ASSERT_THAT(placement, IsOk());
  ASSERT_EQ(commands_.size(), 1u);
  const MissionCommand& c = commands_.back();
  EXPECT_EQ(c.kind, MissionCommandKind::kPlace);
  EXPECT_EQ(c.mission_id, 0u);
  ASSERT_TRUE(c.place.has_value());
  EXPECT_EQ(c.place->id, placement->id);
  EXPECT_EQ(c.place->point, Eigen::Vector2d(0.5, 0.5));
  EXPECT_EQ(c.place->heading, 1.5);
  ASSERT_TRUE(station_.Fleet().placement.has_value());
  EXPECT_EQ(station_.Fleet().placement->state, PlacementState::kPlacing);

  // No start while the robots restart; a bad point never reaches the fleet.
  EXPECT_THAT(station_.StartMission({}, "session 1"),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("being placed")));
  EXPECT_THAT(station_.PlaceStart(At(1.0, 1.0), "session 1"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("in a wall")));
  EXPECT_EQ(commands_.size(), 1u);

  ASSERT_THAT(station_.AnswerPlacement(placement->id, true, "1 robots ready at (0.50, 0.50)",
                                       {Pose2(0.5, 0.5, 1.5)}, "bearer"),
              IsOk());
  const FleetState fleet = station_.Fleet();
  ASSERT_TRUE(fleet.placement.has_value());
  EXPECT_EQ(fleet.placement->state, PlacementState::kPlaced);
  ASSERT_EQ(fleet.placement->starts.size(), 1u);
  EXPECT_THAT(station_.StartMission({}, "session 1"), IsOk());
  // A placement is refused while the mission runs.
  EXPECT_THAT(station_.PlaceStart(At(0.5, 0.5), "session 1"),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("is running")));
}

TEST_F(StationPlacementTest, AnUnansweredPlacementIsRefusedOnTheTimer) {
  const auto placement = station_.PlaceStart(At(0.5, 0.5), "session 1");
  ASSERT_THAT(placement, IsOk());
  clock_.Advance(std::chrono::seconds(61));
  station_.Tick();
  const FleetState fleet = station_.Fleet();
  ASSERT_TRUE(fleet.placement.has_value());
  EXPECT_EQ(fleet.placement->state, PlacementState::kRefused);
  EXPECT_THAT(fleet.placement->message, HasSubstr("no launcher answered"));
  EXPECT_THAT(station_.AnswerPlacement(placement->id, true, "", {}, "bearer"),
              StatusIs(StatusCode::kFailedPrecondition, ::testing::_));
}

}  // namespace
}  // namespace cartomatic::gcs
