// The two implementations of the station's MissionStore
// (gcs_server/station/mission_store.h: the interface, its rows and the
// durability contract): SQLite (WAL, versioned schema with migrations, one
// writer thread that batches appends per transaction, read-only connections
// for reads) and in memory (tests, and the server's --in-memory mode).
#ifndef CARTOMATIC_GCS_SERVER_STORAGE_MISSION_STORE_H_
#define CARTOMATIC_GCS_SERVER_STORAGE_MISSION_STORE_H_

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

#include "gcs_server/station/mission_store.h"
#include "shared/core/status.h"

namespace cartomatic::gcs {

struct SqliteStoreOptions {
  // The writer commits what is queued at least this often (the most a crash can lose).
  std::chrono::milliseconds batch_window{200};
  size_t max_batch_rows = 5000;  // ...or as soon as this many rows are queued.
  // Appends beyond this many queued rows are dropped and counted as failed.
  // The batch being committed is not counted, so up to twice this is in memory.
  size_t max_queue_rows = 200000;
  int read_connections = 2;  // Read-only connections shared by readers.
  // Issue 18 §7 (a full disk): a batch that SQLite could not write for want of
  // space or an I/O error is kept in the queue (its rows not lost, not counted
  // as failed) and tried again this often; StoreStats::write_blocked says so
  // meanwhile. Mission ops in such a batch fail with kUnavailable.
  std::chrono::milliseconds retry_interval{1000};
};

// In memory; never drops a row. Same semantics as the SQLite store (rows are
// committed as they are appended; Flush only reports failed rows).
std::unique_ptr<MissionStore> NewMemoryMissionStore();

// Opens (creating if needed) the database at `path`, migrating its schema to
// the current version. Errors name the file: not a database, a schema newer
// than this build, a read-only folder.
Result<std::unique_ptr<MissionStore>> OpenSqliteMissionStore(
    const std::string& path, const SqliteStoreOptions& options = {});

// Schema version this build writes (PRAGMA user_version).
int CurrentSchemaVersion();

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STORAGE_MISSION_STORE_H_
