#include "gcs_server/http/ws_session_base.h"

#include <algorithm>
#include <array>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <exception>
#include <utility>

#include "gcs_server/http/server.h"

namespace cartomatic::gcs {
namespace {

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

}  // namespace

// executor_ is declared (and so initialised) before ws_: it is taken from
// the stream before the stream moves into ws_.
WsSessionBase::WsSessionBase(beast::tcp_stream&& stream, std::shared_ptr<SharedState> state,
                             std::string peer, std::string who, std::string kind,
                             std::string subprotocol)
    : executor_(stream.get_executor()),
      state_(std::move(state)),
      peer_(std::move(peer)),
      who_(std::move(who)),
      ws_(std::move(stream)),
      ping_timer_(executor_),
      kind_(std::move(kind)),
      subprotocol_(std::move(subprotocol)) {}

void WsSessionBase::Accept(HttpRequest request) {
  request_ = std::move(request);
  // The websocket stream times out by itself; the HTTP deadline must go.
  beast::get_lowest_layer(ws_).expires_never();
  websocket::stream_base::timeout timeout{};
  timeout.handshake_timeout = state_->options.ws_handshake_timeout;
  // Idle detection is ours (OnPingTimer): Beast 1.74 only counts received
  // data when a read starts, so a client that answers pings but never
  // sends a message would be cut by its idle timer.
  timeout.idle_timeout = websocket::stream_base::none();
  timeout.keep_alive_pings = false;
  ws_.set_option(timeout);
  ws_.set_option(websocket::stream_base::decorator(
      [subprotocol = subprotocol_](websocket::response_type& response) {
        response.set(http::field::server, std::string(kServerHeader));
        if (!subprotocol.empty()) response.set(http::field::sec_websocket_protocol, subprotocol);
      }));
  ws_.read_message_max(state_->options.ws_max_message_bytes);
  // Pongs (and pings, closes) are frames from a live peer: they count as activity.
  ws_.control_callback(
      [this](websocket::frame_type, beast::string_view) { last_received_ = Clock::now(); });
  ws_.async_accept(request_,
                   beast::bind_front_handler(&WsSessionBase::OnAccept, shared_from_this()));
}

void WsSessionBase::Shutdown(bool hard) {
  net::post(executor_, [self = shared_from_this(), hard] {
    if (self->closed_) return;
    if (hard || self->Writing() || !self->accepted_) {
      // A write in flight may never finish (the peer stopped reading), and a
      // close frame would queue behind it: cut the connection.
      self->Close();
      return;
    }
    if (self->closing_) return;
    self->closing_ = true;
    self->DropWaiting();
    self->ping_timer_.cancel();
    self->ws_.async_close(websocket::close_code::going_away,
                          [self](beast::error_code) { self->Close(); });
  });
}

void WsSessionBase::OnAccept(beast::error_code ec) {
  if (ec) {
    state_->LogFailure(peer_, kind_ + " handshake", ec);
    Close();
    return;
  }
  accepted_ = true;
  if (state_->stopping) {
    Close();
    return;
  }
  OnAccepted();
  if (closed_) return;
  last_received_ = Clock::now();
  ArmPingTimer();
  DoRead();
}

void WsSessionBase::DoRead() {
  ws_.async_read(buffer_, beast::bind_front_handler(&WsSessionBase::OnRead, shared_from_this()));
}

void WsSessionBase::OnRead(beast::error_code ec, size_t) {
  if (ec) {
    if (ec == websocket::error::message_too_big) {
      // Beast has already sent close 1009 before completing the read.
      state_->Log(peer_, kind_ + " message over " +
                             std::to_string(state_->options.ws_max_message_bytes) +
                             " bytes, closed (1009)");
    } else {
      state_->LogFailure(peer_, kind_ + " read", ec);
    }
    Close();
    return;
  }
  last_received_ = Clock::now();
  const bool binary = !ws_.got_text();
  std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  try {
    HandleMessage(text, binary);
  } catch (const std::exception& e) {
    state_->Log(peer_, kind_ + " message handler: " + e.what());
    OnHandlerError();
  }
  if (!closed_) DoRead();
}

void WsSessionBase::DoWrite() {
  if (closed_ || closing_) return;
  const OutFrame frame = StartWrite();
  if (frame.data == nullptr) return;
  ws_.binary(frame.binary);
  if (frame.prefix.empty()) {
    ws_.async_write(net::buffer(*frame.data),
                    beast::bind_front_handler(&WsSessionBase::OnWrite, shared_from_this()));
    return;
  }
  // The queue may move its frames while this write is in flight: the prefix
  // is copied here; the data lives in a shared buffer that does not move.
  prefix_size_ = std::min(frame.prefix.size(), prefix_.size());
  std::copy_n(frame.prefix.data(), prefix_size_, prefix_.data());
  const std::array<net::const_buffer, 2> buffers = {net::buffer(prefix_.data(), prefix_size_),
                                                    net::buffer(*frame.data)};
  ws_.async_write(buffers, beast::bind_front_handler(&WsSessionBase::OnWrite, shared_from_this()));
}

void WsSessionBase::OnWrite(beast::error_code ec, size_t) {
  FinishWrite();
  if (ec) {
    state_->LogFailure(peer_, kind_ + " write", ec);
    Close();
    return;
  }
  DoWrite();
}

void WsSessionBase::ArmPingTimer() {
  ping_timer_.expires_after(state_->options.ws_ping_interval);
  ping_timer_.async_wait(
      beast::bind_front_handler(&WsSessionBase::OnPingTimer, shared_from_this()));
}

void WsSessionBase::OnPingTimer(beast::error_code ec) {
  if (ec || closed_ || closing_) return;
  if (Clock::now() - last_received_ >= state_->options.ws_idle_timeout) {
    state_->Log(peer_, kind_ + " client silent for " +
                           std::to_string(state_->options.ws_idle_timeout.count()) + " ms, closed");
    Close();
    return;
  }
  if (!ping_outstanding_) {
    ping_outstanding_ = true;
    ws_.async_ping({}, [self = shared_from_this()](beast::error_code) {
      self->ping_outstanding_ = false;  // Failures show up on the read side too.
    });
  }
  ArmPingTimer();
}

void WsSessionBase::Close() {
  if (closed_) return;
  closed_ = true;
  DropWaiting();  // A write in flight completes with an error and leaves it.
  ping_timer_.cancel();
  beast::error_code ignored;
  auto& socket = beast::get_lowest_layer(ws_).socket();
  socket.shutdown(tcp::socket::shutdown_both, ignored);
  socket.close(ignored);
}

}  // namespace cartomatic::gcs
