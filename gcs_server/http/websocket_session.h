// One client of the live WebSocket at /api/v1/live (docs/api.md "WebSocket"),
// after its HTTP session has upgraded: the subscribe and ping messages, with
// the bounded queue of live_write_queue.h behind the one write in flight. The
// handshake, timeouts, pings, the 1009 close of an inbound message over
// options.ws_max_message_bytes and the shutdown are WsSessionBase's
// (ws_session_base.h). It joins the LiveHub once the handshake is done; the
// hub holds it by weak_ptr only. Internal to the server.
//
// Threading: every member is touched on the connection's strand only: the
// stream's handlers run there, and Deliver*() and Shutdown() post there, so
// they may be called from any thread.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_WEBSOCKET_SESSION_H_
#define CARTOMATIC_GCS_SERVER_HTTP_WEBSOCKET_SESSION_H_

#include <boost/beast/core.hpp>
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
#include "gcs_server/http/subscribe_budget.h"
#include "gcs_server/http/ws_session_base.h"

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

class WebSocketSession : public WsSessionBase, public LiveSink {
 public:
  // Takes over the upgraded connection of an HTTP session; `who` passed
  // CheckLiveUpgrade.
  WebSocketSession(boost::beast::tcp_stream&& stream, std::shared_ptr<SharedState> state,
                   std::string peer, std::string who);

  // Answers the upgrade `request` (the handshake) and starts reading. Call once.
  void Run(HttpRequest request) { Accept(std::move(request)); }

  // LiveSink: dropped until the client has subscribed.
  void DeliverFleet(std::shared_ptr<const std::string> json_text) override;
  void DeliverText(std::shared_ptr<const std::string> json_text) override;
  void DeliverTiles(int64_t mission, std::shared_ptr<const std::string> frame) override;

 private:
  // WsSessionBase.
  void OnAccepted() override;
  void HandleMessage(const std::string& text, bool binary) override;
  void OnHandlerError() override;
  OutFrame StartWrite() override;
  void FinishWrite() override { queue_.FinishWrite(); }
  bool Writing() const override { return queue_.writing(); }
  void DropWaiting() override { queue_.DropWaiting(); }

  void Subscribe(const LiveClientMessage& message);
  void SendError(std::string_view code, std::string_view text);

  // The three ways into the write queue; nothing is queued once closing.
  void SendFleet(std::shared_ptr<const std::string> json_text);
  void SendLive(std::shared_ptr<const std::string> data, bool binary);
  void SendSnapshot(std::shared_ptr<const std::string> data, bool binary);
  void TooSlow();  // Logs and cuts a client whose queue is full.

  LiveWriteQueue queue_;
  SubscribeBudget subscribes_;
  int64_t refused_subscribes_ = 0;  // Over the budget; the first one is logged.
  bool subscribed_ = false;
  std::optional<int64_t> mission_;  // Tiles of this mission only; nullopt = any.
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_WEBSOCKET_SESSION_H_
