// objects.json, its crops and the dashboard's poll through the station and
// its backend (issue 16 §4): what the robots detected, fused, served.
#include "gcs_server/app/objects_export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "gcs_server/app/station_backend.h"
#include "gcs_server/storage/mission_store.h"

namespace cartomatic::gcs {
namespace {

using nlohmann::json;

RobotStatus State(const std::string& mode, double t, const Pose2& pose) {
  RobotStatus s;
  s.robot = 0;
  s.mode = RobotModeFromName(mode).value();
  s.stamp = TimeFromSeconds(t);
  s.pose = pose;
  return s;
}

// Robot 0 at `pose` sees an object at `centre` (mission frame) of class `cls`.
ObjectDetection Seen(uint32_t seq, double t, const Pose2& pose, const Eigen::Vector2d& centre,
                     int cls, bool crop) {
  ObjectDetection d;
  d.seq = seq;
  d.stamp = TimeFromSeconds(t);
  d.robot_pose = pose;
  d.footprint_centre = pose.inverse() * centre;
  d.footprint_half = Eigen::Vector2d(0.2, 0.15);
  d.footprint_yaw = -pose.theta();
  d.height = 0.45;
  d.position_sigma = 0.03;
  d.class_probabilities.fill(0.04F);
  d.class_probabilities[static_cast<size_t>(cls)] = 0.8F;
  d.objectness = 0.95F;
  d.num_points = 300 + static_cast<int>(seq);
  if (crop) {
    d.crop.width = 12;
    d.crop.height = 10;
    d.crop.rgb.assign(12 * 10 * 3, static_cast<uint8_t>(40 + cls * 30));
  }
  return d;
}

bool HaveUnzip() { return std::system("command -v unzip > /dev/null 2>&1") == 0; }

std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class ObjectsExportTest : public ::testing::Test {
 protected:
  ObjectsExportTest()
      : station_(
            NewMemoryMissionStore(), [](const MissionCommand&) { return Status::Ok(); }, &clock_),
        backend_(NewStationBackend(station_)) {
    dir_ = std::filesystem::temp_directory_path() /
           ("objects_export_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  ~ObjectsExportTest() override { std::filesystem::remove_all(dir_); }

  int64_t StartMission() {
    station_.OnRobotState(State("idle", 1.0, Pose2(1, 1, 0)));
    EXPECT_TRUE(station_.StartMission(StartMissionRequest{}, "session 2").ok());
    station_.OnRobotState(State("exploring", 2.0, Pose2(1, 1, 0)));
    return *station_.live_mission();
  }

  // A box at (3, 1) seen 4 times, a ball at (2, 3) seen 3 times, a single
  // spurious view at (5, 5).
  void Detect() {
    uint32_t seq = 0;
    for (int i = 0; i < 4; ++i) {
      const Pose2 pose(1.0, 1.0 + 0.1 * i, 0.1 * i);
      station_.OnObjectDetection(0, Seen(seq++, 2 + i, pose, {3.0, 1.0}, 2, i == 1));
      if (i < 3) station_.OnObjectDetection(0, Seen(seq++, 2.5 + i, pose, {2.0, 3.0}, 3, false));
    }
    station_.OnObjectDetection(0, Seen(seq++, 9, Pose2(1, 1, 0), {5.0, 5.0}, 0, true));
  }

  void EndMission() {
    station_.OnRobotState(State("done", 20.0, Pose2(1, 1, 0)));
    station_.Tick();
    EXPECT_FALSE(station_.live_mission());
  }

  Download Get(int64_t mission, const std::string& name) {
    Result<Download> d = backend_->GetDownload(mission, name);
    EXPECT_TRUE(d.ok()) << name << ": " << d.status().ToString();
    return d.ok() ? std::move(d).value() : Download{};
  }

  ManualClock clock_{TimeFromSeconds(1.77e9)};
  GroundStation station_;
  std::unique_ptr<Backend> backend_;
  std::filesystem::path dir_;
};

TEST_F(ObjectsExportTest, ObjectsJsonHoldsTheFusedObjects) {
  const int64_t id = StartMission();
  Detect();
  EndMission();
  const Download d = Get(id, "objects.json");
  EXPECT_EQ(d.content_type, "application/json");
  EXPECT_EQ(d.filename, "mission-" + std::to_string(id) + "-objects.json");
  const json doc = json::parse(d.body);
  EXPECT_EQ(doc["frame"], "mission");
  ASSERT_EQ(doc["objects"].size(), 2u) << "the single view is not an object yet";
  const json& box = doc["objects"][0];
  EXPECT_EQ(box["id"], 1);
  EXPECT_EQ(box["class"], "box");
  EXPECT_GT(box["confidence"].get<double>(), 0.9);
  EXPECT_EQ(box["class_probabilities"].size(), static_cast<size_t>(kNumObjectClasses));
  EXPECT_NEAR(box["position"][0].get<double>(), 3.0, 1e-3);
  EXPECT_NEAR(box["position"][1].get<double>(), 1.0, 1e-3);
  EXPECT_EQ(box["footprint"]["centre"], box["position"]);
  EXPECT_NEAR(box["footprint"]["half"][0].get<double>(), 0.2, 1e-3);
  EXPECT_NEAR(box["height_m"].get<double>(), 0.45, 1e-3);
  EXPECT_EQ(box["views"], 4);
  EXPECT_EQ(box["robots"], json::array({0}));
  EXPECT_EQ(box["first_seen"], 2.0);
  EXPECT_EQ(box["last_seen"], 5.0);
  EXPECT_EQ(box["crop"], "objects/1.png");
  const json& ball = doc["objects"][1];
  EXPECT_EQ(ball["class"], "ball");
  EXPECT_EQ(ball["views"], 3);
  EXPECT_TRUE(ball["crop"].is_null());
  EXPECT_EQ(doc["stats"]["detections"], 8);
  // The crop on its own, a PNG of the view.
  const Download png = Get(id, "objects/1.png");
  EXPECT_EQ(png.content_type, "image/png");
  const std::vector<uchar> bytes(png.body.begin(), png.body.end());
  const cv::Mat image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  ASSERT_EQ(image.cols, 12);
  EXPECT_EQ(image.at<cv::Vec3b>(0, 0)[2], 100);  // Red of the box's crop.
  EXPECT_EQ(backend_->GetDownload(id, "objects/2.png").status().code(), StatusCode::kNotFound)
      << "the ball has no crop";
  EXPECT_EQ(backend_->GetDownload(id, "objects/9.png").status().code(), StatusCode::kNotFound);
}

TEST_F(ObjectsExportTest, PollAnswersUnchangedUntilADetectionArrives) {
  const int64_t id = StartMission();
  EXPECT_EQ(backend_->ObjectsPoll(id, std::nullopt).status().code(), StatusCode::kNotFound);
  Detect();
  Result<std::string> first = backend_->ObjectsPoll(id, std::nullopt);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  const uint64_t version = json::parse(*first)["version"].get<uint64_t>();
  const json same = json::parse(backend_->ObjectsPoll(id, version).value());
  EXPECT_EQ(same["unchanged"], true);
  EXPECT_FALSE(same.contains("objects"));
  station_.OnObjectDetection(0, Seen(50, 12, Pose2(1, 1, 0), {5.0, 5.0}, 0, false));
  const json next = json::parse(backend_->ObjectsPoll(id, version).value());
  EXPECT_GT(next["version"].get<uint64_t>(), version);
  EXPECT_EQ(next["objects"].size(), 3u) << "the second view of (5, 5) confirms it";
}

TEST_F(ObjectsExportTest, BundleHoldsObjectsJsonAndTheCrops) {
  if (!HaveUnzip()) GTEST_SKIP() << "unzip is not installed";
  const int64_t id = StartMission();
  Detect();
  EndMission();
  const std::string zip = (dir_ / "b.zip").string();
  std::ofstream(zip, std::ios::binary) << Get(id, "bundle.zip").body;
  ASSERT_EQ(std::system(("unzip -q -o " + zip + " -d " + (dir_ / "x").string()).c_str()), 0);
  const std::filesystem::path folder = dir_ / "x" / ("mission-" + std::to_string(id));
  EXPECT_EQ(ReadFile(folder / "objects.json"), Get(id, "objects.json").body);
  EXPECT_EQ(ReadFile(folder / "objects" / "1.png"), Get(id, "objects/1.png").body);
  EXPECT_FALSE(std::filesystem::exists(folder / "objects" / "2.png"));
}

TEST_F(ObjectsExportTest, AMissionWithoutDetectionsHasNoObjectsJson) {
  const int64_t id = StartMission();
  EndMission();
  const Result<Download> d = backend_->GetDownload(id, "objects.json");
  EXPECT_EQ(d.status().code(), StatusCode::kNotFound);
  EXPECT_NE(d.status().message().find("no detections arrived"), std::string::npos);
  EXPECT_TRUE(backend_->GetDownload(id, "bundle.zip").ok()) << "the bundle leaves it out";
}

}  // namespace
}  // namespace cartomatic::gcs
