#include "server/http/listener.h"

#include <iostream>

#include "server/http/http_session.h"

namespace guk::http {

Listener::Listener(net::io_context& ioc, const tcp::endpoint& endpoint,
                   std::shared_ptr<const SharedState> state)
    : ioc_(ioc), acceptor_(net::make_strand(ioc)), state_(std::move(state)) {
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
  if (ec) {
    std::cerr << "guk serve: accept: " << ec.message() << '\n';
  } else {
    std::make_shared<HttpSession>(std::move(socket), state_)->Run();
  }
  DoAccept();
}

}  // namespace guk::http
