// The reading side of the SQLite mission store (private to
// gcs_server/storage): a pool of read-only connections and the queries run on
// them. WAL lets these read committed rows while the writer writes.
#ifndef CARTOMATIC_GCS_SERVER_STORAGE_SQLITE_READS_H_
#define CARTOMATIC_GCS_SERVER_STORAGE_SQLITE_READS_H_

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gcs_server/station/mission_store.h"
#include "gcs_server/storage/sqlite_db.h"
#include "shared/core/status.h"

namespace cartomatic::gcs::internal {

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

// The MissionStore's read queries, each on a connection of the pool. Thread-safe.
class SqliteReads {
 public:
  SqliteReads(std::string path, std::vector<std::unique_ptr<Db>> read_dbs)
      : path_(std::move(path)), readers_(std::make_unique<ReadPool>(std::move(read_dbs))) {}

  Result<std::vector<MissionRow>> ListMissions() const;
  Result<MissionRow> GetMission(int64_t id) const;
  Result<std::vector<TileRow>> LatestTiles(int64_t mission, std::string_view layer,
                                           std::optional<double> until) const;
  Result<std::vector<TileRow>> TilesSince(int64_t mission, std::string_view layer,
                                          uint64_t since) const;
  Result<std::vector<KeyframeRow>> Keyframes(int64_t mission, std::optional<int> robot) const;
  Result<std::vector<EventRow>> Events(int64_t mission) const;
  Result<std::vector<PoseRow>> Poses(int64_t mission) const;
  Result<std::vector<CoverageRow>> Coverage(int64_t mission) const;
  Result<std::vector<RgbdKeyframeRow>> RgbdKeyframes(int64_t mission) const;

 private:
  // The tiles named by `latest_cte`, a WITH clause defining latest(level, tx,
  // ty, version) whose ?1 is the mission and ?2 the layer; `bind` binds the
  // rest. Counted first, so that the result (4 KB a tile) is allocated once.
  template <typename Bind>
  Result<std::vector<TileRow>> QueryTiles(const char* latest_cte, int64_t mission,
                                          std::string_view layer, Bind&& bind) const;

  const std::string path_;
  std::unique_ptr<ReadPool> readers_;
};

}  // namespace cartomatic::gcs::internal

#endif  // CARTOMATIC_GCS_SERVER_STORAGE_SQLITE_READS_H_
