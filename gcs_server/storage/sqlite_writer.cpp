// The batching writer of the SQLite mission store (see sqlite_writer.h).
#include "gcs_server/storage/sqlite_writer.h"

#include <sqlite3.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "gcs_server/storage/sqlite_rows.h"

namespace cartomatic::gcs::internal {

Result<WriteStatements> WriteStatements::Prepare(Db& db) {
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
       "ended_t, end_reason, explored_m2, coverage, adopted_t, id) "
       "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)"},
      {&w.update_mission,
       "UPDATE missions SET state = ?1, time_limit_s = ?2, strategy = ?3, created_wall_ms = ?4, "
       "started_t = ?5, ended_t = ?6, end_reason = ?7, explored_m2 = ?8, coverage = ?9, "
       "adopted_t = ?10 WHERE id = ?11"},
      {&w.delete_robots, "DELETE FROM mission_robots WHERE mission = ?1"},
      {&w.insert_robot,
       "INSERT INTO mission_robots (mission, position, robot) VALUES (?1, ?2, ?3)"},
      {&w.insert_keyframe,
       "INSERT OR REPLACE INTO keyframes (mission, robot, seq, t, x, y, theta, angle_min, "
       "angle_increment, range_min, range_max, beams, ranges, intensities, sensor_x, sensor_y, "
       "sensor_theta) "
       "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17)"},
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
      {&w.insert_rgbd_keyframe,
       "INSERT OR REPLACE INTO rgbd_keyframes (mission, robot, seq, t, x, y, theta, camera, "
       "lidar_seq, width, height, fx, fy, cx, cy, depth_min, depth_max, has_rgb, data) "
       "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, "
       "?18, ?19)"},
  };
  for (const Entry& e : entries) {
    auto stmt = Stmt::Prepare(db, e.sql);
    if (!stmt.ok()) return stmt.status();
    *e.stmt = std::move(stmt).value();
  }
  return w;
}

SqliteWriter::SqliteWriter(const SqliteStoreOptions& options, std::unique_ptr<Db> write_db,
                           WriteStatements statements, int64_t last_event_id)
    : path_(write_db->path()),
      options_(options),
      write_db_(std::move(write_db)),
      write_(std::move(statements)),
      last_event_id_(last_event_id),
      writer_([this] { WriterMain(); }) {}

SqliteWriter::~SqliteWriter() {
  Stop();
  write_ = WriteStatements();
  write_db_.reset();
}

void SqliteWriter::Stop() {
  if (!writer_.joinable()) return;
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  writer_cv_.notify_one();
  writer_.join();
}

void SqliteWriter::AppendKeyframe(KeyframeRow row) { Enqueue(std::move(row)); }
void SqliteWriter::AppendTile(TileRow row) {
  Enqueue(std::make_unique<TileRow>(std::move(row)));  // Allocated outside the lock.
}
void SqliteWriter::AppendPose(PoseRow row) { Enqueue(std::move(row)); }
void SqliteWriter::AppendCoverage(CoverageRow row) { Enqueue(std::move(row)); }
void SqliteWriter::AppendRgbdKeyframe(RgbdKeyframeRow row) {
  Enqueue(std::make_unique<RgbdKeyframeRow>(std::move(row)));  // Allocated outside the lock.
}

int64_t SqliteWriter::AppendEvent(EventRow row) {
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

Status SqliteWriter::Flush() {
  std::unique_lock lock(mu_);
  const uint64_t ticket = enqueued_;
  if (processed_ < ticket) {
    flush_until_ = std::max(flush_until_, ticket);
    writer_cv_.notify_one();
    // A blocked store (full disk) answers at once: its rows wait for space.
    done_cv_.wait(lock, [&] { return processed_ >= ticket || blocked_; });
    if (processed_ < ticket) {
      return UnavailableError(path_ + ": the store cannot write (" + stats_.write_blocked_reason +
                              "): " + std::to_string(queued_rows_) +
                              " row(s) wait for space and are retried");
    }
  }
  if (stats_.failed == failed_reported_) return Status::Ok();
  const uint64_t failed = stats_.failed - failed_reported_;
  failed_reported_ = stats_.failed;
  return Status(last_error_code_,
                std::to_string(failed) +
                    " row(s) not stored since the last flush; last error: " + stats_.last_error);
}
StoreStats SqliteWriter::stats() const {
  std::lock_guard lock(mu_);
  StoreStats s = stats_;
  s.write_blocked = blocked_;
  s.waiting = s.queued - s.committed - s.failed;
  return s;
}

// --- Appending (any thread) ---

template <typename Row>
void SqliteWriter::Enqueue(Row row) {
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
bool SqliteWriter::AdmitLocked(Describer&& describe) {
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
bool SqliteWriter::PushLocked(QueueItem item) {
  const bool is_row = !std::holds_alternative<MissionOp*>(item);
  const bool first = queue_.empty();
  if (first) oldest_queued_at_ = Clock::now();
  queue_.push_back(std::move(item));
  ++enqueued_;
  if (is_row) ++queued_rows_;
  return first || queued_rows_ == options_.max_batch_rows;
}

Result<int64_t> SqliteWriter::RunMissionOp(bool create, const MissionRow& row) {
  MissionOp op{create, row, std::nullopt};
  std::unique_lock lock(mu_);
  if (stopping_) return UnavailableError(path_ + ": the store is closing");
  PushLocked(&op);
  ++queued_ops_;
  writer_cv_.notify_one();
  // Not processed_: the rows before it may be kept back (a full disk).
  done_cv_.wait(lock, [&] { return op.done; });
  return std::move(*op.result);
}

// --- The writer thread ---

// Nothing escapes the thread (style §4): a failure is counted and logged.
void SqliteWriter::WriterMain() noexcept {
  std::unique_lock lock(mu_);
  for (;;) {
    writer_cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // Stopping, and everything is committed.
    if (blocked_) {
      // Full disk: the next try after retry_interval (a mission op, or the
      // stop's last try, at once).
      writer_cv_.wait_until(lock, retry_at_, [&] { return stopping_ || queued_ops_ > 0; });
    } else {
      // The oldest queued row waits at most one batch window.
      writer_cv_.wait_until(lock, oldest_queued_at_ + options_.batch_window, [&] {
        return stopping_ || queued_ops_ > 0 || flush_until_ > processed_ ||
               queued_rows_ >= options_.max_batch_rows;
      });
    }
    const bool may_retain = !stopping_;
    std::deque<QueueItem> batch;
    batch.swap(queue_);
    queued_rows_ = 0;
    queued_ops_ = 0;
    const size_t taken = batch.size();
    std::vector<MissionOp*> ops;  // Each is answered below, whatever happens.
    for (QueueItem& item : batch) {
      if (auto* op = std::get_if<MissionOp*>(&item)) ops.push_back(*op);
    }
    lock.unlock();

    BatchOutcome outcome = CommitBatchNoThrow(batch, may_retain);
    size_t items = taken;
    if (outcome.retained) {
      items = taken - batch.size();  // The ops, answered; the rows go back.
    } else {
      batch.clear();  // Frees the rows before taking the lock back.
    }
    if (!outcome.last_error.ok() && !outcome.retained) LogFailure(outcome);

    lock.lock();
    if (outcome.retained) {
      RequeueLocked(batch, outcome.last_error);
    } else if (blocked_ && outcome.transaction_committed) {
      blocked_ = false;
      std::fprintf(stderr, "gcs-store: %s: writing again (%llu batch(es) retried)\n", path_.c_str(),
                   static_cast<unsigned long long>(stats_.write_errors));
    }
    stats_.committed += outcome.committed;
    stats_.failed += outcome.failed;
    if (outcome.transaction_committed) ++stats_.batches;
    if (!outcome.last_error.ok() && !outcome.retained) {
      stats_.last_error = outcome.last_error.message();
      last_error_code_ = outcome.last_error.code();
    }
    processed_ += items;
    for (MissionOp* op : ops) op->done = true;
    done_cv_.notify_all();
  }
}

// At most one line per kLogInterval: a producer that keeps sending rows of
// a mission that does not exist must not flood the log. Writer thread only.
void SqliteWriter::LogFailure(const BatchOutcome& outcome) {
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

void SqliteWriter::RequeueLocked(std::deque<QueueItem>& batch, const Status& error) {
  const std::string& message = error.message();
  const char* reason = "cannot write";
  for (int rc : {SQLITE_FULL, SQLITE_IOERR, SQLITE_READONLY, SQLITE_BUSY, SQLITE_CANTOPEN}) {
    if (message.find(sqlite3_errstr(rc)) != std::string::npos) {
      reason = sqlite3_errstr(rc);
      break;
    }
  }
  if (!blocked_) {
    std::fprintf(stderr,
                 "gcs-store: %s: cannot write (%s): %zu row(s) kept and retried every %lld ms\n",
                 path_.c_str(), reason, batch.size(),
                 static_cast<long long>(options_.retry_interval.count()));
  }
  blocked_ = true;
  stats_.write_blocked_reason = reason;
  ++stats_.write_errors;
  retry_at_ = Clock::now() + options_.retry_interval;
  // In order: the retained rows before those appended meanwhile.
  queued_rows_ += batch.size();
  while (!batch.empty()) {
    queue_.push_front(std::move(batch.back()));
    batch.pop_back();
  }
  oldest_queued_at_ = Clock::now();
}

BatchOutcome SqliteWriter::RetainOrFailBatch(std::deque<QueueItem>& batch, const Status& error,
                                             bool may_retain) noexcept {
  if (!may_retain) return FailBatch(batch, error);
  if (!sqlite3_get_autocommit(write_db_->get())) {
    (void)write_db_->Exec("ROLLBACK", "roll back the batch that could not be written");
  }
  BatchOutcome outcome;
  outcome.retained = true;
  outcome.last_error = error;
  std::deque<QueueItem> rows;
  for (QueueItem& item : batch) {
    if (auto* op = std::get_if<MissionOp*>(&item)) {
      (*op)->result = error;
    } else {
      rows.push_back(std::move(item));
    }
  }
  batch.swap(rows);
  return outcome;
}

BatchOutcome SqliteWriter::CommitBatchNoThrow(std::deque<QueueItem>& batch,
                                              bool may_retain) noexcept {
  try {
    return CommitBatch(batch, may_retain);
  } catch (const std::exception& e) {
    return FailBatch(batch, InternalError(path_ + ": writer: " + e.what()));
  } catch (...) {
    return FailBatch(batch, InternalError(path_ + ": writer: unknown exception"));
  }
}

// Everything in `batch` failed with `error`: rolls back, answers the ops.
BatchOutcome SqliteWriter::FailBatch(std::deque<QueueItem>& batch, const Status& error) noexcept {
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
// Issue 18 §7: a storage error (kUnavailable: a full disk, an I/O error, a
// busy or read-only file) on BEGIN, on any row or on COMMIT keeps the whole
// batch for the next try instead of losing it.
BatchOutcome SqliteWriter::CommitBatch(std::deque<QueueItem>& batch, bool may_retain) {
  Status begin = write_db_->Exec("BEGIN IMMEDIATE", "begin batch");
  if (!begin.ok()) return RetainOrFailBatch(batch, begin, may_retain);
  BatchOutcome outcome;
  for (QueueItem& item : batch) {
    if (auto* op = std::get_if<MissionOp*>(&item)) {
      (*op)->result = ApplyMissionOp(**op);
      if (!(*op)->result->ok() && (*op)->result->status().code() == StatusCode::kUnavailable) {
        const Status error = (*op)->result->status();
        return RetainOrFailBatch(batch, error, may_retain);
      }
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
      } else if (s.code() == StatusCode::kUnavailable) {
        return RetainOrFailBatch(batch, s, may_retain);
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
  if (!commit.ok()) return RetainOrFailBatch(batch, commit, may_retain);
  outcome.transaction_committed = true;
  return outcome;
}

Result<int64_t> SqliteWriter::ApplyMissionOp(const MissionOp& op) {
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

Result<int64_t> SqliteWriter::WriteMission(const MissionOp& op) {
  const MissionRow& m = op.row;
  int64_t id = m.id;
  if (op.create) {
    Stmt& s = write_.insert_mission;
    s.Reset();
    BindMission(s, m);
    // NULL: SQLite picks the next rowid; a given id (an adopted mission) is kept.
    if (m.id != 0) {
      s.Bind(11, m.id);
    } else {
      s.BindNull(11);
    }
    CARTO_RETURN_IF_ERROR(s.Run("create mission"));
    id = sqlite3_last_insert_rowid(write_db_->get());
  } else {
    Stmt& s = write_.update_mission;
    s.Reset();
    BindMission(s, m);
    s.Bind(11, m.id);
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

Status SqliteWriter::WriteRow(const KeyframeRow& k) {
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
  s.Bind(13, *blob);  // Copied (SQLITE_TRANSIENT): the compressor's buffer may be reused.
  if (k.intensities.empty()) {
    s.BindNull(14);
  } else if (k.intensities.size() != k.ranges_mm.size()) {
    return InvalidArgumentError(path_ + ": " + Describe(k) + ": " +
                                std::to_string(k.intensities.size()) + " intensities for " +
                                std::to_string(k.ranges_mm.size()) + " ranges");
  } else {
    auto codes = compressor_.Compress(k.intensities);
    if (!codes.ok()) return codes.status().WithContext(path_ + ": " + Describe(k));
    s.Bind(14, *codes);
  }
  s.Bind(15, k.sensor_in_robot.x());
  s.Bind(16, k.sensor_in_robot.y());
  s.Bind(17, k.sensor_in_robot.theta());
  return s.Run(Describe(k));
}

Status SqliteWriter::WriteRow(const TileRow& t) {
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

Status SqliteWriter::WriteRow(const std::unique_ptr<TileRow>& t) { return WriteRow(*t); }

Status SqliteWriter::WriteRow(const PoseRow& p) {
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

Status SqliteWriter::WriteRow(const CoverageRow& c) {
  Stmt& s = write_.insert_coverage;
  s.Reset();
  s.Bind(1, c.mission);
  s.Bind(2, c.t);
  s.Bind(3, c.elapsed_s);
  s.Bind(4, c.explored_m2);
  s.Bind(5, c.fraction);
  return s.Run(Describe(c));
}

Status SqliteWriter::WriteRow(const EventRow& e) {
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

Status SqliteWriter::WriteRow(const std::unique_ptr<RgbdKeyframeRow>& row) {
  const RgbdKeyframeRow& r = *row;
  const size_t pixels =
      static_cast<size_t>(std::max(r.width, 0)) * static_cast<size_t>(std::max(r.height, 0));
  const bool has_rgb = !r.rgb.empty();
  if (r.width <= 0 || r.height <= 0 || r.depth_mm.size() != pixels ||
      (has_rgb && r.rgb.size() != 3 * pixels)) {
    return InvalidArgumentError(path_ + ": " + Describe(r) + ": " +
                                std::to_string(r.depth_mm.size()) + " depths and " +
                                std::to_string(r.rgb.size()) + " colour bytes for " +
                                std::to_string(r.width) + " x " + std::to_string(r.height));
  }
  auto blob = compressor_.Compress(internal::RgbdPixelsToBytes(r));
  if (!blob.ok()) return blob.status().WithContext(path_ + ": " + Describe(r));
  const std::vector<uint8_t> camera = internal::CameraToLittleEndian(r.camera_in_robot);
  Stmt& s = write_.insert_rgbd_keyframe;
  s.Reset();
  s.Bind(1, r.mission);
  s.Bind(2, int64_t{r.robot});
  s.Bind(3, int64_t{r.seq});
  s.Bind(4, r.t);
  s.Bind(5, r.pose.x());
  s.Bind(6, r.pose.y());
  s.Bind(7, r.pose.theta());
  s.Bind(8, std::span<const uint8_t>(camera));
  s.Bind(9, int64_t{r.lidar_keyframe_seq});
  s.Bind(10, int64_t{r.width});
  s.Bind(11, int64_t{r.height});
  s.Bind(12, r.fx);
  s.Bind(13, r.fy);
  s.Bind(14, r.cx);
  s.Bind(15, r.cy);
  s.Bind(16, r.depth_min);
  s.Bind(17, r.depth_max);
  s.Bind(18, int64_t{has_rgb ? 1 : 0});
  s.Bind(19, *blob);
  return s.Run(Describe(r));
}

}  // namespace cartomatic::gcs::internal
