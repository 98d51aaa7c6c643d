#include "gcs_server/storage/zlib_codec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "shared/testing/matchers.h"

namespace cartomatic::gcs::internal {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::vector<uint8_t> Compressed(const std::vector<uint8_t>& bytes) {
  ZlibCompressor compressor;
  auto blob = compressor.Compress(bytes);
  EXPECT_THAT(blob, IsOk());
  return blob.ok() ? std::vector<uint8_t>(blob->begin(), blob->end()) : std::vector<uint8_t>{};
}

Status Decompress(std::span<const uint8_t> blob, std::span<uint8_t> out) {
  return ZlibDecompressor().Decompress(blob, out);
}

TEST(ZlibCodecTest, RangesAreLittleEndianWhateverTheHost) {
  EXPECT_THAT(RangesToLittleEndian({0x1234, 0xff00, 1}),
              ElementsAre(0x34, 0x12, 0x00, 0xff, 0x01, 0x00));
  const std::vector<uint8_t> bytes = {0x34, 0x12, 0x00, 0xff};
  EXPECT_THAT(RangesFromLittleEndian(bytes), ElementsAre(0x1234, 0xff00));
}

TEST(ZlibCodecTest, RoundTripsExactly) {
  std::vector<uint8_t> bytes(4096, 255);
  for (size_t i = 0; i < bytes.size(); i += 5) bytes[i] = static_cast<uint8_t>(i % 101);
  const std::vector<uint8_t> blob = Compressed(bytes);
  EXPECT_LT(blob.size(), bytes.size());
  std::vector<uint8_t> out(bytes.size());
  ASSERT_THAT(Decompress(blob, out), IsOk());
  EXPECT_EQ(out, bytes);
}

TEST(ZlibCodecTest, OneCompressorAndDecompressorServeManyBlobs) {
  ZlibCompressor compressor;
  ZlibDecompressor decompressor;
  for (int n : {4096, 10, 0, 2162}) {
    std::vector<uint8_t> bytes(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) bytes[i] = static_cast<uint8_t>(i * n);
    auto blob = compressor.Compress(bytes);
    ASSERT_THAT(blob, IsOk());
    std::vector<uint8_t> out(bytes.size());
    ASSERT_THAT(decompressor.Decompress(*blob, out), IsOk());
    EXPECT_EQ(out, bytes);
  }
  // A failed BLOB leaves the decompressor usable.
  const std::vector<uint8_t> garbage = {1, 2, 3, 4};
  std::vector<uint8_t> out(4);
  EXPECT_THAT(decompressor.Decompress(garbage, out), StatusIs(StatusCode::kDataLoss, ::testing::_));
  const std::vector<uint8_t> ok = Compressed({9, 8, 7, 6});
  EXPECT_THAT(decompressor.Decompress(ok, out), IsOk());
}

TEST(ZlibCodecTest, EmptyInputRoundTrips) {
  const std::vector<uint8_t> blob = Compressed({});
  std::vector<uint8_t> out;
  EXPECT_THAT(Decompress(blob, out), IsOk());
}

TEST(ZlibCodecTest, StreamOfAnotherSizeIsDataLoss) {
  const std::vector<uint8_t> blob = Compressed(std::vector<uint8_t>(10, 7));
  std::vector<uint8_t> smaller(9);
  EXPECT_THAT(Decompress(blob, smaller),
              StatusIs(StatusCode::kDataLoss, HasSubstr("more than the expected 9 bytes")));
  std::vector<uint8_t> larger(11);
  EXPECT_THAT(Decompress(blob, larger),
              StatusIs(StatusCode::kDataLoss, HasSubstr("inflates to 10 bytes, expected 11")));
}

TEST(ZlibCodecTest, DamagedOrTruncatedStreamIsDataLoss) {
  std::vector<uint8_t> bytes(1000);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<uint8_t>(i * 37);
  std::vector<uint8_t> blob = Compressed(bytes);
  std::vector<uint8_t> out(bytes.size());

  std::vector<uint8_t> truncated(blob.begin(), blob.begin() + static_cast<long>(blob.size() / 2));
  EXPECT_THAT(Decompress(truncated, out), StatusIs(StatusCode::kDataLoss, HasSubstr("truncated")));
  blob[blob.size() / 2] ^= 0x55;  // The Adler-32 check (or the stream) catches it.
  EXPECT_THAT(Decompress(blob, out), StatusIs(StatusCode::kDataLoss, ::testing::_));
  const std::vector<uint8_t> garbage = {1, 2, 3, 4};
  EXPECT_THAT(Decompress(garbage, out),
              StatusIs(StatusCode::kDataLoss, HasSubstr("not a valid zlib stream")));
}

}  // namespace
}  // namespace cartomatic::gcs::internal
