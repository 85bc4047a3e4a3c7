#pragma once

// One HTTP connection (Beast advanced-server's http_session): reads a request with the size
// limits and a deadline, hands it to the blocking pool (API and files), writes the answer, and
// upgrades /api/runs/ID/stream to a WebSocketSession. Nothing here blocks a thread: a streamed
// body is written piece by piece on the connection's strand, each piece made by a short pool
// task, and an answer that waits for a worker or the writer is sent by its completion handler.

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "server/http/beast.h"
#include "server/http/request_reading.h"
#include "server/http/request_route.h"
#include "server/http/shared_state.h"

namespace guk::http {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, std::shared_ptr<const SharedState> state);
  void Run();

 private:
  // Reading a request: the first bytes within the idle (keep-alive) timeout, then the whole
  // request within the request timeout.
  void DoRead();
  void OnFirstBytes(beast::error_code ec, std::size_t bytes);
  void DoReadHeader();
  void OnReadHeader(beast::error_code ec, std::size_t bytes);
  void DoReadBody();
  void OnRead(beast::error_code ec, std::size_t bytes);
  void Dispatch(Request request);
  void StartStream(Request request);
  void Refuse(bhttp::status status, const std::string& code, const std::string& message);

  // Answering: a deferred answer started on the pool, the others on the strand. `request`
  // numbers the request the answer is for: only the awaited one's answer is sent, so the
  // answer of a deferred request given after its deadline is dropped.
  void OnAnswer(std::uint64_t request, api::ApiResponse answer);
  void ArmAnswerDeadline(std::uint64_t request);
  void Answer(std::uint64_t request, api::ApiResponse answer);
  void DoWrite(Response response);
  void SendFile(const api::Head& head, const std::string& path);
  void OnWrite(bool close, beast::error_code ec, std::size_t bytes);

  // A streamed body: the header, then each piece as a chunk, then the last chunk.
  void StartPieces(api::Streamed answer);
  void OnHeaderWritten(beast::error_code ec, std::size_t bytes);
  void DoNextPiece();
  void OnPiece(std::optional<std::string> piece, bool failed);
  void OnPieceWritten(bool last, beast::error_code ec, std::size_t bytes);
  void EndPieces(bool ok);

  void DoClose();
  void DoDrain();

  beast::tcp_stream stream_;
  // Bounded: a chunk header (its extensions) or the trailer must fit in it, so neither can grow
  // a connection's memory without end.
  beast::flat_buffer buffer_;
  std::shared_ptr<const SharedState> state_;
  std::optional<RequestParser> parser_;
  RequestLimits limits_;  // the parser's chunk callback: it lives as long as the session
  bool first_request_ = true;
  std::shared_ptr<Response> response_;  // alive until its write completes

  // The request being answered.
  unsigned version_ = 11;
  bool keep_alive_ = false;
  bool head_ = false;
  std::uint64_t requests_ = 0;         // requests dispatched so far
  std::uint64_t awaited_ = 0;          // the one whose answer is awaited; 0: none
  net::steady_timer answer_deadline_;  // a deferred answer's (SharedState)
  // What the request log (request_log.h) says of it.
  std::chrono::steady_clock::time_point started_;
  std::string log_method_;
  std::string log_target_;

  // A streamed answer.
  api::BodyPieces pieces_;
  std::optional<bhttp::response<bhttp::empty_body>> stream_header_;
  std::optional<bhttp::response_serializer<bhttp::empty_body>> serializer_;
  std::string piece_;  // the chunk being written

  bool draining_ = false;
  std::unique_ptr<std::array<char, 65536>> drain_buffer_;
  std::size_t drained_ = 0;
};

// A write (an answer, or a part of a streamed one) not done within this is a client gone.
inline constexpr std::chrono::seconds kWriteTimeout{30};
}  // namespace guk::http
