// The binary tile frame of docs/api.md ("Server → client, binary"): how the
// global map's tiles travel to browsers, live and for replay. Little-endian,
// fixed layout, so a browser decodes it with a DataView and no library.
#ifndef CARTOMATIC_GCS_SERVER_FLEET_TILE_FRAME_H_
#define CARTOMATIC_GCS_SERVER_FLEET_TILE_FRAME_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/status.h"
#include "shared/mapping/global_map.h"

namespace cartomatic::gcs {

inline constexpr uint32_t kTileFrameMagic = 0x4C544D43;  // "CMTL" in memory order.
inline constexpr size_t kTileFrameHeader = 16;
inline constexpr size_t kTileRecordHeader = 32;
inline constexpr size_t kTileRecordSize = kTileRecordHeader + kTileCells;

std::string EncodeTileFrame(uint32_t mission, const std::vector<mapping::VersionedTile>& tiles);

struct DecodedTileFrame {
  uint32_t mission = 0;
  std::vector<mapping::VersionedTile> tiles;
};
// Errors (kDataLoss) name the byte offset at fault.
Result<DecodedTileFrame> DecodeTileFrame(std::string_view frame);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_FLEET_TILE_FRAME_H_
