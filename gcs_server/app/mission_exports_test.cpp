#include "gcs_server/app/mission_exports.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "gcs_server/app/station_backend.h"
#include "gcs_server/station/testing/room_scan.h"
#include "gcs_server/storage/mission_store.h"
#include "shared/core/wall_types.h"
#include "shared/io/ply_writer.h"
#include "shared/io/ros_map.h"

namespace cartomatic::gcs {
namespace {

using nlohmann::json;

// The room every keyframe sees: walls on x = 0, x = kW, y = 0, y = kH.
constexpr double kW = 6.0;
constexpr double kH = 4.0;

// 1440 beams (0.25°): under a 5 cm cell apart on the far walls.
LaserScan RoomScan(const Pose2& pose) { return testing::RoomScan(pose, kW, kH, 1440); }

RobotStatus State(const std::string& mode, double t, const Pose2& pose) {
  RobotStatus s;
  s.robot = 0;
  s.mode = RobotModeFromName(mode).value();
  s.stamp = TimeFromSeconds(t);
  s.pose = pose;
  return s;
}

// An RGB-D keyframe of the room (walls and floor) from `pose`: exact depths,
// walls red, floor grey.
RgbdKeyframe RoomRgbd(uint32_t seq, double t, const Pose2& pose) {
  RgbdKeyframe k;
  k.seq = seq;
  k.pose = pose;
  k.camera_in_robot = NominalCameraInRobot();
  RgbdFrame& f = k.frame;
  f.stamp = TimeFromSeconds(t);
  f.intrinsics = CameraIntrinsics::FromFieldOfView(80, 60, 57.0 * M_PI / 180, 43.0 * M_PI / 180);
  f.depth_mm.assign(f.intrinsics.PixelCount(), 0);
  f.rgb.assign(3 * f.intrinsics.PixelCount(), 0);
  const Eigen::Isometry3d cam = LiftPose2(pose) * k.camera_in_robot;
  const Eigen::Vector3d o = cam.translation();
  for (int v = 0; v < 60; ++v) {
    for (int u = 0; u < 80; ++u) {
      const Eigen::Vector3d d = cam.linear() * f.intrinsics.Ray(u, v);
      double best = 1e9;
      bool floor = false;
      auto consider = [&](double tt, bool is_floor) {
        if (tt > 1e-9 && tt < best) best = tt, floor = is_floor;
      };
      if (d.x() > 1e-9) consider((kW - o.x()) / d.x(), false);
      if (d.x() < -1e-9) consider(-o.x() / d.x(), false);
      if (d.y() > 1e-9) consider((kH - o.y()) / d.y(), false);
      if (d.y() < -1e-9) consider(-o.y() / d.y(), false);
      if (d.z() < -1e-9) consider(-o.z() / d.z(), true);
      if (best < 0.5 || best > 4.5) continue;  // Depth = t: the ray has unit z.
      const size_t i = static_cast<size_t>(v) * 80 + u;
      f.depth_mm[i] = static_cast<uint16_t>(std::lround(best * 1000));
      f.rgb[3 * i] = floor ? 90 : 200;
      f.rgb[3 * i + 1] = floor ? 90 : 30;
      f.rgb[3 * i + 2] = floor ? 90 : 30;
    }
  }
  return k;
}

// Distance of p to the room's surfaces (walls and floor).
double RoomDistance(const io::ColoredPoint& p) {
  return std::min({std::abs(p.x), std::abs(p.x - static_cast<float>(kW)), std::abs(p.y),
                   std::abs(p.y - static_cast<float>(kH)), std::abs(p.z)});
}

bool HaveUnzip() { return std::system("command -v unzip > /dev/null 2>&1") == 0; }

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A finished mission of one robot that drove through the room, with the
// downloads served the way the HTTP layer gets them (the station's Backend).
class MissionExportsTest : public ::testing::Test {
 protected:
  MissionExportsTest()
      : station_(
            NewMemoryMissionStore(), [](const MissionCommand&) { return Status::Ok(); }, &clock_),
        backend_(NewStationBackend(station_)) {
    dir_ = std::filesystem::temp_directory_path() /
           ("mission_exports_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  ~MissionExportsTest() override { std::filesystem::remove_all(dir_); }

  int64_t RunMission() {
    station_.OnRobotState(State("idle", 1.0, Pose2(1, 1, 0)));
    StartMissionRequest request;
    EXPECT_TRUE(station_.StartMission(request, "session 2").ok());
    const int64_t id = *station_.live_mission();
    const std::vector<Pose2> route = {Pose2(1.0, 1.0, 0.0), Pose2(3.0, 2.0, 0.7),
                                      Pose2(5.0, 3.0, 2.0), Pose2(2.0, 3.0, -1.0),
                                      Pose2(4.5, 1.0, 3.0)};
    for (size_t k = 0; k < route.size(); ++k) {
      const double t = 2.0 + 2.0 * static_cast<double>(k);
      station_.OnRobotState(State("exploring", t, route[k]));
      Keyframe keyframe;
      keyframe.seq = static_cast<uint32_t>(k);
      keyframe.stamp = TimeFromSeconds(t);
      keyframe.pose = route[k];
      keyframe.scan = RoomScan(route[k]);
      station_.OnKeyframe(0, keyframe);
      if (rgbd_) station_.OnRgbdKeyframe(0, RoomRgbd(static_cast<uint32_t>(k), t, route[k]));
      if (rgbd_ && k == 2) {
        // During the mission: the dashboard's 3D view polls this.
        const Download live = Get(id, "map3d.ply");
        Result<std::vector<io::ColoredPoint>> points = io::ParsePly(live.body);
        EXPECT_TRUE(points.ok() && !points->empty()) << points.status().ToString();
      }
      clock_.Advance(std::chrono::seconds(2));
      station_.Tick();
    }
    station_.OnRobotState(State("done", 20.0, route.back()));
    station_.Tick();
    EXPECT_FALSE(station_.live_mission());
    return id;
  }

  Download Get(int64_t mission, const std::string& name) {
    Result<Download> d = backend_->GetDownload(mission, name);
    EXPECT_TRUE(d.ok()) << name << ": " << d.status().ToString();
    return d.ok() ? std::move(d).value() : Download{};
  }

  std::string Save(const std::string& name, const std::string& bytes) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }

  bool rgbd_ = false;                           // RunMission sends RGB-D keyframes too.
  ManualClock clock_{TimeFromSeconds(1.77e9)};  // 2026.
  GroundStation station_;
  std::unique_ptr<Backend> backend_;
  std::filesystem::path dir_;
};

// The downloaded map, read back with the ROS map reader, has the room that
// was inserted: its four walls occupied, its inside free, beyond the walls
// unknown.
TEST_F(MissionExportsTest, MapPgmHoldsTheWallsAndFreeSpaceThatWereInserted) {
  const int64_t id = RunMission();
  const Download pgm = Get(id, "map.pgm");
  const Download yaml = Get(id, "map.yaml");
  EXPECT_EQ(pgm.content_type, "image/x-portable-graymap");
  EXPECT_EQ(pgm.filename, "mission-" + std::to_string(id) + "-map.pgm");
  EXPECT_EQ(yaml.content_type, "application/x-yaml");
  ASSERT_EQ(pgm.body.substr(0, 2), "P5");
  Save("map.pgm", pgm.body);
  Result<io::LoadedMap> loaded = io::LoadRosMap(Save("map.yaml", yaml.body));
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  const Grid2D<uint8_t>& map = loaded->occupancy;
  EXPECT_DOUBLE_EQ(map.limits().resolution(), 0.05);
  auto at = [&](double x, double y) {
    return map.ValueOr(map.limits().WorldToCell({x, y}), kUnknownCell);
  };
  // Each wall, sampled every 5 cm away from the corners: one of the two cells
  // either side of the wall line is occupied (a hit lands on one of them).
  auto wall_at = [&](double x, double y, bool vertical) {
    const double e = 0.02;
    return vertical ? (at(x - e, y) == 100 || at(x + e, y) == 100)
                    : (at(x, y - e) == 100 || at(x, y + e) == 100);
  };
  int wall_samples = 0, wall_hits = 0;
  for (double s = 0.3; s <= kH - 0.3; s += 0.05) {
    wall_samples += 2;
    wall_hits += wall_at(0.0, s, true) + wall_at(kW, s, true);
  }
  for (double s = 0.3; s <= kW - 0.3; s += 0.05) {
    wall_samples += 2;
    wall_hits += wall_at(s, 0.0, false) + wall_at(s, kH, false);
  }
  EXPECT_EQ(wall_hits, wall_samples) << "every sampled wall point is occupied";
  // The inside, 30 cm off the walls, is free everywhere.
  int inside = 0, free = 0;
  for (double x = 0.3; x <= kW - 0.3; x += 0.1) {
    for (double y = 0.3; y <= kH - 0.3; y += 0.1) {
      ++inside;
      free += at(x, y) == 0 ? 1 : 0;
    }
  }
  EXPECT_EQ(free, inside);
  // No beam goes through a wall: beyond them the map is unknown.
  for (const auto& [x, y] : {std::pair{-0.5, 2.0}, std::pair{kW + 0.5, 2.0}, std::pair{3.0, -0.5},
                             std::pair{3.0, kH + 0.5}}) {
    EXPECT_EQ(at(x, y), kUnknownCell) << x << ", " << y;
  }
  // And it is the station's map, cell for cell, classified as map_server reads it.
  Result<Grid2D<uint8_t>> station_map = station_.MissionMap(id);
  ASSERT_TRUE(station_map.ok());
  ASSERT_EQ(map.limits().width(), station_map->limits().width());
  ASSERT_EQ(map.limits().height(), station_map->limits().height());
  EXPECT_NEAR(map.limits().origin().x(), station_map->limits().origin().x(), 1e-6);
  EXPECT_NEAR(map.limits().origin().y(), station_map->limits().origin().y(), 1e-6);
  for (int j = 0; j < map.limits().height(); ++j) {
    for (int i = 0; i < map.limits().width(); ++i) {
      const uint8_t v = station_map->at(i, j);
      const uint8_t expected = v == kUnknownCell ? kUnknownCell : v <= 25 ? 0 : v >= 65 ? 100 : 255;
      ASSERT_EQ(map.at(i, j), expected) << i << ", " << j;
    }
  }
}

TEST_F(MissionExportsTest, PngIsTheSameImageAsThePgm) {
  const int64_t id = RunMission();
  const Download png = Get(id, "map.png");
  EXPECT_EQ(png.content_type, "image/png");
  const cv::Mat from_png = cv::imread(Save("map.png", png.body), cv::IMREAD_UNCHANGED);
  const cv::Mat from_pgm =
      cv::imread(Save("map.pgm", Get(id, "map.pgm").body), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(from_png.empty());
  ASSERT_FALSE(from_pgm.empty());
  ASSERT_EQ(from_png.type(), CV_8UC1);
  ASSERT_EQ(from_png.size(), from_pgm.size());
  EXPECT_EQ(cv::countNonZero(from_png != from_pgm), 0);
}

TEST_F(MissionExportsTest, JsonFilesCarryTheMissionsRecords) {
  const int64_t id = RunMission();
  const json trajectories = json::parse(Get(id, "trajectories.json").body);
  ASSERT_TRUE(trajectories["robots"].contains("0"));
  const json& poses = trajectories["robots"]["0"];
  ASSERT_GE(poses.size(), 5u);                       // One per RobotState at least 1 s apart.
  EXPECT_DOUBLE_EQ(poses[1][0].get<double>(), 4.0);  // t of the second waypoint.
  EXPECT_DOUBLE_EQ(poses[1][1].get<double>(), 3.0);  // x.
  EXPECT_DOUBLE_EQ(poses[1][2].get<double>(), 2.0);  // y.
  EXPECT_DOUBLE_EQ(poses[1][3].get<double>(), 0.7);  // theta.

  const json coverage = json::parse(Get(id, "coverage.json").body)["samples"];
  ASSERT_GE(coverage.size(), 2u);
  double last_t = -1;
  for (const json& s : coverage) {
    ASSERT_EQ(s.size(), 3u);
    EXPECT_GT(s[0].get<double>(), last_t);
    last_t = s[0].get<double>();
    EXPECT_LE(s[1].get<double>(), (kW + 0.2) * (kH + 0.2)) << "no more than the room";
    EXPECT_TRUE(s[2].is_null()) << "no reference floor plan";
  }
  EXPECT_GT(coverage.back()[1].get<double>(), 0.8 * kW * kH);

  const json events = json::parse(Get(id, "events.json").body)["events"];
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front()["kind"], "command");
  EXPECT_EQ(events.front()["who"], "session 2");
  EXPECT_EQ(events.front()["wall_ms"], int64_t{1770000000000});
  EXPECT_FALSE(events.front().contains("mission"));
  EXPECT_EQ(events.back()["message"], "mission " + std::to_string(id) + " finished (all_finished)");
}

// The bundle, unpacked by Info-ZIP's unzip (an implementation that is not ours).
TEST_F(MissionExportsTest, BundleHoldsEveryFileAsDownloadedAlone) {
  if (!HaveUnzip()) GTEST_SKIP() << "unzip is not installed";
  const int64_t id = RunMission();
  const Download bundle = Get(id, "bundle.zip");
  EXPECT_EQ(bundle.content_type, "application/zip");
  EXPECT_EQ(bundle.filename, "mission-" + std::to_string(id) + ".zip");
  const std::string zip = Save("bundle.zip", bundle.body);
  ASSERT_EQ(std::system(("unzip -q -o " + zip + " -d " + (dir_ / "x").string()).c_str()), 0);
  const std::filesystem::path folder = dir_ / "x" / ("mission-" + std::to_string(id));
  for (const std::string name : {"map.pgm", "map.yaml", "map.png", "trajectories.json",
                                 "coverage.json", "events.json", "walls.geojson"}) {
    EXPECT_EQ(ReadFile(folder / name), Get(id, name).body) << name;
  }
  const json mission = json::parse(ReadFile(folder / "mission.json"));
  EXPECT_EQ(mission["id"], id);
  EXPECT_EQ(mission["state"], "finished");
  EXPECT_EQ(mission["end_reason"], "all_finished");
}

TEST_F(MissionExportsTest, MissingMapsAndUnknownNames) {
  station_.OnRobotState(State("idle", 1.0, Pose2(1, 1, 0)));
  ASSERT_TRUE(station_.StartMission(StartMissionRequest{}, "s").ok());
  const int64_t id = *station_.live_mission();
  EXPECT_EQ(backend_->GetDownload(id, "map.pgm").status().code(), StatusCode::kNotFound)
      << "no keyframe yet: no map";
  EXPECT_EQ(backend_->GetDownload(id, "passwd").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(backend_->GetDownload(id, "mission.json").status().code(), StatusCode::kNotFound)
      << "only inside the bundle";
  EXPECT_EQ(backend_->GetDownload(id + 5, "map.pgm").status().code(), StatusCode::kNotFound);
  // Issue 15: no map, no topology.
  EXPECT_EQ(backend_->GetDownload(id, "topology.json").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(backend_->GetDownload(id + 5, "topology.json").status().code(), StatusCode::kNotFound);
  if (!HaveUnzip()) return;
  // The bundle of a mission without a map leaves the map files out.
  const std::string zip = Save("empty.zip", Get(id, "bundle.zip").body);
  ASSERT_EQ(std::system(("unzip -q -o " + zip + " -d " + (dir_ / "y").string()).c_str()), 0);
  const std::filesystem::path folder = dir_ / "y" / ("mission-" + std::to_string(id));
  EXPECT_FALSE(std::filesystem::exists(folder / "map.pgm"));
  EXPECT_TRUE(std::filesystem::exists(folder / "events.json"));
  EXPECT_TRUE(std::filesystem::exists(folder / "mission.json"));
}

// Issue 14 §4: the coloured 3D map, during and after the mission, in the
// bundle; its points lie on the room's surfaces.
TEST_F(MissionExportsTest, Map3dPlyHoldsTheRoomsSurfaces) {
  rgbd_ = true;
  const int64_t id = RunMission();
  const Download ply = Get(id, "map3d.ply");
  EXPECT_EQ(ply.filename, "mission-" + std::to_string(id) + "-map3d.ply");
  EXPECT_EQ(ply.body.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  Result<std::vector<io::ColoredPoint>> points = io::ParsePly(ply.body);
  ASSERT_TRUE(points.ok()) << points.status().ToString();
  ASSERT_GT(points->size(), 1000u);
  std::vector<double> distances;
  size_t red = 0;
  for (const io::ColoredPoint& p : *points) {
    distances.push_back(RoomDistance(p));
    if (p.r == 200 && p.g == 30) ++red;
  }
  std::sort(distances.begin(), distances.end());
  // Exact depths, mm quantisation, the robots' true poses (the station's
  // graph may move them by millimetres). A voxel at an edge of the room
  // averages two surfaces' points: the tail, not the bulk.
  EXPECT_LT(distances[distances.size() * 95 / 100], 0.005);
  EXPECT_LT(distances.back(), 0.03);
  EXPECT_GT(red, points->size() / 4);
  Result<std::vector<io::ColoredPoint>> voxels = io::ParsePly(Get(id, "map3d_voxels.ply").body);
  ASSERT_TRUE(voxels.ok());
  EXPECT_EQ(voxels->size(), points->size());
  if (!HaveUnzip()) return;
  const std::string zip = Save("bundle3d.zip", Get(id, "bundle.zip").body);
  ASSERT_EQ(std::system(("unzip -q -o " + zip + " -d " + (dir_ / "z").string()).c_str()), 0);
  const std::filesystem::path folder = dir_ / "z" / ("mission-" + std::to_string(id));
  EXPECT_EQ(ReadFile(folder / "map3d.ply"), ply.body);
  EXPECT_TRUE(std::filesystem::exists(folder / "map3d_voxels.ply"));
}

TEST_F(MissionExportsTest, Map3dPlyWithoutRgbdIsNotFoundWithTheReason) {
  const int64_t id = RunMission();
  const Result<Download> d = backend_->GetDownload(id, "map3d.ply");
  EXPECT_EQ(d.status().code(), StatusCode::kNotFound);
  EXPECT_NE(d.status().message().find("no RGB-D keyframe"), std::string::npos)
      << d.status().ToString();
}

// Issue 15 §3–4: topology.json of the one-room mission — one room, its
// outline inside the walls, no door — and in the bundle.
TEST_F(MissionExportsTest, TopologyJsonHoldsTheRoom) {
  const int64_t id = RunMission();
  const Download d = Get(id, "topology.json");
  EXPECT_EQ(d.content_type, "application/json");
  EXPECT_EQ(d.filename, "mission-" + std::to_string(id) + "-topology.json");
  const json t = json::parse(d.body);
  EXPECT_EQ(t["frame"], "cartomatic mission frame, metres");
  ASSERT_EQ(t["spaces"].size(), 1u) << d.body;
  const json& room = t["spaces"][0];
  EXPECT_EQ(room["kind"], "room");
  EXPECT_EQ(room["label"], "room 1");
  // The 6 x 4 m room, less the wall cells the scans blur.
  EXPECT_GT(room["area_m2"].get<double>(), 18.0);
  EXPECT_LT(room["area_m2"].get<double>(), 24.5);
  EXPECT_NEAR(room["centroid"][0].get<double>(), kW / 2, 0.3);
  EXPECT_NEAR(room["centroid"][1].get<double>(), kH / 2, 0.3);
  ASSERT_GE(room["polygon"].size(), 4u);
  for (const json& p : room["polygon"]) {
    EXPECT_GT(p[0].get<double>(), -0.1);
    EXPECT_LT(p[0].get<double>(), kW + 0.1);
  }
  EXPECT_TRUE(t["doors"].empty());
  EXPECT_TRUE(t["edges"].empty());
  if (!HaveUnzip()) return;
  const std::string zip = Save("bundle_topology.zip", Get(id, "bundle.zip").body);
  ASSERT_EQ(std::system(("unzip -q -o " + zip + " -d " + (dir_ / "t").string()).c_str()), 0);
  const std::filesystem::path folder = dir_ / "t" / ("mission-" + std::to_string(id));
  EXPECT_EQ(json::parse(ReadFile(folder / "topology.json"))["spaces"].size(), 1u);
}

}  // namespace
}  // namespace cartomatic::gcs

namespace cartomatic::gcs {
namespace {

// Issue 15 §2: walls.geojson of the room mission holds its four walls, in
// the mission frame, with the properties the dashboard reads; in the bundle.
TEST_F(MissionExportsTest, WallsGeoJsonHoldsTheRoomsFourWalls) {
  const int64_t id = RunMission();
  const Download d = Get(id, "walls.geojson");
  EXPECT_EQ(d.content_type, "application/geo+json");
  EXPECT_EQ(d.filename, "mission-" + std::to_string(id) + "-walls.geojson");
  const json g = json::parse(d.body);
  EXPECT_EQ(g["type"], "FeatureCollection");
  EXPECT_EQ(g["frame"], "cartomatic mission frame, metres (not WGS 84)");
  double on_walls = 0.0, total = 0.0;
  for (const json& f : g["features"]) {
    EXPECT_EQ(f["type"], "Feature");
    EXPECT_EQ(f["geometry"]["type"], "LineString");
    const json& c = f["geometry"]["coordinates"];
    ASSERT_EQ(c.size(), 2u);
    const Eigen::Vector2d a(c[0][0].get<double>(), c[0][1].get<double>());
    const Eigen::Vector2d b(c[1][0].get<double>(), c[1][1].get<double>());
    const json& p = f["properties"];
    for (const char* key : {"id", "type", "confidence", "length_m", "offset_sigma_m",
                            "angle_sigma_rad", "robots", "observations"}) {
      EXPECT_TRUE(p.contains(key)) << key;
    }
    EXPECT_TRUE(IsWallType(p["type"].get<std::string>())) << p["type"];
    EXPECT_GE(p["confidence"].get<double>(), 0.0);
    EXPECT_LE(p["confidence"].get<double>(), 1.0);
    EXPECT_NEAR(p["length_m"].get<double>(), (b - a).norm(), 0.002);
    const double len = (b - a).norm();
    total += len;
    const auto on = [](const Eigen::Vector2d& q) {
      return std::min({std::abs(q.x()), std::abs(q.x() - kW), std::abs(q.y()),
                       std::abs(q.y() - kH)}) < 0.05;
    };
    if (on(a) && on(b) && on(0.5 * (a + b))) on_walls += len;
  }
  EXPECT_GE(g["features"].size(), 4u);
  EXPECT_GT(total, 0.9 * 2 * (kW + kH)) << "the room's perimeter";
  EXPECT_GT(on_walls, 0.95 * total);
}

// walls4: the station's timer keeps the live mission's topology up to date,
// so that nothing is computed when the dashboard or a download asks.
TEST_F(MissionExportsTest, TheTimerComputesTheLiveTopology) {
  station_.OnRobotState(State("idle", 1.0, Pose2(1, 1, 0)));
  ASSERT_TRUE(station_.StartMission(StartMissionRequest{}, "session 2").ok());
  const int64_t id = *station_.live_mission();
  EXPECT_EQ(station_.CachedTopology(id), nullptr);
  Keyframe keyframe;
  keyframe.stamp = TimeFromSeconds(2.0);
  keyframe.pose = Pose2(3.0, 2.0, 0.7);
  keyframe.scan = RoomScan(keyframe.pose);
  station_.OnRobotState(State("exploring", 2.0, keyframe.pose));
  station_.OnKeyframe(0, keyframe);
  clock_.Advance(std::chrono::seconds(1));
  station_.Tick();
  const std::shared_ptr<const TopologySnapshot> first = station_.CachedTopology(id);
  ASSERT_NE(first, nullptr) << "no topology after a tick of a live mission with a map";
  EXPECT_FALSE(first->final);
  EXPECT_GE(first->topology.spaces.size(), 1u);
  // Within min_interval the tick computes nothing new; after it, again.
  clock_.Advance(std::chrono::seconds(1));
  station_.Tick();
  EXPECT_EQ(station_.CachedTopology(id), first);
  clock_.Advance(std::chrono::seconds(5));
  station_.Tick();
  const std::shared_ptr<const TopologySnapshot> second = station_.CachedTopology(id);
  ASSERT_NE(second, nullptr);
  EXPECT_NE(second, first);
  EXPECT_GT(second->computed, first->computed);
}

}  // namespace
}  // namespace cartomatic::gcs

namespace cartomatic::gcs {
namespace {

// walls5 (issue 15 §2): a mission without RGB-D keyframes keeps the LIDAR's
// types on its final walls (the colour cue, station_walls_glue.cpp, has no
// 3D map to sample: kNotFound is not an error). The room's scans carry no
// remission, so every wall stays unknown: none is brick.
double BrickShare(const std::string& geojson, double* total) {
  const json g = json::parse(geojson);
  double brick = 0.0;
  *total = 0.0;
  for (const json& f : g["features"]) {
    const double len = f["properties"]["length_m"].get<double>();
    *total += len;
    if (f["properties"]["type"] == "brick") brick += len;
  }
  return *total > 0 ? brick / *total : 0.0;
}

TEST_F(MissionExportsTest, FinalWallsWithoutRgbdKeepTheLidarTypes) {
  const int64_t id = RunMission();
  double total = 0.0;
  EXPECT_EQ(BrickShare(Get(id, "walls.geojson").body, &total), 0.0);
  EXPECT_GT(total, 0.9 * 2 * (kW + kH)) << "the room's perimeter";
}

}  // namespace
}  // namespace cartomatic::gcs
