#include "gcs_server/http/listener.h"

#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <chrono>
#include <cstdio>
#include <utility>

#include "gcs_server/http/http_session.h"

namespace cartomatic::gcs {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

Listener::Listener(net::io_context& ioc, std::shared_ptr<SharedState> state)
    : ioc_(ioc),
      state_(std::move(state)),
      acceptor_(net::make_strand(ioc)),
      accept_retry_(acceptor_.get_executor()) {}

Result<std::unique_ptr<Listener>> Listener::Open(net::io_context& ioc,
                                                 const std::string& bind_address, uint16_t port,
                                                 std::shared_ptr<SharedState> state) {
  const std::string where = bind_address + ":" + std::to_string(port);
  beast::error_code ec;
  const auto address = net::ip::make_address(bind_address, ec);
  if (ec) return InvalidArgumentError("bind address '" + bind_address + "': " + ec.message());
  const tcp::endpoint endpoint(address, port);
  std::unique_ptr<Listener> listener(new Listener(ioc, std::move(state)));
  tcp::acceptor& acceptor = listener->acceptor_;
  acceptor.open(endpoint.protocol(), ec);
  if (!ec) acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (ec) return UnavailableError("cannot open a socket for " + where + ": " + ec.message());
  acceptor.bind(endpoint, ec);
  if (ec) {
    acceptor.close(ec);
    return UnavailableError("cannot bind " + where + ": " + ec.message());
  }
  acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    acceptor.close(ec);
    return UnavailableError("cannot listen on " + where + ": " + ec.message());
  }
  listener->port_ = acceptor.local_endpoint(ec).port();
  return listener;
}

void Listener::Run() { DoAccept(); }

void Listener::Close() {
  net::post(acceptor_.get_executor(), [this] {
    beast::error_code ignored;
    acceptor_.close(ignored);
    accept_retry_.cancel();
  });
}

void Listener::DoAccept() {
  acceptor_.async_accept(net::make_strand(ioc_), [this](beast::error_code ec, tcp::socket socket) {
    OnAccept(ec, std::move(socket));
  });
}

void Listener::OnAccept(beast::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
  if (ec) {
    // EMFILE and the like: wait a little instead of spinning on the error.
    std::fprintf(stderr, "gcs-server: accept: %s\n", ec.message().c_str());
    accept_retry_.expires_after(std::chrono::milliseconds(100));
    accept_retry_.async_wait([this](beast::error_code wait_ec) {
      if (!wait_ec && acceptor_.is_open()) DoAccept();
    });
    return;
  }
  auto session = std::make_shared<HttpSession>(std::move(socket), state_);
  state_->sessions.Add(std::weak_ptr<Closable>(session));
  session->Run();
  DoAccept();
}

}  // namespace cartomatic::gcs
