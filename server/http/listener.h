#pragma once

// Accepts connections and starts an HttpSession for each, on a strand of its own. When accept
// fails for want of resources (EMFILE at the descriptor limit, ENFILE, ENOBUFS, ENOMEM) it
// backs off on a timer instead of retrying at once: a retry loop would spin a core and write
// millions of log lines while the limit lasts, and the pending connection is still there when
// descriptors come back.

#include <chrono>
#include <cstdint>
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
  void BackOff(const beast::error_code& ec);

  net::io_context& ioc_;
  tcp::acceptor acceptor_;
  net::steady_timer retry_timer_;
  std::shared_ptr<const SharedState> state_;
  std::chrono::milliseconds backoff_{0};  // 0: accepting normally
  std::uint64_t failures_ = 0;            // accept errors since the last success
  std::chrono::steady_clock::time_point last_log_{};
};

// The first wait after an accept error, doubled per failure up to the longest.
inline constexpr std::chrono::milliseconds kAcceptBackoffFirst{10};
inline constexpr std::chrono::milliseconds kAcceptBackoffMax{1000};
// At most one log line per this while accept keeps failing.
inline constexpr std::chrono::seconds kAcceptLogInterval{10};

}  // namespace guk::http
