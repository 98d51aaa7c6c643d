// Row helpers shared by the SQLite mission store's writer and readers (private
// to gcs_server/storage): names of rows for error messages, version
// conversion, mission binding and reading, and stepping through a query.
#ifndef CARTOMATIC_GCS_SERVER_STORAGE_SQLITE_ROWS_H_
#define CARTOMATIC_GCS_SERVER_STORAGE_SQLITE_ROWS_H_

#include <sqlite3.h>

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gcs_server/station/mission_store.h"
#include "gcs_server/storage/sqlite_db.h"
#include "shared/core/status.h"

namespace cartomatic::gcs::internal {

// Names rows in error messages.
std::string Describe(const KeyframeRow& r);
std::string Describe(const TileRow& r);
std::string Describe(const std::unique_ptr<TileRow>& r);
std::string Describe(const PoseRow& r);
std::string Describe(const CoverageRow& r);
std::string Describe(const EventRow& r);
std::string Describe(const RgbdKeyframeRow& r);
std::string Describe(const std::unique_ptr<RgbdKeyframeRow>& r);

// An RGB-D keyframe's BLOBs (schema version 3): camera_in_robot as 12 float64
// little-endian; the pixels as the uint16 little-endian depths followed by the
// RGB8 bytes (none without colour), compressed by the caller.
std::vector<uint8_t> CameraToLittleEndian(const std::array<double, 12>& m);
// DataLoss unless `bytes` holds exactly 12 float64.
Result<std::array<double, 12>> CameraFromLittleEndian(std::span<const uint8_t> bytes);
std::vector<uint8_t> RgbdPixelsToBytes(const RgbdKeyframeRow& r);
// Fills r's depth_mm (and rgb when `has_rgb`) from the inflated pixel bytes,
// whose size the caller checked (RgbdPixelBytes).
void RgbdPixelsFromBytes(std::span<const uint8_t> bytes, bool has_rgb, RgbdKeyframeRow* r);
inline size_t RgbdPixelBytes(size_t pixels, bool has_rgb) { return pixels * (has_rgb ? 5 : 2); }

// SQLite integers are signed 64-bit: versions are stored bit for bit, so
// versions from 2^63 would sort below the others (no producer gets there).
inline int64_t ToSql(uint64_t v) { return static_cast<int64_t>(v); }
inline uint64_t FromSql(int64_t v) { return static_cast<uint64_t>(v); }

// Binds the mission's columns ?1..?10 (all but id).
void BindMission(Stmt& s, const MissionRow& m);

inline constexpr const char* kMissionColumns =
    "id, state, time_limit_s, strategy, created_wall_ms, started_t, ended_t, end_reason, "
    "explored_m2, coverage, adopted_t";

// A mission row (without its robots) from a query selecting kMissionColumns.
MissionRow ReadMission(const Stmt& s);

// Steps a query to its end, handing each row to `on_row` (which may fail).
template <typename OnRow>
Status ForEachRow(Stmt& s, std::string_view what, OnRow&& on_row) {
  for (;;) {
    const int rc = s.Step();
    if (rc == SQLITE_DONE) return Status::Ok();
    if (rc != SQLITE_ROW) return s.db()->LastError(rc, what);
    CARTO_RETURN_IF_ERROR(on_row(s));
  }
}

}  // namespace cartomatic::gcs::internal

#endif  // CARTOMATIC_GCS_SERVER_STORAGE_SQLITE_ROWS_H_
