// The simulated-drive benchmark of Slam-O-matic (issue 3, docs/benchmarks.md):
// a 5-minute route through hospital_section per seed (slam_drive.h), printing
// the trajectory error, the distance driven, the map's walls against the floor
// plan and the time spent in SLAM. Not a Google Benchmark: the figures are the
// accuracy, and one drive is one measurement. With --max-ate, --min-precision
// or --min-recall it fails (exit 1) when a seed's figure is past the threshold
// (the CTest smoke run; a drive is deterministic, so the figures repeat). Exit
// 77 when the map is missing (CTest: skipped).
//
//   slam_drive_bench [--seconds 300] [--seeds 1,2,3] [--map maps/hospital_section.yaml]
//                    [--wander] [--config FILE] [--png DIR]
//                    [--max-ate M] [--min-precision P] [--min-recall R]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "robot/slam/slam_options_json.h"
#include "shared/io/file_util.h"
#include "shared/io/ros_map.h"
#include "tests/bench/bench_data.h"
#include "tests/bench/slam_drive.h"

namespace cartomatic {
namespace {

using evaluation::AnyNear;

// The floor plan coloured by the comparison, as CompareWithFloorPlan counts
// it: recalled walls black, missed walls red, mapped obstacles away from any
// wall blue, mapped free space white, the rest grey.
void WriteDiagnosis(const std::string& path, const Grid2D<uint8_t>& walls,
                    const testing::SlamDriveResult& r) {
  const MapLimits& w = walls.limits();
  const double cell = std::max(w.resolution(), r.obstacles.limits().resolution());
  const double tol = cell + 0.5 * std::min(w.resolution(), r.obstacles.limits().resolution());
  cv::Mat image(w.height(), w.width(), CV_8UC3, cv::Scalar(190, 190, 190));
  for (int j = 0; j < w.height(); ++j)
    for (int i = 0; i < w.width(); ++i) {
      const Eigen::Vector2d c = w.CellCenter(CellIndex(i, j));
      cv::Vec3b& px = image.at<cv::Vec3b>(w.height() - 1 - j, i);
      const CellIndex m = r.obstacles.limits().WorldToCell(c);
      if (walls.at(i, j)) {
        if (!AnyNear(r.free, c, tol + cell)) {
          px = cv::Vec3b(120, 120, 120);
        } else {
          px = AnyNear(r.obstacles, c, tol) ? cv::Vec3b(0, 0, 0) : cv::Vec3b(0, 0, 255);
        }
      } else if (r.obstacles.ValueOr(m, 0)) {
        px = AnyNear(walls, c, tol) ? cv::Vec3b(0, 160, 0) : cv::Vec3b(255, 0, 0);
      } else if (r.free.ValueOr(m, 0)) {
        px = cv::Vec3b(255, 255, 255);
      }
    }
  cv::imwrite(path, image);
}

std::vector<uint64_t> ParseSeeds(const std::string& text) {
  std::vector<uint64_t> seeds;
  size_t pos = 0;
  while (pos < text.size()) {
    const size_t comma = text.find(',', pos);
    seeds.push_back(std::strtoull(text.substr(pos, comma - pos).c_str(), nullptr, 10));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return seeds;
}

int Main(int argc, char** argv) {
  testing::SlamDriveOptions options;
  std::vector<uint64_t> seeds = {1, 2, 3};
  std::string map_file = "maps/hospital_section.yaml";
  std::string png_dir;
  // Thresholds on every seed's figures; negative = not checked.
  double max_ate = -1.0, min_precision = -1.0, min_recall = -1.0;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    const bool has_value = k + 1 < argc;
    if (arg == "--seconds" && has_value) {
      options.seconds = std::atof(argv[++k]);
    } else if (arg == "--seeds" && has_value) {
      seeds = ParseSeeds(argv[++k]);
    } else if (arg == "--map" && has_value) {
      map_file = argv[++k];
    } else if (arg == "--wander") {
      options.wander = true;
    } else if (arg == "--config" && has_value) {
      const Result<std::string> text = io::ReadFileToString(argv[++k]);
      if (!text.ok()) {
        std::fprintf(stderr, "%s\n", text.status().ToString().c_str());
        return 1;
      }
      const nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
      const Result<slam::SlamOptions> parsed = slam::ParseSlamOptions(j, options.slam);
      if (!parsed.ok()) {
        std::fprintf(stderr, "%s: %s\n", argv[k], parsed.status().ToString().c_str());
        return 1;
      }
      options.slam = *parsed;
    } else if (arg == "--png" && has_value) {
      png_dir = argv[++k];
    } else if (arg == "--max-ate" && has_value) {
      max_ate = std::atof(argv[++k]);
    } else if (arg == "--min-precision" && has_value) {
      min_precision = std::atof(argv[++k]);
    } else if (arg == "--min-recall" && has_value) {
      min_recall = std::atof(argv[++k]);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--seconds S] [--seeds 1,2,3] [--map maps/X.yaml] [--wander] "
                   "[--config FILE] [--png DIR] [--max-ate M] [--min-precision P] "
                   "[--min-recall R]\n",
                   argv[0]);
      return 2;
    }
  }
  const std::optional<std::string> yaml = bench::DataFile(map_file);
  if (!yaml) {
    std::fprintf(stderr, "%s not found under CARTOMATIC_DATA (default ../shared/data)\n",
                 map_file.c_str());
    return 77;
  }
  const Result<io::LoadedMap> map = io::LoadRosMap(*yaml);
  if (!map.ok()) {
    std::fprintf(stderr, "%s\n", map.status().ToString().c_str());
    return 1;
  }
  std::printf("%s, %.0f s per drive, %s, simulated UTM-30LX with noise, odometry-free\n",
              map_file.c_str(), options.seconds, options.wander ? "wander" : "route");
  std::printf("%5s %7s %6s %9s %8s %8s %6s %6s %9s %9s %6s %9s %6s %7s\n", "seed", "driven",
              "goals", "ate_rmse", "ate_max", "low_conf", "scans", "keyfr", "precision", "recall",
              "walls", "face_rec", "faces", "slam_s");
  double sum_rmse = 0, worst_max = 0, sum_p = 0, sum_r = 0, sum_fr = 0;
  std::vector<std::string> failures;
  auto check = [&](uint64_t seed, const char* figure, double value, bool ok, const char* flag,
                   double threshold) {
    if (ok) return;
    char line[160];
    std::snprintf(line, sizeof(line), "seed %llu: %s %.4f %s %.4f",
                  static_cast<unsigned long long>(seed), figure, value, flag, threshold);
    failures.push_back(line);
  };
  for (const uint64_t seed : seeds) {
    options.seed = seed;
    const testing::SlamDriveResult r = testing::RunSlamDrive(map->occupancy, options);
    std::printf("%5llu %6.1fm %6d %8.4fm %7.4fm %8d %6d %6d %9.4f %9.4f %6lld %9.4f %6lld %6.2fs\n",
                static_cast<unsigned long long>(seed), r.distance, r.goals, r.ate_rmse, r.max_error,
                r.low_confidence, r.scans, r.keyframes, r.walls.precision(), r.walls.recall(),
                static_cast<long long>(r.walls.observed_walls), r.wall_faces.recall(),
                static_cast<long long>(r.wall_faces.observed_walls), r.wall_seconds);
    std::fflush(stdout);
    sum_rmse += r.ate_rmse;
    worst_max = std::max(worst_max, r.max_error);
    sum_p += r.walls.precision();
    sum_r += r.walls.recall();
    sum_fr += r.wall_faces.recall();
    if (max_ate >= 0.0) {
      check(seed, "ATE RMSE (m)", r.ate_rmse, r.ate_rmse <= max_ate, "> --max-ate", max_ate);
    }
    if (min_precision >= 0.0) {
      check(seed, "wall precision", r.walls.precision(), r.walls.precision() >= min_precision,
            "< --min-precision", min_precision);
    }
    if (min_recall >= 0.0) {
      check(seed, "wall recall", r.walls.recall(), r.walls.recall() >= min_recall, "< --min-recall",
            min_recall);
    }
    if (!png_dir.empty()) {
      const std::string path = png_dir + "/slam_drive_seed" + std::to_string(seed) + ".png";
      const Status s = io::WritePng(path, r.map);
      if (!s.ok()) std::fprintf(stderr, "%s\n", s.ToString().c_str());
      WriteDiagnosis(png_dir + "/slam_drive_seed" + std::to_string(seed) + "_walls.png",
                     sim::WallMask(map->occupancy), r);
      if (FILE* f = std::fopen(
              (png_dir + "/slam_drive_seed" + std::to_string(seed) + "_error.txt").c_str(), "w")) {
        for (const auto& e : r.errors) {
          std::fprintf(f, "%.1f %.4f %.4f %.2f %.2f\n", e[0], e[1], e[2], e[3], e[4]);
        }
        std::fclose(f);
      }
    }
  }
  const double n = static_cast<double>(std::max<size_t>(1, seeds.size()));
  std::printf(
      "mean over %zu seeds: ATE RMSE %.4f m (worst max %.4f m), precision %.4f, recall %.4f, "
      "face recall %.4f\n",
      seeds.size(), sum_rmse / n, worst_max, sum_p / n, sum_r / n, sum_fr / n);
  for (const std::string& f : failures)
    std::fprintf(stderr, "slam_drive_bench: FAILED: %s\n", f.c_str());
  return failures.empty() ? 0 : 1;
}

}  // namespace
}  // namespace cartomatic

int main(int argc, char** argv) { return cartomatic::Main(argc, argv); }
