#include "server/http/listener.h"

#include <algorithm>
#include <iostream>

#include "server/http/http_session.h"

namespace guk::http {

Listener::Listener(net::io_context& ioc, const tcp::endpoint& endpoint,
                   std::shared_ptr<const SharedState> state)
    : ioc_(ioc),
      acceptor_(net::make_strand(ioc)),
      retry_timer_(acceptor_.get_executor()),
      state_(std::move(state)) {
  acceptor_.open(endpoint.protocol());
  acceptor_.set_option(net::socket_base::reuse_address(true));
  acceptor_.bind(endpoint);
  acceptor_.listen(net::socket_base::max_listen_connections);
}

void Listener::Run() { DoAccept(); }

void Listener::DoAccept() {
  // Each connection gets a strand of its own.
  acceptor_.async_accept(net::make_strand(ioc_),
                         beast::bind_front_handler(&Listener::OnAccept, shared_from_this()));
}

void Listener::OnAccept(beast::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted) return;
  if (ec) return BackOff(ec);
  if (failures_ > 0) {
    std::cerr << "guk serve: accepting again after " << failures_ << " failed accept(s)\n";
    failures_ = 0;
  }
  backoff_ = std::chrono::milliseconds(0);
  std::make_shared<HttpSession>(std::move(socket), state_)->Run();
  DoAccept();
}

void Listener::BackOff(const beast::error_code& ec) {
  ++failures_;
  const auto now = std::chrono::steady_clock::now();
  if (failures_ == 1 || now - last_log_ >= kAcceptLogInterval) {
    last_log_ = now;
    std::cerr << "guk serve: accept: " << ec.message() << " (" << failures_
              << " so far); retrying with back-off up to " << kAcceptBackoffMax.count() << " ms\n";
  }
  // Any error gets the same treatment: an error that is not about resources (ECONNABORTED of
  // a client that gave up) costs one short wait and no spin either.
  backoff_ = std::clamp(backoff_ * 2, kAcceptBackoffFirst, kAcceptBackoffMax);
  retry_timer_.expires_after(backoff_);
  retry_timer_.async_wait([self = shared_from_this()](beast::error_code wait_error) {
    if (!wait_error) self->DoAccept();
  });
}

}  // namespace guk::http
