#include "shared/io/ros_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "shared/core/map_tiles.h"
#include "shared/io/io_test_util.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::io {
namespace {

using ::cartomatic::io::testing::ReadAll;
using ::cartomatic::io::testing::WriteBytes;
using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr char kGoodYaml[] =
    "image: floor.pgm\n"
    "resolution: 0.04\n"
    "origin: [-1.5, 2.25, 0.0]\n"
    "negate: 0\n"
    "occupied_thresh: 0.65\n"
    "free_thresh: 0.196\n";

// A binary PGM of `rows` (row 0 = top of the image).
std::string Pgm(const std::vector<std::vector<uint8_t>>& rows) {
  std::string s =
      "P5\n" + std::to_string(rows[0].size()) + " " + std::to_string(rows.size()) + "\n255\n";
  for (const auto& row : rows) s.append(row.begin(), row.end());
  return s;
}

// Writes NAME.yaml (with `yaml_tail` appended after image/resolution/origin)
// and NAME.pgm into a fresh folder, returns the YAML path.
std::string WriteMap(const std::string& dir, const std::vector<std::vector<uint8_t>>& rows,
                     const std::string& yaml_tail = "") {
  WriteBytes(dir + "/m.pgm", Pgm(rows));
  WriteBytes(dir + "/m.yaml",
             "image: m.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\n" + yaml_tail);
  return dir + "/m.yaml";
}

// ---------------------------------------------------------------------------
// ParseRosMapYaml.

TEST(ParseRosMapYamlTest, ReadsAllFields) {
  const Result<RosMapMetadata> meta =
      ParseRosMapYaml(std::string(kGoodYaml) + "mode: scale\n", "good.yaml");
  ASSERT_THAT(meta, IsOk());
  EXPECT_EQ(meta->image, "floor.pgm");
  EXPECT_DOUBLE_EQ(meta->resolution, 0.04);
  EXPECT_EQ(meta->origin, Eigen::Vector3d(-1.5, 2.25, 0.0));
  EXPECT_FALSE(meta->negate);
  EXPECT_DOUBLE_EQ(meta->occupied_thresh, 0.65);
  EXPECT_DOUBLE_EQ(meta->free_thresh, 0.196);
  EXPECT_EQ(meta->mode, RosMapMetadata::Mode::kScale);
}

TEST(ParseRosMapYamlTest, OptionalFieldsTakeMapServerDefaults) {
  const Result<RosMapMetadata> meta =
      ParseRosMapYaml("image: a.png\nresolution: 1\norigin: [0, 0, 0]\nnegate: true\n", "a.yaml");
  ASSERT_THAT(meta, IsOk());
  EXPECT_TRUE(meta->negate);
  EXPECT_DOUBLE_EQ(meta->occupied_thresh, 0.65);
  EXPECT_DOUBLE_EQ(meta->free_thresh, 0.196);
  EXPECT_EQ(meta->mode, RosMapMetadata::Mode::kTrinary);
}

TEST(ParseRosMapYamlTest, MissingResolutionNamesFileAndField) {
  EXPECT_THAT(
      ParseRosMapYaml("image: a.png\norigin: [0, 0, 0]\n", "a.yaml"),
      StatusIs(StatusCode::kDataLoss,
               AllOf(HasSubstr("a.yaml:1"), HasSubstr("'resolution'"), HasSubstr("missing"))));
}

TEST(ParseRosMapYamlTest, NonNumericResolutionNamesLine) {
  EXPECT_THAT(
      ParseRosMapYaml("image: a.png\nresolution: fine\norigin: [0, 0, 0]\n", "a.yaml"),
      StatusIs(StatusCode::kDataLoss,
               AllOf(HasSubstr("a.yaml:2"), HasSubstr("'resolution'"), HasSubstr("not a number"))));
}

TEST(ParseRosMapYamlTest, RejectsNonPositiveResolution) {
  for (const char* value : {"0", "-0.05"}) {
    EXPECT_THAT(
        ParseRosMapYaml(std::string("image: a.png\norigin: [0, 0, 0]\nresolution: ") + value + "\n",
                        "a.yaml"),
        StatusIs(StatusCode::kInvalidArgument,
                 AllOf(HasSubstr("a.yaml:3"), HasSubstr("'resolution'"))))
        << value;
  }
}

TEST(ParseRosMapYamlTest, OriginMustBeAListOfThreeNumbers) {
  for (const char* origin : {"[0, 0]", "5", "[0, x, 0]", "{x: 1}"}) {
    EXPECT_THAT(
        ParseRosMapYaml(std::string("image: a.png\nresolution: 1\norigin: ") + origin + "\n",
                        "a.yaml"),
        StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("a.yaml:3"), HasSubstr("'origin'"))))
        << origin;
  }
}

TEST(ParseRosMapYamlTest, RejectsOriginYaw) {
  EXPECT_THAT(ParseRosMapYaml("image: a.png\nresolution: 1\norigin: [0, 0, 0.3]\n", "a.yaml"),
              StatusIs(StatusCode::kInvalidArgument, AllOf(HasSubstr("yaw"), HasSubstr("origin"))));
}

TEST(ParseRosMapYamlTest, RejectsBadThresholds) {
  const std::string head = "image: a.png\nresolution: 1\norigin: [0, 0, 0]\n";
  EXPECT_THAT(ParseRosMapYaml(head + "occupied_thresh: 1.5\n", "a.yaml"),
              StatusIs(StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("a.yaml:4"), HasSubstr("'occupied_thresh'"))));
  EXPECT_THAT(ParseRosMapYaml(head + "free_thresh: -0.1\n", "a.yaml"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("'free_thresh'")));
  EXPECT_THAT(ParseRosMapYaml(head + "occupied_thresh: 0.4\nfree_thresh: 0.4\n", "a.yaml"),
              StatusIs(StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("a.yaml:5"), HasSubstr("below occupied_thresh"))));
}

TEST(ParseRosMapYamlTest, RejectsUnknownModeAndBadNegate) {
  const std::string head = "image: a.png\nresolution: 1\norigin: [0, 0, 0]\n";
  EXPECT_THAT(ParseRosMapYaml(head + "mode: fuzzy\n", "a.yaml"),
              StatusIs(StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("a.yaml:4"), HasSubstr("'mode'"), HasSubstr("fuzzy"))));
  EXPECT_THAT(ParseRosMapYaml(head + "negate: 2\n", "a.yaml"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("'negate'")));
}

TEST(ParseRosMapYamlTest, SyntaxErrorsBecomeStatusWithLine) {
  EXPECT_THAT(ParseRosMapYaml("image: a.png\nresolution: 1\norigin: [0, 0, 0\n", "a.yaml"),
              StatusIs(StatusCode::kDataLoss, AllOf(HasSubstr("a.yaml:"), HasSubstr("YAML"))));
  EXPECT_THAT(ParseRosMapYaml("- just\n- a list\n", "a.yaml"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("mapping")));
  EXPECT_THAT(ParseRosMapYaml("", "a.yaml"), StatusIs(StatusCode::kDataLoss, HasSubstr("a.yaml")));
}

// ---------------------------------------------------------------------------
// LoadRosMap: pixel rules and geometry on hand-made images.

TEST(LoadRosMapTest, TrinaryFollowsMapServerAndFlipsRows) {
  const std::string dir = ::cartomatic::testing::TempDir();
  // Row 0 (top): black, white, map_saver's unknown gray. Row 1: mid gray,
  // just-free and just-occupied shades.
  // p = (255 - v) / 255: 89 -> 0.651 (occupied), 205 -> 0.19608 (unknown),
  // 206 -> 0.1922 (free).
  const Result<LoadedMap> map = LoadRosMap(WriteMap(dir, {{0, 254, 205}, {128, 206, 89}}));
  ASSERT_THAT(map, IsOk());
  const Grid2D<uint8_t>& g = map->occupancy;
  EXPECT_EQ(g.limits(), MapLimits(0.5, Eigen::Vector2d(1.0, 2.0), 3, 2));
  EXPECT_EQ(g.at(0, 1), 100);  // Top image row is the top grid row (j = height - 1).
  EXPECT_EQ(g.at(1, 1), 0);
  EXPECT_EQ(g.at(2, 1), kUnknownCell);
  EXPECT_EQ(g.at(0, 0), kUnknownCell);
  EXPECT_EQ(g.at(1, 0), 0);
  EXPECT_EQ(g.at(2, 0), 100);
  EXPECT_EQ(map->image_path, dir + "/m.pgm");
}

TEST(LoadRosMapTest, NegateSwapsBlackAndWhite) {
  const std::string dir = ::cartomatic::testing::TempDir();
  const Result<LoadedMap> map = LoadRosMap(WriteMap(dir, {{0, 255}}, "negate: 1\n"));
  ASSERT_THAT(map, IsOk());
  EXPECT_EQ(map->occupancy.at(0, 0), 0);
  EXPECT_EQ(map->occupancy.at(1, 0), 100);
}

TEST(LoadRosMapTest, ScaleModeIsLinearBetweenThresholds) {
  const std::string dir = ::cartomatic::testing::TempDir();
  // free 0.2, occupied 0.6: v = 153 -> p = 0.4 -> 50 %.
  const Result<LoadedMap> map = LoadRosMap(
      WriteMap(dir, {{153, 0, 255}}, "mode: scale\nfree_thresh: 0.2\noccupied_thresh: 0.6\n"));
  ASSERT_THAT(map, IsOk());
  EXPECT_EQ(map->occupancy.at(0, 0), 50);
  EXPECT_EQ(map->occupancy.at(1, 0), 100);
  EXPECT_EQ(map->occupancy.at(2, 0), 0);
}

TEST(LoadRosMapTest, RawModeKeepsPercentValues) {
  const std::string dir = ::cartomatic::testing::TempDir();
  const Result<LoadedMap> map = LoadRosMap(WriteMap(dir, {{0, 42, 100, 101, 255}}, "mode: raw\n"));
  ASSERT_THAT(map, IsOk());
  EXPECT_EQ(map->occupancy.at(0, 0), 0);
  EXPECT_EQ(map->occupancy.at(1, 0), 42);
  EXPECT_EQ(map->occupancy.at(2, 0), 100);
  EXPECT_EQ(map->occupancy.at(3, 0), kUnknownCell);
  EXPECT_EQ(map->occupancy.at(4, 0), kUnknownCell);
}

TEST(LoadRosMapTest, SixteenBitColourAndAlphaPngs) {
  const std::string dir = ::cartomatic::testing::TempDir();
  WriteBytes(dir + "/m.yaml", "image: m.png\nresolution: 1\norigin: [0, 0, 0]\nmode: scale\n");

  cv::Mat sixteen(1, 2, CV_16UC1);
  sixteen.at<uint16_t>(0, 0) = 0;
  sixteen.at<uint16_t>(0, 1) = 65535;
  ASSERT_TRUE(cv::imwrite(dir + "/m.png", sixteen));
  Result<LoadedMap> map = LoadRosMap(dir + "/m.yaml");
  ASSERT_THAT(map, IsOk());
  EXPECT_EQ(map->occupancy.at(0, 0), 100);
  EXPECT_EQ(map->occupancy.at(1, 0), 0);

  // Colour: the mean of the channels. (0, 0, 255) -> 85 -> p = 0.667 -> occupied;
  // (255, 255, 0) -> 170 -> p = 0.333 -> in between.
  cv::Mat colour(1, 2, CV_8UC3);
  colour.at<cv::Vec3b>(0, 0) = {0, 0, 255};
  colour.at<cv::Vec3b>(0, 1) = {255, 255, 0};
  ASSERT_TRUE(cv::imwrite(dir + "/m.png", colour));
  map = LoadRosMap(dir + "/m.yaml");
  ASSERT_THAT(map, IsOk());
  EXPECT_EQ(map->occupancy.at(0, 0), 100);
  EXPECT_EQ(map->occupancy.at(1, 0), 30);  // 100 * (0.3333 - 0.196) / (0.65 - 0.196).

  // Alpha: a translucent in-between pixel is unknown in scale mode.
  cv::Mat alpha(1, 2, CV_8UC4);
  alpha.at<cv::Vec4b>(0, 0) = {170, 170, 170, 255};
  alpha.at<cv::Vec4b>(0, 1) = {170, 170, 170, 0};
  ASSERT_TRUE(cv::imwrite(dir + "/m.png", alpha));
  map = LoadRosMap(dir + "/m.yaml");
  ASSERT_THAT(map, IsOk());
  EXPECT_EQ(map->occupancy.at(0, 0), 30);
  EXPECT_EQ(map->occupancy.at(1, 0), kUnknownCell);
}

// ---------------------------------------------------------------------------
// LoadRosMap errors.

TEST(LoadRosMapTest, MissingYamlIsNotFound) {
  EXPECT_THAT(LoadRosMap(::cartomatic::testing::TempDir() + "/nope.yaml"),
              StatusIs(StatusCode::kNotFound, HasSubstr("nope.yaml")));
}

TEST(LoadRosMapTest, MissingImageIsNotFound) {
  const std::string dir = ::cartomatic::testing::TempDir();
  WriteBytes(dir + "/m.yaml", "image: gone.png\nresolution: 1\norigin: [0, 0, 0]\n");
  EXPECT_THAT(LoadRosMap(dir + "/m.yaml"),
              StatusIs(StatusCode::kNotFound, AllOf(HasSubstr("gone.png"), HasSubstr("m.yaml"))));
}

TEST(LoadRosMapTest, UndecodableImageIsDataLoss) {
  const std::string dir = ::cartomatic::testing::TempDir();
  WriteBytes(dir + "/m.yaml", "image: m.jpg\nresolution: 1\norigin: [0, 0, 0]\n");
  WriteBytes(dir + "/m.jpg", "this is not an image");
  EXPECT_THAT(LoadRosMap(dir + "/m.yaml"), StatusIs(StatusCode::kDataLoss, HasSubstr("m.jpg")));
}

TEST(LoadRosMapTest, HugePgmHeaderIsRefusedBeforeDecoding) {
  const std::string dir = ::cartomatic::testing::TempDir();
  WriteBytes(dir + "/m.yaml", "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\n");
  WriteBytes(dir + "/m.pgm", "P5\n# a comment\n100000 100000\n255\n");
  EXPECT_THAT(
      LoadRosMap(dir + "/m.yaml"),
      StatusIs(StatusCode::kOutOfRange, AllOf(HasSubstr("100000x100000"), HasSubstr("m.pgm"))));
}

TEST(LoadRosMapTest, HugePngHeaderIsRefusedBeforeDecoding) {
  const std::string dir = ::cartomatic::testing::TempDir();
  WriteBytes(dir + "/m.yaml", "image: m.png\nresolution: 1\norigin: [0, 0, 0]\n");
  // Signature, IHDR length 13, "IHDR", width = height = 100000 (0x000186A0),
  // then junk where the rest of the chunk and the CRC would be.
  // (33 bytes; the length was given as 37, which read past the literal.)
  constexpr char kPng[] =
      "\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR\x00\x01\x86\xa0\x00\x01\x86\xa0"
      "\x08\x00\x00\x00\x00junk";
  const std::string png(kPng, sizeof kPng - 1);
  WriteBytes(dir + "/m.png", png);
  EXPECT_THAT(LoadRosMap(dir + "/m.yaml"),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("100000x100000")));
}

// Issue 18: a 1 KB image could declare a size that decodes to ~1 GB: a
// 16-bit RGBA PNG of 10000 x 10000 is within max_cells but 800 MB decoded.
TEST(LoadRosMapTest, DecodedBytesAreCheckedFromTheHeader) {
  const std::string dir = ::cartomatic::testing::TempDir();
  WriteBytes(dir + "/m.yaml", "image: m.png\nresolution: 1\norigin: [0, 0, 0]\n");
  // IHDR 10000 x 10000 (0x2710), bit depth 16, colour type 6 (RGBA).
  constexpr char kPng[] =
      "\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR\x00\x00\x27\x10\x00\x00\x27\x10"
      "\x10\x06\x00\x00\x00junk";
  const std::string png(kPng, sizeof kPng - 1);
  WriteBytes(dir + "/m.png", png);
  EXPECT_THAT(LoadRosMap(dir + "/m.yaml"),
              StatusIs(StatusCode::kOutOfRange,
                       AllOf(HasSubstr("10000x10000"), HasSubstr("8 bytes per pixel"),
                             HasSubstr("decoding limit"))));
}

TEST(LoadRosMapTest, RefusesFifosAndDevices) {
  const std::string dir = ::cartomatic::testing::TempDir();
  WriteBytes(dir + "/m.yaml", "image: /dev/zero\nresolution: 1\norigin: [0, 0, 0]\n");
  EXPECT_THAT(LoadRosMap(dir + "/m.yaml"),
              StatusIs(StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("/dev/zero"), HasSubstr("not a regular file"))));
  EXPECT_THAT(LoadRosMap("/dev/zero"), StatusIs(StatusCode::kInvalidArgument, ::testing::_));
}

TEST(ParseRosMapYamlTest, RejectsImplausibleResolutionAndOrigin) {
  EXPECT_THAT(
      ParseRosMapYaml("image: a.pgm\nresolution: 1e300\norigin: [0, 0, 0]\n", "m.yaml"),
      StatusIs(StatusCode::kInvalidArgument,
               AllOf(HasSubstr("m.yaml:2"), HasSubstr("'resolution'"), HasSubstr("implausible"))));
  EXPECT_THAT(ParseRosMapYaml("image: a.pgm\nresolution: 1e-5\norigin: [0, 0, 0]\n", "m.yaml"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("'resolution'")));
  EXPECT_THAT(ParseRosMapYaml("image: a.pgm\nresolution: 0.05\norigin: [0, 1e15, 0]\n", "m.yaml"),
              StatusIs(StatusCode::kInvalidArgument,
                       AllOf(HasSubstr("m.yaml:3"), HasSubstr("'origin'"), HasSubstr("1e15"))));
  EXPECT_THAT(ParseRosMapYaml("image: a.pgm\nresolution: 0.001\norigin: [-1e6, 1e6, 0]\n", "m"),
              IsOk());
}

TEST(LoadRosMapTest, MaxCellsOptionApplies) {
  const std::string dir = ::cartomatic::testing::TempDir();
  LoadOptions options;
  options.max_cells = 5;
  EXPECT_THAT(LoadRosMap(WriteMap(dir, {{0, 0, 0}, {0, 0, 0}}), options),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("limit of 5")));
}

TEST(LoadRosMapTest, MalformedPgmHeaderIsDataLoss) {
  const std::string dir = ::cartomatic::testing::TempDir();
  WriteBytes(dir + "/m.yaml", "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\n");
  WriteBytes(dir + "/m.pgm", "P5\nwide tall\n255\n");
  EXPECT_THAT(LoadRosMap(dir + "/m.yaml"), StatusIs(StatusCode::kDataLoss, HasSubstr("m.pgm")));
}

// ---------------------------------------------------------------------------
// Writing.

Grid2D<uint8_t> SampleGrid() {
  Grid2D<uint8_t> g(MapLimits(0.04, Eigen::Vector2d(-3.2, 1.08), 4, 3), kUnknownCell);
  g.at(0, 0) = 0;
  g.at(1, 0) = 25;   // Free (at the threshold).
  g.at(2, 0) = 50;   // In between -> unknown.
  g.at(3, 0) = 65;   // Occupied (at the threshold).
  g.at(0, 2) = 100;  // Top-left.
  g.at(3, 2) = 0;
  return g;
}

enum class Class { kFree, kOccupied, kUnknown };

Class Classify(uint8_t v) {
  if (v == kUnknownCell) return Class::kUnknown;
  if (v >= 65) return Class::kOccupied;
  if (v <= 25) return Class::kFree;
  return Class::kUnknown;
}

TEST(WriteRosMapTest, RoundTripKeepsLimitsAndClasses) {
  const std::string dir = ::cartomatic::testing::TempDir();
  const Grid2D<uint8_t> grid = SampleGrid();
  ASSERT_THAT((WriteRosMap(dir, "floor", grid)), IsOk());
  const Result<LoadedMap> map = LoadRosMap(dir + "/floor.yaml");
  ASSERT_THAT(map, IsOk());
  EXPECT_EQ(map->occupancy.limits(), grid.limits());  // Exact, not approximate.
  for (int j = 0; j < grid.height(); ++j) {
    for (int i = 0; i < grid.width(); ++i) {
      EXPECT_EQ(Classify(map->occupancy.at(i, j)), Classify(grid.at(i, j))) << i << "," << j;
    }
  }
}

TEST(WriteRosMapTest, WrittenFilesFollowMapSaverConventions) {
  const std::string dir = ::cartomatic::testing::TempDir();
  ASSERT_THAT((WriteRosMap(dir, "floor", SampleGrid())), IsOk());

  const std::string bytes = ReadAll(dir + "/floor.pgm");
  ASSERT_EQ(bytes.substr(0, 3), "P5\n");
  const std::string pixels = bytes.substr(bytes.size() - 12);
  // Top image row = grid row j = 2: occupied, unknown, unknown, free.
  EXPECT_EQ(static_cast<uint8_t>(pixels[0]), 0);
  EXPECT_EQ(static_cast<uint8_t>(pixels[1]), 205);
  EXPECT_EQ(static_cast<uint8_t>(pixels[3]), 254);
  // Bottom row = grid row 0: free, free, unknown, occupied.
  EXPECT_EQ(static_cast<uint8_t>(pixels[8]), 254);
  EXPECT_EQ(static_cast<uint8_t>(pixels[9]), 254);
  EXPECT_EQ(static_cast<uint8_t>(pixels[10]), 205);
  EXPECT_EQ(static_cast<uint8_t>(pixels[11]), 0);

  // The YAML's thresholds classify map_saver's gray levels as map_server does.
  const std::string yaml = ReadAll(dir + "/floor.yaml");
  const Result<RosMapMetadata> meta = ParseRosMapYaml(yaml, "floor.yaml");
  ASSERT_THAT(meta, IsOk());
  EXPECT_EQ(meta->image, "floor.pgm");
  EXPECT_EQ(meta->mode, RosMapMetadata::Mode::kTrinary);
  EXPECT_FALSE(meta->negate);
  auto p = [](int gray) { return (255.0 - gray) / 255.0; };
  EXPECT_GT(p(0), meta->occupied_thresh);
  EXPECT_LT(p(254), meta->free_thresh);
  EXPECT_GE(p(205), meta->free_thresh);
  EXPECT_LE(p(205), meta->occupied_thresh);
}

TEST(WriteRosMapTest, PngHasTheSameGrayLevels) {
  const std::string path = ::cartomatic::testing::TempDir() + "/floor.png";
  ASSERT_THAT((WritePng(path, SampleGrid())), IsOk());
  const cv::Mat png = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_8UC1);
  ASSERT_EQ(png.cols, 4);
  ASSERT_EQ(png.rows, 3);
  EXPECT_EQ(png.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(png.at<uint8_t>(0, 1), 205);
  EXPECT_EQ(png.at<uint8_t>(2, 0), 254);
  EXPECT_EQ(png.at<uint8_t>(2, 3), 0);
}

TEST(WriteRosMapTest, Errors) {
  const std::string dir = ::cartomatic::testing::TempDir();
  EXPECT_THAT((WriteRosMap(dir + "/missing", "m", SampleGrid())),
              StatusIs(StatusCode::kNotFound, HasSubstr("missing")));
  EXPECT_THAT((WriteRosMap(dir, "a/b", SampleGrid())),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("a/b")));
  EXPECT_THAT((WriteRosMap(dir, "m", Grid2D<uint8_t>())),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("empty")));
  Grid2D<uint8_t> bad = SampleGrid();
  bad.at(1, 1) = 150;
  EXPECT_THAT((WritePng(dir + "/bad.png", bad)),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("(1, 1)")));
}

// ---------------------------------------------------------------------------
// The reference floor plans.

struct RealMap {
  const char* yaml;
  const char* png;
  int width;
  int height;
  double resolution;
};

class RealMapTest : public ::testing::TestWithParam<RealMap> {};

TEST_P(RealMapTest, LoadsWithTheRightGeometry) {
  const RealMap& expected = GetParam();
  CARTO_REQUIRE_DATA_FILE(yaml, expected.yaml);
  CARTO_REQUIRE_DATA_FILE(png, expected.png);
  const Result<LoadedMap> map = LoadRosMap(yaml);
  ASSERT_THAT(map, IsOk());
  const Grid2D<uint8_t>& g = map->occupancy;
  EXPECT_EQ(g.width(), expected.width);
  EXPECT_EQ(g.height(), expected.height);
  EXPECT_DOUBLE_EQ(g.limits().resolution(), expected.resolution);
  EXPECT_EQ(g.limits().origin(), Eigen::Vector2d::Zero());
  const auto free = std::count(g.data().begin(), g.data().end(), 0);
  const auto occupied = std::count(g.data().begin(), g.data().end(), 100);
  EXPECT_GT(free, 0);
  EXPECT_GT(occupied, 0);
  EXPECT_EQ(free + occupied, g.width() * int64_t{g.height()});  // Black-and-white plans.

  // Image row 0 (top) is grid row height - 1, pixel by pixel, and so on down.
  const cv::Mat image = cv::imread(png, cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(image.rows, expected.height);
  for (int row : {0, expected.height / 2, expected.height - 1}) {
    for (int i = 0; i < expected.width; ++i) {
      const uint8_t want = image.at<uint8_t>(row, i) < 128 ? 100 : 0;
      ASSERT_EQ(g.at(i, expected.height - 1 - row), want) << "row " << row << " col " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    ReferenceData, RealMapTest,
    ::testing::Values(RealMap{"maps/hospital_section.yaml", "maps/hospital_section.png", 1086, 443,
                              0.04},
                      RealMap{"maps/autolab.yaml", "maps/autolab.png", 809, 689, 0.025},
                      RealMap{"maps/cave.yaml", "maps/cave.png", 500, 500, 0.032}),
    [](const auto& info) {
      std::string name = std::filesystem::path(info.param.yaml).stem().string();
      std::erase(name, '_');
      return name;
    });

}  // namespace
}  // namespace cartomatic::io
