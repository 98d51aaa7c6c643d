// One client of the Foxglove WebSocket endpoint at /foxglove (docs/api.md
// "Foxglove WebSocket"), after its HTTP session upgraded: the handshake with
// the subprotocol foxglove.websocket.v1, serverInfo and advertise, the
// client's subscribe/unsubscribe, and message data for its subscriptions
// through the bounded FoxgloveWriteQueue. The handshake, timeouts, pings, the
// idle timeout and the shutdown are WsSessionBase's (ws_session_base.h), as
// for the live socket. Joins the FoxgloveHub once the handshake is done; the
// hub holds it by weak_ptr only.
//
// Threading: every member is touched on the connection's strand only.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_SESSION_H_
#define CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_SESSION_H_

#include <boost/beast/core.hpp>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "gcs_server/http/foxglove_hub.h"
#include "gcs_server/http/foxglove_write_queue.h"
#include "gcs_server/http/request_handler.h"
#include "gcs_server/http/shared_state.h"
#include "gcs_server/http/websocket_session.h"
#include "gcs_server/http/ws_session_base.h"

namespace cartomatic::gcs {

// The live socket's checks (CheckLiveUpgrade: cookie or bearer token, the
// Origin rule), plus the operator token as `?token=` in the URL, which is
// what the Foxglove viewer can send, and the subprotocol: an upgrade that
// does not offer foxglove.websocket.v1 is a 400 naming it.
LiveUpgradeCheck CheckFoxgloveUpgrade(const HttpRequest& request, const SharedState& state,
                                      const std::string& peer);

class FoxgloveSession : public WsSessionBase, public FoxgloveSink {
 public:
  FoxgloveSession(boost::beast::tcp_stream&& stream, std::shared_ptr<SharedState> state,
                  std::string peer, std::string who);

  void Run(HttpRequest request) { Accept(std::move(request)); }  // Call once.

  void DeliverAdvertise(std::shared_ptr<const std::string> json_text) override;
  void DeliverMessage(const FoxgloveMessage& message) override;
  bool Wants(uint32_t channel) const override;

 private:
  // WsSessionBase.
  void OnAccepted() override;
  void HandleMessage(const std::string& text, bool binary) override;
  void OnHandlerError() override { SendStatus(2, "internal error (logged)"); }
  OutFrame StartWrite() override;
  void FinishWrite() override { queue_.FinishWrite(); }
  bool Writing() const override { return queue_.writing(); }
  void DropWaiting() override { queue_.DropWaiting(); }

  void SendStatus(int level, const std::string& message);
  void Send(std::shared_ptr<const std::string> data, bool binary, uint64_t key, bool counted,
            std::string header = {});
  void SendMessage(uint32_t subscription, const FoxgloveMessage& message, bool snapshot);

  FoxgloveWriteQueue queue_;
  std::map<uint32_t, uint32_t> channel_of_;        // Subscription id -> channel.
  std::multimap<uint32_t, uint32_t> subscribers_;  // Channel -> subscription ids.
  // The channels of subscribers_, for Wants() from the hub's thread.
  mutable std::mutex wanted_mu_;
  std::multiset<uint32_t> wanted_;  // Guarded by wanted_mu_.
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_SESSION_H_
