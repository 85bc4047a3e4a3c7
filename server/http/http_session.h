#pragma once

// One HTTP connection (Beast advanced-server's http_session): reads a request with the size
// limits and a deadline, hands it to the blocking pool (API and files), writes the answer, and
// upgrades /api/runs/ID/stream to a WebSocketSession.

#include <array>
#include <chrono>
#include <memory>
#include <optional>

#include "server/http/beast.h"
#include "server/http/shared_state.h"

namespace guk::http {

using Request = bhttp::request<bhttp::string_body>;
using Response = bhttp::response<bhttp::string_body>;

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, std::shared_ptr<const SharedState> state);
  void Run();

 private:
  void DoRead();
  void OnReadHeader(beast::error_code ec, std::size_t bytes);
  void DoReadBody();
  void OnRead(beast::error_code ec, std::size_t bytes);
  void Dispatch(Request request);
  void StartStream(Request request);
  void Refuse(bhttp::status status, const std::string& code, const std::string& message);
  void DoWrite(Response response);
  // On the pool thread: the header, then each part as a chunk, each write waited for.
  void StreamOnPool(api::ApiResponse answer, unsigned version, bool keep_alive);
  template <class Start>
  bool BlockingWrite(const Start& start);
  void OnWrite(bool close, beast::error_code ec, std::size_t bytes);
  void DoClose();
  void DoDrain();

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::shared_ptr<const SharedState> state_;
  std::optional<bhttp::request_parser<bhttp::string_body>> parser_;
  std::shared_ptr<Response> response_;  // alive until its write completes
  bool draining_ = false;
  std::unique_ptr<std::array<char, 65536>> drain_buffer_;
  std::size_t drained_ = 0;
};

// A write (an answer, or a part of a streamed one) not done within this is a client gone.
inline constexpr std::chrono::seconds kWriteTimeout{30};

// The Beast response for an API or file answer.
Response ToResponse(api::ApiResponse&& answer, unsigned version, bool keep_alive, bool head);

}  // namespace guk::http
