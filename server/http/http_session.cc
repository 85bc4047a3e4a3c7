#include "server/http/http_session.h"

#include <charconv>
#include <cstdio>

#include "server/api/api_types.h"
#include "server/foxglove/foxglove_session.h"
#include "server/http/access.h"
#include "server/http/request_checks.h"
#include "server/http/websocket_session.h"
#include "server/request_log.h"

namespace guk::http {

namespace {

// GET or HEAD /api/health: answered on the I/O thread, so that a busy pool never delays it.
bool IsHealth(std::string_view target) {
  return target == "/api/health" || target.starts_with("/api/health?");
}

}  // namespace

HttpSession::HttpSession(tcp::socket&& socket, std::shared_ptr<const SharedState> state)
    : stream_(std::move(socket)),
      buffer_(BufferLimit(state->options)),
      state_(std::move(state)),
      limits_(state_->options),
      answer_deadline_(stream_.get_executor()) {}

void HttpSession::Run() {
  // On the session's strand from the start.
  net::dispatch(stream_.get_executor(),
                beast::bind_front_handler(&HttpSession::DoRead, shared_from_this()));
}

void HttpSession::DoRead() {
  // A fresh parser per request, with the limits of DESIGN §4.
  limits_.Start(parser_);
  // A keep-alive connection may idle between requests for the idle timeout (what --help
  // says); a request that has begun must arrive whole within the request timeout.
  if (first_request_ || buffer_.size() > 0) return DoReadHeader();
  stream_.expires_after(state_->options.idle_timeout);
  stream_.async_read_some(
      buffer_.prepare(std::min<std::size_t>(4096, buffer_.max_size() - buffer_.size())),
      beast::bind_front_handler(&HttpSession::OnFirstBytes, shared_from_this()));
}

void HttpSession::OnFirstBytes(beast::error_code ec, std::size_t bytes) {
  if (ec) return DoClose();  // idle too long, or gone
  buffer_.commit(bytes);
  DoReadHeader();
}

void HttpSession::DoReadHeader() {
  first_request_ = false;
  // The whole request must arrive within the deadline: a slow-loris client is cut off.
  stream_.expires_after(state_->options.request_timeout);
  bhttp::async_read_header(
      stream_, buffer_, *parser_,
      beast::bind_front_handler(&HttpSession::OnReadHeader, shared_from_this()));
}

void HttpSession::OnReadHeader(beast::error_code ec, std::size_t bytes) {
  if (ec) return OnRead(ec, bytes);
  // Framing the parser would get wrong (a second request hidden in a body) or a request
  // HTTP/1.1 forbids: refused before any body is read.
  if (auto refusal = CheckRequestHeader(parser_->get())) {
    return Refuse(static_cast<bhttp::status>(refusal->status), refusal->code, refusal->message);
  }
  // Host, Origin, token and Content-Type (access.h), before any of the body is read.
  if (auto refusal = CheckAccess(state_->options, ReadAccess(parser_->get()))) {
    const auto& header = parser_->get();
    draining_ = !parser_->is_done();
    return DoWrite(ToResponse(
        log::ObserveRequest(std::string(header.method_string()), std::string(header.target()),
                            std::move(*refusal), std::chrono::steady_clock::now()),
        header.version(), false, false));
  }
  if (parser_->is_done()) return OnRead(ec, bytes);
  // curl and others wait for "100 Continue" before they send a larger body.
  if (beast::iequals(parser_->get()[bhttp::field::expect], "100-continue")) {
    auto go_on = std::make_shared<bhttp::response<bhttp::empty_body>>(bhttp::status::continue_,
                                                                      parser_->get().version());
    bhttp::async_write(stream_, *go_on,
                       [self = shared_from_this(), go_on](beast::error_code ec, std::size_t) {
                         if (!ec) self->DoReadBody();
                       });
    return;
  }
  DoReadBody();
}

void HttpSession::DoReadBody() {
  bhttp::async_read(stream_, buffer_, *parser_,
                    beast::bind_front_handler(&HttpSession::OnRead, shared_from_this()));
}

void HttpSession::OnRead(beast::error_code ec, std::size_t) {
  if (ec == bhttp::error::end_of_stream) return DoClose();
  if (ec == beast::error::timeout) return;  // the stream closed the socket
  if (auto refusal = ReadRefusal(ec, state_->options, buffer_.max_size())) {
    return Refuse(static_cast<bhttp::status>(refusal->status), refusal->code, refusal->message);
  }
  if (ec) return DoClose();
  Request request = parser_->release();
  if (websocket::is_upgrade(request)) return StartStream(std::move(request));
  Dispatch(std::move(request));
}

void HttpSession::Dispatch(Request request) {
  version_ = request.version();
  keep_alive_ = request.keep_alive();
  head_ = request.method() == bhttp::verb::head;
  const std::string target(request.target());
  started_ = std::chrono::steady_clock::now();
  log_method_ = std::string(request.method_string());
  log_target_ = target;
  // HEAD is GET without the body, for the API as for files.
  const std::string method = head_ ? "GET" : std::string(request.method_string());
  const std::uint64_t id = awaited_ = ++requests_;
  if (IsHealth(target) && method == "GET") {
    return Answer(id, state_->api.Handle({method, target, std::string()}));
  }
  // Files and other API answers are made on the blocking pool, never on an I/O thread.
  net::post(state_->pool, [self = shared_from_this(), request = std::move(request), target, method,
                           id]() mutable {
    api::ApiResponse answer =
        Route(self->state_->api, self->state_->files, method, target, std::move(request.body()));
    self->OnAnswer(id, std::move(answer));
  });
}

// On the blocking pool, or where a deferred answer was sent from. A deferred answer is started
// here and answered later by whoever has it (a run's strand, the writer's completion handler,
// both posted to from here), or by its deadline: nothing waits for it.
void HttpSession::OnAnswer(std::uint64_t request, api::ApiResponse answer) {
  if (auto* deferred = std::get_if<api::Deferred>(&answer)) {
    const auto start = std::move(deferred->start);
    // Posted before the start, so the deadline is armed before any answer reaches the strand.
    net::post(stream_.get_executor(),
              [self = shared_from_this(), request] { self->ArmAnswerDeadline(request); });
    try {
      return start(state_->pool.get_executor(),
                   [self = shared_from_this(), request](api::ApiResponse late) {
                     self->OnAnswer(request, std::move(late));
                   });
    } catch (const std::exception& e) {
      answer = api::Error(500, "internal_error", std::string("the server failed: ") + e.what(), "");
    }
  }
  net::post(stream_.get_executor(),
            [self = shared_from_this(), request, answer = std::move(answer)]() mutable {
              self->Answer(request, std::move(answer));
            });
}

void HttpSession::ArmAnswerDeadline(std::uint64_t request) {
  if (request != awaited_) return;  // answered already
  const std::chrono::milliseconds timeout = state_->deferred_answer_timeout;
  answer_deadline_.expires_after(timeout);
  answer_deadline_.async_wait([self = shared_from_this(), request, timeout](beast::error_code ec) {
    if (ec || request != self->awaited_) return;
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%g", std::chrono::duration<double>(timeout).count());
    self->Answer(request, api::Error(503, "not_answered",
                                     std::string("no answer within ") + seconds +
                                         " s: the database writer or the run is busy; the request "
                                         "may still take effect, look before repeating it",
                                     ""));
  });
}

void HttpSession::Answer(std::uint64_t request, api::ApiResponse answer) {
  if (request != awaited_) return;  // its deadline answered it
  awaited_ = 0;
  answer_deadline_.cancel();
  answer = log::ObserveRequest(log_method_, log_target_, std::move(answer), started_);
  if (auto* streamed = std::get_if<api::Streamed>(&answer)) {
    if (auto* file = std::get_if<api::FileBody>(&streamed->body)) {
      return SendFile(*streamed, file->path);
    }
    return StartPieces(std::move(*streamed));
  }
  DoWrite(ToResponse(std::get<api::Ready>(std::move(answer)), version_, keep_alive_, head_));
}

// A web root file, read from disk as the socket takes it (Beast's file_body): a client that
// does not read costs an open file and the socket's buffer, never the file's size in memory.
void HttpSession::SendFile(const api::Head& head, const std::string& path) {
  bhttp::file_body::value_type file;
  beast::error_code ec;
  file.open(path.c_str(), beast::file_mode::scan, ec);
  if (ec) {
    return DoWrite(ToResponse(api::Error(404, "not_found", "the file is gone", ""), version_,
                              keep_alive_, head_));
  }
  Response header = ToHeader(head, version_, keep_alive_);
  header.content_length(file.size());
  if (head_) return DoWrite(std::move(header));
  auto response = std::make_shared<bhttp::response<bhttp::file_body>>(std::move(header.base()),
                                                                      std::move(file));
  const bool close = response->need_eof();
  stream_.expires_after(kWriteTimeout);
  bhttp::async_write(
      stream_, *response,
      [self = shared_from_this(), response, close](beast::error_code ec, std::size_t bytes) {
        self->OnWrite(close, ec, bytes);
      });
}

void HttpSession::Refuse(bhttp::status status, const std::string& code,
                         const std::string& message) {
  draining_ = true;  // the client may still be sending what we refused
  DoWrite(ToResponse(api::Error(static_cast<int>(status), code, message, ""), 11, false, false));
}

void HttpSession::StartStream(Request request) {
  const api::Target target = api::ParseTarget(std::string(request.target()));
  // The Foxglove WebSocket (server/foxglove/foxglove_session.h).
  if (target.valid && target.path == foxglove::kPath) {
    if (auto refusal = foxglove::CheckUpgrade(request)) {
      return DoWrite(ToResponse(std::move(*refusal), request.version(), false, false));
    }
    stream_.expires_never();
    return std::make_shared<foxglove::FoxgloveSession>(stream_.release_socket(), state_)
        ->Run(std::move(request));
  }
  const std::optional<std::int64_t> run = StreamRunId(target);
  if (!run) {
    return DoWrite(
        ToResponse(api::Error(404, "not_found", "WebSocket streams are at /api/runs/ID/stream", ""),
                   request.version(), false, false));
  }
  const std::int64_t id = *run;
  int fps = 30;
  if (const auto it = target.query.find("fps"); it != target.query.end()) {
    const auto [end, ec] =
        std::from_chars(it->second.data(), it->second.data() + it->second.size(), fps);
    if (ec != std::errc() || end != it->second.data() + it->second.size() || fps < 1 || fps > 120) {
      return DoWrite(ToResponse(
          api::Error(400, "invalid_parameter",
                     "fps must be an integer in [1, 120], got '" + it->second + "'", "?fps"),
          request.version(), false, false));
    }
  }
  const auto format_or = runs::ParseStreamFormat(target.query);
  if (const auto* error = std::get_if<runs::StreamFormatError>(&format_or)) {
    return DoWrite(ToResponse(api::Error(400, "invalid_parameter", error->message, error->path),
                              request.version(), false, false));
  }
  const runs::StreamFormat format = std::get<runs::StreamFormat>(format_or);
  // The hello needs the database: it is made on the blocking pool.
  stream_.expires_never();
  net::post(state_->pool, [self = shared_from_this(), request = std::move(request), id, fps,
                           format]() mutable {
    std::optional<api::StreamStart> start;
    try {
      start = self->state_->api.PrepareStream(id, fps);
    } catch (const std::exception&) {
      start.reset();
    }
    net::post(self->stream_.get_executor(), [self, request = std::move(request),
                                             start = std::move(start), id, fps, format]() mutable {
      if (!start) {
        return self->DoWrite(
            ToResponse(api::Error(404, "not_found", "no run " + std::to_string(id), ""),
                       request.version(), false, false));
      }
      std::make_shared<WebSocketSession>(self->stream_.release_socket(), self->state_,
                                         std::move(*start), fps, format)
          ->Run(std::move(request));
    });
  });
}

// ---------------------------------------------------------------------------------------------
// A streamed body

void HttpSession::StartPieces(api::Streamed answer) {
  stream_header_.emplace(static_cast<bhttp::status>(answer.status), version_);
  auto& header = *stream_header_;
  header.set(bhttp::field::server, "guk/" GUK_VERSION);
  header.set(bhttp::field::content_type, answer.content_type);
  header.set(bhttp::field::cache_control, "no-store");
  for (const auto& [name, value] : answer.headers) header.set(name, value);
  header.keep_alive(keep_alive_);
  header.chunked(true);
  pieces_ = head_ ? nullptr : std::get<api::BodyPieces>(std::move(answer.body));
  serializer_.emplace(header);
  stream_.expires_after(kWriteTimeout);
  bhttp::async_write_header(
      stream_, *serializer_,
      beast::bind_front_handler(&HttpSession::OnHeaderWritten, shared_from_this()));
}

void HttpSession::OnHeaderWritten(beast::error_code ec, std::size_t) {
  if (ec) return EndPieces(false);
  if (!pieces_) {  // HEAD: the header is the whole answer
    serializer_.reset();
    stream_header_.reset();
    return keep_alive_ ? DoRead() : DoClose();
  }
  DoNextPiece();
}

void HttpSession::DoNextPiece() {
  // The piece is read and formatted on the pool; the connection's strand only writes it.
  net::post(state_->pool, [self = shared_from_this()] {
    std::optional<std::string> piece;
    bool failed = false;
    try {
      piece = self->pieces_();
    } catch (const std::exception&) {
      failed = true;  // the status is sent already: the answer is cut short
    }
    net::post(self->stream_.get_executor(), [self, piece = std::move(piece), failed]() mutable {
      self->OnPiece(std::move(piece), failed);
    });
  });
}

void HttpSession::OnPiece(std::optional<std::string> piece, bool failed) {
  if (failed) return EndPieces(false);
  stream_.expires_after(kWriteTimeout);
  if (!piece) {
    return net::async_write(
        stream_, bhttp::make_chunk_last(),
        beast::bind_front_handler(&HttpSession::OnPieceWritten, shared_from_this(), true));
  }
  if (piece->empty()) return DoNextPiece();  // an empty chunk would end the body
  piece_ = std::move(*piece);
  net::async_write(
      stream_, bhttp::make_chunk(net::buffer(piece_)),
      beast::bind_front_handler(&HttpSession::OnPieceWritten, shared_from_this(), false));
}

void HttpSession::OnPieceWritten(bool last, beast::error_code ec, std::size_t) {
  if (ec) return EndPieces(false);
  if (last) return EndPieces(true);
  DoNextPiece();
}

void HttpSession::EndPieces(bool ok) {
  pieces_ = nullptr;
  piece_ = std::string();
  serializer_.reset();
  stream_header_.reset();
  if (ok && keep_alive_) return DoRead();
  DoClose();
}

// ---------------------------------------------------------------------------------------------

void HttpSession::DoWrite(Response response) {
  response_ = std::make_shared<Response>(std::move(response));
  const bool close = response_->need_eof();
  // A fresh deadline: the answer may have taken longer than the request's.
  stream_.expires_after(kWriteTimeout);
  bhttp::async_write(stream_, *response_,
                     beast::bind_front_handler(&HttpSession::OnWrite, shared_from_this(), close));
}

void HttpSession::OnWrite(bool close, beast::error_code ec, std::size_t) {
  response_.reset();
  if (ec) return;
  if (close) return DoClose();
  DoRead();
}

void HttpSession::DoClose() {
  beast::error_code ec;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  if (draining_) DoDrain();
}

// After refusing a request, read and drop what the client still sends for a short while:
// closing a socket with unread data resets it, and the client could lose the answer.
void HttpSession::DoDrain() {
  if (!drain_buffer_) {
    drain_buffer_ = std::make_unique<std::array<char, 65536>>();
    stream_.expires_after(std::chrono::seconds(5));
  }
  stream_.async_read_some(net::buffer(*drain_buffer_),
                          [self = shared_from_this()](beast::error_code ec, std::size_t bytes) {
                            self->drained_ += bytes;
                            if (!ec && self->drained_ < (std::size_t{64} << 20)) self->DoDrain();
                          });
}

}  // namespace guk::http
