// A thin RAII layer over the SQLite C API for the mission store (private to
// gcs_server/storage): a connection that knows its file name, so that every
// error names the database, and prepared statements.
//
// Not thread-safe: a connection and its statements are used by one thread at
// a time (the store's writer thread, or a reader holding it from the pool).
#ifndef CARTOMATIC_GCS_SERVER_STORAGE_SQLITE_DB_H_
#define CARTOMATIC_GCS_SERVER_STORAGE_SQLITE_DB_H_

#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "shared/core/status.h"

namespace cartomatic::gcs::internal {

// The Status for SQLite result code `rc`: NOTADB and CORRUPT are DataLoss, a
// file that cannot be opened or written (CANTOPEN, READONLY, PERM, IOERR,
// FULL, BUSY, LOCKED) is Unavailable, a violated constraint is
// InvalidArgument, anything else Internal. "<path>: <what>: <detail>".
Status SqliteStatus(int rc, const std::string& path, std::string_view what,
                    std::string_view detail);

class Db {
 public:
  // Opens `path` read-write (creating it) or read-only. No I/O happens yet:
  // SQLite reads the file on the first statement, so a file that is not a
  // database is only reported then.
  static Result<std::unique_ptr<Db>> Open(const std::string& path, bool read_only);
  ~Db();
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  sqlite3* get() const { return db_; }
  const std::string& path() const { return path_; }

  // Runs one or more statements that return no rows we need.
  Status Exec(const char* sql, std::string_view what);
  // The first column of the first row of `sql` as an integer.
  Result<int64_t> QueryInt(const char* sql, std::string_view what);
  // The Status for the connection's last error.
  Status LastError(int rc, std::string_view what) const;

 private:
  Db(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  sqlite3* db_;
  std::string path_;
};

// A prepared statement. Bind indexes count from 1, column indexes from 0 (as
// in the C API). Movable, not copyable; finalised on destruction.
class Stmt {
 public:
  Stmt() = default;
  static Result<Stmt> Prepare(Db& db, const char* sql);
  ~Stmt();
  Stmt(Stmt&& other) noexcept;
  Stmt& operator=(Stmt&& other) noexcept;
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  // Resets the statement and clears its bindings, ready for the next row.
  void Reset();
  void Bind(int i, int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  void Bind(int i, double v) { sqlite3_bind_double(stmt_, i, v); }
  // Text and BLOBs are copied by SQLite (SQLITE_TRANSIENT): the caller's
  // buffer may go away before the statement runs.
  void Bind(int i, std::string_view v);
  void Bind(int i, std::span<const uint8_t> v);
  void Bind(int i, std::optional<double> v);
  void Bind(int i, std::optional<int64_t> v);
  void BindNull(int i) { sqlite3_bind_null(stmt_, i); }

  // SQLITE_ROW, SQLITE_DONE or an error code.
  int Step() { return sqlite3_step(stmt_); }
  // Steps a statement that returns no row; the error names `what`.
  Status Run(std::string_view what);

  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Double(int col) const { return sqlite3_column_double(stmt_, col); }
  std::string Text(int col) const;
  std::span<const uint8_t> Blob(int col) const;
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::optional<double> OptionalDouble(int col) const;

  Db* db() const { return db_; }

 private:
  Stmt(Db* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  Db* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
};

// A read transaction on a read-only connection, so that a query made of
// several statements sees one snapshot of the committed rows. Ends (COMMIT,
// which only releases the snapshot) on destruction.
class ReadTransaction {
 public:
  explicit ReadTransaction(Db& db) : db_(db) {}  // `db` must outlive this.
  Status Begin() { return db_.Exec("BEGIN", "begin read transaction"); }
  ~ReadTransaction();
  ReadTransaction(const ReadTransaction&) = delete;
  ReadTransaction& operator=(const ReadTransaction&) = delete;

 private:
  Db& db_;
};

}  // namespace cartomatic::gcs::internal

#endif  // CARTOMATIC_GCS_SERVER_STORAGE_SQLITE_DB_H_
