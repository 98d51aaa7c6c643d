// Walls with location and type (shared/mapping/walls.h, issue 15 targets)
// against the simulated world's faces, in process: a generated building
// (14 rooms, seeded paints, a brick corridor, glass fronts on glass_fraction
// of the rooms, 2-5 objects per room) is seen by the simulated UTM-30LX
// (noise and remission intensities on) from keyframe poses that 5 robots
// would record: the free space sampled on a grid (spacing, clearance), each
// pose given to robot k mod 5 and perturbed by a pose error like the station
// graph's (sigma_xy, sigma_theta). The station's map builder
// (mapping::GlobalMap) makes the mission map from those keyframes at the
// perturbed poses; ExtractWalls runs on the map and the keyframes as the
// station's walls code does (station_walls_glue.cpp). It is not a full
// mission: no exploration, no SLAM; docs/walls.md says what that leaves out.
//
// Figures (robot/evaluation/wall_evaluation.h): share of the observed true
// wall length found, share of the extracted length on a true wall, mean line
// offset, type correct by length (per type too), extraction time on the final
// map, the keyframe bytes with and without intensities.
//
// --rgbd (walls5, issue 15 §2 "colour where RGB-D is there"): each keyframe
// also has a Kinect frame (160 x 120, noise on, the nominal mount) rendered at
// its true pose and fused into the station's coloured 3D map
// (mapping::ColorMap3d) at the keyframe's pose; the walls are scored without
// and with mapping::ApplyWallColour (walls_colour.h) on that map's points.
//
// --paint-remission R: every paint reflects R at 905 nm (0.50-0.58: paints
// whose remission falls in or next to brick's band, another kind of scene).
//
//   walls_bench [--seed 1] [--glass 0.3] [--robots 5] [--spacing 1.0] [--json] [--rgbd]
//               [--paint-remission R]
//   walls_bench --map ros.yaml --picture out.png  (walls on a real map)
//   walls_bench --check [--targets]  (CTest smoke: seed 1, regression bounds;
//                                     --targets: the issue's, not all met yet)
#include <CLI/CLI.hpp>
#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "robot/evaluation/wall_evaluation.h"
#include "robot/sim/building_generator.h"
#include "robot/sim/rgbd_camera.h"
#include "robot/sim/sensors.h"
#include "robot/sim/world3d_catalogue.h"
#include "shared/dds/conversions.h"
#include "shared/dds/topic_traits.h"
#include "shared/io/file_util.h"
#include "shared/io/rgb_png.h"
#include "shared/io/ros_map.h"
#include "shared/mapping/color_map3d.h"
#include "shared/mapping/global_map.h"
#include "shared/mapping/walls.h"
#include "shared/mapping/walls_colour.h"

namespace cartomatic::bench {
namespace {

using SteadyClock = std::chrono::steady_clock;

struct Flags {
  uint64_t seed = 1;
  double glass = 0.3;
  int robots = 5;
  double spacing = 1.0;
  double sigma_xy = 0.01;
  double sigma_theta = 0.002;
  bool json = false;
  bool check = false;
  bool targets = false;
  std::string picture;           // Where to draw the map, the true faces and the walls (PNG).
  std::string map;               // A ROS map (YAML) to extract walls from instead (map only).
  bool misses = false;           // List the missed stretches of the true faces.
  bool rgbd = false;             // Also a Kinect frame per keyframe: the colour cue, off vs on.
  double paint_remission = 0.0;  // > 0: every paint's LIDAR remission (another kind of scene).
};

// The missed stretches (>= 0.1 m) of the observed true faces: where, how
// long, of which face and type — what the found share loses, by kind.
void PrintMisses(const Grid2D<uint8_t>& grid, std::span<const mapping::Wall> walls,
                 std::span<const evaluation::TrueWall> faces) {
  const MapLimits& lim = grid.limits();
  const auto observed = [&](const Eigen::Vector2d& p) {
    const CellIndex c = lim.WorldToCell(p);
    return lim.Contains(c) && grid.at(c.x(), c.y()) <= 25;
  };
  double missed = 0.0, at_ends = 0.0, short_runs = 0.0;
  for (const evaluation::TrueWall& f : faces) {
    const double len = (f.b - f.a).norm();
    if (len < 0.3) continue;
    const int n = std::max(1, static_cast<int>(len / 0.02));
    int run = 0, first = 0;
    const auto flush = [&](int end) {
      missed += run * len / n;
      if (run * len / n < 0.1) short_runs += run * len / n;
      if (run > 0 && (first * len / n < 0.25 || (first + run) * len / n > len - 0.25)) {
        at_ends += run * len / n;
      }
      if (run * len / n >= 0.1) {
        const Eigen::Vector2d p = f.a + (first + 0.5 * run) / n * (f.b - f.a);
        std::printf("miss %.2f m at (%.2f, %.2f) of a %.2f m %s face, normal (%.0f, %.0f)\n",
                    run * len / n, p.x(), p.y(), len, f.type.c_str(), f.normal.x(), f.normal.y());
      }
      run = 0;
      first = end;
    };
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d p = f.a + (k + 0.5) / n * (f.b - f.a);
      if (!observed(p + 1.5 * lim.resolution() * f.normal)) {
        flush(k + 1);
        continue;
      }
      bool found = false;
      for (const mapping::Wall& w : walls) {
        if (w.normal.dot(f.normal) < std::cos(0.2)) continue;
        const Eigen::Vector2d d = w.b - w.a;
        const double t = std::clamp((p - w.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
        if ((p - (w.a + t * d)).norm() <= 0.1) {
          found = true;
          break;
        }
      }
      if (found) {
        flush(k + 1);
      } else {
        if (run == 0) first = k;
        ++run;
      }
    }
    flush(n);
  }
  std::printf("missed %.2f m: %.2f m within 0.25 m of a face's end, %.2f m in stretches < 0.1 m\n",
              missed, at_ends, short_runs);
}

// The map (grey), the observed true faces (green where found, red where
// missed, 2 cm samples) and the extracted walls (blue on a true face, magenta
// off every face), 2 pixels a cell: where the missing and the false length are.
RgbThumbnail DrawScore(const Grid2D<uint8_t>& grid, std::span<const mapping::Wall> walls,
                       std::span<const evaluation::TrueWall> faces) {
  const MapLimits& lim = grid.limits();
  constexpr int kScale = 2;
  RgbThumbnail img;
  img.width = lim.width() * kScale;
  img.height = lim.height() * kScale;
  img.rgb.assign(static_cast<size_t>(img.width) * img.height * 3, 0);
  const auto put = [&](const Eigen::Vector2d& p, uint8_t r, uint8_t g, uint8_t b) {
    const int x = static_cast<int>((p.x() - lim.origin().x()) / lim.resolution() * kScale);
    const int y =
        img.height - 1 - static_cast<int>((p.y() - lim.origin().y()) / lim.resolution() * kScale);
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    uint8_t* px = &img.rgb[(static_cast<size_t>(y) * img.width + x) * 3];
    px[0] = r;
    px[1] = g;
    px[2] = b;
  };
  for (int j = 0; j < lim.height(); ++j) {
    for (int i = 0; i < lim.width(); ++i) {
      const uint8_t v = grid.at(i, j);
      const uint8_t c = v == kUnknownCell ? 160 : static_cast<uint8_t>(255 - v * 2);
      for (int dy = 0; dy < kScale; ++dy) {
        for (int dx = 0; dx < kScale; ++dx) {
          const size_t at = (static_cast<size_t>(img.height - 1 - (j * kScale + dy)) * img.width +
                             i * kScale + dx) *
                            3;
          img.rgb[at] = img.rgb[at + 1] = img.rgb[at + 2] = c;
        }
      }
    }
  }
  for (const evaluation::TrueWall& f : faces) {
    const double len = (f.b - f.a).norm();
    const int n = std::max(1, static_cast<int>(len / 0.02));
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d p = f.a + (k + 0.5) / n * (f.b - f.a);
      bool found = false;
      for (const mapping::Wall& w : walls) {
        if (w.normal.dot(f.normal) < std::cos(0.2)) continue;
        const Eigen::Vector2d d = w.b - w.a;
        const double t = std::clamp((p - w.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
        if ((p - (w.a + t * d)).norm() <= 0.1) {
          found = true;
          break;
        }
      }
      const Eigen::Vector2d q = p + 0.5 * lim.resolution() * f.normal;
      if (found) {
        put(q, 0, 170, 0);
      } else {
        put(q, 230, 0, 0);
      }
    }
  }
  for (const mapping::Wall& w : walls) {
    const int n = std::max(1, static_cast<int>(w.length() / 0.01));
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d p = w.a + (k + 0.5) / n * (w.b - w.a);
      bool on = false;
      for (const evaluation::TrueWall& f : faces) {
        if (w.normal.dot(f.normal) < std::cos(0.2)) continue;
        const Eigen::Vector2d d = f.b - f.a;
        const double t = std::clamp((p - f.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
        if ((p - (f.a + t * d)).norm() <= 0.1) {
          on = true;
          break;
        }
      }
      const Eigen::Vector2d q = p + 1.5 * lim.resolution() * w.normal;
      if (on) {
        put(q, 0, 0, 230);
      } else {
        put(q, 230, 0, 230);
      }
    }
  }
  return img;
}

// Walls on a real map (no ground truth, no keyframes: the map's lines, type
// unknown): the map grey, each wall a line of its own colour shade (walls
// alternate between two blues so that neighbours are told apart) with a tick
// into its free side, 1 pixel a cell.
int RunOnMap(const Flags& f) {
  const Result<io::LoadedMap> m = io::LoadRosMap(f.map);
  if (!m.ok()) {
    std::fprintf(stderr, "walls_bench: %s\n", m.status().ToString().c_str());
    return 1;
  }
  const std::clock_t cpu_start = std::clock();
  Result<mapping::WallsResult> walls = mapping::ExtractWalls(m->occupancy, {});
  const double cpu = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  if (!walls.ok()) {
    std::fprintf(stderr, "walls_bench: %s\n", walls.status().ToString().c_str());
    return 1;
  }
  double length = 0.0;
  for (const mapping::Wall& w : walls->walls) length += w.length();
  std::printf("walls_bench %s: %zu walls, %.1f m, %.3f s CPU\n", f.map.c_str(), walls->walls.size(),
              length, cpu);
  if (f.picture.empty()) return 0;
  const Grid2D<uint8_t>& grid = m->occupancy;
  const MapLimits& lim = grid.limits();
  RgbThumbnail img;
  img.width = lim.width();
  img.height = lim.height();
  img.rgb.assign(static_cast<size_t>(img.width) * img.height * 3, 0);
  for (int j = 0; j < lim.height(); ++j) {
    for (int i = 0; i < lim.width(); ++i) {
      const uint8_t v = grid.at(i, j);
      const uint8_t c = v == kUnknownCell ? 200 : (v >= 50 ? 90 : 255);
      uint8_t* px = &img.rgb[(static_cast<size_t>(img.height - 1 - j) * img.width + i) * 3];
      px[0] = px[1] = px[2] = c;
    }
  }
  const auto put = [&](const Eigen::Vector2d& p, uint8_t r, uint8_t g, uint8_t b) {
    const CellIndex c = lim.WorldToCell(p);
    if (!lim.Contains(c)) return;
    uint8_t* px = &img.rgb[(static_cast<size_t>(img.height - 1 - c.y()) * img.width + c.x()) * 3];
    px[0] = r;
    px[1] = g;
    px[2] = b;
  };
  for (size_t k = 0; k < walls->walls.size(); ++k) {
    const mapping::Wall& w = walls->walls[k];
    const uint8_t g = k % 2 == 0 ? 0 : 140;
    const int n = std::max(1, static_cast<int>(w.length() / (0.25 * lim.resolution())));
    for (int s = 0; s <= n; ++s) {
      const Eigen::Vector2d p = w.a + static_cast<double>(s) / n * (w.b - w.a);
      put(p + 0.5 * lim.resolution() * w.normal, 220, g, 0);
      put(p + 1.5 * lim.resolution() * w.normal, 220, g, 0);
      put(p + 2.5 * lim.resolution() * w.normal, 220, g, 0);
    }
  }
  Result<std::string> png = io::EncodeRgbPng(img);
  Status written = png.ok() ? io::WriteFileAtomically(f.picture, *png) : png.status();
  if (!written.ok()) {
    std::fprintf(stderr, "walls_bench: %s\n", written.ToString().c_str());
    return 1;
  }
  return 0;
}

int Run(const Flags& f) {
  if (!f.map.empty()) return RunOnMap(f);
  sim::BuildingOptions bo;
  bo.seed = f.seed;
  const sim::Building building = sim::GenerateBuilding(bo);
  const sim::World world(building.occupancy);
  sim::GeneratedWorld3DOptions wo;
  wo.glass_fraction = f.glass;
  sim::World3DDescription description = sim::DescribeGeneratedBuilding(building, world, f.seed, wo);
  if (f.paint_remission > 0.0) {
    // Another kind of scene: paints whose 905 nm reflectance is brick-like.
    for (sim::Material& m : description.materials) {
      if (m.type == "plaster") m.remission = f.paint_remission;
    }
  }
  Result<sim::World3D> w3 = sim::World3D::Create(world, std::move(description));
  if (!w3.ok()) {
    std::fprintf(stderr, "walls_bench: %s\n", w3.status().ToString().c_str());
    return 1;
  }
  // Keyframe poses on a grid over the free space.
  std::mt19937_64 rng(f.seed * 7919 + 13);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> heading(-3.14159, 3.14159);
  const MapLimits& lim = world.limits();
  std::vector<Keyframe> keyframes;
  std::vector<int> robot_of;
  std::vector<Pose2> truth;
  const sim::LidarOptions lidar;
  for (double y = lim.origin().y() + 0.5 * f.spacing; y < lim.max().y(); y += f.spacing) {
    for (double x = lim.origin().x() + 0.5 * f.spacing; x < lim.max().x(); x += f.spacing) {
      const Eigen::Vector2d p(x, y);
      if (world.Clearance(p) < 0.35) continue;
      const Pose2 pose(x, y, heading(rng));
      Keyframe k;
      k.seq = static_cast<uint32_t>(keyframes.size());
      k.stamp = Time(std::chrono::seconds(keyframes.size()));
      k.scan = sim::SimulateLaserScan(world, pose, {}, 0.25, lidar, rng, k.stamp, &*w3);
      k.pose = Pose2(x + f.sigma_xy * unit(rng), y + f.sigma_xy * unit(rng),
                     pose.theta() + f.sigma_theta * unit(rng));
      truth.push_back(pose);
      robot_of.push_back(static_cast<int>(keyframes.size()) % f.robots);
      keyframes.push_back(std::move(k));
    }
  }
  // Keyframes as the station holds them: decoded from their wire form.
  size_t bytes = 0, bytes_without = 0;
  for (Keyframe& k : keyframes) {
    const auto msg = dds::ToMessage(robot_of[k.seq], k);
    bytes += dds::TopicTraits<cartomatic_msgs_Keyframe>::WireSize(msg.get());
    bytes_without +=
        dds::TopicTraits<cartomatic_msgs_Keyframe>::WireSize(msg.get()) - msg->intensities._length;
    auto back = dds::FromMessage(msg.get(), dds::MessageLimits{});
    if (!back.ok()) {
      std::fprintf(stderr, "walls_bench: %s\n", back.status().ToString().c_str());
      return 1;
    }
    k = back->data;
  }
  mapping::GlobalMap map;
  for (const Keyframe& k : keyframes) {
    if (Status s = map.Insert(k, ToSeconds(k.stamp.time_since_epoch())); !s.ok()) {
      std::fprintf(stderr, "walls_bench: %s\n", s.ToString().c_str());
      return 1;
    }
  }
  const Grid2D<uint8_t> grid = map.Encoded();
  std::vector<mapping::WallScan> scans;
  for (const Keyframe& k : keyframes) {
    scans.push_back(mapping::WallScan{robot_of[k.seq], k.pose * k.sensor_in_robot, &k.scan});
  }
  const auto start = SteadyClock::now();
  const std::clock_t cpu_start = std::clock();
  Result<mapping::WallsResult> walls = mapping::ExtractWalls(grid, scans);
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const double seconds = std::chrono::duration<double>(SteadyClock::now() - start).count();
  if (!walls.ok()) {
    std::fprintf(stderr, "walls_bench: %s\n", walls.status().ToString().c_str());
    return 1;
  }
  std::vector<evaluation::TrueWall> faces;
  for (const sim::WallFace& face : w3->faces()) {
    faces.push_back({face.a, face.b, face.normal, w3->materials()[face.material].type});
  }
  const evaluation::WallScore s = evaluation::ScoreWalls(walls->walls, faces, grid);
  nlohmann::json colour = nullptr;
  if (f.rgbd) {
    // The station's coloured 3D map of the keyframes' Kinect frames, at the
    // keyframes' (perturbed) poses, then the colour cue on a copy of the walls.
    sim::KinectOptions ko;
    ko.width = 160;
    ko.height = 120;
    mapping::ColorMap3d map3d;
    std::mt19937_64 camera_rng(f.seed * 104729 + 7);
    const Eigen::Isometry3d mount = NominalCameraInRobot();
    const std::clock_t render_start = std::clock();
    for (const Keyframe& k : keyframes) {
      const RgbdFrame frame = sim::RenderRgbd(*w3, truth[k.seq], mount, ko, &camera_rng);
      if (Status st = map3d.Insert(frame, LiftPose2(k.pose) * mount); !st.ok()) {
        std::fprintf(stderr, "walls_bench: %s\n", st.ToString().c_str());
        return 1;
      }
    }
    const double render_cpu = static_cast<double>(std::clock() - render_start) / CLOCKS_PER_SEC;
    const std::vector<mapping::ColorVoxelPoint> points = map3d.Points();
    std::vector<mapping::Wall> coloured = walls->walls;
    const std::clock_t colour_start = std::clock();
    Result<mapping::WallColourStats> cs = mapping::ApplyWallColour(coloured, points);
    const double colour_cpu = static_cast<double>(std::clock() - colour_start) / CLOCKS_PER_SEC;
    if (!cs.ok()) {
      std::fprintf(stderr, "walls_bench: %s\n", cs.status().ToString().c_str());
      return 1;
    }
    const evaluation::WallScore sc = evaluation::ScoreWalls(coloured, faces, grid);
    // What the samples look like per true type (the wall's own type when it
    // is on no face of one type: printed for the record of the rule).
    nlohmann::json samples = nlohmann::json::array();
    for (const mapping::Wall& w : walls->walls) {
      const mapping::WallColourSample cw = mapping::SampleWallColour(w, points);
      if (cw.points == 0) continue;
      samples.push_back({{"lidar_type", w.type},
                         {"length_m", w.length()},
                         {"remission", w.remission},
                         {"points", cw.points},
                         {"coverage", cw.coverage},
                         {"luma", cw.luma},
                         {"warmth", cw.warmth},
                         {"chroma", cw.chroma},
                         {"colour_type", cw.colour_type}});
    }
    nlohmann::json by_type_on = nlohmann::json::object();
    for (const auto& [type, length] : sc.on_true_length_by_type) {
      const double ok =
          sc.correct_length_by_type.count(type) ? sc.correct_length_by_type.at(type) : 0;
      by_type_on[type] = length > 0 ? ok / length : 0.0;
    }
    colour = {{"voxel_points", points.size()},
              {"render_cpu_s", render_cpu},
              {"colour_cpu_s", colour_cpu},
              {"walls_sampled", cs->sampled},
              {"walls_retyped", cs->retyped},
              {"type_accuracy_off", s.type_accuracy()},
              {"type_accuracy_on", sc.type_accuracy()},
              {"by_type_on", by_type_on},
              {"samples", samples}};
    std::fprintf(stderr,
                 "walls_bench --rgbd: %zu voxel points (render %.2f s CPU); %d walls sampled, %d "
                 "retyped; type by length %.4f without colour, %.4f with (%.3f s CPU)\n",
                 points.size(), render_cpu, cs->sampled, cs->retyped, s.type_accuracy(),
                 sc.type_accuracy(), colour_cpu);
  }
  if (f.misses) PrintMisses(grid, walls->walls, faces);
  if (!f.picture.empty()) {
    Result<std::string> png = io::EncodeRgbPng(DrawScore(grid, walls->walls, faces));
    Status written = png.ok() ? io::WriteFileAtomically(f.picture, *png) : png.status();
    if (!written.ok()) {
      std::fprintf(stderr, "walls_bench: %s\n", written.ToString().c_str());
      return 1;
    }
  }
  nlohmann::json by_type = nlohmann::json::object();
  for (const auto& [type, length] : s.true_length_by_type) {
    const double on = s.on_true_length_by_type.count(type) ? s.on_true_length_by_type.at(type) : 0;
    const double ok = s.correct_length_by_type.count(type) ? s.correct_length_by_type.at(type) : 0;
    by_type[type] = {
        {"true_m", length}, {"extracted_on_m", on}, {"type_accuracy", on > 0 ? ok / on : 0.0}};
  }
  const nlohmann::json out = {
      {"seed", f.seed},
      {"glass_fraction", f.glass},
      {"keyframes", keyframes.size()},
      {"walls", walls->walls.size()},
      {"true_length_m", s.true_length},
      {"found_share", s.found_share()},
      {"precision", s.precision()},
      {"mean_offset_m", s.mean_offset},
      {"type_accuracy", s.type_accuracy()},
      {"by_type", by_type},
      {"extract_s", seconds},
      {"extract_cpu_s", cpu_seconds},
      {"keyframe_bytes_mean", static_cast<double>(bytes) / keyframes.size()},
      {"keyframe_bytes_mean_without_intensities",
       static_cast<double>(bytes_without) / keyframes.size()},
      {"colour", colour}};
  if (f.json) {
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf(
        "walls_bench seed %llu glass %.2f: %zu keyframes, %zu walls; found %.3f, precision %.3f, "
        "offset %.4f m, type %.3f; extract %.3f s wall, %.3f s CPU; keyframe %.0f B (%.0f without "
        "intensities)\n",
        static_cast<unsigned long long>(f.seed), f.glass, keyframes.size(), walls->walls.size(),
        s.found_share(), s.precision(), s.mean_offset, s.type_accuracy(), seconds, cpu_seconds,
        out["keyframe_bytes_mean"].get<double>(),
        out["keyframe_bytes_mean_without_intensities"].get<double>());
    std::printf("%s\n", by_type.dump().c_str());
  }
  if (f.check) {
    bool ok = true;
    const auto need = [&](bool cond, const char* what) {
      if (!cond) {
        std::fprintf(stderr, "walls_bench --check: %s\n", what);
        ok = false;
      }
    };
    // Regression guards below the measured figures (seed 1, 2026-12-21,
    // walls4: found 0.990, precision 0.996, offset 2.3 mm, type 1.000);
    // --targets asks for the (docs/benchmarks.md "Walls", held-out
    // seeds).
    need(s.found_share() >= (f.targets ? 0.95 : 0.975), "found share below the bound");
    need(s.precision() >= (f.targets ? 0.95 : 0.985), "precision below the bound");
    need(s.mean_offset <= (f.targets ? 0.03 : 0.01), "mean offset above the bound");
    need(s.type_accuracy() >= (f.targets ? 0.90 : 0.97), "type accuracy below the bound");
    return ok ? 0 : 1;
  }
  return 0;
}

}  // namespace
}  // namespace cartomatic::bench

int main(int argc, char** argv) {
  cartomatic::bench::Flags f;
  CLI::App app{"walls_bench: walls against the simulated world's faces"};
  app.add_option("--seed", f.seed, "building and sampling seed");
  app.add_option("--glass", f.glass, "share of rooms with a glass front");
  app.add_option("--robots", f.robots, "robots the keyframes are spread over")
      ->check(CLI::PositiveNumber);
  app.add_option("--spacing", f.spacing, "keyframe grid spacing (m)")->check(CLI::PositiveNumber);
  app.add_option("--sigma-xy", f.sigma_xy, "keyframe position error sigma (m)");
  app.add_option("--sigma-theta", f.sigma_theta, "keyframe heading error sigma (rad)");
  app.add_flag("--json", f.json, "print JSON");
  app.add_option("--picture", f.picture, "draw the map, the true faces and the walls (PNG)");
  app.add_option("--map", f.map, "extract walls from this ROS map (YAML) instead, map only");
  app.add_flag("--misses", f.misses, "list the missed stretches of the true faces");
  app.add_flag("--rgbd", f.rgbd, "Kinect frames too: type accuracy without and with colour");
  app.add_option("--paint-remission", f.paint_remission,
                 "every paint's LIDAR remission (0: the catalogue's 0.60-0.80)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("--check", f.check, "fail below the regression bounds");
  app.add_flag("--targets", f.targets, "with --check: the issue's targets instead");
  CLI11_PARSE(app, argc, argv);
  return cartomatic::bench::Run(f);
}
