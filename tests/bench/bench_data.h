// Shared by the benchmarks: the reference data folder and the floor plan.
// Benchmarks cannot use cartomatic_testing (it links gtest), so the lookup of
// shared/testing/test_data.cpp is repeated here.
#ifndef CARTOMATIC_TESTS_BENCH_BENCH_DATA_H_
#define CARTOMATIC_TESTS_BENCH_BENCH_DATA_H_

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>

#include "shared/core/grid2d.h"

namespace cartomatic::bench {

// `relative` under CARTOMATIC_DATA (default ../shared/data, relative to the
// working directory), or nullopt if missing.
inline std::optional<std::string> DataFile(const std::string& relative) {
  const char* root = std::getenv("CARTOMATIC_DATA");
  const std::filesystem::path p =
      std::filesystem::path(root && *root ? root : "../shared/data") / relative;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) return std::nullopt;
  return p.string();
}

// A floor plan as walls: black = wall by the map_server rule (occupancy
// (255 - v) / 255 > 0.65), image row 0 at the top (max y), origin (0, 0).
inline std::optional<Grid2D<uint8_t>> LoadFloorPlan(const std::string& relative,
                                                    double resolution) {
  const std::optional<std::string> path = DataFile(relative);
  if (!path) return std::nullopt;
  const cv::Mat image = cv::imread(*path, cv::IMREAD_GRAYSCALE);
  if (image.empty()) return std::nullopt;
  Grid2D<uint8_t> walls(MapLimits(resolution, Eigen::Vector2d::Zero(), image.cols, image.rows), 0);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      walls.at(c, image.rows - 1 - r) = (255 - image.at<uint8_t>(r, c)) / 255.0 > 0.65;
    }
  }
  return walls;
}

inline constexpr char kHospitalSection[] = "maps/hospital_section.png";
inline constexpr char kMissingData[] =
    "reference data maps/hospital_section.png not found (set CARTOMATIC_DATA to the "
    "../shared/data folder)";

}  // namespace cartomatic::bench

#endif  // CARTOMATIC_TESTS_BENCH_BENCH_DATA_H_
