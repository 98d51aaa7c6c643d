#include "shared/io/ply_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "shared/io/io_test_util.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::io {
namespace {

using ::cartomatic::io::testing::ReadAll;
using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

const std::vector<ColoredPoint> kPoints = {
    {0.0f, 0.0f, 0.0f, 0, 0, 0},
    {1.5f, -2.25f, 0.1f, 255, 128, 7},
    {-1e-7f, 3.4e38f, 12345.678f, 1, 2, 3},
};

// Splits a PLY file into its header lines and the body after "end_header\n".
std::vector<std::string> HeaderLines(const std::string& file, std::string* body) {
  const std::string marker = "end_header\n";
  const size_t end = file.find(marker);
  EXPECT_NE(end, std::string::npos);
  *body = file.substr(end + marker.size());
  std::vector<std::string> lines;
  std::istringstream in(file.substr(0, end + marker.size()));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(WritePlyTest, AsciiRoundTrip) {
  const std::string path = ::cartomatic::testing::TempDir() + "/cloud.ply";
  ASSERT_THAT((WritePly(path, kPoints, PlyFormat::kAscii)), IsOk());
  std::string body;
  const std::vector<std::string> header = HeaderLines(ReadAll(path), &body);
  EXPECT_EQ(header.front(), "ply");
  EXPECT_THAT(header, ::testing::Contains("format ascii 1.0"));
  EXPECT_THAT(header, ::testing::Contains("element vertex 3"));
  EXPECT_THAT(header, ::testing::Contains("property uchar blue"));

  std::istringstream in(body);
  for (const ColoredPoint& want : kPoints) {
    float x, y, z;
    int r, g, b;
    ASSERT_TRUE(in >> x >> y >> z >> r >> g >> b);
    EXPECT_EQ(x, want.x);  // Shortest round-trip text: exact.
    EXPECT_EQ(y, want.y);
    EXPECT_EQ(z, want.z);
    EXPECT_EQ(r, want.r);
    EXPECT_EQ(g, want.g);
    EXPECT_EQ(b, want.b);
  }
  std::string rest;
  EXPECT_FALSE(in >> rest);
}

TEST(WritePlyTest, BinaryRoundTrip) {
  const std::string path = ::cartomatic::testing::TempDir() + "/cloud.ply";
  ASSERT_THAT((WritePly(path, kPoints, PlyFormat::kBinaryLittleEndian)), IsOk());
  std::string body;
  const std::vector<std::string> header = HeaderLines(ReadAll(path), &body);
  EXPECT_THAT(header, ::testing::Contains("format binary_little_endian 1.0"));
  EXPECT_THAT(header, ::testing::Contains("element vertex 3"));
  ASSERT_EQ(body.size(), kPoints.size() * 15);
  for (size_t k = 0; k < kPoints.size(); ++k) {
    const char* p = body.data() + 15 * k;
    float xyz[3];
    std::memcpy(xyz, p, sizeof(xyz));  // The test host is little-endian (x86-64).
    EXPECT_EQ(xyz[0], kPoints[k].x);
    EXPECT_EQ(xyz[1], kPoints[k].y);
    EXPECT_EQ(xyz[2], kPoints[k].z);
    EXPECT_EQ(static_cast<uint8_t>(p[12]), kPoints[k].r);
    EXPECT_EQ(static_cast<uint8_t>(p[13]), kPoints[k].g);
    EXPECT_EQ(static_cast<uint8_t>(p[14]), kPoints[k].b);
  }
}

TEST(WritePlyTest, EmptyCloudIsValid) {
  const std::string path = ::cartomatic::testing::TempDir() + "/empty.ply";
  ASSERT_THAT((WritePly(path, {}, PlyFormat::kBinaryLittleEndian)), IsOk());
  std::string body;
  EXPECT_THAT(HeaderLines(ReadAll(path), &body), ::testing::Contains("element vertex 0"));
  EXPECT_TRUE(body.empty());
}

TEST(WritePlyTest, Errors) {
  const std::string dir = ::cartomatic::testing::TempDir();
  std::vector<ColoredPoint> bad = kPoints;
  bad[1].y = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT((WritePly(dir + "/bad.ply", bad, PlyFormat::kAscii)),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("point 1")));
  EXPECT_THAT((WritePly(dir + "/no/such/folder.ply", kPoints, PlyFormat::kAscii)),
              StatusIs(StatusCode::kNotFound, HasSubstr("folder.ply")));
}

TEST(ReadPlyTest, RoundTripsBothFormats) {
  for (PlyFormat format : {PlyFormat::kAscii, PlyFormat::kBinaryLittleEndian}) {
    const std::string path = ::cartomatic::testing::TempDir() + "/round.ply";
    ASSERT_THAT((WritePly(path, kPoints, format)), IsOk());
    Result<std::vector<ColoredPoint>> back = ReadPly(path);
    ASSERT_THAT(back.status(), IsOk());
    ASSERT_EQ(back->size(), kPoints.size());
    for (size_t k = 0; k < kPoints.size(); ++k) {
      EXPECT_EQ((*back)[k].x, kPoints[k].x);
      EXPECT_EQ((*back)[k].y, kPoints[k].y);
      EXPECT_EQ((*back)[k].z, kPoints[k].z);
      EXPECT_EQ((*back)[k].r, kPoints[k].r);
      EXPECT_EQ((*back)[k].g, kPoints[k].g);
      EXPECT_EQ((*back)[k].b, kPoints[k].b);
    }
  }
}

TEST(ReadPlyTest, EncodeMatchesTheFile) {
  const std::string path = ::cartomatic::testing::TempDir() + "/enc.ply";
  ASSERT_THAT((WritePly(path, kPoints, PlyFormat::kBinaryLittleEndian)), IsOk());
  Result<std::string> bytes = EncodePly(kPoints, PlyFormat::kBinaryLittleEndian);
  ASSERT_THAT(bytes.status(), IsOk());
  EXPECT_EQ(*bytes, ReadAll(path));
}

TEST(ReadPlyTest, MalformedFilesNameTheFault) {
  Result<std::string> good = EncodePly(kPoints, PlyFormat::kBinaryLittleEndian);
  ASSERT_THAT(good.status(), IsOk());
  EXPECT_THAT(ParsePly("hello").status(), StatusIs(StatusCode::kDataLoss, HasSubstr("not a PLY")));
  EXPECT_THAT(ParsePly(good->substr(0, good->size() - 1)).status(),
              StatusIs(StatusCode::kDataLoss, HasSubstr("vertices need")));
  std::string other = *good;
  other.replace(other.find("uchar red"), 9, "float red");
  EXPECT_THAT(ParsePly(other).status(), StatusIs(StatusCode::kDataLoss, HasSubstr("property 3")));
  std::string big = *good;
  big.replace(big.find("binary_little_endian"), 20, "binary_big_endian");
  EXPECT_THAT(ParsePly(big).status(), StatusIs(StatusCode::kDataLoss, HasSubstr("format")));
  EXPECT_THAT(ReadPly("/no/such.ply").status(),
              StatusIs(StatusCode::kNotFound, HasSubstr("such.ply")));
}

// fuzz6 (ply_fuzz, 519,479 executions into its long run): an ASCII header
// declaring 2e16 vertices made ParsePly reserve them before reading any and
// abort on the allocation; now it is refused against the body's size.
TEST(ReadPlyTest, AsciiVertexCountBeyondTheBodyIsRefusedBeforeAllocating) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 20000000000000002\nproperty float x\n"
      "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nend_header\n";
  EXPECT_THAT(ParsePly(header + "0 0 0 0 0 0\n").status(),
              StatusIs(StatusCode::kDataLoss, HasSubstr("too few for 20000000000000002")));
  std::string two = header;
  two.replace(two.find("20000000000000002"), 17, "2");
  Result<std::vector<ColoredPoint>> ok = ParsePly(two + "0 0 0 0 0 0\n1 1 1 1 1 1");  // 23 bytes.
  ASSERT_THAT(ok.status(), IsOk());
  EXPECT_EQ(ok->size(), 2u);
  EXPECT_THAT(ParsePly(two + "0 0 0 0 0 0").status(),
              StatusIs(StatusCode::kDataLoss, HasSubstr("too few for 2")));
}

}  // namespace
}  // namespace cartomatic::io
