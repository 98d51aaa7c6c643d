#include "robot/sim/world3d.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "robot/sim/building_generator.h"
#include "robot/sim/test_worlds.h"
#include "robot/sim/world3d_catalogue.h"
#include "shared/core/objects.h"
#include "shared/testing/matchers.h"

namespace cartomatic::sim {
namespace {

using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

// 6 x 4 m inside, 0.1 m cells, a wall at x = 3 m with a 1 m door at y 1.5..2.5.
Grid2D<uint8_t> TwoRooms() {
  Grid2D<uint8_t> g = testing::BoxRoom(6.0, 4.0, 0.1);
  for (int j = 0; j < g.height(); ++j) g.at(31, j) = 100;
  for (int j = 16; j < 26; ++j) g.at(31, j) = 0;
  return g;
}

World3D Make(const World& world, World3DDescription d) {
  auto w = World3D::Create(world, std::move(d));
  CARTO_CHECK(w.ok());
  return std::move(w).value();
}

TEST(World3DTest, CatalogueClassesAreTheSharedObjectVocabulary) {
  // The robots' classifier and the station name classes by
  // kObjectClassNames (shared/core/objects.h); the catalogue must agree.
  const auto& catalogue = ObjectCatalogue();
  ASSERT_EQ(static_cast<int>(catalogue.size()), kNumObjectClasses);
  for (const ObjectClass& c : catalogue) {
    EXPECT_GE(ObjectClassIndex(c.name), 0) << c.name;
  }
}

TEST(World3DTest, BoxRoomHasFourMergedFacesAndItsWallArea) {
  const World world(testing::BoxRoom(6.0, 4.0, 0.1));
  const World3D w3 = Make(world, DefaultDescription(world));
  ASSERT_EQ(w3.faces().size(), 4u);
  EXPECT_NEAR(w3.WallAreaBelow(2.0), 2.0 * 2.0 * (6.0 + 4.0), 1e-9);
  EXPECT_NEAR(w3.WallAreaBelow(10.0), 2.5 * 2.0 * (6.0 + 4.0), 1e-9);
  for (const WallFace& f : w3.faces()) {
    // Normals point into the room: the face's centre plus a bit of normal is free.
    const Eigen::Vector2d inside = 0.5 * (f.a + f.b) + 0.05 * f.normal;
    EXPECT_FALSE(world.IsWall(inside));
    const Eigen::Vector2d d = (f.b - f.a).normalized();
    EXPECT_NEAR(Eigen::Vector2d(-d.y(), d.x()).dot(f.normal), 1.0, 1e-12);
  }
}

TEST(World3DTest, DoorOpeningStaysOpen) {
  const World world(TwoRooms());
  const World3D w3 = Make(world, DefaultDescription(world));
  // Through the door at 1 m height: reaches the far wall of the second room.
  const SurfaceHit through = w3.CastExact({1.0, 2.1, 1.0}, {1.0, 0.0, 0.0}, 100.0);
  EXPECT_EQ(through.kind, SurfaceKind::kWall);
  EXPECT_NEAR(through.point.x(), 6.1, 1e-9);
  // Beside the door the dividing wall stops it.
  const SurfaceHit blocked = w3.CastExact({1.0, 0.5, 1.0}, {1.0, 0.0, 0.0}, 100.0);
  EXPECT_NEAR(blocked.point.x(), 3.1, 1e-9);
  // Above the wall top there is nothing.
  EXPECT_EQ(w3.CastExact({1.0, 0.5, 1.0}, {1.0, 0.0, 1.0}, 100.0).kind, SurfaceKind::kNone);
}

TEST(World3DTest, DistanceToSurfaceIsExact) {
  const World world(testing::BoxRoom(6.0, 4.0, 0.1));
  World3DDescription d = DefaultDescription(world);
  d.objects.push_back(MakeObject(*FindObjectClass("ball"), {3.0, 2.0}, 0.0));
  d.objects.push_back(MakeObject(*FindObjectClass("table"), {1.5, 2.0}, 0.3));
  const World3D w3 = Make(world, std::move(d));
  EXPECT_NEAR(w3.DistanceToSurface({0.4, 1.0, 1.0}), 0.3, 1e-12);         // Wall at x = 0.1.
  EXPECT_NEAR(w3.DistanceToSurface({4.5, 1.0, 0.2}), 0.2, 1e-12);         // Floor.
  EXPECT_NEAR(w3.DistanceToSurface({3.0, 2.0, 0.5}), 0.5 - 0.25, 1e-12);  // Above the ball.
  EXPECT_NEAR(w3.DistanceToSurface({1.5, 2.0, 0.80}), 0.05, 1e-12);       // Above the table.
  EXPECT_NEAR(w3.DistanceToSurface({0.2, 0.2, 1.0}, 0.01), 0.01, 1e-12);  // Capped.
  // Brute-force check on random points against every face.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> x(0.0, 6.2), y(0.0, 4.2), z(0.0, 2.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p(x(rng), y(rng), z(rng));
    double brute = 0.5;
    for (const WallFace& f : w3.faces()) {
      const Eigen::Vector2d u = (f.b - f.a).normalized();
      const double s = std::clamp((p.head<2>() - f.a).dot(u), 0.0, f.length());
      brute = std::min(brute, std::hypot((p.head<2>() - (f.a + s * u)).norm(),
                                         p.z() - std::clamp(p.z(), 0.0, f.height)));
    }
    EXPECT_LE(w3.DistanceToSurface(p, 0.5), brute + 1e-12);
  }
}

TEST(World3DTest, GlassIsTransparentToTheOpaqueCaster) {
  const World world(TwoRooms());
  World3DDescription d = DefaultDescription(world);
  d.materials.push_back(Material{"glass", {170, 200, 205}, Texture::kPlain, 0.1, true, "glass"});
  for (int j = 1; j < 16; ++j) d.cell_material.at(31, j) = 2;
  const World3D w3 = Make(world, std::move(d));
  EXPECT_TRUE(w3.has_glass());
  EXPECT_TRUE(w3.IsGlass({31, 5}));
  EXPECT_FALSE(w3.IsGlass({31, 30}));
  EXPECT_NEAR(w3.walls().Cast({1.0, 0.5}, 0.0, 20.0).range, 2.1, 1e-9);
  EXPECT_NEAR(w3.opaque_walls().Cast({1.0, 0.5}, 0.0, 20.0).range, 5.1, 1e-9);
  // The exact caster skips glass by default and stops on it when asked.
  EXPECT_NEAR(w3.CastExact({1.0, 0.5, 1.0}, {1.0, 0, 0}, 20.0).point.x(), 6.1, 1e-9);
  EXPECT_NEAR(w3.CastExact({1.0, 0.5, 1.0}, {1.0, 0, 0}, 20.0, false).point.x(), 3.1, 1e-9);
}

TEST(World3DTest, BadDescriptionsAreRefusedNamingTheProblem) {
  const World world(testing::BoxRoom(2.0, 2.0, 0.1));
  World3DDescription d = DefaultDescription(world);
  d.floor_material = 7;
  EXPECT_THAT(World3D::Create(world, d).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("floor material 7")));
  d = DefaultDescription(world);
  d.wall_height = -1.0;
  EXPECT_THAT(World3D::Create(world, d).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("wall_height")));
  d = DefaultDescription(world);
  d.objects.push_back(MakeObject(*FindObjectClass("bin"), {9.0, 1.0}, 0.0));
  EXPECT_THAT(World3D::Create(world, d).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("outside the map")));
  d = DefaultDescription(world);
  d.cell_material.at(5, 5) = 9;
  EXPECT_THAT(World3D::Create(world, d).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("has material 9")));
}

TEST(World3DTest, SectionsAtTheLidarHeight) {
  const World world(testing::BoxRoom(6.0, 4.0, 0.1));
  World3DDescription d = DefaultDescription(world);
  for (const char* name : {"chair", "table", "box", "ball", "bin", "cabinet"}) {
    d.objects.push_back(MakeObject(*FindObjectClass(name), {3.0, 2.0}, 0.0));
  }
  const World3D w3 = Make(world, std::move(d));
  // Chair, table, cabinet reach 0.40 m; box (0.30), ball (0.25), bin (0.35) do not.
  EXPECT_EQ(w3.SectionsAt(0.40).size(), 3u);
  EXPECT_EQ(w3.SectionsAt(0.10).size(), 6u);
}

TEST(GeneratedWorld3DTest, SeededObjectsInRoomsClearOfWallsAndDoors) {
  BuildingOptions bo;
  bo.rooms = 6;
  bo.length = 20.0;
  bo.resolution = 0.05;
  const Building b = GenerateBuilding(bo);
  const World world(b.occupancy);
  GeneratedWorld3DOptions o;
  o.glass_fraction = 0.5;
  const World3DDescription d1 = DescribeGeneratedBuilding(b, world, 7, o);
  const World3DDescription d2 = DescribeGeneratedBuilding(b, world, 7, o);
  const World3DDescription d3 = DescribeGeneratedBuilding(b, world, 8, o);
  ASSERT_EQ(d1.objects.size(), d2.objects.size());
  for (size_t k = 0; k < d1.objects.size(); ++k) {
    EXPECT_EQ(d1.objects[k].position, d2.objects[k].position);
  }
  EXPECT_GE(d1.objects.size(), 2u * 6u);
  EXPECT_FALSE(d1.objects.size() == d3.objects.size() &&
               d1.objects.front().position == d3.objects.front().position);
  for (const WorldObject& obj : d1.objects) {
    // Footprint corners (and centre) free; far enough from every door.
    const double rx = 0.5 * obj.size.x(),
                 ry = obj.shape == ShapeKind::kBox ? 0.5 * obj.size.y() : 0.5 * obj.size.x();
    for (const auto& [sx, sy] : {std::pair{0, 0}, {-1, -1}, {-1, 1}, {1, -1}, {1, 1}}) {
      const Eigen::Vector2d c = obj.position + Eigen::Rotation2Dd(obj.yaw) *
                                                   Eigen::Vector2d(sx * rx * 0.99, sy * ry * 0.99);
      EXPECT_FALSE(world.IsWall(c)) << obj.class_name << " at " << obj.position.transpose();
    }
    for (const auto& door : b.doors) EXPECT_GT((door.center() - obj.position).norm(), 1.0);
  }
  const auto w3 = World3D::Create(world, d1);
  ASSERT_TRUE(w3.ok()) << w3.status().ToString();
  EXPECT_TRUE(w3->has_glass());
  EXPECT_GT(w3->faces().size(), 6u * 4u);
}

}  // namespace
}  // namespace cartomatic::sim
