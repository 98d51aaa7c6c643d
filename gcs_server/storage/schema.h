// The mission store's schema and its migrations (private to
// gcs_server/storage). The version lives in the database (PRAGMA
// user_version), so a file written by any earlier build is brought up to date
// step by step, and a file from a newer build is refused instead of being
// written with an older idea of its tables.
#ifndef CARTOMATIC_GCS_SERVER_STORAGE_SCHEMA_H_
#define CARTOMATIC_GCS_SERVER_STORAGE_SCHEMA_H_

#include <cstdint>
#include <span>

#include "gcs_server/storage/sqlite_db.h"
#include "shared/core/status.h"

namespace cartomatic::gcs::internal {

// One step: the SQL that takes the schema from version - 1 to version.
struct Migration {
  int version = 0;
  const char* sql = "";
};

struct Schema {
  // Marks the files of this schema (PRAGMA application_id), so that an SQLite
  // database of another application is refused instead of written into.
  int32_t application_id = 0;
  // In order, versions 1, 2, ...; the last one's is the schema's version.
  std::span<const Migration> steps;
};

// The mission store's schema; its last step's version is CurrentSchemaVersion().
const Schema& MissionStoreSchema();

// Brings `db` to the last version of `schema`. Each step runs in its own
// transaction together with its user_version (and application_id) update, so
// a failing step leaves the database at the previous version. Errors name the
// file: FailedPrecondition for a database newer than the schema or of another
// application, DataLoss for a file that is not a database, and the step's
// version when a step fails. REQUIRES: steps numbered 1, 2, ... in order.
Status Migrate(Db& db, const Schema& schema);

}  // namespace cartomatic::gcs::internal

#endif  // CARTOMATIC_GCS_SERVER_STORAGE_SCHEMA_H_
