#pragma once

// Accepts connections and starts an HttpSession for each, on a strand of its own.

#include <memory>

#include "server/http/beast.h"
#include "server/http/shared_state.h"

namespace guk::http {

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  // Binds and listens at once, so a bad address or a taken port throws here.
  Listener(net::io_context& ioc, const tcp::endpoint& endpoint,
           std::shared_ptr<const SharedState> state);

  tcp::endpoint local_endpoint() const { return acceptor_.local_endpoint(); }
  void Run();

 private:
  void DoAccept();
  void OnAccept(beast::error_code ec, tcp::socket socket);

  net::io_context& ioc_;
  tcp::acceptor acceptor_;
  std::shared_ptr<const SharedState> state_;
};

}  // namespace guk::http
