#include "gcs_server/storage/sqlite_db.h"

#include <utility>

namespace cartomatic::gcs::internal {

Status SqliteStatus(int rc, const std::string& path, std::string_view what,
                    std::string_view detail) {
  std::string message = path + ": " + std::string(what) + ": " + std::string(detail);
  const std::string_view code_name = sqlite3_errstr(rc);
  if (detail.find(code_name) == std::string_view::npos)
    message += " (" + std::string(code_name) + ")";
  switch (rc & 0xff) {  // The primary code of an extended result code.
    case SQLITE_NOTADB:
    case SQLITE_CORRUPT:
      return DataLossError(std::move(message));
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_PERM:
    case SQLITE_IOERR:
    case SQLITE_FULL:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return UnavailableError(std::move(message));
    case SQLITE_CONSTRAINT:
      return InvalidArgumentError(std::move(message));
    default:
      return InternalError(std::move(message));
  }
}

Result<std::unique_ptr<Db>> Db::Open(const std::string& path, bool read_only) {
  // NOMUTEX: the store guarantees one thread per connection at a time.
  const int flags =
      (read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) |
      SQLITE_OPEN_NOMUTEX;
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string detail = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    sqlite3_close_v2(db);  // A handle is returned even on most failures.
    return SqliteStatus(rc, path, read_only ? "cannot open for reading" : "cannot open for writing",
                        detail);
  }
  sqlite3_extended_result_codes(db, 1);
  return std::unique_ptr<Db>(new Db(db, path));
}

Db::~Db() { sqlite3_close_v2(db_); }

Status Db::Exec(const char* sql, std::string_view what) {
  char* error = nullptr;
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &error);
  if (rc == SQLITE_OK) return Status::Ok();
  const std::string detail = error ? error : sqlite3_errstr(rc);
  sqlite3_free(error);
  return SqliteStatus(rc, path_, what, detail);
}

Result<int64_t> Db::QueryInt(const char* sql, std::string_view what) {
  auto stmt = Stmt::Prepare(*this, sql);
  if (!stmt.ok()) return stmt.status().WithContext(what);
  const int rc = stmt->Step();
  if (rc == SQLITE_ROW) return stmt->Int(0);
  if (rc == SQLITE_DONE) return InternalError(path_ + ": " + std::string(what) + ": no row");
  return LastError(rc, what);
}

Status Db::LastError(int rc, std::string_view what) const {
  return SqliteStatus(rc, path_, what, sqlite3_errmsg(db_));
}

Result<Stmt> Stmt::Prepare(Db& db, const char* sql) {
  sqlite3_stmt* stmt = nullptr;
  const int rc = sqlite3_prepare_v2(db.get(), sql, -1, &stmt, nullptr);
  if (rc != SQLITE_OK) {
    return db.LastError(rc, std::string("cannot prepare \"") + sql + "\"");
  }
  return Stmt(&db, stmt);
}

Stmt::~Stmt() { sqlite3_finalize(stmt_); }

Stmt::Stmt(Stmt&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)), stmt_(std::exchange(other.stmt_, nullptr)) {}

Stmt& Stmt::operator=(Stmt&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    db_ = std::exchange(other.db_, nullptr);
    stmt_ = std::exchange(other.stmt_, nullptr);
  }
  return *this;
}

void Stmt::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

void Stmt::Bind(int i, std::string_view v) {
  sqlite3_bind_text64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
}

void Stmt::Bind(int i, std::span<const uint8_t> v) {
  // A zero-length BLOB is still a BLOB, not NULL (the NOT NULL columns).
  static constexpr uint8_t kEmpty = 0;
  sqlite3_bind_blob64(stmt_, i, v.empty() ? &kEmpty : v.data(), v.size(), SQLITE_TRANSIENT);
}

void Stmt::Bind(int i, std::optional<double> v) {
  if (v) {
    Bind(i, *v);
  } else {
    BindNull(i);
  }
}

void Stmt::Bind(int i, std::optional<int64_t> v) {
  if (v) {
    Bind(i, *v);
  } else {
    BindNull(i);
  }
}

Status Stmt::Run(std::string_view what) {
  const int rc = Step();
  if (rc == SQLITE_DONE || rc == SQLITE_ROW) return Status::Ok();
  Status status = db_->LastError(rc, what);
  sqlite3_reset(stmt_);
  return status;
}

std::string Stmt::Text(int col) const {
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  if (!text) return {};
  return std::string(text, static_cast<size_t>(sqlite3_column_bytes(stmt_, col)));
}

std::span<const uint8_t> Stmt::Blob(int col) const {
  const auto* data = static_cast<const uint8_t*>(sqlite3_column_blob(stmt_, col));
  const int size = sqlite3_column_bytes(stmt_, col);  // After column_blob (SQLite's rule).
  if (!data) return {};
  return {data, static_cast<size_t>(size)};
}

std::optional<double> Stmt::OptionalDouble(int col) const {
  if (IsNull(col)) return std::nullopt;
  return Double(col);
}

ReadTransaction::~ReadTransaction() {
  // A failed COMMIT of a read transaction leaves nothing behind worth
  // reporting; ROLLBACK makes sure no snapshot stays open on the connection.
  if (!sqlite3_get_autocommit(db_.get())) {
    if (!db_.Exec("COMMIT", "end read transaction").ok()) {
      (void)db_.Exec("ROLLBACK", "end read transaction");
    }
  }
}

}  // namespace cartomatic::gcs::internal
