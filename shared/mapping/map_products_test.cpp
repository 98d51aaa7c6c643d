#include "shared/mapping/map_products.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "shared/core/map_tiles.h"

namespace cartomatic::mapping {
namespace {

using nlohmann::json;

// Two 3 x 3 m rooms side by side, a 0.9 m door in the wall between them.
Grid2D<uint8_t> TwoRooms() {
  constexpr double kRes = 0.05;
  Grid2D<uint8_t> g(MapLimits(kRes, Eigen::Vector2d::Zero(), 140, 80), kUnknownCell);
  for (int j = 0; j < g.height(); ++j) {
    for (int i = 0; i < g.width(); ++i) {
      const Eigen::Vector2d c = g.limits().CellCenter(CellIndex(i, j));
      const bool inside = c.x() > 0.3 && c.x() < 6.7 && c.y() > 0.3 && c.y() < 3.7;
      const bool wall = c.x() > 3.4 && c.x() < 3.6 && !(c.y() > 1.5 && c.y() < 2.4);
      const bool rim = c.x() > 0.1 && c.x() < 6.9 && c.y() > 0.1 && c.y() < 3.9;
      if (inside && !wall) {
        g.at(i, j) = 0;
      } else if (rim) {
        g.at(i, j) = 100;
      }
    }
  }
  return g;
}

TEST(MapProductsTest, WallsAreAFeatureCollectionInTheMissionFrame) {
  const Grid2D<uint8_t> map = TwoRooms();
  const Result<WallsResult> walls = ExtractWalls(map, {});
  ASSERT_TRUE(walls.ok());
  ASSERT_GE(walls->walls.size(), 8u);
  const json j = json::parse(WallsGeoJson(*walls));
  EXPECT_EQ(j["type"], "FeatureCollection");
  EXPECT_EQ(j["frame"], kWallsFrame);
  ASSERT_EQ(j["features"].size(), walls->walls.size());
  for (size_t k = 0; k < walls->walls.size(); ++k) {
    const json& f = j["features"][k];
    const Wall& w = walls->walls[k];
    EXPECT_EQ(f["type"], "Feature");
    EXPECT_EQ(f["geometry"]["type"], "LineString");
    ASSERT_EQ(f["geometry"]["coordinates"].size(), 2u);
    EXPECT_NEAR(f["geometry"]["coordinates"][0][0].get<double>(), w.a.x(), 1e-3);
    EXPECT_NEAR(f["geometry"]["coordinates"][1][1].get<double>(), w.b.y(), 1e-3);
    EXPECT_NEAR(f["properties"]["length_m"].get<double>(), w.length(), 1e-3);
    EXPECT_EQ(f["properties"]["type"], "unknown") << "the map alone types nothing";
    EXPECT_EQ(f["properties"]["id"], w.id);
  }
}

TEST(MapProductsTest, TopologyHasTheRoomsTheDoorAndTheEdge) {
  const Result<Topology> t = ComputeTopology(TwoRooms());
  ASSERT_TRUE(t.ok());
  const json j = json::parse(TopologyJson(*t, 7, true));
  EXPECT_EQ(j["version"], 7);
  EXPECT_EQ(j["final"], true);
  ASSERT_EQ(j["spaces"].size(), 2u);
  ASSERT_EQ(j["doors"].size(), 1u);
  ASSERT_EQ(j["edges"].size(), 1u);
  EXPECT_NEAR(j["doors"][0]["width_m"].get<double>(), 0.9, 0.1);
  EXPECT_NEAR(j["doors"][0]["position"][0].get<double>(), 3.5, 0.15);
  for (const json& s : j["spaces"]) {
    EXPECT_NEAR(s["area_m2"].get<double>(), 3.1 * 3.4, 1.0);
    EXPECT_GE(s["polygon"].size(), 4u);
    EXPECT_EQ(s["doors"], json::array({j["doors"][0]["id"]}));
  }
}

}  // namespace
}  // namespace cartomatic::mapping
