// One client of the live WebSocket at /api/v1/live (docs/api.md "WebSocket"),
// after its HTTP session has upgraded (the websocket_session of Beast's
// chat-multi example): the handshake, subscribe and ping messages, one
// outstanding write with the bounded queue of live_write_queue.h behind it,
// server pings and the idle timeout, and the 1009 close of an inbound message
// over options.ws_max_message_bytes. It joins the LiveHub once the handshake
// is done; the hub holds it by weak_ptr only. Internal to the server.
//
// Threading: every member is touched on the connection's strand only: the
// stream's handlers run there, and Deliver*() and Shutdown() post there, so
// they may be called from any thread.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_WEBSOCKET_SESSION_H_
#define CARTOMATIC_GCS_SERVER_HTTP_WEBSOCKET_SESSION_H_

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "gcs_server/http/live_hub.h"
#include "gcs_server/http/live_messages.h"
#include "gcs_server/http/live_write_queue.h"
#include "gcs_server/http/request_handler.h"
#include "gcs_server/http/shared_state.h"

namespace cartomatic::gcs {

// The checks an upgrade to the live socket passes before the handshake:
// credentials (the session cookie or a bearer token), then the Origin rule
// (OriginAllowed, server.h). Socket-free; the HTTP session sends `refusal`
// instead of the handshake when `who` is empty.
struct LiveUpgradeCheck {
  std::optional<std::string> who;  // "session N" / "bearer" when the upgrade may proceed.
  HttpResponse refusal;            // 401 or 403 (Connection: close) otherwise.
};
// A refused Origin is logged for `peer`. A bearer token passes the login
// throttle first (429 with Retry-After while `peer`'s address must wait) and a
// wrong one counts as a failed login (issue 18 leftovers: wrong tokens on the
// upgrade were not throttled).
LiveUpgradeCheck CheckLiveUpgrade(const HttpRequest& request, const SharedState& state,
                                  const std::string& peer);

// The login throttle on an upgrade (the live socket's bearer header,
// /foxglove's ?token=): the 429 refusal (Connection: close, Retry-After) while
// `peer`'s address or every client must wait; nullopt when it may try.
std::optional<HttpResponse> ThrottledUpgrade(const HttpRequest& request, const SharedState& state,
                                             const std::string& peer);
// A wrong token on an upgrade (`how`: "websocket bearer", "foxglove token"):
// into the throttle and the backend's security events, as a wrong login.
void RecordWrongUpgradeToken(const SharedState& state, const std::string& peer,
                             std::string_view how);

class WebSocketSession : public std::enable_shared_from_this<WebSocketSession>,
                         public LiveSink,
                         public Closable {
 public:
  // Takes over the upgraded connection of an HTTP session; `who` passed
  // CheckLiveUpgrade.
  WebSocketSession(boost::beast::tcp_stream&& stream, std::shared_ptr<SharedState> state,
                   std::string peer, std::string who);

  // Answers the upgrade `request` (the handshake) and starts reading. Call once.
  void Run(HttpRequest request);

  // LiveSink: dropped until the client has subscribed.
  void DeliverFleet(std::shared_ptr<const std::string> json_text) override;
  void DeliverText(std::shared_ptr<const std::string> json_text) override;
  void DeliverTiles(int64_t mission, std::shared_ptr<const std::string> frame) override;

  // Closable: a 1001 close frame when nothing blocks it, else cut.
  void Shutdown(bool hard) override;

 private:
  using Clock = std::chrono::steady_clock;

  void OnAccept(boost::beast::error_code ec);
  void DoRead();
  void OnRead(boost::beast::error_code ec, size_t bytes);
  void HandleMessage(const std::string& text, bool binary);
  void Subscribe(const LiveClientMessage& message);
  void SendError(std::string_view code, std::string_view text);

  // The three ways into the write queue; nothing is queued once closing.
  void SendFleet(std::shared_ptr<const std::string> json_text);
  void SendLive(std::shared_ptr<const std::string> data, bool binary);
  void SendSnapshot(std::shared_ptr<const std::string> data, bool binary);
  void TooSlow();  // Logs and cuts a client whose queue is full.
  void DoWrite();
  void OnWrite(boost::beast::error_code ec, size_t bytes);

  void ArmPingTimer();
  void OnPingTimer(boost::beast::error_code ec);
  void Close();

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::asio::any_io_executor executor_;  // The connection's strand.
  boost::asio::steady_timer ping_timer_;
  std::shared_ptr<SharedState> state_;
  const std::string peer_;
  const std::string who_;
  HttpRequest request_;  // The upgrade request; kept until the handshake is done.
  boost::beast::flat_buffer buffer_;
  LiveWriteQueue queue_;
  bool accepted_ = false;
  bool closing_ = false;  // async_close in progress.
  bool closed_ = false;
  bool ping_outstanding_ = false;
  bool subscribed_ = false;
  std::optional<int64_t> mission_;  // Tiles of this mission only; nullopt = any.
  Clock::time_point last_received_ = Clock::now();
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_WEBSOCKET_SESSION_H_
