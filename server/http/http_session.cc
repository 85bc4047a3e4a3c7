#include "server/http/http_session.h"

#include <charconv>
#include <future>

#include "server/api/api_types.h"
#include "server/http/access.h"
#include "server/http/websocket_session.h"
#include "server/request_log.h"

namespace guk::http {

Response ToResponse(api::ApiResponse&& answer, unsigned version, bool keep_alive, bool head) {
  Response res{static_cast<bhttp::status>(answer.status), version};
  res.set(bhttp::field::server, "guk/" GUK_VERSION);
  res.set(bhttp::field::content_type, answer.content_type);
  res.set(bhttp::field::cache_control, "no-store");
  for (const auto& [name, value] : answer.headers) res.set(name, value);
  res.keep_alive(keep_alive);
  if (head) {
    res.content_length(answer.body.size());
  } else {
    res.body() = std::move(answer.body);
    res.prepare_payload();
  }
  return res;
}

HttpSession::HttpSession(tcp::socket&& socket, std::shared_ptr<const SharedState> state)
    : stream_(std::move(socket)), state_(std::move(state)) {}

void HttpSession::Run() {
  // On the session's strand from the start.
  net::dispatch(stream_.get_executor(),
                beast::bind_front_handler(&HttpSession::DoRead, shared_from_this()));
}

void HttpSession::DoRead() {
  // A fresh parser per request, with the limits of DESIGN §4.
  parser_.emplace();
  parser_->header_limit(static_cast<std::uint32_t>(state_->options.max_header));
  parser_->body_limit(state_->options.max_body);
  // The whole request must arrive within the deadline: a slow-loris client is cut off.
  stream_.expires_after(state_->options.request_timeout);
  bhttp::async_read_header(
      stream_, buffer_, *parser_,
      beast::bind_front_handler(&HttpSession::OnReadHeader, shared_from_this()));
}

void HttpSession::OnReadHeader(beast::error_code ec, std::size_t bytes) {
  // Host, Origin, token and Content-Type (access.h), before any of the body is read.
  if (auto refusal = ec ? std::nullopt : CheckAccess(state_->options, ReadAccess(parser_->get()))) {
    const auto& header = parser_->get();
    draining_ = !parser_->is_done();
    return DoWrite(ToResponse(
        log::ObserveRequest(std::string(header.method_string()), std::string(header.target()),
                            std::move(*refusal), std::chrono::steady_clock::now()),
        header.version(), false, false));
  }
  if (ec || parser_->is_done()) return OnRead(ec, bytes);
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
  if (ec == bhttp::error::body_limit) {
    return Refuse(
        bhttp::status::payload_too_large, "payload_too_large",
        "the request body is larger than " + std::to_string(state_->options.max_body) + " bytes");
  }
  if (ec == bhttp::error::header_limit) {
    return Refuse(bhttp::status::request_header_fields_too_large, "header_too_large",
                  "the request header is larger than " +
                      std::to_string(state_->options.max_header) + " bytes");
  }
  if (ec.category() == bhttp::make_error_code(bhttp::error::bad_target).category()) {
    return Refuse(bhttp::status::bad_request, "bad_request",
                  "malformed HTTP request: " + ec.message());
  }
  if (ec) return DoClose();
  Request request = parser_->release();
  if (websocket::is_upgrade(request)) return StartStream(std::move(request));
  Dispatch(std::move(request));
}

void HttpSession::Dispatch(Request request) {
  // Files and API answers are made on the blocking pool, never on an I/O thread.
  net::post(state_->pool, [self = shared_from_this(), request = std::move(request),
                           started = std::chrono::steady_clock::now()]() mutable {
    const std::string target(request.target());
    const bool head = request.method() == bhttp::verb::head;
    api::ApiResponse answer;
    // Answers that stream stay on this pool thread until their last part is written.
    if (target == "/api" || target.starts_with("/api/") || target.starts_with("/api?")) {
      answer = self->state_->api.Handle(
          {std::string(request.method_string()), target, std::move(request.body())});
    } else if (request.method() == bhttp::verb::get || head) {
      answer = self->state_->files.Get(target);
    } else {
      answer = api::Error(405, "method_not_allowed", "files are read with GET or HEAD", "");
      answer.headers.emplace_back("Allow", "GET, HEAD");
    }
    answer = log::ObserveRequest(std::string(request.method_string()), target, std::move(answer),
                                 started);
    if (answer.stream)
      return self->StreamOnPool(std::move(answer), request.version(), request.keep_alive());
    Response response =
        ToResponse(std::move(answer), request.version(), request.keep_alive(), head);
    net::post(self->stream_.get_executor(), [self, response = std::move(response)]() mutable {
      self->DoWrite(std::move(response));
    });
  });
}

void HttpSession::Refuse(bhttp::status status, const std::string& code,
                         const std::string& message) {
  draining_ = true;  // the client may still be sending what we refused
  DoWrite(ToResponse(api::Error(static_cast<int>(status), code, message, ""), 11, false, false));
}

void HttpSession::StartStream(Request request) {
  const api::Target target = api::ParseTarget(std::string(request.target()));
  std::string_view path = target.path;
  std::int64_t id = 0;
  const bool stream_path =
      target.valid && path.starts_with("/api/runs/") && path.ends_with("/stream");
  if (stream_path) {
    path.remove_prefix(10);
    path.remove_suffix(7);
    const auto [end, ec] = std::from_chars(path.data(), path.data() + path.size(), id);
    if (ec != std::errc() || end != path.data() + path.size() || id <= 0) id = 0;
  }
  if (id == 0) {
    return DoWrite(
        ToResponse(api::Error(404, "not_found", "WebSocket streams are at /api/runs/ID/stream", ""),
                   request.version(), false, false));
  }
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
  // The hello needs the database: it is made on the blocking pool.
  stream_.expires_never();
  net::post(
      state_->pool, [self = shared_from_this(), request = std::move(request), id, fps]() mutable {
        std::optional<api::StreamStart> start;
        try {
          start = self->state_->api.PrepareStream(id, fps);
        } catch (const std::exception&) {
          start.reset();
        }
        net::post(self->stream_.get_executor(), [self, request = std::move(request),
                                                 start = std::move(start), id, fps]() mutable {
          if (!start) {
            return self->DoWrite(
                ToResponse(api::Error(404, "not_found", "no run " + std::to_string(id), ""),
                           request.version(), false, false));
          }
          std::make_shared<WebSocketSession>(self->stream_.release_socket(), self->state_,
                                             std::move(*start), fps)
              ->Run(std::move(request));
        });
      });
}

template <class Start>
bool HttpSession::BlockingWrite(const Start& start) {
  std::promise<bool> written;
  std::future<bool> result = written.get_future();
  net::post(stream_.get_executor(), [this, &start, &written] {
    stream_.expires_after(kWriteTimeout);
    start([&written](beast::error_code ec, std::size_t) { written.set_value(!ec); });
  });
  return result.get();
}

void HttpSession::StreamOnPool(api::ApiResponse answer, unsigned version, bool keep_alive) {
  bhttp::response<bhttp::empty_body> header{static_cast<bhttp::status>(answer.status), version};
  header.set(bhttp::field::server, "guk/" GUK_VERSION);
  header.set(bhttp::field::content_type, answer.content_type);
  header.set(bhttp::field::cache_control, "no-store");
  for (const auto& [name, value] : answer.headers) header.set(name, value);
  header.keep_alive(keep_alive);
  header.chunked(true);
  bhttp::response_serializer<bhttp::empty_body> serializer{header};
  bool ok = BlockingWrite(
      [&](auto&& done) { bhttp::async_write_header(stream_, serializer, std::move(done)); });
  const api::BodyWriter write = [&](std::string&& part) {
    if (!ok || part.empty()) return ok;
    const std::string chunk = std::move(part);
    const auto body = bhttp::make_chunk(net::buffer(chunk));
    ok = BlockingWrite([&](auto&& done) { net::async_write(stream_, body, std::move(done)); });
    return ok;
  };
  try {
    answer.stream(write);
  } catch (const std::exception&) {
    ok = false;  // the status is sent already: cut the connection short
  }
  if (ok) {
    const auto last = bhttp::make_chunk_last();
    ok = BlockingWrite([&](auto&& done) { net::async_write(stream_, last, std::move(done)); });
  }
  net::post(stream_.get_executor(), [self = shared_from_this(), ok, keep_alive] {
    if (ok && keep_alive) return self->DoRead();
    self->DoClose();
  });
}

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
