#include "server/http/websocket_session.h"

#include <algorithm>

#include "server/metrics.h"
#include "server/runs/run_command.h"

namespace guk::http {

using nlohmann::json;

WebSocketSession::WebSocketSession(tcp::socket&& socket, std::shared_ptr<const SharedState> state,
                                   api::StreamStart start, int fps, runs::StreamFormat format)
    : ws_(std::move(socket)),
      timer_(ws_.get_executor()),
      state_(std::move(state)),
      start_(std::move(start)),
      fps_(fps),
      format_(format),
      binary_(format.encoding != runs::StreamEncoding::kJson) {
  metrics::ViewerOpened();  // GET /api/metrics (metrics.h)
}

WebSocketSession::~WebSocketSession() {
  metrics::ViewerClosed();
  if (start_.active) start_.active->Leave(this);  // the run's viewer count drops now
}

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
  DoRead();
  if (!start_.active) {
    // A finished run: hello with its whole history, then end.
    queue_.push_back({start_.hello, false});
    queue_.push_back({start_.end, false});
    ended_ = true;
    ready_ = true;
    return MaybeWrite();
  }
  // Join on the run's strand; the hello made on the blocking pool and sent back here once the
  // writer has stored the frames before the join. Frames delivered meanwhile wait in
  // newest_frame_.
  start_.active->Join(shared_from_this(), [self = shared_from_this()](runs::ViewerJoin join) {
    net::post(self->state_->pool, [self, join = std::move(join)]() mutable {
      const auto joined = [self, join](runs::Message hello) {
        self->OnJoined(std::move(hello), join);
      };
      try {
        self->state_->api.LiveHello(self->start_, join, self->ws_.get_executor(), joined);
      } catch (const std::exception& e) {
        net::post(self->ws_.get_executor(),
                  [joined, hello = std::make_shared<const std::string>(json{
                               {"type", "error"},
                               {"code", "internal_error"},
                               {"message", e.what()}}.dump())] { joined(hello); });
      }
    });
  });
}

void WebSocketSession::OnJoined(runs::Message hello, runs::ViewerJoin join) {
  if (closed_) return;
  // hello, the status the run has now, then the first live frame: the one right after the
  // history hello names.
  queue_.push_front({hello, false});
  if (join.finished) {
    queue_.push_back({join.end, false});
    ended_ = true;
  } else {
    queue_.push_back({runs::StatusMessage(join.snapshot->status, join.snapshot->t), false});
    if (join.first_frame) {
      metrics::CountFramesSent(1);
      queue_.push_back({join.first_frame, binary_});
    } else {
      pin_next_frame_ = true;
    }
  }
  ready_ = true;
  MaybeWrite();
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
  if (!closed_) DoRead();
}

void WebSocketSession::HandleCommand(const std::string& text) {
  auto command = runs::ParseCommandText(text, state_->options.max_json_depth);
  if (auto* error = std::get_if<runs::CommandError>(&command)) {
    return SendError(error->code, error->message, error->path);
  }
  if (!start_.active || ended_) {
    // A viewer's speed for a finished run (it may send one right after hello) is let pass.
    if (std::get<runs::RunCommand>(command).kind == runs::CommandKind::kSpeed) return;
    return SendError("run_finished", "the run has finished; it takes no more commands", "");
  }
  const auto refusal = start_.active->Submit(
      std::move(std::get<runs::RunCommand>(command)),
      [self = shared_from_this()](const runs::CommandVerdict& verdict) {
        net::post(self->ws_.get_executor(), [self, verdict] { self->OnVerdict(verdict); });
      });
  if (refusal) return SendError(refusal->code, refusal->message, refusal->path);
}

void WebSocketSession::OnVerdict(const runs::CommandVerdict& verdict) {
  if (!verdict.refusal) {
    refused_in_a_row_ = 0;
    return;
  }
  // A refused set's error is broadcast by the run to every viewer already.
  if (verdict.refusal->code == "invalid_command") return CountRefusal();
  SendError(verdict.refusal->code, verdict.refusal->message, verdict.refusal->path);
}

void WebSocketSession::SendError(const std::string& code, const std::string& message,
                                 const std::string& path) {
  Push(std::make_shared<const std::string>(
      json{{"type", "error"}, {"code", code}, {"message", message}, {"path", path}}.dump(
          -1, ' ', false, json::error_handler_t::replace)));
  CountRefusal();
}

void WebSocketSession::CountRefusal() {
  if (++refused_in_a_row_ >= kMaxRefusedInARow) {
    ClosePolicy("too many refused commands (" + std::to_string(kMaxRefusedInARow) +
                " in a row); fix the client and reconnect");
  }
}

void WebSocketSession::ClosePolicy(const std::string& reason) {
  if (closed_) return;
  closed_ = true;
  timer_.cancel();
  queue_.clear();
  backlog_.clear();
  newest_frame_.reset();
  // A close frame (1008, policy violation) with the reason, after the write in flight.
  websocket::close_reason close(websocket::close_code::policy_error, reason.substr(0, 120));
  ws_.async_close(close, [self = shared_from_this()](beast::error_code) {});
}

void WebSocketSession::DeliverFrame(runs::Message frame) {
  net::post(ws_.get_executor(), beast::bind_front_handler(&WebSocketSession::OnDeliverFrame,
                                                          shared_from_this(), std::move(frame)));
}

void WebSocketSession::OnDeliverFrame(runs::Message frame) {
  if (ended_ || closed_) return;
  if (pin_next_frame_) {
    // The run had no frame when this viewer joined: its very first one must arrive.
    pin_next_frame_ = false;
    metrics::CountFramesSent(1);
    return Push(std::move(frame), binary_);
  }
  if (newest_frame_) {
    if (due_ > backlog_.size()) {
      // Its fps allowed it and only the write in flight held it back: it is kept.
      backlog_.push_back(std::move(newest_frame_));
      if (backlog_.size() > kMaxBacklog) {
        backlog_.pop_front();
        metrics::CountFramesDropped(1);
      }
    } else {
      metrics::CountFramesDropped(1);  // replaced before it was sent: newest wins
    }
  }
  newest_frame_ = std::move(frame);
  MaybeWrite();
}

void WebSocketSession::Deliver(runs::Message message, bool last) {
  net::post(ws_.get_executor(),
            beast::bind_front_handler(&WebSocketSession::OnDeliver, shared_from_this(),
                                      std::move(message), last));
}

void WebSocketSession::OnDeliver(runs::Message message, bool last) {
  if (ended_ || closed_) return;
  if (last) {
    // The final frames before `end`, unless they were sent already.
    for (runs::Message& frame : backlog_) {
      metrics::CountFramesSent(1);
      queue_.push_back({std::move(frame), binary_});
    }
    backlog_.clear();
    if (newest_frame_) {
      metrics::CountFramesSent(1);
      queue_.push_back({std::move(newest_frame_), binary_});
    }
    newest_frame_.reset();
    ended_ = true;
    timer_.cancel();
  }
  Push(std::move(message));
}

void WebSocketSession::Push(runs::Message message, bool binary) {
  if (closed_) return;
  if (queue_.size() >= kMaxQueued) {
    // Not reading at all: drop the connection rather than grow.
    closed_ = true;
    timer_.cancel();
    beast::get_lowest_layer(ws_).close();
    return;
  }
  queue_.push_back({std::move(message), binary});
  MaybeWrite();
}

void WebSocketSession::DoTick() {
  timer_.expires_after(std::chrono::microseconds(1'000'000 / fps_));
  timer_.async_wait(beast::bind_front_handler(&WebSocketSession::OnTick, shared_from_this()));
}

void WebSocketSession::OnTick(beast::error_code ec) {
  if (ec || ended_ || closed_) return;
  due_ = std::min(due_ + 1, kMaxBacklog + 1);
  MaybeWrite();
  DoTick();
}

void WebSocketSession::MaybeWrite() {
  if (!ready_ || in_flight_ || closed_) return;
  bool binary = false;
  if (!queue_.empty()) {
    in_flight_ = std::move(queue_.front().message);
    binary = queue_.front().binary;
    queue_.pop_front();
  } else if (due_ > 0 && (!backlog_.empty() || newest_frame_) && !ended_) {
    // Held-back frames first, in order; then the newest (whatever else came was replaced).
    --due_;
    metrics::CountFramesSent(1);
    if (!backlog_.empty()) {
      in_flight_ = std::move(backlog_.front());
      backlog_.pop_front();
    } else {
      in_flight_ = std::move(newest_frame_);
      newest_frame_.reset();
    }
    binary = binary_;
  } else {
    if (ended_) {
      closed_ = true;
      ws_.async_close(websocket::close_code::normal,
                      [self = shared_from_this()](beast::error_code) {});
    }
    return;
  }
  ws_.binary(binary);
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
