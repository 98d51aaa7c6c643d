// The ground station's HTTP + WebSocket server (docs/api.md): one port for the
// dashboard's static files, the REST API (request_handler.h) and the live
// WebSocket at /api/v1/live (live_hub.h). Beast and Asio stay out of this
// header; inside, the layout is that of Beast's examples: listener.h accepts,
// http_session.h answers requests and upgrades, websocket_session.h serves
// the live socket (its queue policy in live_write_queue.h), shared_state.h is
// what they share.
//
// Threading: the server runs `io_threads` threads over one io_context. Each
// connection (HTTP, then WebSocket after an upgrade) runs on its own strand,
// so a session's state is only touched by one handler at a time. Backend and
// Authenticator are called from those threads concurrently.
//
// Slow WebSocket clients: every session has one outstanding write and a
// bounded queue behind it. A newer "fleet" text replaces the fleet text still
// queued (a slow client sees fewer, but always the newest, fleet states).
// Other live messages (events, mission, coverage, frontiers, tiles) are never
// dropped: a client with `ws_write_queue_limit` of them waiting is
// disconnected (TCP close, no close frame: it is not reading anyway) and
// resynchronises by reconnecting with its `tiles_since`. The snapshot sent in
// answer to a subscribe counts against the bound too (its texts as frames,
// every frame in `ws_write_queue_bytes`).
#ifndef CARTOMATIC_GCS_SERVER_HTTP_SERVER_H_
#define CARTOMATIC_GCS_SERVER_HTTP_SERVER_H_

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "gcs_server/http/auth.h"
#include "gcs_server/http/backend.h"
#include "gcs_server/http/live_hub.h"
#include "shared/core/status.h"

namespace cartomatic::gcs {

class FoxgloveHub;

struct ServerOptions {
  std::string bind_address = "127.0.0.1";  // Loopback unless told otherwise (design brief).
  uint16_t port = 8080;                    // 0 = an ephemeral port; see Server::port().
  std::filesystem::path web_root;          // The built dashboard (web/dist); empty = none.
  size_t max_body_bytes = 64 * 1024;       // Request bodies above get 413.
  uint32_t max_header_bytes = 8 * 1024;    // Request headers above get 431.
  std::chrono::milliseconds http_read_timeout{30000};     // Per request, and idle keep-alive.
  size_t ws_max_message_bytes = 4 * 1024;                 // Inbound; larger closes with 1009.
  std::chrono::milliseconds ws_ping_interval{5000};       // Server pings this often.
  std::chrono::milliseconds ws_idle_timeout{15000};       // Nothing received for this long: closed.
  std::chrono::milliseconds ws_handshake_timeout{10000};  // Upgrade and close handshakes.
  size_t ws_write_queue_limit = 64;  // Queued non-fleet frames per client before it is dropped.
  // Bytes queued per client (every frame, the subscribe snapshot's tiles
  // included) before it is dropped (issue 18).
  size_t ws_write_queue_bytes = 64u << 20;
  // Subscribes per client (subscribe_budget.h): `ws_subscribe_burst` at once,
  // then `ws_subscribe_per_second`; beyond, a RESOURCE_EXHAUSTED error and no
  // snapshot is built (issue 18: subscribe storms).
  int ws_subscribe_burst = 8;
  double ws_subscribe_per_second = 2.0;
  // Origins accepted for the WebSocket besides the rule of docs/api.md (the
  // server's own origin, http://127.0.0.1:*, http://localhost:*), exact match,
  // e.g. "http://gcs.local:8080" when bound to a LAN address.
  std::vector<std::string> extra_allowed_origins;
  int io_threads = 2;             // Threads running the io_context.
  bool log_client_errors = true;  // Malformed requests to stderr (tests turn it off).
  std::string version = "0.1.0";  // Reported by /api/v1/health.
  // Foxglove endpoint (issue 19): frames a client may have waiting beyond the
  // latest-wins ones (foxglove_write_queue.h) before it is dropped.
  size_t foxglove_write_queue_limit = 256;
};

// True if a WebSocket upgrade with this Origin may proceed (docs/api.md): an
// absent Origin (a non-browser client: it cannot be a cross-site page, and it
// still needs the token), "http://<host header>", any "http://127.0.0.1:*",
// "http://localhost:*" or "http://[::1]:*" origin, or one of `extra`.
bool OriginAllowed(std::string_view origin, std::string_view host_header,
                   const std::vector<std::string>& extra);

class Server {
 public:
  // `backend` and `auth` are borrowed and must outlive the server.
  Server(ServerOptions options, Backend& backend, Authenticator& auth);
  ~Server();  // Stop()s.
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds, listens and starts the threads. An error names the address and
  // port ("cannot bind 127.0.0.1:8080: Address already in use"). Call once.
  Status Start();

  // Closes the listener and every session (WebSocket clients get a 1001
  // close frame when they are not stuck behind a blocked write; stuck ones are
  // cut), then joins the threads. Bounded in time whatever the clients do.
  // Idempotent; safe to call from any thread but an I/O thread of this server.
  void Stop();

  // The bound port (the ephemeral one when options.port was 0); 0 before Start.
  uint16_t port() const;

  // Live messages to the WebSocket clients; valid for the server's lifetime.
  LiveHub& hub();
  // Messages to the Foxglove WebSocket clients (issue 19); same lifetime.
  FoxgloveHub& foxglove();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_SERVER_H_
