#include "server/http/websocket_session.h"

#include "engine/json_text.h"
#include "server/metrics.h"
#include "server/runs/run_command.h"

namespace guk::http {

using nlohmann::json;

WebSocketSession::WebSocketSession(tcp::socket&& socket, std::shared_ptr<const SharedState> state,
                                   api::StreamStart start, int fps)
    : ws_(std::move(socket)),
      timer_(ws_.get_executor()),
      state_(std::move(state)),
      start_(std::move(start)),
      fps_(fps) {
  metrics::ViewerOpened();  // GET /api/metrics (metrics.h)
}

WebSocketSession::~WebSocketSession() { metrics::ViewerClosed(); }

void WebSocketSession::Run(Request request) {
  // Beast's own timeouts for WebSockets: handshake, idle with keep-alive pings.
  beast::get_lowest_layer(ws_).expires_never();
  websocket::stream_base::timeout timeout =
      websocket::stream_base::timeout::suggested(beast::role_type::server);
  timeout.idle_timeout = state_->options.idle_timeout;
  ws_.set_option(timeout);
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(bhttp::field::server, "guk/" GUK_VERSION); }));
  ws_.read_message_max(state_->options.max_ws_message);
  ws_.async_accept(request,
                   beast::bind_front_handler(&WebSocketSession::OnAccept, shared_from_this()));
}

void WebSocketSession::OnAccept(beast::error_code ec) {
  if (ec) return;
  // hello first, then the status the run has now (it may have moved since hello was made).
  queue_.push_back(start_.hello);
  if (start_.active) {
    const runs::ViewerJoin join = start_.active->AddViewer(shared_from_this());
    queue_.push_back(runs::StatusMessage(join.snapshot.status, join.snapshot.t));
    if (join.finished) {
      queue_.push_back(join.end);
      ended_ = true;
    }
  } else {
    queue_.push_back(start_.end);
    ended_ = true;
  }
  ready_ = true;
  MaybeWrite();
  DoRead();
  if (!ended_) DoTick();
}

void WebSocketSession::DoRead() {
  ws_.async_read(buffer_, beast::bind_front_handler(&WebSocketSession::OnRead, shared_from_this()));
}

void WebSocketSession::OnRead(beast::error_code ec, std::size_t) {
  if (ec) {
    // Closed by the peer, timed out, or a message over the limit (Beast closes with 1009).
    closed_ = true;
    timer_.cancel();
    return;
  }
  const std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  try {
    HandleCommand(text);
  } catch (const std::exception& e) {
    // No client message may end the server: whatever a command throws is told to its sender.
    SendError("internal_error", std::string("the command failed: ") + e.what(), "");
  }
  DoRead();
}

void WebSocketSession::HandleCommand(const std::string& text) {
  auto parsed = ParseJsonText(text, state_->options.max_json_depth);
  if (auto* error = std::get_if<ValidationError>(&parsed)) {
    return SendError("invalid_json", error->message, error->path);
  }
  auto command = runs::ParseCommand(std::get<json>(parsed));
  if (auto* error = std::get_if<runs::CommandError>(&command)) {
    return SendError(error->code, error->message, error->path);
  }
  if (!start_.active || ended_) {
    // A viewer's speed for a finished run (it may send one right after hello) is let pass.
    if (std::get<runs::RunCommand>(command).kind == runs::CommandKind::kSpeed) return;
    return SendError("run_finished", "the run has finished; it takes no more commands", "");
  }
  if (auto refusal = start_.active->Submit(std::move(std::get<runs::RunCommand>(command)))) {
    SendError(refusal->code, refusal->message, "");
  }
}

void WebSocketSession::SendError(const std::string& code, const std::string& message,
                                 const std::string& path) {
  Push(std::make_shared<const std::string>(
      json{{"type", "error"}, {"code", code}, {"message", message}, {"path", path}}.dump(
          -1, ' ', false, json::error_handler_t::replace)));
}

void WebSocketSession::Deliver(runs::Message message, bool last) {
  net::post(ws_.get_executor(),
            beast::bind_front_handler(&WebSocketSession::OnDeliver, shared_from_this(),
                                      std::move(message), last));
}

void WebSocketSession::OnDeliver(runs::Message message, bool last) {
  if (ended_ || closed_) return;
  if (last) {
    // The final frame before `end`, unless it was sent already.
    const runs::FrameSnapshot frame = start_.active->LatestFrame();
    if (frame.seq > sent_seq_) {
      sent_seq_ = frame.seq;
      Push(frame.message);
    }
    ended_ = true;
    timer_.cancel();
  }
  Push(std::move(message));
}

void WebSocketSession::Push(runs::Message message) {
  if (closed_) return;
  if (queue_.size() >= kMaxQueued) {
    // Not reading at all: drop the connection rather than grow.
    closed_ = true;
    timer_.cancel();
    beast::get_lowest_layer(ws_).close();
    return;
  }
  queue_.push_back(std::move(message));
  MaybeWrite();
}

void WebSocketSession::DoTick() {
  timer_.expires_after(std::chrono::microseconds(1'000'000 / fps_));
  timer_.async_wait(beast::bind_front_handler(&WebSocketSession::OnTick, shared_from_this()));
}

void WebSocketSession::OnTick(beast::error_code ec) {
  if (ec || ended_ || closed_) return;
  frame_due_ = true;
  MaybeWrite();
  DoTick();
}

void WebSocketSession::MaybeWrite() {
  if (!ready_ || in_flight_ || closed_) return;
  if (!queue_.empty()) {
    in_flight_ = std::move(queue_.front());
    queue_.pop_front();
  } else if (frame_due_ && start_.active && !ended_) {
    // Newest frame wins: whatever came in between is skipped.
    runs::FrameSnapshot frame = start_.active->LatestFrame();
    if (frame.seq <= sent_seq_) return;
    // Frames before a late viewer's first are history, not drops.
    if (sent_seq_ > 0) metrics::CountFramesDropped(frame.seq - sent_seq_ - 1);
    metrics::CountFramesSent(1);
    sent_seq_ = frame.seq;
    frame_due_ = false;
    in_flight_ = std::move(frame.message);
  } else {
    if (ended_) {
      closed_ = true;
      ws_.async_close(websocket::close_code::normal,
                      [self = shared_from_this()](beast::error_code) {});
    }
    return;
  }
  ws_.text(true);
  ws_.async_write(net::buffer(*in_flight_),
                  beast::bind_front_handler(&WebSocketSession::OnWrite, shared_from_this()));
}

void WebSocketSession::OnWrite(beast::error_code ec, std::size_t) {
  in_flight_.reset();
  if (ec) {
    closed_ = true;
    timer_.cancel();
    return;
  }
  MaybeWrite();
}

}  // namespace guk::http
