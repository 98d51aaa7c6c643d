// The SQLite mission store (design brief "SQLite"): WAL, the versioned schema
// of schema.cpp, one writer thread that commits the queued rows in one
// transaction per batch, and a small pool of read-only connections for reads.
//
// Why a writer thread: the DDS thread appends keyframes and tiles as they
// arrive and must never wait for a disk; SQLite allows one writer at a time
// and pays a fixed cost per transaction (locks, the WAL commit frame and
// index), so grouping rows into one transaction per batch window is what makes
// the ingest rate (see gcs_store_bench). WAL lets the HTTP threads read committed rows on their own
// connections while the writer writes.
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "gcs_server/storage/mission_store.h"
#include "gcs_server/storage/schema.h"
#include "gcs_server/storage/sqlite_db.h"
#include "gcs_server/storage/zlib_codec.h"

namespace cartomatic::gcs {
namespace {

using internal::Db;
using internal::ReadTransaction;
using internal::Stmt;
using Clock = std::chrono::steady_clock;

// How long a connection waits for a lock held by another connection (a
// reader's snapshot during a checkpoint, another process) before failing.
constexpr int kBusyTimeoutMs = 5000;

// A CreateMission or UpdateMission handed to the writer thread, so that it is
// ordered with the rows queued before it. Lives on the caller's stack; the
// caller waits until the writer is done with it.
struct MissionOp {
  bool create = true;
  MissionRow row;
  std::optional<Result<int64_t>> result;  // Set by the writer thread.
};

// Tiles are boxed: 4 KB of cells inline would make every queue entry that big.
using QueueItem =
    std::variant<KeyframeRow, std::unique_ptr<TileRow>, PoseRow, CoverageRow, EventRow, MissionOp*>;

// Names rows in error messages.
std::string Describe(const KeyframeRow& r) {
  return "keyframe (mission " + std::to_string(r.mission) + ", robot " + std::to_string(r.robot) +
         ", seq " + std::to_string(r.seq) + ")";
}
std::string Describe(const TileRow& r) {
  return "tile (mission " + std::to_string(r.mission) + ", layer '" + r.layer + "', level " +
         std::to_string(r.level) + ", tile " + std::to_string(r.tx) + "," + std::to_string(r.ty) +
         ", version " + std::to_string(r.version) + ")";
}
std::string Describe(const std::unique_ptr<TileRow>& r) { return Describe(*r); }
std::string Describe(const PoseRow& r) {
  return "pose (mission " + std::to_string(r.mission) + ", robot " + std::to_string(r.robot) +
         ", t " + std::to_string(r.t) + ")";
}
std::string Describe(const CoverageRow& r) {
  return "coverage (mission " + std::to_string(r.mission) + ", t " + std::to_string(r.t) + ")";
}
std::string Describe(const EventRow& r) {
  return "event " + std::to_string(r.id) + " (mission " + std::to_string(r.mission) + ")";
}

// SQLite integers are signed 64-bit: versions are stored bit for bit, so
// versions from 2^63 would sort below the others (no producer gets there).
int64_t ToSql(uint64_t v) { return static_cast<int64_t>(v); }
uint64_t FromSql(int64_t v) { return static_cast<uint64_t>(v); }

// Read-only connections shared by the reading threads. Thread-safe.
class ReadPool {
 public:
  explicit ReadPool(std::vector<std::unique_ptr<Db>> dbs) : free_(std::move(dbs)) {}

  // A connection for the lease's lifetime; returned to the pool after.
  class Lease {
   public:
    Lease(ReadPool* pool, std::unique_ptr<Db> db) : pool_(pool), db_(std::move(db)) {}
    ~Lease() { pool_->Return(std::move(db_)); }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Db& operator*() const { return *db_; }

   private:
    ReadPool* pool_;
    std::unique_ptr<Db> db_;
  };

  // Waits while every connection is taken (reads are short).
  Lease Acquire() {
    std::unique_lock lock(mu_);
    available_.wait(lock, [&] { return !free_.empty(); });
    std::unique_ptr<Db> db = std::move(free_.back());
    free_.pop_back();
    return Lease(this, std::move(db));
  }

 private:
  void Return(std::unique_ptr<Db> db) {
    {
      std::lock_guard lock(mu_);
      free_.push_back(std::move(db));
    }
    available_.notify_one();
  }

  std::mutex mu_;
  std::condition_variable available_;
  std::vector<std::unique_ptr<Db>> free_;
};

// The writer's prepared statements, on the write connection. Used by the
// writer thread only (and by OpenSqliteMissionStore before it starts).
struct WriteStatements {
  Stmt insert_mission;
  Stmt update_mission;
  Stmt delete_robots;
  Stmt insert_robot;
  Stmt insert_keyframe;
  Stmt insert_tile;
  Stmt insert_pose;
  Stmt insert_coverage;
  Stmt insert_event;

  static Result<WriteStatements> Prepare(Db& db) {
    WriteStatements w;
    struct Entry {
      Stmt* stmt;
      const char* sql;
    };
    // A row with the key of a stored one replaces it (a keyframe or tile sent
    // again after a reconnection), as the memory store does.
    const Entry entries[] = {
        {&w.insert_mission,
         "INSERT INTO missions (state, time_limit_s, strategy, created_wall_ms, started_t, "
         "ended_t, end_reason, explored_m2, coverage) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)"},
        {&w.update_mission,
         "UPDATE missions SET state = ?1, time_limit_s = ?2, strategy = ?3, created_wall_ms = ?4, "
         "started_t = ?5, ended_t = ?6, end_reason = ?7, explored_m2 = ?8, coverage = ?9 "
         "WHERE id = ?10"},
        {&w.delete_robots, "DELETE FROM mission_robots WHERE mission = ?1"},
        {&w.insert_robot,
         "INSERT INTO mission_robots (mission, position, robot) VALUES (?1, ?2, ?3)"},
        {&w.insert_keyframe,
         "INSERT OR REPLACE INTO keyframes (mission, robot, seq, t, x, y, theta, angle_min, "
         "angle_increment, range_min, range_max, beams, ranges) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)"},
        {&w.insert_tile,
         "INSERT OR REPLACE INTO map_tiles (mission, layer, level, tx, ty, version, t, "
         "resolution, data) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)"},
        {&w.insert_pose,
         "INSERT INTO poses (mission, robot, t, x, y, theta, mode) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)"},
        {&w.insert_coverage,
         "INSERT INTO coverage (mission, t, elapsed_s, explored_m2, fraction) "
         "VALUES (?1, ?2, ?3, ?4, ?5)"},
        {&w.insert_event,
         "INSERT OR REPLACE INTO events (id, mission, wall_ms, t, kind, severity, robot, who, "
         "message) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)"},
    };
    for (const Entry& e : entries) {
      auto stmt = Stmt::Prepare(db, e.sql);
      if (!stmt.ok()) return stmt.status();
      *e.stmt = std::move(stmt).value();
    }
    return w;
  }
};

// Binds the mission's columns ?1..?9 (all but id).
void BindMission(Stmt& s, const MissionRow& m) {
  s.Bind(1, m.state);
  s.Bind(2, m.time_limit_s);
  s.Bind(3, m.strategy);
  s.Bind(4, m.created_wall_ms);
  s.Bind(5, m.started_t);
  s.Bind(6, m.ended_t);
  if (m.end_reason) {
    s.Bind(7, std::string_view(*m.end_reason));
  } else {
    s.BindNull(7);
  }
  s.Bind(8, m.explored_m2);
  s.Bind(9, m.coverage);
}

constexpr const char* kMissionColumns =
    "id, state, time_limit_s, strategy, created_wall_ms, started_t, ended_t, end_reason, "
    "explored_m2, coverage";

MissionRow ReadMission(const Stmt& s) {
  MissionRow m;
  m.id = s.Int(0);
  m.state = s.Text(1);
  m.time_limit_s = s.Double(2);
  m.strategy = s.Text(3);
  m.created_wall_ms = s.Int(4);
  m.started_t = s.OptionalDouble(5);
  m.ended_t = s.OptionalDouble(6);
  if (!s.IsNull(7)) m.end_reason = s.Text(7);
  m.explored_m2 = s.Double(8);
  m.coverage = s.OptionalDouble(9);
  return m;
}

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

// What the writer made of one batch.
struct BatchOutcome {
  uint64_t committed = 0;
  uint64_t failed = 0;
  bool transaction_committed = false;
  Status last_error;  // Of the last failed row, or of the batch.
};

// Thread-safety: safe for concurrent use. mu_ guards the queue and the
// counters; the write connection and its statements belong to the writer
// thread; read connections are lent out by the pool.
class SqliteMissionStore final : public MissionStore {
 public:
  SqliteMissionStore(const SqliteStoreOptions& options, std::unique_ptr<Db> write_db,
                     WriteStatements statements, std::vector<std::unique_ptr<Db>> read_dbs,
                     int64_t last_event_id)
      : path_(write_db->path()),
        options_(options),
        write_db_(std::move(write_db)),
        write_(std::move(statements)),
        readers_(std::make_unique<ReadPool>(std::move(read_dbs))),
        last_event_id_(last_event_id),
        writer_([this] { WriterMain(); }) {}

  // Commits what is still queued, then closes the read connections before the
  // write connection so that the last close checkpoints the WAL into the
  // database and removes it.
  ~SqliteMissionStore() override {
    {
      std::lock_guard lock(mu_);
      stopping_ = true;
    }
    writer_cv_.notify_one();
    writer_.join();
    readers_.reset();
    write_ = WriteStatements();
    write_db_.reset();
  }

  Result<int64_t> CreateMission(const MissionRow& mission) override {
    return RunMissionOp(/*create=*/true, mission);
  }

  Status UpdateMission(const MissionRow& mission) override {
    return RunMissionOp(/*create=*/false, mission).status();
  }

  void AppendKeyframe(KeyframeRow row) override { Enqueue(std::move(row)); }
  void AppendTile(TileRow row) override {
    Enqueue(std::make_unique<TileRow>(std::move(row)));  // Allocated outside the lock.
  }
  void AppendPose(PoseRow row) override { Enqueue(std::move(row)); }
  void AppendCoverage(CoverageRow row) override { Enqueue(std::move(row)); }

  int64_t AppendEvent(EventRow row) override {
    bool wake = false;
    int64_t id = 0;
    {
      std::lock_guard lock(mu_);
      if (!AdmitLocked([] { return std::string("event"); })) return 0;
      // Assigned here, under the queue's lock, so ids follow append order and
      // are known before the commit (the caller reports them at once).
      id = row.id = ++last_event_id_;
      wake = PushLocked(std::move(row));
    }
    if (wake) writer_cv_.notify_one();
    return id;
  }

  Status Flush() override {
    std::unique_lock lock(mu_);
    const uint64_t ticket = enqueued_;
    if (processed_ < ticket) {
      flush_until_ = std::max(flush_until_, ticket);
      writer_cv_.notify_one();
      done_cv_.wait(lock, [&] { return processed_ >= ticket; });
    }
    if (stats_.failed == failed_reported_) return Status::Ok();
    const uint64_t failed = stats_.failed - failed_reported_;
    failed_reported_ = stats_.failed;
    return Status(last_error_code_,
                  std::to_string(failed) +
                      " row(s) not stored since the last flush; last error: " + stats_.last_error);
  }

  Result<std::vector<MissionRow>> ListMissions() const override {
    auto lease = readers_->Acquire();
    Db& db = *lease;
    ReadTransaction txn(db);
    CARTO_RETURN_IF_ERROR(txn.Begin());
    std::vector<MissionRow> missions;
    std::map<int64_t, size_t> index;
    {
      const std::string sql =
          std::string("SELECT ") + kMissionColumns + " FROM missions ORDER BY id DESC";
      auto s = Stmt::Prepare(db, sql.c_str());
      if (!s.ok()) return s.status();
      CARTO_RETURN_IF_ERROR(ForEachRow(*s, "list missions", [&](const Stmt& row) {
        index[row.Int(0)] = missions.size();
        missions.push_back(ReadMission(row));
        return Status::Ok();
      }));
    }
    auto s =
        Stmt::Prepare(db, "SELECT mission, robot FROM mission_robots ORDER BY mission, position");
    if (!s.ok()) return s.status();
    CARTO_RETURN_IF_ERROR(ForEachRow(*s, "list mission robots", [&](const Stmt& row) {
      auto it = index.find(row.Int(0));
      if (it != index.end()) missions[it->second].robots.push_back(static_cast<int>(row.Int(1)));
      return Status::Ok();
    }));
    return missions;
  }

  Result<MissionRow> GetMission(int64_t id) const override {
    auto lease = readers_->Acquire();
    Db& db = *lease;
    ReadTransaction txn(db);
    CARTO_RETURN_IF_ERROR(txn.Begin());
    std::optional<MissionRow> mission;
    {
      const std::string sql =
          std::string("SELECT ") + kMissionColumns + " FROM missions WHERE id = ?1";
      auto s = Stmt::Prepare(db, sql.c_str());
      if (!s.ok()) return s.status();
      s->Bind(1, id);
      CARTO_RETURN_IF_ERROR(ForEachRow(*s, "get mission", [&](const Stmt& row) {
        mission = ReadMission(row);
        return Status::Ok();
      }));
    }
    if (!mission) return NotFoundError(path_ + ": no mission " + std::to_string(id));
    auto s =
        Stmt::Prepare(db, "SELECT robot FROM mission_robots WHERE mission = ?1 ORDER BY position");
    if (!s.ok()) return s.status();
    s->Bind(1, id);
    CARTO_RETURN_IF_ERROR(ForEachRow(*s, "get mission robots", [&](const Stmt& row) {
      mission->robots.push_back(static_cast<int>(row.Int(0)));
      return Status::Ok();
    }));
    return std::move(*mission);
  }

  Result<std::vector<TileRow>> LatestTiles(int64_t mission, std::string_view layer,
                                           std::optional<double> until) const override {
    // The per-tile MAX(version) runs on map_tiles_by_tile_time alone (t is in
    // it). Without `until` the bound is +infinity, which every finite t
    // satisfies.
    static constexpr const char* kLatest =
        "WITH latest AS ("
        "  SELECT level, tx, ty, MAX(version) AS version FROM map_tiles"
        "  WHERE mission = ?1 AND layer = ?2 AND t <= ?3 GROUP BY level, tx, ty) ";
    return QueryTiles(kLatest, mission, layer, [&](Stmt& s) {
      s.Bind(3, until.value_or(std::numeric_limits<double>::infinity()));
    });
  }

  Result<std::vector<TileRow>> TilesSince(int64_t mission, std::string_view layer,
                                          uint64_t since) const override {
    // A resuming client asks for the few versions above the one it has: a
    // range scan of map_tiles_by_version, not a scan of the whole layer (the
    // planner, without statistics, would pick map_tiles_by_tile_time for the
    // GROUP BY). A tile with any version above `since` has its latest there.
    static constexpr const char* kLatest =
        "WITH latest AS ("
        "  SELECT level, tx, ty, MAX(version) AS version"
        "  FROM map_tiles INDEXED BY map_tiles_by_version"
        "  WHERE mission = ?1 AND layer = ?2 AND version > ?3 GROUP BY level, tx, ty) ";
    return QueryTiles(kLatest, mission, layer, [&](Stmt& s) { s.Bind(3, ToSql(since)); });
  }

  Result<std::vector<KeyframeRow>> Keyframes(int64_t mission,
                                             std::optional<int> robot) const override {
    auto lease = readers_->Acquire();
    Db& db = *lease;
    auto s = Stmt::Prepare(
        db,
        "SELECT robot, seq, t, x, y, theta, angle_min, angle_increment, range_min, range_max, "
        "beams, ranges FROM keyframes WHERE mission = ?1 AND (?2 IS NULL OR robot = ?2) "
        "ORDER BY robot, seq");
    if (!s.ok()) return s.status();
    s->Bind(1, mission);
    s->Bind(2, robot ? std::optional<int64_t>(*robot) : std::nullopt);
    std::vector<KeyframeRow> out;
    internal::ZlibDecompressor inflater;
    CARTO_RETURN_IF_ERROR(ForEachRow(*s, "read keyframes", [&](const Stmt& row) -> Status {
      KeyframeRow k;
      k.mission = mission;
      k.robot = static_cast<int>(row.Int(0));
      k.seq = static_cast<uint32_t>(row.Int(1));
      k.t = row.Double(2);
      k.pose = Pose2(row.Double(3), row.Double(4), row.Double(5));
      k.angle_min = row.Double(6);
      k.angle_increment = row.Double(7);
      k.range_min = static_cast<float>(row.Double(8));
      k.range_max = static_cast<float>(row.Double(9));
      const int64_t beams = row.Int(10);
      if (beams < 0 || beams > (int64_t{1} << 24)) {
        return DataLossError(path_ + ": " + Describe(k) + ": implausible beam count " +
                             std::to_string(beams));
      }
      std::vector<uint8_t> bytes(2 * static_cast<size_t>(beams));
      Status inflated = inflater.Decompress(row.Blob(11), bytes);
      if (!inflated.ok()) return inflated.WithContext(path_ + ": " + Describe(k) + ": ranges");
      k.ranges_mm = internal::RangesFromLittleEndian(bytes);
      out.push_back(std::move(k));
      return Status::Ok();
    }));
    return out;
  }

  Result<std::vector<EventRow>> Events(int64_t mission) const override {
    auto lease = readers_->Acquire();
    Db& db = *lease;
    auto s = Stmt::Prepare(db,
                           "SELECT id, wall_ms, t, kind, severity, robot, who, message FROM events "
                           "WHERE mission = ?1 ORDER BY id");
    if (!s.ok()) return s.status();
    s->Bind(1, mission);
    std::vector<EventRow> out;
    CARTO_RETURN_IF_ERROR(ForEachRow(*s, "read events", [&](const Stmt& row) {
      EventRow e;
      e.id = row.Int(0);
      e.mission = mission;
      e.wall_ms = row.Int(1);
      e.t = row.Double(2);
      e.kind = row.Text(3);
      e.severity = row.Text(4);
      if (!row.IsNull(5)) e.robot = static_cast<int>(row.Int(5));
      e.who = row.Text(6);
      e.message = row.Text(7);
      out.push_back(std::move(e));
      return Status::Ok();
    }));
    return out;
  }

  Result<std::vector<PoseRow>> Poses(int64_t mission) const override {
    auto lease = readers_->Acquire();
    Db& db = *lease;
    // rowid breaks ties in append order, as the memory store's stable sort.
    auto s = Stmt::Prepare(db,
                           "SELECT robot, t, x, y, theta, mode FROM poses WHERE mission = ?1 "
                           "ORDER BY robot, t, rowid");
    if (!s.ok()) return s.status();
    s->Bind(1, mission);
    std::vector<PoseRow> out;
    CARTO_RETURN_IF_ERROR(ForEachRow(*s, "read poses", [&](const Stmt& row) {
      PoseRow p;
      p.mission = mission;
      p.robot = static_cast<int>(row.Int(0));
      p.t = row.Double(1);
      p.pose = Pose2(row.Double(2), row.Double(3), row.Double(4));
      const std::string mode = row.Text(5);
      const std::optional<RobotMode> parsed = RobotModeFromName(mode);
      if (!parsed) {
        return DataLossError("poses of mission " + std::to_string(mission) + ", robot " +
                             std::to_string(p.robot) + ": unknown mode '" + mode + "'");
      }
      p.mode = *parsed;
      out.push_back(std::move(p));
      return Status::Ok();
    }));
    return out;
  }

  Result<std::vector<CoverageRow>> Coverage(int64_t mission) const override {
    auto lease = readers_->Acquire();
    Db& db = *lease;
    auto s = Stmt::Prepare(db,
                           "SELECT t, elapsed_s, explored_m2, fraction FROM coverage "
                           "WHERE mission = ?1 ORDER BY t, rowid");
    if (!s.ok()) return s.status();
    s->Bind(1, mission);
    std::vector<CoverageRow> out;
    CARTO_RETURN_IF_ERROR(ForEachRow(*s, "read coverage", [&](const Stmt& row) {
      CoverageRow c;
      c.mission = mission;
      c.t = row.Double(0);
      c.elapsed_s = row.Double(1);
      c.explored_m2 = row.Double(2);
      c.fraction = row.OptionalDouble(3);
      out.push_back(c);
      return Status::Ok();
    }));
    return out;
  }

  StoreStats stats() const override {
    std::lock_guard lock(mu_);
    return stats_;
  }

 private:
  // --- Appending (any thread) ---

  template <typename Row>
  void Enqueue(Row row) {
    bool wake = false;
    {
      std::lock_guard lock(mu_);
      if (!AdmitLocked([&] { return Describe(row); })) return;
      wake = PushLocked(std::move(row));
    }
    if (wake) writer_cv_.notify_one();
  }

  // Counts an appended row; false (and counted as failed) if the queue is
  // full: the DDS thread must never wait for the disk, and the queue must not
  // grow without bound when the disk cannot keep up.
  // `describe` names the row, only when it is dropped.
  template <typename Describer>
  bool AdmitLocked(Describer&& describe) {
    ++stats_.queued;
    if (queued_rows_ < options_.max_queue_rows && !stopping_) {
      if (dropping_) {
        std::fprintf(stderr, "gcs-store: %s: write queue accepts rows again\n", path_.c_str());
        dropping_ = false;
      }
      return true;
    }
    ++stats_.failed;
    stats_.last_error = path_ + ": " + describe() + ": dropped, the write queue is full (" +
                        std::to_string(options_.max_queue_rows) + " rows)";
    last_error_code_ = StatusCode::kUnavailable;
    if (!dropping_) {  // Once per episode, not once per row.
      std::fprintf(stderr, "gcs-store: %s\n", stats_.last_error.c_str());
      dropping_ = true;
    }
    return false;
  }

  // Queues an item; true if the writer should be woken (first row of a
  // batch, whose window starts now, or a full batch).
  bool PushLocked(QueueItem item) {
    const bool is_row = !std::holds_alternative<MissionOp*>(item);
    const bool first = queue_.empty();
    if (first) oldest_queued_at_ = Clock::now();
    queue_.push_back(std::move(item));
    ++enqueued_;
    if (is_row) ++queued_rows_;
    return first || queued_rows_ == options_.max_batch_rows;
  }

  Result<int64_t> RunMissionOp(bool create, const MissionRow& row) {
    MissionOp op{create, row, std::nullopt};
    std::unique_lock lock(mu_);
    if (stopping_) return UnavailableError(path_ + ": the store is closing");
    PushLocked(&op);
    ++queued_ops_;
    const uint64_t ticket = enqueued_;
    writer_cv_.notify_one();
    done_cv_.wait(lock, [&] { return processed_ >= ticket; });
    return std::move(*op.result);
  }

  // --- The writer thread ---

  // Nothing escapes the thread (style §4): a failure is counted and logged.
  void WriterMain() noexcept {
    std::unique_lock lock(mu_);
    for (;;) {
      writer_cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // Stopping, and everything is committed.
      // The oldest queued row waits at most one batch window.
      writer_cv_.wait_until(lock, oldest_queued_at_ + options_.batch_window, [&] {
        return stopping_ || queued_ops_ > 0 || flush_until_ > processed_ ||
               queued_rows_ >= options_.max_batch_rows;
      });
      std::deque<QueueItem> batch;
      batch.swap(queue_);
      queued_rows_ = 0;
      queued_ops_ = 0;
      lock.unlock();

      BatchOutcome outcome = CommitBatchNoThrow(batch);
      const size_t items = batch.size();
      batch.clear();  // Frees the rows before taking the lock back.
      if (!outcome.last_error.ok()) LogFailure(outcome);

      lock.lock();
      stats_.committed += outcome.committed;
      stats_.failed += outcome.failed;
      if (outcome.transaction_committed) ++stats_.batches;
      if (!outcome.last_error.ok()) {
        stats_.last_error = outcome.last_error.message();
        last_error_code_ = outcome.last_error.code();
      }
      processed_ += items;
      done_cv_.notify_all();
    }
  }

  // At most one line per kLogInterval: a producer that keeps sending rows of
  // a mission that does not exist must not flood the log. Writer thread only.
  void LogFailure(const BatchOutcome& outcome) {
    static constexpr auto kLogInterval = std::chrono::seconds(10);
    unlogged_failures_ += outcome.failed;
    const auto now = Clock::now();
    if (now - last_failure_log_ < kLogInterval) return;
    last_failure_log_ = now;
    std::fprintf(stderr, "gcs-store: %llu row(s) not stored; last error: %s\n",
                 static_cast<unsigned long long>(unlogged_failures_),
                 outcome.last_error.ToString().c_str());
    unlogged_failures_ = 0;
  }

  BatchOutcome CommitBatchNoThrow(std::deque<QueueItem>& batch) noexcept {
    try {
      return CommitBatch(batch);
    } catch (const std::exception& e) {
      return FailBatch(batch, InternalError(path_ + ": writer: " + e.what()));
    } catch (...) {
      return FailBatch(batch, InternalError(path_ + ": writer: unknown exception"));
    }
  }

  // Everything in `batch` failed with `error`: rolls back, answers the ops.
  BatchOutcome FailBatch(std::deque<QueueItem>& batch, const Status& error) noexcept {
    if (!sqlite3_get_autocommit(write_db_->get())) {
      (void)write_db_->Exec("ROLLBACK", "roll back the failed batch");
    }
    BatchOutcome outcome;
    outcome.last_error = error;
    for (QueueItem& item : batch) {
      if (auto* op = std::get_if<MissionOp*>(&item)) {
        (*op)->result = error;
      } else {
        ++outcome.failed;
      }
    }
    return outcome;
  }

  // One transaction for the whole batch, items in queue order. A row that
  // fails (a mission that does not exist) is counted and the others are kept:
  // SQLite undoes only the failing statement.
  BatchOutcome CommitBatch(std::deque<QueueItem>& batch) {
    Status begin = write_db_->Exec("BEGIN IMMEDIATE", "begin batch");
    if (!begin.ok()) return FailBatch(batch, begin);
    BatchOutcome outcome;
    for (QueueItem& item : batch) {
      if (auto* op = std::get_if<MissionOp*>(&item)) {
        (*op)->result = ApplyMissionOp(**op);
      } else {
        Status s = std::visit(
            [&](auto& row) -> Status {
              if constexpr (std::is_same_v<std::decay_t<decltype(row)>, MissionOp*>) {
                return Status::Ok();  // Handled above.
              } else {
                return WriteRow(row);
              }
            },
            item);
        if (s.ok()) {
          ++outcome.committed;
        } else {
          ++outcome.failed;
          outcome.last_error = s;
        }
      }
      // I/O errors and a full disk make SQLite roll the whole transaction
      // back: nothing of this batch will be committed.
      if (sqlite3_get_autocommit(write_db_->get())) {
        return FailBatch(batch, outcome.last_error.ok()
                                    ? InternalError(path_ + ": batch rolled back by SQLite")
                                    : outcome.last_error);
      }
    }
    Status commit = write_db_->Exec("COMMIT", "commit batch");
    if (!commit.ok()) return FailBatch(batch, commit);
    outcome.transaction_committed = true;
    return outcome;
  }

  Result<int64_t> ApplyMissionOp(const MissionOp& op) {
    // A savepoint, so that a mission half written (robots) is undone alone.
    CARTO_RETURN_IF_ERROR(write_db_->Exec("SAVEPOINT mission_op", "mission savepoint"));
    Result<int64_t> result = WriteMission(op);
    if (!result.ok()) {
      (void)write_db_->Exec("ROLLBACK TO mission_op", "mission savepoint");
    }
    Status release = write_db_->Exec("RELEASE mission_op", "mission savepoint");
    if (result.ok() && !release.ok()) return release;
    return result;
  }

  Result<int64_t> WriteMission(const MissionOp& op) {
    const MissionRow& m = op.row;
    int64_t id = m.id;
    if (op.create) {
      Stmt& s = write_.insert_mission;
      s.Reset();
      BindMission(s, m);
      CARTO_RETURN_IF_ERROR(s.Run("create mission"));
      id = sqlite3_last_insert_rowid(write_db_->get());
    } else {
      Stmt& s = write_.update_mission;
      s.Reset();
      BindMission(s, m);
      s.Bind(10, m.id);
      CARTO_RETURN_IF_ERROR(s.Run("update mission " + std::to_string(m.id)));
      if (sqlite3_changes(write_db_->get()) == 0) {
        return NotFoundError(path_ + ": no mission " + std::to_string(m.id));
      }
      Stmt& d = write_.delete_robots;
      d.Reset();
      d.Bind(1, id);
      CARTO_RETURN_IF_ERROR(d.Run("update mission robots"));
    }
    Stmt& r = write_.insert_robot;
    for (size_t i = 0; i < m.robots.size(); ++i) {
      r.Reset();
      r.Bind(1, id);
      r.Bind(2, static_cast<int64_t>(i));
      r.Bind(3, int64_t{m.robots[i]});
      CARTO_RETURN_IF_ERROR(r.Run("mission robots"));
    }
    return id;
  }

  Status WriteRow(const KeyframeRow& k) {
    auto blob = compressor_.Compress(internal::RangesToLittleEndian(k.ranges_mm));
    if (!blob.ok()) return blob.status().WithContext(path_ + ": " + Describe(k));
    Stmt& s = write_.insert_keyframe;
    s.Reset();
    s.Bind(1, k.mission);
    s.Bind(2, int64_t{k.robot});
    s.Bind(3, int64_t{k.seq});
    s.Bind(4, k.t);
    s.Bind(5, k.pose.x());
    s.Bind(6, k.pose.y());
    s.Bind(7, k.pose.theta());
    s.Bind(8, k.angle_min);
    s.Bind(9, k.angle_increment);
    s.Bind(10, double{k.range_min});
    s.Bind(11, double{k.range_max});
    s.Bind(12, static_cast<int64_t>(k.ranges_mm.size()));
    s.Bind(13, *blob);
    return s.Run(Describe(k));
  }

  Status WriteRow(const TileRow& t) {
    auto blob = compressor_.Compress(t.cells);
    if (!blob.ok()) return blob.status().WithContext(path_ + ": " + Describe(t));
    Stmt& s = write_.insert_tile;
    s.Reset();
    s.Bind(1, t.mission);
    s.Bind(2, std::string_view(t.layer));
    s.Bind(3, int64_t{t.level});
    s.Bind(4, int64_t{t.tx});
    s.Bind(5, int64_t{t.ty});
    s.Bind(6, ToSql(t.version));
    s.Bind(7, t.t);
    s.Bind(8, t.resolution);
    s.Bind(9, *blob);
    return s.Run(Describe(t));
  }

  Status WriteRow(const std::unique_ptr<TileRow>& t) { return WriteRow(*t); }

  Status WriteRow(const PoseRow& p) {
    Stmt& s = write_.insert_pose;
    s.Reset();
    s.Bind(1, p.mission);
    s.Bind(2, int64_t{p.robot});
    s.Bind(3, p.t);
    s.Bind(4, p.pose.x());
    s.Bind(5, p.pose.y());
    s.Bind(6, p.pose.theta());
    s.Bind(7, RobotModeName(p.mode));
    return s.Run(Describe(p));
  }

  Status WriteRow(const CoverageRow& c) {
    Stmt& s = write_.insert_coverage;
    s.Reset();
    s.Bind(1, c.mission);
    s.Bind(2, c.t);
    s.Bind(3, c.elapsed_s);
    s.Bind(4, c.explored_m2);
    s.Bind(5, c.fraction);
    return s.Run(Describe(c));
  }

  Status WriteRow(const EventRow& e) {
    Stmt& s = write_.insert_event;
    s.Reset();
    s.Bind(1, e.id);
    s.Bind(2, e.mission);
    s.Bind(3, e.wall_ms);
    s.Bind(4, e.t);
    s.Bind(5, std::string_view(e.kind));
    s.Bind(6, std::string_view(e.severity));
    s.Bind(7, e.robot ? std::optional<int64_t>(*e.robot) : std::nullopt);
    s.Bind(8, std::string_view(e.who));
    s.Bind(9, std::string_view(e.message));
    return s.Run(Describe(e));
  }

  // --- Reading (any thread) ---

  // The tiles named by `latest_cte`, a WITH clause defining latest(level, tx,
  // ty, version) whose ?1 is the mission and ?2 the layer; `bind` binds the
  // rest. Counted first, so that the result (4 KB a tile) is allocated once.
  template <typename Bind>
  Result<std::vector<TileRow>> QueryTiles(const char* latest_cte, int64_t mission,
                                          std::string_view layer, Bind&& bind) const {
    // CROSS JOIN keeps `latest` the outer loop: only the winning versions'
    // rows, and BLOBs, are read, each by primary key.
    static constexpr const char* kRows =
        "SELECT m.level, m.tx, m.ty, m.version, m.t, m.resolution, m.data"
        " FROM latest CROSS JOIN map_tiles AS m ON m.mission = ?1 AND m.layer = ?2"
        "  AND m.level = latest.level AND m.tx = latest.tx AND m.ty = latest.ty"
        "  AND m.version = latest.version"
        " ORDER BY m.version, m.level, m.tx, m.ty";
    auto lease = readers_->Acquire();
    Db& db = *lease;
    ReadTransaction txn(db);  // The count and the rows from one snapshot.
    CARTO_RETURN_IF_ERROR(txn.Begin());
    auto prepare = [&](const char* select) -> Result<Stmt> {
      const std::string sql = std::string(latest_cte) + select;
      auto s = Stmt::Prepare(db, sql.c_str());
      if (!s.ok()) return s.status();
      s->Bind(1, mission);
      s->Bind(2, layer);
      bind(*s);
      return s;
    };
    auto count = prepare("SELECT count(*) FROM latest");
    if (!count.ok()) return count.status();
    const int rc = count->Step();
    if (rc != SQLITE_ROW) return db.LastError(rc, "count tiles");
    std::vector<TileRow> out;
    out.reserve(static_cast<size_t>(count->Int(0)));
    auto s = prepare(kRows);
    if (!s.ok()) return s.status();
    internal::ZlibDecompressor inflater;
    CARTO_RETURN_IF_ERROR(ForEachRow(*s, "read tiles", [&](const Stmt& row) -> Status {
      TileRow& t = out.emplace_back();  // Filled in place: no 4 KB copy.
      t.mission = mission;
      t.layer = std::string(layer);
      t.level = static_cast<int>(row.Int(0));
      t.tx = static_cast<int>(row.Int(1));
      t.ty = static_cast<int>(row.Int(2));
      t.version = FromSql(row.Int(3));
      t.t = row.Double(4);
      t.resolution = row.Double(5);
      Status inflated = inflater.Decompress(row.Blob(6), t.cells);
      if (!inflated.ok()) return inflated.WithContext(path_ + ": " + Describe(t) + ": data");
      return Status::Ok();
    }));
    return out;
  }

  const std::string path_;
  const SqliteStoreOptions options_;
  std::unique_ptr<Db> write_db_;         // Writer thread only.
  WriteStatements write_;                // Writer thread only.
  internal::ZlibCompressor compressor_;  // Writer thread only.
  Clock::time_point last_failure_log_;   // Writer thread only.
  uint64_t unlogged_failures_ = 0;       // Writer thread only.
  std::unique_ptr<ReadPool> readers_;

  mutable std::mutex mu_;
  std::condition_variable writer_cv_;  // Wakes the writer: rows, ops, flush, stop.
  std::condition_variable done_cv_;    // Wakes Flush and mission ops: a batch is done.
  // FIFO of rows and mission ops. A deque: growing it never moves the queued
  // rows, so an append never waits for a reallocation of the whole queue.
  std::deque<QueueItem> queue_;
  size_t queued_rows_ = 0;  // Rows (not ops) in queue_.
  size_t queued_ops_ = 0;   // Mission ops in queue_: commit at once.
  Clock::time_point oldest_queued_at_;
  uint64_t enqueued_ = 0;     // Items ever queued; a Flush waits for this count...
  uint64_t processed_ = 0;    // ...to be processed by the writer.
  uint64_t flush_until_ = 0;  // The highest count a Flush waits for.
  bool stopping_ = false;
  bool dropping_ = false;  // The queue was full at the last append (logs once).
  int64_t last_event_id_;
  StoreStats stats_;
  uint64_t failed_reported_ = 0;  // stats_.failed already returned by a Flush.
  StatusCode last_error_code_ = StatusCode::kOk;

  std::thread writer_;  // Last: starts once every member above exists.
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
