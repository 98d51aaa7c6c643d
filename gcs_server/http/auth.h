// Operator authentication for the ground station's HTTP API (docs/api.md
// "Authentication"): one operator token kept in <data-dir>/token, login
// sessions held in memory (a restart means logging in again), and the bearer
// alternative for headless clients.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_AUTH_H_
#define CARTOMATIC_GCS_SERVER_HTTP_AUTH_H_

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

#include "gcs_server/http/login_throttle.h"
#include "shared/core/status.h"

namespace cartomatic::gcs {

inline constexpr std::string_view kSessionCookieName = "cartomatic_session";

struct OperatorToken {
  std::string token;     // 32 lowercase hex digits (128 bits).
  bool created = false;  // True when this call wrote the file: the caller prints it once.
};

// Reads <data_dir>/token, or creates it (and data_dir) at first start with a
// fresh random token. Creation is atomic and exclusive: the token is written
// to a temporary file opened O_CREAT|O_EXCL with mode 0600, fsync'ed, then
// hard-linked to `token`, so a reader never sees a half-written file and two
// servers starting together agree on one token.
// An existing token file readable or writable by group or others is refused
// (FAILED_PRECONDITION naming the file and the chmod to run) rather than fixed
// silently: a widened mode means someone else may already have read it.
// A file that does not hold 32 hex digits is DATA_LOSS.
Result<OperatorToken> LoadOrCreateToken(const std::filesystem::path& data_dir);

// 128 random bits from std::random_device as 32 lowercase hex digits.
std::string RandomHex128();

// Compares without an early exit, so the time taken does not reveal how many
// leading characters of a guess were right.
bool ConstantTimeEquals(std::string_view a, std::string_view b);

struct AuthOptions {
  size_t max_sessions = 1000;     // Login sessions kept; the oldest is evicted beyond this.
  LoginThrottleOptions throttle;  // Wrong tokens per client address (issue 18).
};

// The operator token and the table of login sessions.
// Thread-safety: safe for concurrent use (one mutex inside guards the session
// table; the token is immutable).
class Authenticator {
 public:
  explicit Authenticator(std::string token, AuthOptions options = {});
  Authenticator(const Authenticator&) = delete;
  Authenticator& operator=(const Authenticator&) = delete;

  bool CheckToken(std::string_view candidate) const;

  // On the right token, a new session id (the cookie value); nullopt otherwise.
  std::optional<std::string> Login(std::string_view token);
  void Logout(std::string_view session_id);

  // "session N" for a live session id, nullopt otherwise.
  std::optional<std::string> SessionWho(std::string_view session_id) const;

  // Who is calling, from the raw `Cookie` and `Authorization` header values
  // (empty when absent): "session N" for a live session cookie, "bearer" for
  // `Authorization: Bearer <token>`, nullopt when neither is valid.
  std::optional<std::string> Authenticate(std::string_view cookie_header,
                                          std::string_view authorization_header) const;

  size_t session_count() const;
  // Wrong tokens (login and bearer) per client address; the request handler
  // asks it before checking a token and tells it each outcome.
  LoginThrottle& throttle() const { return throttle_; }

 private:
  const std::string token_;
  const AuthOptions options_;
  mutable LoginThrottle throttle_;
  mutable std::mutex mu_;
  uint64_t next_number_ = 1;                            // Guarded by mu_.
  std::unordered_map<std::string, uint64_t> sessions_;  // id -> number; guarded by mu_.
  std::map<uint64_t, std::string> by_age_;              // number -> id; guarded by mu_.
};

// The value of cookie `name` in a `Cookie` header ("a=1; b=2"), if present.
std::optional<std::string_view> FindCookie(std::string_view cookie_header, std::string_view name);

// `Set-Cookie` values for a new session and for logging out.
std::string SessionCookie(std::string_view session_id);
std::string ExpiredSessionCookie();

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_AUTH_H_
