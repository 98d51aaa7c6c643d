// Accepts the connections of one endpoint and starts an HttpSession for each
// (the listener of Beast's chat-multi and advanced/server examples). Accept
// errors (EMFILE and the like) are logged and retried after 100 ms instead of
// spinning on the error. Internal to the server.
//
// Threading: the acceptor runs on its own strand; Close() posts there and may
// be called from any thread. Lifetime: handlers refer to the listener, so it
// must outlive the I/O threads (the Server destroys it after joining them).
#ifndef CARTOMATIC_GCS_SERVER_HTTP_LISTENER_H_
#define CARTOMATIC_GCS_SERVER_HTTP_LISTENER_H_

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core/error.hpp>
#include <cstdint>
#include <memory>
#include <string>

#include "gcs_server/http/shared_state.h"
#include "shared/core/status.h"

namespace cartomatic::gcs {

class Listener {
 public:
  // Opens, binds and listens on bind_address:port (port 0: an ephemeral one).
  // `ioc` is borrowed and must outlive the listener. Errors name the address
  // and port: kInvalidArgument for a malformed address, kUnavailable when the
  // socket cannot be opened, bound or listened on ("cannot bind
  // 127.0.0.1:8080: Address already in use").
  static Result<std::unique_ptr<Listener>> Open(boost::asio::io_context& ioc,
                                                const std::string& bind_address, uint16_t port,
                                                std::shared_ptr<SharedState> state);
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;

  // Starts accepting. Call once.
  void Run();
  // Stops accepting; sessions already started are the registry's to close.
  void Close();

  // The bound port (the ephemeral one when asked for 0).
  uint16_t port() const { return port_; }

 private:
  Listener(boost::asio::io_context& ioc, std::shared_ptr<SharedState> state);

  void DoAccept();
  void OnAccept(boost::beast::error_code ec, boost::asio::ip::tcp::socket socket);

  boost::asio::io_context& ioc_;
  std::shared_ptr<SharedState> state_;
  boost::asio::ip::tcp::acceptor acceptor_;  // On its own strand.
  boost::asio::steady_timer accept_retry_;   // Same strand.
  uint16_t port_ = 0;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_LISTENER_H_
