#include "robot/sim/calibration_sequence.h"

#include <numbers>
#include <utility>

namespace cartomatic::sim {

std::vector<RgbdScanPair> SimulateTurnInPlace(const World& world, const World3D& world3d,
                                              const Pose2& start,
                                              const Eigen::Isometry3d& camera_in_robot,
                                              const TurnInPlaceOptions& options,
                                              std::mt19937_64& rng) {
  CARTO_CHECK(options.views >= 1);
  std::vector<RgbdScanPair> out;
  out.reserve(static_cast<size_t>(options.views));
  for (int i = 0; i < options.views; ++i) {
    RgbdScanPair pair;
    pair.pose =
        Pose2(start.translation(), start.theta() + 2.0 * std::numbers::pi * i / options.views);
    const Time stamp = Time() + options.kinect.period * i;
    pair.frame = RenderRgbd(world3d, pair.pose, camera_in_robot, options.kinect, &rng, stamp);
    pair.scan = SimulateLaserScan(world, pair.pose * options.lidar.mount, {}, 0.0, options.lidar,
                                  rng, stamp, &world3d);
    out.push_back(std::move(pair));
  }
  return out;
}

Result<GeneratedScene> GenerateScene3D(const BuildingOptions& building,
                                       const GeneratedWorld3DOptions& world3d) {
  GeneratedScene scene;
  scene.building = GenerateBuilding(building);
  scene.world = std::make_unique<World>(scene.building.occupancy);
  Result<World3D> w3 = World3D::Create(
      *scene.world,
      DescribeGeneratedBuilding(scene.building, *scene.world, building.seed, world3d));
  if (!w3.ok()) return w3.status().WithContext("generated building 3D world");
  scene.world3d = std::make_unique<World3D>(std::move(w3).value());
  return scene;
}

}  // namespace cartomatic::sim
