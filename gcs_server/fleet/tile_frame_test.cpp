#include "gcs_server/fleet/tile_frame.h"

#include <gtest/gtest.h>

namespace cartomatic::gcs {
namespace {

TEST(TileFrameTest, RoundTripAndLayout) {
  mapping::VersionedTile a;
  a.tile.key = {-3, 7};
  a.tile.version = (uint64_t{1} << 40) + 5;
  a.tile.resolution = 0.05;
  a.t = 12.5;
  for (int k = 0; k < kTileCells; ++k) a.tile.cells[k] = static_cast<uint8_t>(k % 101);
  mapping::VersionedTile b = a;
  b.tile.key = {0, 0};
  b.tile.cells.fill(kUnknownCell);
  const std::string frame = EncodeTileFrame(9, {a, b});
  ASSERT_EQ(frame.size(), kTileFrameHeader + 2 * kTileRecordSize);
  EXPECT_EQ(frame.substr(0, 4), "CMTL");  // docs/api.md: the bytes C M T L.
  Result<DecodedTileFrame> decoded = DecodeTileFrame(frame);
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(decoded->mission, 9u);
  ASSERT_EQ(decoded->tiles.size(), 2u);
  EXPECT_EQ(decoded->tiles[0].tile.key.tx, -3);
  EXPECT_EQ(decoded->tiles[0].tile.key.ty, 7);
  EXPECT_EQ(decoded->tiles[0].tile.version, a.tile.version);
  EXPECT_NEAR(decoded->tiles[0].tile.resolution, 0.05, 1e-7);
  EXPECT_FLOAT_EQ(static_cast<float>(decoded->tiles[0].t), 12.5f);
  EXPECT_EQ(decoded->tiles[0].tile.cells, a.tile.cells);
  EXPECT_EQ(decoded->tiles[1].tile.cells, b.tile.cells);
  EXPECT_EQ(EncodeTileFrame(1, {}).size(), kTileFrameHeader);
}

TEST(TileFrameTest, TruncatedOrForeignFramesAreRefused) {
  mapping::VersionedTile a;
  const std::string frame = EncodeTileFrame(1, {a});
  EXPECT_EQ(DecodeTileFrame(frame.substr(0, 10)).status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(DecodeTileFrame(frame.substr(0, frame.size() - 1)).status().code(),
            StatusCode::kDataLoss);
  std::string bad = frame;
  bad[0] = 'X';
  EXPECT_NE(DecodeTileFrame(bad).status().message().find("magic"), std::string::npos);
}

}  // namespace
}  // namespace cartomatic::gcs
