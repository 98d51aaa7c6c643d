// The writing side of the SQLite mission store (private to
// gcs_server/storage): the queue of appended rows and mission ops, and the one
// writer thread that commits them in one transaction per batch on the write
// connection.
//
// Why a writer thread: the DDS thread appends keyframes and tiles as they
// arrive and must never wait for a disk; SQLite allows one writer at a time
// and pays a fixed cost per transaction (locks, the WAL commit frame and
// index), so grouping rows into one transaction per batch window is what makes
// the ingest rate (see gcs_store_bench).
#ifndef CARTOMATIC_GCS_SERVER_STORAGE_SQLITE_WRITER_H_
#define CARTOMATIC_GCS_SERVER_STORAGE_SQLITE_WRITER_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>

#include "gcs_server/station/mission_store.h"
#include "gcs_server/storage/mission_store.h"
#include "gcs_server/storage/sqlite_db.h"
#include "gcs_server/storage/zlib_codec.h"
#include "shared/core/status.h"

namespace cartomatic::gcs::internal {

using Clock = std::chrono::steady_clock;

// A CreateMission or UpdateMission handed to the writer thread, so that it is
// ordered with the rows queued before it. Lives on the caller's stack; the
// caller waits until the writer is done with it.
struct MissionOp {
  bool create = true;
  MissionRow row;
  std::optional<Result<int64_t>> result;  // Set by the writer thread.
  bool done = false;                      // Answered (guarded by the writer's mu_).
};

// Tiles are boxed: 4 KB of cells inline would make every queue entry that big.
// So are RGB-D keyframes (~100 KB).
using QueueItem = std::variant<KeyframeRow, std::unique_ptr<TileRow>, PoseRow, CoverageRow,
                               EventRow, MissionOp*, std::unique_ptr<RgbdKeyframeRow>>;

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
  Stmt insert_rgbd_keyframe;

  static Result<WriteStatements> Prepare(Db& db);
};

// What the writer made of one batch.
struct BatchOutcome {
  uint64_t committed = 0;
  uint64_t failed = 0;
  bool transaction_committed = false;
  // Issue 18 §7: SQLite could not write (full disk, I/O error): the batch was
  // rolled back and its rows (the ops answered and removed) stay in `batch`
  // to be queued again.
  bool retained = false;
  Status last_error;  // Of the last failed row, or of the batch.
};

// Thread-safety: safe for concurrent use. mu_ guards the queue and the
// counters; the write connection and its statements belong to the writer
// thread.
class SqliteWriter {
 public:
  // Starts the writer thread on `write_db` (prepared as `statements`).
  SqliteWriter(const SqliteStoreOptions& options, std::unique_ptr<Db> write_db,
               WriteStatements statements, int64_t last_event_id);
  // Stop(), then closes the write connection.
  ~SqliteWriter();
  SqliteWriter(const SqliteWriter&) = delete;
  SqliteWriter& operator=(const SqliteWriter&) = delete;

  // Commits what is still queued and ends the writer thread. Idempotent.
  void Stop();

  void AppendKeyframe(KeyframeRow row);
  void AppendTile(TileRow row);
  void AppendPose(PoseRow row);
  void AppendCoverage(CoverageRow row);
  void AppendRgbdKeyframe(RgbdKeyframeRow row);
  int64_t AppendEvent(EventRow row);
  Status Flush();
  // A CreateMission (create) or UpdateMission, ordered with the queued rows.
  Result<int64_t> RunMissionOp(bool create, const MissionRow& row);
  StoreStats stats() const;

 private:
  // --- Appending (any thread) ---
  template <typename Row>
  void Enqueue(Row row);
  template <typename Describer>
  bool AdmitLocked(Describer&& describe);
  bool PushLocked(QueueItem item);

  // --- The writer thread ---
  void WriterMain() noexcept;
  void LogFailure(const BatchOutcome& outcome);
  BatchOutcome CommitBatchNoThrow(std::deque<QueueItem>& batch, bool may_retain) noexcept;
  BatchOutcome FailBatch(std::deque<QueueItem>& batch, const Status& error) noexcept;
  // A storage error (kUnavailable: full disk, I/O): rolls back, answers and
  // removes the ops, keeps the rows in `batch` (or fails them all when the
  // writer is stopping: `may_retain` false).
  BatchOutcome RetainOrFailBatch(std::deque<QueueItem>& batch, const Status& error,
                                 bool may_retain) noexcept;
  // Puts a retained batch back at the queue's front and marks the store blocked.
  // REQUIRES mu_ held.
  void RequeueLocked(std::deque<QueueItem>& batch, const Status& error);
  BatchOutcome CommitBatch(std::deque<QueueItem>& batch, bool may_retain);
  Result<int64_t> ApplyMissionOp(const MissionOp& op);
  Result<int64_t> WriteMission(const MissionOp& op);
  Status WriteRow(const KeyframeRow& k);
  Status WriteRow(const TileRow& t);
  Status WriteRow(const std::unique_ptr<TileRow>& t);
  Status WriteRow(const PoseRow& p);
  Status WriteRow(const CoverageRow& c);
  Status WriteRow(const EventRow& e);
  Status WriteRow(const std::unique_ptr<RgbdKeyframeRow>& r);

  const std::string path_;
  const SqliteStoreOptions options_;
  std::unique_ptr<Db> write_db_;         // Writer thread only.
  WriteStatements write_;                // Writer thread only.
  internal::ZlibCompressor compressor_;  // Writer thread only.
  Clock::time_point last_failure_log_;   // Writer thread only.
  uint64_t unlogged_failures_ = 0;       // Writer thread only.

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
  // Issue 18 §7: the last batch could not be written; retried at retry_at_.
  bool blocked_ = false;
  Clock::time_point retry_at_;

  std::thread writer_;  // Last: starts once every member above exists.
};

}  // namespace cartomatic::gcs::internal

#endif  // CARTOMATIC_GCS_SERVER_STORAGE_SQLITE_WRITER_H_
