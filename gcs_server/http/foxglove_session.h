// One client of the Foxglove WebSocket endpoint at /foxglove (docs/api.md
// "Foxglove WebSocket"), after its HTTP session upgraded: the handshake with
// the subprotocol foxglove.websocket.v1, serverInfo and advertise, the
// client's subscribe/unsubscribe, and message data for its subscriptions
// through the bounded FoxgloveWriteQueue. Pings and the idle timeout are the
// live socket's (websocket_session.h). Joins the FoxgloveHub once the
// handshake is done; the hub holds it by weak_ptr only.
//
// Threading: every member is touched on the connection's strand only.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_SESSION_H_
#define CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_SESSION_H_

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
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

namespace cartomatic::gcs {

// The live socket's checks (CheckLiveUpgrade: cookie or bearer token, the
// Origin rule), plus the operator token as `?token=` in the URL, which is
// what the Foxglove viewer can send, and the subprotocol: an upgrade that
// does not offer foxglove.websocket.v1 is a 400 naming it.
LiveUpgradeCheck CheckFoxgloveUpgrade(const HttpRequest& request, const SharedState& state,
                                      const std::string& peer);

class FoxgloveSession : public std::enable_shared_from_this<FoxgloveSession>,
                        public FoxgloveSink,
                        public Closable {
 public:
  FoxgloveSession(boost::beast::tcp_stream&& stream, std::shared_ptr<SharedState> state,
                  std::string peer, std::string who);

  void Run(HttpRequest request);  // Call once.

  void DeliverAdvertise(std::shared_ptr<const std::string> json_text) override;
  void DeliverMessage(const FoxgloveMessage& message) override;
  bool Wants(uint32_t channel) const override;
  void Shutdown(bool hard) override;

 private:
  using Clock = std::chrono::steady_clock;

  void OnAccept(boost::beast::error_code ec);
  void DoRead();
  void OnRead(boost::beast::error_code ec, size_t bytes);
  void HandleMessage(const std::string& text, bool binary);
  void SendStatus(int level, const std::string& message);
  void Send(std::shared_ptr<const std::string> data, bool binary, uint64_t key, bool counted);
  void SendMessage(uint32_t subscription, const FoxgloveMessage& message, bool snapshot);
  void DoWrite();
  void OnWrite(boost::beast::error_code ec, size_t bytes);
  void ArmPingTimer();
  void OnPingTimer(boost::beast::error_code ec);
  void Close();

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::asio::any_io_executor executor_;
  boost::asio::steady_timer ping_timer_;
  std::shared_ptr<SharedState> state_;
  const std::string peer_;
  const std::string who_;
  HttpRequest request_;
  boost::beast::flat_buffer buffer_;
  FoxgloveWriteQueue queue_;
  std::map<uint32_t, uint32_t> channel_of_;        // Subscription id -> channel.
  std::multimap<uint32_t, uint32_t> subscribers_;  // Channel -> subscription ids.
  // The channels of subscribers_, for Wants() from the hub's thread.
  mutable std::mutex wanted_mu_;
  std::multiset<uint32_t> wanted_;  // Guarded by wanted_mu_.
  bool accepted_ = false;
  bool closing_ = false;
  bool closed_ = false;
  bool ping_outstanding_ = false;
  Clock::time_point last_received_ = Clock::now();
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_SESSION_H_
