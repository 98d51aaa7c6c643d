#include "gcs_server/http/shared_state.h"

#include <algorithm>
#include <boost/asio/error.hpp>
#include <boost/beast/core/error.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/websocket/error.hpp>
#include <cstdio>
#include <utility>

namespace cartomatic::gcs {
namespace {

namespace beast = boost::beast;
namespace net = boost::asio;

bool IsBenign(const beast::error_code& ec) {
  return ec == net::error::operation_aborted || ec == net::error::eof ||
         ec == net::error::connection_reset || ec == net::error::broken_pipe ||
         ec == net::error::not_connected || ec == net::error::bad_descriptor ||
         ec == beast::websocket::error::closed || ec == beast::error::timeout ||
         ec == beast::http::error::end_of_stream;
}

}  // namespace

void SessionRegistry::Add(std::weak_ptr<Closable> session) {
  std::lock_guard<std::mutex> lock(mu_);
  if (sessions_.size() >= prune_at_) {
    std::erase_if(sessions_, [](const auto& w) { return w.expired(); });
    prune_at_ = std::max<size_t>(64, 2 * sessions_.size());
  }
  sessions_.push_back(std::move(session));
}

void SessionRegistry::ShutdownAll(bool hard) {
  std::vector<std::shared_ptr<Closable>> live;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& weak : sessions_) {
      if (auto s = weak.lock()) live.push_back(std::move(s));
    }
  }
  for (const auto& s : live) s->Shutdown(hard);
}

SharedState::SharedState(ServerOptions o, Backend& b, Authenticator& a)
    : options(std::move(o)), backend(b), auth(a) {
  handler_options.web_root = options.web_root;
  handler_options.max_body_bytes = options.max_body_bytes;
  handler_options.version = options.version;
  handler_options.extra_allowed_origins = options.extra_allowed_origins;
}

void SharedState::Log(const std::string& peer, const std::string& what) const {
  if (!options.log_client_errors) return;
  std::fprintf(stderr, "gcs-server: %s: %s\n", peer.c_str(), what.c_str());
}

void SharedState::LogFailure(const std::string& peer, std::string_view what,
                             const beast::error_code& ec) const {
  if (IsBenign(ec)) return;
  Log(peer, std::string(what) + ": " + ec.message());
}

}  // namespace cartomatic::gcs
