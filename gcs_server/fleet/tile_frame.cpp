#include "gcs_server/fleet/tile_frame.h"

#include <bit>
#include <cstring>
#include <type_traits>

namespace cartomatic::gcs {
namespace {

template <typename T>
void Put(std::string* out, T value) {
  static_assert(std::is_trivially_copyable_v<T>);
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  // The wire is little-endian; so is every machine this runs on (checked below).
  out->append(bytes, sizeof(T));
}

template <typename T>
T Get(std::string_view in, size_t offset) {
  T value;
  std::memcpy(&value, in.data() + offset, sizeof(T));
  return value;
}

static_assert(std::endian::native == std::endian::little, "tile frames are little-endian");

}  // namespace

std::string EncodeTileFrame(uint32_t mission, const std::vector<mapping::VersionedTile>& tiles) {
  std::string out;
  out.reserve(kTileFrameHeader + tiles.size() * kTileRecordSize);
  Put<uint32_t>(&out, kTileFrameMagic);
  Put<uint32_t>(&out, mission);
  Put<uint32_t>(&out, static_cast<uint32_t>(tiles.size()));
  Put<uint32_t>(&out, 0);
  for (const mapping::VersionedTile& v : tiles) {
    Put<int32_t>(&out, v.tile.key.tx);
    Put<int32_t>(&out, v.tile.key.ty);
    Put<uint64_t>(&out, v.tile.version);
    Put<float>(&out, static_cast<float>(v.tile.resolution));
    Put<float>(&out, static_cast<float>(v.t));
    Put<uint32_t>(&out, 0);
    Put<uint32_t>(&out, 0);
    out.append(reinterpret_cast<const char*>(v.tile.cells.data()), v.tile.cells.size());
  }
  return out;
}

Result<DecodedTileFrame> DecodeTileFrame(std::string_view frame) {
  if (frame.size() < kTileFrameHeader) {
    return DataLossError("tile frame: " + std::to_string(frame.size()) +
                         " bytes, shorter than its 16-byte header");
  }
  if (Get<uint32_t>(frame, 0) != kTileFrameMagic) {
    return DataLossError("tile frame: bad magic at offset 0");
  }
  DecodedTileFrame out;
  out.mission = Get<uint32_t>(frame, 4);
  const uint32_t count = Get<uint32_t>(frame, 8);
  if ((frame.size() - kTileFrameHeader) != uint64_t{count} * kTileRecordSize) {
    return DataLossError("tile frame: header at offset 8 says " + std::to_string(count) +
                         " tiles but the frame holds " + std::to_string(frame.size()) + " bytes");
  }
  out.tiles.resize(count);
  for (uint32_t k = 0; k < count; ++k) {
    const size_t at = kTileFrameHeader + k * kTileRecordSize;
    mapping::VersionedTile& v = out.tiles[k];
    v.tile.key.tx = Get<int32_t>(frame, at);
    v.tile.key.ty = Get<int32_t>(frame, at + 4);
    v.tile.version = Get<uint64_t>(frame, at + 8);
    v.tile.resolution = Get<float>(frame, at + 16);
    v.t = Get<float>(frame, at + 20);
    std::memcpy(v.tile.cells.data(), frame.data() + at + kTileRecordHeader, kTileCells);
  }
  return out;
}

}  // namespace cartomatic::gcs
