#include "gcs_server/http/http_session.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <string_view>
#include <utility>

#include "gcs_server/http/foxglove_session.h"
#include "gcs_server/http/websocket_session.h"

namespace cartomatic::gcs {
namespace {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

std::string EndpointText(const tcp::endpoint& endpoint) {
  const auto address = endpoint.address();
  std::string host = address.is_v6() ? "[" + address.to_string() + "]" : address.to_string();
  return host + ":" + std::to_string(endpoint.port());
}

}  // namespace

HttpSession::HttpSession(tcp::socket&& socket, std::shared_ptr<SharedState> state)
    : stream_(std::move(socket)), executor_(stream_.get_executor()), state_(std::move(state)) {
  beast::error_code ec;
  // Live frames are small and latency-bound: Nagle plus the peer's delayed
  // ACK would hold each one back by up to 40 ms.
  stream_.socket().set_option(tcp::no_delay(true), ec);
  const auto remote = stream_.socket().remote_endpoint(ec);
  peer_ = ec ? std::string("unknown peer") : EndpointText(remote);
}

void HttpSession::Run() {
  net::dispatch(executor_, beast::bind_front_handler(&HttpSession::DoRead, shared_from_this()));
}

void HttpSession::Shutdown(bool) {
  net::post(executor_, [self = shared_from_this()] {
    if (self->upgraded_) return;  // The WebSocketSession owns the socket now.
    self->CloseSocket();
  });
}

void HttpSession::DoRead() {
  if (state_->stopping) return CloseSocket();
  parser_.emplace();
  parser_->body_limit(state_->options.max_body_bytes);
  parser_->header_limit(state_->options.max_header_bytes);
  stream_.expires_after(state_->options.http_read_timeout);
  http::async_read(stream_, buffer_, *parser_,
                   beast::bind_front_handler(&HttpSession::OnRead, shared_from_this()));
}

void HttpSession::OnRead(beast::error_code ec, size_t) {
  if (ec == http::error::end_of_stream || ec == http::error::partial_message ||
      ec == beast::error::timeout) {
    return CloseSocket();
  }
  if (ec && ec.category() != http::make_error_code(http::error::bad_target).category()) {
    state_->LogFailure(peer_, "http read", ec);
    return CloseSocket();
  }
  if (ec) {
    // A malformed request: answer and hang up, the byte stream is lost.
    http::status status = http::status::bad_request;
    std::string_view code = "INVALID_ARGUMENT";
    if (ec == http::error::body_limit) {
      status = http::status::payload_too_large;
      code = "PAYLOAD_TOO_LARGE";
    } else if (ec == http::error::header_limit) {
      status = http::status::request_header_fields_too_large;
      code = "INVALID_ARGUMENT";
    }
    state_->Log(peer_, "malformed request: " + ec.message());
    return Write(MakeErrorResponse(11, false, status, code, "malformed request: " + ec.message()));
  }
  HttpRequest request = parser_->release();
  const std::string_view target(request.target().data(), request.target().size());
  if (beast::websocket::is_upgrade(request) && target.substr(0, target.find('?')) == kLivePath) {
    return Upgrade(std::move(request));
  }
  if (beast::websocket::is_upgrade(request) &&
      target.substr(0, target.find('?')) == kFoxglovePath) {
    return UpgradeFoxglove(std::move(request));
  }
  RequestContext context{state_->backend, state_->auth, state_->handler_options, peer_};
  HttpResponse response = HandleRequest(request, context);
  response.set(http::field::server, std::string(kServerHeader));
  Write(std::move(response));
}

void HttpSession::Upgrade(HttpRequest request) {
  LiveUpgradeCheck check = CheckLiveUpgrade(request, *state_, peer_);
  if (!check.who) return Write(std::move(check.refusal));
  upgraded_ = true;
  auto session =
      std::make_shared<WebSocketSession>(std::move(stream_), state_, peer_, std::move(*check.who));
  state_->sessions.Add(std::weak_ptr<Closable>(session));
  session->Run(std::move(request));
}

// Issue 19: the Foxglove WebSocket endpoint.
void HttpSession::UpgradeFoxglove(HttpRequest request) {
  LiveUpgradeCheck check = CheckFoxgloveUpgrade(request, *state_, peer_);
  if (!check.who) return Write(std::move(check.refusal));
  upgraded_ = true;
  auto session =
      std::make_shared<FoxgloveSession>(std::move(stream_), state_, peer_, std::move(*check.who));
  state_->sessions.Add(std::weak_ptr<Closable>(session));
  session->Run(std::move(request));
}

void HttpSession::Write(HttpResponse response) {
  response_ = std::move(response);
  stream_.expires_after(state_->options.http_read_timeout);
  http::async_write(stream_, response_,
                    beast::bind_front_handler(&HttpSession::OnWrite, shared_from_this()));
}

void HttpSession::OnWrite(beast::error_code ec, size_t) {
  if (ec) {
    state_->LogFailure(peer_, "http write", ec);
    return CloseSocket();
  }
  if (response_.need_eof()) {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    return;  // The last reference goes: the socket closes.
  }
  DoRead();
}

void HttpSession::CloseSocket() {
  beast::error_code ignored;
  stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
  stream_.close();
}

}  // namespace cartomatic::gcs
