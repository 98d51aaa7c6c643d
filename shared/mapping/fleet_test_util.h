// Two robots driving through a hall with drifting front ends, for the tests
// of the station's pose graph (fleet_graph_map_test, station_graph_test).
#ifndef CARTOMATIC_SHARED_MAPPING_FLEET_TEST_UTIL_H_
#define CARTOMATIC_SHARED_MAPPING_FLEET_TEST_UTIL_H_

#include <cmath>
#include <numbers>
#include <vector>

#include "shared/core/fleet.h"
#include "shared/mapping/mapping_test_util.h"

namespace cartomatic::mapping::testing {

// A 20 x 6 m hall with boxes along both walls and a few in the middle, so
// that every stretch of it constrains a scan in every direction.
inline Grid2D<uint8_t> Hall() {
  Grid2D<uint8_t> g = EmptyWorld(20.0, 6.0, 0.05);
  AddBox(g, 2.0, 0.0, 2.3, 0.8);
  AddBox(g, 5.5, 5.0, 6.5, 6.0);
  AddBox(g, 8.0, 0.0, 8.6, 1.2);
  AddBox(g, 11.0, 2.8, 11.4, 3.2);
  AddBox(g, 13.5, 4.6, 13.8, 6.0);
  AddBox(g, 16.0, 0.0, 17.0, 0.5);
  AddBox(g, 4.0, 2.9, 4.2, 3.1);
  AddBox(g, 18.2, 4.0, 18.6, 4.4);
  return g;
}

// A noiseless 360° scan from `pose` (the robots drive through each other's
// submaps in opposite directions: a 270° scan would miss what is behind).
inline LaserScan FullScan(const RayCaster& caster, const Pose2& pose, double t) {
  LaserScan s = PerfectScan(caster, pose, t, 720, 30.0);
  s.angle_min = -std::numbers::pi;
  s.angle_increment = 2 * std::numbers::pi / 720;
  for (int k = 0; k < 720; ++k) {
    const RayHit hit = caster.Cast(pose.translation(), pose.theta() + s.BeamAngle(k), 30.0);
    s.ranges[k] = hit.hit ? static_cast<float>(hit.range) : 30.0f;
  }
  return s;
}

struct Drive {
  int robot = 0;
  std::vector<Pose2> truth;
  std::vector<Keyframe> keyframes;  // Front-end poses, drifting.
};

// A robot driving a straight line through the hall, a keyframe every 0.5 m;
// its front end's relative motions are the true ones turned by `bias` rad
// and scaled by `scale` (the drift of a front end without loop closure).
inline Drive MakeDrive(const RayCaster& caster, int robot, const Pose2& start, int n, double bias,
                       double scale, double t0) {
  Drive d;
  d.robot = robot;
  Pose2 front = start;
  for (int k = 0; k < n; ++k) {
    const Pose2 truth = start * Pose2(0.5 * k, 0.0, 0.0);
    if (k > 0) {
      const Pose2 step = Between(d.truth.back(), truth);
      front = front * Pose2(scale * step.x(), scale * step.y(), step.theta() + bias);
    }
    d.truth.push_back(truth);
    Keyframe kf;
    kf.seq = static_cast<uint32_t>(k);
    kf.stamp = TimeFromSeconds(t0 + k);
    kf.pose = front;
    kf.scan = FullScan(caster, truth, t0 + k);
    d.keyframes.push_back(kf);
  }
  return d;
}

// Robot 0 east along y = 2, robot 1 west along y = 4.2: they pass each other
// halfway and each then drives through what the other mapped; their front
// ends drift opposite ways (0.22 m RMSE each).
inline std::vector<Drive> CrossingDrives(const RayCaster& caster) {
  return {MakeDrive(caster, 0, Pose2(1.0, 2.0, 0.0), 35, 0.0015, 1.01, 0.0),
          MakeDrive(caster, 1, Pose2(18.5, 4.2, std::numbers::pi), 35, -0.0015, 0.99, 0.5)};
}

}  // namespace cartomatic::mapping::testing

#endif  // CARTOMATIC_SHARED_MAPPING_FLEET_TEST_UTIL_H_
