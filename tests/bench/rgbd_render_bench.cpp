// Simulated Kinect throughput (robot/sim/rgbd_camera.h): RenderRgbd frames
// per second on one core, in the default generated building (14 rooms along a
// 60 m corridor, 3 cm cells, seeded paints and 2-5 objects per room), from
// random free poses (fixed seed), noise on.
//   BM_RenderLevel/W/H    nominal (level) mount: one 2D cast per image column
//   BM_RenderTilted/W/H   mis-mounted camera (roll 3°, pitch -4°, yaw 2°): 2D
//                         casts per azimuth bin, shared by the pixels between
//                         two that meet one wall line
// --check (the CTest smoke run): on 24 poses, noise-free depth of 400 sampled
// pixels per frame equals World3D::CastExact's within 1 mm for >= 99 % of the
// pixels, level and tilted; and the RgbdImage of a noisy 160 x 120 frame
// (zlib depth, raw colour) stays within the 100 kB per frame budget
// (docs/protocol.md), mean and largest printed.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "robot/sim/building_generator.h"
#include "robot/sim/rgbd_camera.h"
#include "robot/sim/world3d_catalogue.h"
#include "shared/dds/rgbd_conversions.h"
#include "shared/dds/topic_traits.h"
#include "tests/bench/bench_main.h"

namespace cartomatic::bench {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Fixture {
  sim::World world;
  sim::World3D world3d;
  std::vector<Pose2> poses;
};

const Fixture& Building() {
  static const Fixture fixture = [] {
    const sim::Building b = sim::GenerateBuilding(sim::BuildingOptions{});
    sim::World world(b.occupancy);
    auto w3 = sim::World3D::Create(
        world, sim::DescribeGeneratedBuilding(b, world, 1, sim::GeneratedWorld3DOptions{}));
    CARTO_CHECK(w3.ok());
    std::vector<Pose2> poses;
    std::mt19937_64 rng(42);
    const MapLimits& l = world.limits();
    std::uniform_real_distribution<double> ux(l.origin().x(), l.max().x());
    std::uniform_real_distribution<double> uy(l.origin().y(), l.max().y());
    std::uniform_real_distribution<double> ua(-std::numbers::pi, std::numbers::pi);
    while (poses.size() < 64) {
      const Eigen::Vector2d p(ux(rng), uy(rng));
      if (world.Clearance(p) < 0.3) continue;
      poses.emplace_back(p.x(), p.y(), ua(rng));
    }
    return Fixture{std::move(world), std::move(w3).value(), std::move(poses)};
  }();
  return fixture;
}

Eigen::Isometry3d TiltedMount() {
  return CameraInRobot(0.09, 0.01, 0.46, 3 * kDeg, -4 * kDeg, 2 * kDeg);
}

void Render(benchmark::State& state, const Eigen::Isometry3d& mount) {
  const Fixture& f = Building();
  sim::KinectOptions options;
  options.width = static_cast<int>(state.range(0));
  options.height = static_cast<int>(state.range(1));
  std::mt19937_64 rng(1);
  size_t k = 0;
  for (auto _ : state) {
    RgbdFrame frame =
        sim::RenderRgbd(f.world3d, f.poses[k++ % f.poses.size()], mount, options, &rng);
    benchmark::DoNotOptimize(frame.depth_mm.data());
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_RenderLevel(benchmark::State& state) { Render(state, NominalCameraInRobot()); }
void BM_RenderTilted(benchmark::State& state) { Render(state, TiltedMount()); }
BENCHMARK(BM_RenderLevel)
    ->Args({640, 480})
    ->Args({320, 240})
    ->Args({160, 120})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderTilted)
    ->Args({640, 480})
    ->Args({320, 240})
    ->Args({160, 120})
    ->Unit(benchmark::kMillisecond);

CheckResult Check() {
  const Fixture& f = Building();
  sim::KinectOptions options;
  options.width = 160;
  options.height = 120;
  bool ok = true;
  for (const auto& [name, mount] :
       {std::pair{"level", NominalCameraInRobot()}, std::pair{"tilted", TiltedMount()}}) {
    int good = 0, total = 0;
    std::mt19937_64 rng(7);
    std::uniform_int_distribution<int> u(0, options.width - 1), v(0, options.height - 1);
    for (size_t p = 0; p < 24; ++p) {
      const RgbdFrame frame = sim::RenderRgbd(f.world3d, f.poses[p], mount, options, nullptr);
      const Eigen::Isometry3d cam = LiftPose2(f.poses[p]) * mount;
      for (int s = 0; s < 400; ++s) {
        const int pu = u(rng), pv = v(rng);
        const sim::SurfaceHit hit = f.world3d.CastExact(
            cam.translation(), cam.linear() * frame.intrinsics.Ray(pu, pv), 100.0);
        const double expected = hit.kind != sim::SurfaceKind::kNone && hit.t >= options.depth_min &&
                                        hit.t <= options.depth_max
                                    ? hit.t
                                    : 0.0;
        good += std::abs(frame.DepthMm(pu, pv) / 1000.0 - expected) <= 1e-3;
        ++total;
      }
    }
    const double share = static_cast<double>(good) / total;
    std::printf("check %s: %d of %d sampled pixels within 1 mm of the exact cast (%.2f %%)\n", name,
                good, total, 100.0 * share);
    ok = ok && share >= 0.99;
  }
  // Wire size of the mission's frames.
  std::mt19937_64 rng(3);
  double sum = 0.0;
  size_t largest = 0, depth_sum = 0;
  for (size_t p = 0; p < 24; ++p) {
    const RgbdFrame frame = sim::RenderRgbd(f.world3d, f.poses[p], TiltedMount(), options, &rng);
    const dds::Sample<cartomatic_msgs_RgbdImage> m = dds::ToMessage(0, frame);
    const size_t bytes = dds::TopicTraits<cartomatic_msgs_RgbdImage>::WireSize(m.get());
    sum += static_cast<double>(bytes);
    depth_sum += m->depth._length;
    largest = std::max(largest, bytes);
  }
  std::printf(
      "check wire size 160x120: mean %.1f kB (depth %.1f kB deflated of 38.4), max %.1f kB\n",
      sum / 24 / 1000.0, depth_sum / 24.0 / 1000.0, largest / 1000.0);
  ok = ok && largest <= 100000;
  return ok ? CheckResult::kPassed : CheckResult::kFailed;
}

}  // namespace
}  // namespace cartomatic::bench

int main(int argc, char** argv) {
  return cartomatic::bench::BenchmarkMain(argc, argv, cartomatic::bench::Check);
}
