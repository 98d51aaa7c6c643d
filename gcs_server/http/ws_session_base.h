// What every WebSocket session of the server shares, after its HTTP session
// upgraded: the handshake (with an optional subprotocol), the stream's
// timeouts and inbound size limit (a 1009 close), the read loop, one write in
// flight from the session's queue, server pings and the idle timeout, the
// polite (1001) or hard shutdown, and cutting the connection. The live socket
// (websocket_session.h) and the Foxglove endpoint (foxglove_session.h) add
// their protocol through the hooks below. After Beast's chat-multi example's
// websocket_session. Internal to the server.
//
// Threading: every member is touched on the connection's strand only: the
// stream's handlers run there, and Shutdown() posts there.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_WS_SESSION_BASE_H_
#define CARTOMATIC_GCS_SERVER_HTTP_WS_SESSION_BASE_H_

#include <array>
#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "gcs_server/http/request_handler.h"
#include "gcs_server/http/shared_state.h"

namespace cartomatic::gcs {

class WsSessionBase : public std::enable_shared_from_this<WsSessionBase>, public Closable {
 public:
  WsSessionBase(const WsSessionBase&) = delete;
  WsSessionBase& operator=(const WsSessionBase&) = delete;

  // Closable: a 1001 close frame when nothing blocks it, else cut.
  void Shutdown(bool hard) override;

 protected:
  using Clock = std::chrono::steady_clock;

  // `kind` names the session in the log ("websocket", "foxglove");
  // `subprotocol` is answered in the handshake when not empty.
  WsSessionBase(boost::beast::tcp_stream&& stream, std::shared_ptr<SharedState> state,
                std::string peer, std::string who, std::string kind, std::string subprotocol);
  ~WsSessionBase() override = default;

  // Answers the upgrade `request` (the handshake), then OnAccepted() and the
  // read loop. Call once.
  void Accept(HttpRequest request);

  // --- The protocol's hooks (on the strand). ---
  // The handshake is done and the server is not stopping: join the hub, send
  // the greeting. Pings and reads start after it returns.
  virtual void OnAccepted() = 0;
  // One inbound message; an exception is logged and passed to OnHandlerError.
  virtual void HandleMessage(const std::string& text, bool binary) = 0;
  virtual void OnHandlerError() = 0;
  // The write queue: the next frame to write (nullptr when writing or empty),
  // the end of that write, whether one is in flight, and dropping what waits.
  // `prefix` (at most kMaxPrefix bytes, copied before the write starts) goes
  // on the wire before `data` in the same message: the Foxglove frame header
  // of one subscription in front of a payload shared by every subscriber.
  static constexpr size_t kMaxPrefix = 16;
  struct OutFrame {
    const std::string* data = nullptr;
    bool binary = false;
    std::string_view prefix;
  };
  virtual OutFrame StartWrite() = 0;
  virtual void FinishWrite() = 0;
  virtual bool Writing() const = 0;
  virtual void DropWaiting() = 0;

  // Starts the next write if none is in flight (after queueing a frame).
  void DoWrite();
  // Cuts the TCP connection; outstanding operations complete with errors and
  // release their references to the session.
  void Close();
  // The session as its own type, for the hubs' weak_ptrs and posted work.
  template <typename T>
  std::shared_ptr<T> SelfAs() {
    return std::static_pointer_cast<T>(shared_from_this());
  }

  bool accepted() const { return accepted_; }
  bool closing() const { return closing_; }
  bool closed() const { return closed_; }
  // Nothing more may be queued: closed, closing, or not yet accepted.
  bool sending_stopped() const { return closed_ || closing_ || !accepted_; }

  boost::asio::any_io_executor executor_;  // The connection's strand.
  std::shared_ptr<SharedState> state_;
  const std::string peer_;
  const std::string who_;

 private:
  void OnAccept(boost::beast::error_code ec);
  void DoRead();
  void OnRead(boost::beast::error_code ec, size_t bytes);
  void OnWrite(boost::beast::error_code ec, size_t bytes);
  void ArmPingTimer();
  void OnPingTimer(boost::beast::error_code ec);

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  // The prefix of the write in flight (OutFrame::prefix).
  std::array<char, kMaxPrefix> prefix_{};
  size_t prefix_size_ = 0;
  boost::asio::steady_timer ping_timer_;
  const std::string kind_;
  const std::string subprotocol_;
  HttpRequest request_;  // The upgrade request; kept until the handshake is done.
  boost::beast::flat_buffer buffer_;
  bool accepted_ = false;
  bool closing_ = false;  // async_close in progress.
  bool closed_ = false;
  bool ping_outstanding_ = false;
  Clock::time_point last_received_ = Clock::now();
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_WS_SESSION_BASE_H_
