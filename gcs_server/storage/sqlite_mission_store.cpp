// The SQLite mission store (design brief "SQLite"): WAL, the versioned schema
// of schema.cpp, one writer thread that commits the queued rows in one
// transaction per batch (sqlite_writer.h), and a small pool of read-only
// connections for reads (sqlite_reads.h). This file opens the database and
// wires the two behind the MissionStore interface.
//
// WAL lets the HTTP threads read committed rows on their own connections
// while the writer writes.
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gcs_server/storage/mission_store.h"
#include "gcs_server/storage/schema.h"
#include "gcs_server/storage/sqlite_db.h"
#include "gcs_server/storage/sqlite_reads.h"
#include "gcs_server/storage/sqlite_writer.h"

namespace cartomatic::gcs {
namespace {

using internal::Db;
using internal::SqliteReads;
using internal::SqliteWriter;
using internal::Stmt;
using internal::WriteStatements;

// How long a connection waits for a lock held by another connection (a
// reader's snapshot during a checkpoint, another process) before failing.
constexpr int kBusyTimeoutMs = 5000;

// Thread-safety: safe for concurrent use, as its writer and readers are.
class SqliteMissionStore final : public MissionStore {
 public:
  SqliteMissionStore(const SqliteStoreOptions& options, std::unique_ptr<Db> write_db,
                     WriteStatements statements, std::vector<std::unique_ptr<Db>> read_dbs,
                     int64_t last_event_id)
      : reads_(std::make_unique<SqliteReads>(write_db->path(), std::move(read_dbs))),
        writer_(std::make_unique<SqliteWriter>(options, std::move(write_db), std::move(statements),
                                               last_event_id)) {}

  // Commits what is still queued, then closes the read connections before the
  // write connection so that the last close checkpoints the WAL into the
  // database and removes it.
  ~SqliteMissionStore() override {
    writer_->Stop();
    reads_.reset();
    writer_.reset();
  }

  Result<int64_t> CreateMission(const MissionRow& mission) override {
    return writer_->RunMissionOp(/*create=*/true, mission);
  }

  Status UpdateMission(const MissionRow& mission) override {
    return writer_->RunMissionOp(/*create=*/false, mission).status();
  }

  void AppendKeyframe(KeyframeRow row) override { writer_->AppendKeyframe(std::move(row)); }
  void AppendRgbdKeyframe(RgbdKeyframeRow row) override {
    writer_->AppendRgbdKeyframe(std::move(row));
  }
  void AppendTile(TileRow row) override { writer_->AppendTile(std::move(row)); }
  void AppendPose(PoseRow row) override { writer_->AppendPose(std::move(row)); }
  void AppendCoverage(CoverageRow row) override { writer_->AppendCoverage(std::move(row)); }
  int64_t AppendEvent(EventRow row) override { return writer_->AppendEvent(std::move(row)); }
  Status Flush() override { return writer_->Flush(); }

  Result<std::vector<MissionRow>> ListMissions() const override { return reads_->ListMissions(); }
  Result<MissionRow> GetMission(int64_t id) const override { return reads_->GetMission(id); }
  Result<std::vector<TileRow>> LatestTiles(int64_t mission, std::string_view layer,
                                           std::optional<double> until) const override {
    return reads_->LatestTiles(mission, layer, until);
  }
  Result<std::vector<TileRow>> TilesSince(int64_t mission, std::string_view layer,
                                          uint64_t since) const override {
    return reads_->TilesSince(mission, layer, since);
  }
  Result<std::vector<KeyframeRow>> Keyframes(int64_t mission,
                                             std::optional<int> robot) const override {
    return reads_->Keyframes(mission, robot);
  }
  Result<std::vector<EventRow>> Events(int64_t mission) const override {
    return reads_->Events(mission);
  }
  Result<std::vector<PoseRow>> Poses(int64_t mission) const override {
    return reads_->Poses(mission);
  }
  Result<std::vector<CoverageRow>> Coverage(int64_t mission) const override {
    return reads_->Coverage(mission);
  }
  Result<std::vector<RgbdKeyframeRow>> RgbdKeyframes(int64_t mission) const override {
    return reads_->RgbdKeyframes(mission);
  }

  StoreStats stats() const override { return writer_->stats(); }

 private:
  std::unique_ptr<SqliteReads> reads_;
  std::unique_ptr<SqliteWriter> writer_;  // Last: its thread starts once the reads exist.
};

Status ConfigureConnection(Db& db) {
  const int rc = sqlite3_busy_timeout(db.get(), kBusyTimeoutMs);
  if (rc != SQLITE_OK) return db.LastError(rc, "set the busy timeout");
  return Status::Ok();
}

// The first column of the first row of `sql` as text.
Result<std::string> QueryText(Db& db, const char* sql, std::string_view what) {
  auto s = Stmt::Prepare(db, sql);
  if (!s.ok()) return s.status();
  const int rc = s->Step();
  if (rc != SQLITE_ROW) return db.LastError(rc, what);
  return s->Text(0);
}

}  // namespace

int CurrentSchemaVersion() { return internal::MissionStoreSchema().steps.back().version; }

Result<std::unique_ptr<MissionStore>> OpenSqliteMissionStore(const std::string& path,
                                                             const SqliteStoreOptions& options) {
  CARTO_CHECK(options.read_connections >= 1);
  CARTO_CHECK(options.max_batch_rows >= 1);
  CARTO_CHECK(options.batch_window.count() >= 0 && options.batch_window <= std::chrono::hours(24));
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path file(path);
  const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (!fs::is_directory(folder, ec)) {
    return NotFoundError(path + ": folder " + folder.string() + " does not exist");
  }
  if (fs::is_directory(file, ec)) return UnavailableError(path + ": is a folder, not a file");
  // Checked here for a clear message: SQLite would report these later, as
  // "unable to open database file" or "attempt to write a readonly database".
  if (::access(folder.c_str(), W_OK) != 0) {
    return UnavailableError(path + ": folder " + folder.string() +
                            " is not writable (the store writes its -wal and -shm files there)");
  }
  if (fs::exists(file, ec) && ::access(path.c_str(), W_OK) != 0) {
    return UnavailableError(path + ": the file is read-only");
  }

  auto write_db = Db::Open(path, /*read_only=*/false);
  if (!write_db.ok()) return write_db.status();
  Db& db = **write_db;
  CARTO_RETURN_IF_ERROR(ConfigureConnection(db));
  // Takes effect only on a new (empty) file. A keyframe row (~2.1 KB: scan
  // ranges hardly compress) does not fit twice in a 4 KB page, so 4 KB pages
  // hold one each; 8 KB pages hold three (4.1 -> 2.7 KB a keyframe on disk).
  CARTO_RETURN_IF_ERROR(db.Exec("PRAGMA page_size = 8192", "set the page size"));
  CARTO_RETURN_IF_ERROR(internal::Migrate(db, internal::MissionStoreSchema()));
  // SQLite silently opens a write-protected file read-only.
  if (sqlite3_db_readonly(db.get(), "main") == 1) {
    return UnavailableError(path + ": the file is read-only");
  }

  // WAL: readers see the last commit while the writer writes; NORMAL syncs at
  // checkpoints only, so a power cut may lose the last commits but never
  // corrupts the file, and a process crash loses nothing committed.
  auto mode = QueryText(db, "PRAGMA journal_mode = WAL", "cannot switch to WAL");
  if (!mode.ok()) return mode.status();
  if (*mode != "wal") {
    return FailedPreconditionError(path + ": cannot use WAL journaling (got '" + *mode +
                                   "'; is the folder on a network file system?)");
  }
  // journal_size_limit: a burst committed in one big batch grows the WAL; it
  // is truncated back to 64 MB after the next checkpoint instead of keeping
  // its high-water mark on disk.
  CARTO_RETURN_IF_ERROR(db.Exec(
      "PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON; PRAGMA journal_size_limit = 67108864",
      "configure the connection"));

  auto last_event_id = db.QueryInt("SELECT COALESCE(MAX(id), 0) FROM events", "read event ids");
  if (!last_event_id.ok()) return last_event_id.status();
  auto statements = WriteStatements::Prepare(db);
  if (!statements.ok()) return statements.status();

  std::vector<std::unique_ptr<Db>> readers;
  for (int i = 0; i < options.read_connections; ++i) {
    auto reader = Db::Open(path, /*read_only=*/true);
    if (!reader.ok()) return reader.status();
    CARTO_RETURN_IF_ERROR(ConfigureConnection(**reader));
    readers.push_back(std::move(reader).value());
  }
  return std::unique_ptr<MissionStore>(new SqliteMissionStore(options, std::move(write_db).value(),
                                                              std::move(statements).value(),
                                                              std::move(readers), *last_event_id));
}

}  // namespace cartomatic::gcs
