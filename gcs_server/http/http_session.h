// One HTTP/1.1 connection (the http_session of Beast's chat-multi and
// advanced/server examples): reads requests one at a time (keep-alive) within
// options.http_read_timeout, answers each through the socket-free
// HandleRequest (request_handler.h), answers a malformed request with one 4xx
// and hangs up, and hands an upgrade at /api/v1/live that passes
// CheckLiveUpgrade to a WebSocketSession. Internal to the server.
//
// Threading: every member is touched on the connection's strand only;
// Shutdown() posts there and may be called from any thread.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_HTTP_SESSION_H_
#define CARTOMATIC_GCS_SERVER_HTTP_HTTP_SESSION_H_

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "gcs_server/http/request_handler.h"
#include "gcs_server/http/shared_state.h"

namespace cartomatic::gcs {

class HttpSession : public std::enable_shared_from_this<HttpSession>, public Closable {
 public:
  // Takes an accepted connection; its executor is the connection's strand.
  HttpSession(boost::asio::ip::tcp::socket&& socket, std::shared_ptr<SharedState> state);

  // Starts reading requests. Call once.
  void Run();

  // Closable: closes the connection unless it has been upgraded (the
  // WebSocketSession owns it then and is registered on its own).
  void Shutdown(bool hard) override;

 private:
  void DoRead();
  void OnRead(boost::beast::error_code ec, size_t bytes);
  void Upgrade(HttpRequest request);
  void UpgradeFoxglove(HttpRequest request);  // Issue 19: /foxglove.
  void Write(HttpResponse response);
  void OnWrite(boost::beast::error_code ec, size_t bytes);
  void CloseSocket();

  boost::beast::tcp_stream stream_;
  boost::asio::any_io_executor executor_;  // The connection's strand (outlives a move of stream_).
  std::shared_ptr<SharedState> state_;
  std::string peer_;  // "127.0.0.1:53412", for log lines.
  boost::beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  HttpResponse response_;
  bool upgraded_ = false;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_HTTP_SESSION_H_
