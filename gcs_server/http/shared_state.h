// What the listener and every session of the Server share (the shared state
// of Beast's chat-multi example): the options, the borrowed Backend and
// Authenticator, the LiveHub the sessions subscribe to, the registry of open
// connections that Stop() closes, and the stopping flag. Sessions hold it by
// shared_ptr, so that a handler destroyed late (with the io_context) never
// dangles. Internal to the server (server.h is the interface for callers).
#ifndef CARTOMATIC_GCS_SERVER_HTTP_SHARED_STATE_H_
#define CARTOMATIC_GCS_SERVER_HTTP_SHARED_STATE_H_

#include <atomic>
#include <boost/beast/core/error.hpp>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "gcs_server/http/auth.h"
#include "gcs_server/http/backend.h"
#include "gcs_server/http/foxglove_hub.h"
#include "gcs_server/http/live_hub.h"
#include "gcs_server/http/request_handler.h"
#include "gcs_server/http/server.h"

namespace cartomatic::gcs {

// The Server header of every HTTP response and of the WebSocket handshake.
inline constexpr std::string_view kServerHeader = "cartomatic-gcs";

// A connection the server can close on Stop().
class Closable {
 public:
  virtual ~Closable() = default;
  // hard = false: a polite close (WebSocket 1001) when possible; true: cut now.
  // Only posts to the connection's strand; returns at once.
  virtual void Shutdown(bool hard) = 0;
};

// Every connection, by weak_ptr: the registry never keeps one alive.
// Thread-safety: safe for concurrent use; the mutex is released before any
// connection is called.
class SessionRegistry {
 public:
  void Add(std::weak_ptr<Closable> session);
  // Shutdown(hard) on every connection still alive.
  void ShutdownAll(bool hard);

 private:
  std::mutex mu_;
  std::vector<std::weak_ptr<Closable>> sessions_;  // Guarded by mu_.
  size_t prune_at_ = 64;                           // Guarded by mu_.
};

// Thread-safety: safe for concurrent use. The options are const, hub and
// sessions lock inside, stopping is atomic; Backend and Authenticator are
// safe for concurrent use (backend.h, auth.h).
struct SharedState {
  // `backend` and `auth` are borrowed and must outlive every session.
  SharedState(ServerOptions options, Backend& backend, Authenticator& auth);
  SharedState(const SharedState&) = delete;
  SharedState& operator=(const SharedState&) = delete;

  // "gcs-server: <peer>: <what>" on stderr, unless options.log_client_errors is off.
  void Log(const std::string& peer, const std::string& what) const;
  // "<what>: <error>", unless the error is one a peer causes by simply going
  // away (EOF, reset, timeout, cancelled): those are not worth a line.
  void LogFailure(const std::string& peer, std::string_view what,
                  const boost::beast::error_code& ec) const;

  const ServerOptions options;
  HandlerOptions handler_options;  // Derived from options.
  Backend& backend;
  Authenticator& auth;
  LiveHub hub;
  FoxgloveHub foxglove;  // Issue 19: the /foxglove endpoint's sessions.
  SessionRegistry sessions;
  std::atomic<bool> stopping{false};  // Set by Server::Stop(): no new requests or sessions.
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_SHARED_STATE_H_
