// LIDAR–Kinect calibration benchmark (issue 14 §3 targets, paper §IV): random
// mis-mounts (seeded; up to ±5° per angle and ±5 cm per axis about the
// nominal mount), noise on, each in a room of its own generated building
// (a new seed per case), the robot turning in place. Prints per case and, per
// parameter, the max and RMS error; then the 3D error of the depth points
// placed with the mis-mount left uncorrected (the nominal mount) against the
// calibrated one — what calibration buys. --check: every case calibrates and
// every angle is within --max-angle-deg, every offset within --max-offset-cm.
//
// Not a Google Benchmark: each case renders its views first (untimed), then
// times CalibrateKinect.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "robot/perception/kinect_calibration.h"
#include "robot/sim/calibration_sequence.h"
#include "shared/testing/bench_stats.h"

namespace cartomatic {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Flags {
  int cases = 20;
  uint64_t seed = 1;
  int width = 640;
  int height = 480;
  int views = 12;
  int stride = 4;
  bool check = false;
  double max_angle_deg = 0.2;
  double max_offset_cm = 1.0;
};

bool ParseFlags(int argc, char** argv, Flags* f) {
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    const auto next = [&]() -> const char* { return k + 1 < argc ? argv[++k] : nullptr; };
    const char* v = nullptr;
    if (a == "--check") {
      f->check = true;
    } else if ((a == "--cases" || a == "--seed" || a == "--width" || a == "--height" ||
                a == "--views" || a == "--stride" || a == "--max-angle-deg" ||
                a == "--max-offset-cm") &&
               (v = next()) != nullptr) {
      char* end = nullptr;
      const double x = std::strtod(v, &end);
      if (*end != '\0' || !(x > 0.0)) {
        std::fprintf(stderr, "calibration_bench: %s wants a positive number, got '%s'\n", a.c_str(),
                     v);
        return false;
      }
      if (a == "--cases") f->cases = static_cast<int>(x);
      if (a == "--seed") f->seed = static_cast<uint64_t>(x);
      if (a == "--width") f->width = static_cast<int>(x);
      if (a == "--height") f->height = static_cast<int>(x);
      if (a == "--views") f->views = static_cast<int>(x);
      if (a == "--stride") f->stride = static_cast<int>(x);
      if (a == "--max-angle-deg") f->max_angle_deg = x;
      if (a == "--max-offset-cm") f->max_offset_cm = x;
    } else {
      std::fprintf(stderr,
                   "usage: calibration_bench [--cases N] [--seed S] [--width W --height H] "
                   "[--views V] [--stride S] [--check [--max-angle-deg D] "
                   "[--max-offset-cm C]]\n(bad or incomplete flag '%s')\n",
                   a.c_str());
      return false;
    }
  }
  return true;
}

double Rms(const std::vector<double>& v) {
  double s = 0.0;
  for (const double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}
double MaxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (const double x : v) m = std::max(m, std::abs(x));
  return m;
}

// Mean and 95th percentile of the distance between each depth point placed
// with `mount` and placed with the true mount (same measurement).
void PlacementError(const std::vector<sim::RgbdScanPair>& pairs, const Eigen::Isometry3d& truth,
                    const Eigen::Isometry3d& mount, std::vector<double>* errors) {
  for (const sim::RgbdScanPair& p : pairs) {
    const Eigen::Isometry3d robot = LiftPose2(p.pose);
    const Eigen::Isometry3d a = robot * truth, b = robot * mount;
    const perception::DepthPoints d = perception::BackProjectDepth(p.frame, 8, p.frame.depth_max);
    for (const Eigen::Vector3d& q : d.points) errors->push_back((a * q - b * q).norm());
  }
}

int Main(int argc, char** argv) {
  Flags flags;
  if (!ParseFlags(argc, argv, &flags)) return 2;
  std::mt19937_64 rng(flags.seed);
  std::uniform_real_distribution<double> angle(-5.0 * kDeg, 5.0 * kDeg);
  std::uniform_real_distribution<double> offset(-0.05, 0.05);
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  const Eigen::Isometry3d nominal = NominalCameraInRobot();
  std::vector<double> e_roll, e_pitch, e_yaw, e_x, e_y, e_z, seconds, uncorrected, corrected;
  int refused = 0;
  std::printf(
      "case seed room  roll_err pitch_err yaw_err (deg)  x_err y_err z_err (cm)  walls  s\n");
  for (int c = 0; c < flags.cases; ++c) {
    sim::BuildingOptions b;
    b.seed = flags.seed * 1000 + static_cast<uint64_t>(c);
    b.rooms = 6;
    b.length = 30.0;
    Result<sim::GeneratedScene> scene = sim::GenerateScene3D(b, sim::GeneratedWorld3DOptions{});
    if (!scene.ok()) {
      std::fprintf(stderr, "case %d: %s\n", c, scene.status().ToString().c_str());
      return 1;
    }
    const size_t room = static_cast<size_t>(rng() % scene->building.room_centres.size());
    const Eigen::Vector3d t = nominal.translation();
    const Eigen::Isometry3d truth =
        CameraInRobot(t.x() + offset(rng), t.y() + offset(rng), t.z() + offset(rng), angle(rng),
                      angle(rng), angle(rng));
    sim::TurnInPlaceOptions sensors;
    sensors.views = flags.views;
    sensors.kinect.width = flags.width;
    sensors.kinect.height = flags.height;
    const std::vector<sim::RgbdScanPair> pairs = sim::SimulateTurnInPlace(
        *scene->world, *scene->world3d, Pose2(scene->building.room_centres[room], heading(rng)),
        truth, sensors, rng);
    std::vector<perception::CalibrationView> views;
    for (const sim::RgbdScanPair& p : pairs) views.push_back({p.frame, p.scan});
    perception::CalibrationOptions options;
    options.lidar_in_robot = sensors.lidar.mount;
    options.pixel_stride = std::max(1, flags.stride * flags.width / 640);
    const auto start = std::chrono::steady_clock::now();
    const Result<perception::CalibrationResult> r = perception::CalibrateKinect(views, options);
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    seconds.push_back(s);
    if (!r.ok()) {
      ++refused;
      std::printf("%4d %4llu %4zu  refused: %s\n", c, static_cast<unsigned long long>(b.seed), room,
                  r.status().ToString().c_str());
      continue;
    }
    const MountAngles a = MountAnglesOf(truth);
    e_roll.push_back((r->roll.value - a.roll) / kDeg);
    e_pitch.push_back((r->pitch.value - a.pitch) / kDeg);
    e_yaw.push_back(NormalizeAngle(r->yaw.value - a.yaw) / kDeg);
    e_x.push_back(100.0 * (r->x.value - truth.translation().x()));
    e_y.push_back(100.0 * (r->y.value - truth.translation().y()));
    e_z.push_back(100.0 * (r->z.value - truth.translation().z()));
    PlacementError(pairs, truth, nominal, &uncorrected);
    PlacementError(pairs, truth, r->camera_in_robot, &corrected);
    std::printf("%4d %4llu %4zu  %8.3f %9.3f %7.3f        %6.2f %5.2f %5.2f       %3d  %.2f\n", c,
                static_cast<unsigned long long>(b.seed), room, e_roll.back(), e_pitch.back(),
                e_yaw.back(), e_x.back(), e_y.back(), e_z.back(), r->walls_used, s);
  }
  std::printf("\n%d cases, %d refused, %dx%d, %d views, pixel stride %d\n", flags.cases, refused,
              flags.width, flags.height, flags.views,
              std::max(1, flags.stride * flags.width / 640));
  std::printf("parameter   max |err|   RMS err\n");
  std::printf("roll (deg)  %9.3f %9.3f\n", MaxAbs(e_roll), Rms(e_roll));
  std::printf("pitch (deg) %9.3f %9.3f\n", MaxAbs(e_pitch), Rms(e_pitch));
  std::printf("yaw (deg)   %9.3f %9.3f\n", MaxAbs(e_yaw), Rms(e_yaw));
  std::printf("x (cm)      %9.3f %9.3f\n", MaxAbs(e_x), Rms(e_x));
  std::printf("y (cm)      %9.3f %9.3f\n", MaxAbs(e_y), Rms(e_y));
  std::printf("z (cm)      %9.3f %9.3f\n", MaxAbs(e_z), Rms(e_z));
  double mean_u = 0.0, mean_c = 0.0;
  for (const double e : uncorrected) mean_u += e;
  for (const double e : corrected) mean_c += e;
  mean_u /= std::max<size_t>(1, uncorrected.size());
  mean_c /= std::max<size_t>(1, corrected.size());
  std::vector<double> u = uncorrected, k = corrected;
  std::printf(
      "3D point error (depth points placed with the mount vs the true mount, same measurement):\n"
      "  uncorrected (nominal mount): mean %.1f mm, p95 %.1f mm\n"
      "  calibrated:                  mean %.1f mm, p95 %.1f mm\n",
      1000.0 * mean_u, 1000.0 * testing::Percentile(u, 0.95), 1000.0 * mean_c,
      1000.0 * testing::Percentile(k, 0.95));
  std::vector<double> sec = seconds;
  std::printf("CalibrateKinect time per case: median %.2f s, max %.2f s\n",
              testing::Percentile(sec, 0.5), MaxAbs(seconds));
  if (!flags.check) return 0;
  const bool ok = refused == 0 && MaxAbs(e_roll) <= flags.max_angle_deg &&
                  MaxAbs(e_pitch) <= flags.max_angle_deg && MaxAbs(e_yaw) <= flags.max_angle_deg &&
                  MaxAbs(e_x) <= flags.max_offset_cm && MaxAbs(e_y) <= flags.max_offset_cm &&
                  MaxAbs(e_z) <= flags.max_offset_cm;
  std::printf("check: %s (every case calibrated, angles within %.2f deg, offsets within %.2f cm)\n",
              ok ? "passed" : "FAILED", flags.max_angle_deg, flags.max_offset_cm);
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace cartomatic

int main(int argc, char** argv) { return cartomatic::Main(argc, argv); }
