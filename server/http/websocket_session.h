#pragma once

// One WebSocket viewer of a run (Beast chat-multi's websocket_session): sends `hello`, then
// the newest frame at the viewer's fps (a slow viewer skips frames, never queues them),
// `status`, and `end`; reads commands and answers one it does not understand with `error`.
// One write in flight; besides the frame, a short queue of the messages that must all arrive.

#include <cstdint>
#include <deque>
#include <memory>

#include "server/api/api.h"
#include "server/http/beast.h"
#include "server/http/http_session.h"
#include "server/http/shared_state.h"
#include "server/runs/viewer.h"

namespace guk::http {

class WebSocketSession : public runs::Viewer,
                         public std::enable_shared_from_this<WebSocketSession> {
 public:
  WebSocketSession(tcp::socket&& socket, std::shared_ptr<const SharedState> state,
                   api::StreamStart start, int fps);
  ~WebSocketSession() override;
  void Run(Request request);
  void Deliver(runs::Message message, bool last) override;

  // A viewer whose must-arrive messages pile up this high is not reading: it is dropped.
  static constexpr std::size_t kMaxQueued = 256;

 private:
  void OnAccept(beast::error_code ec);
  void DoRead();
  void OnRead(beast::error_code ec, std::size_t bytes);
  void HandleCommand(const std::string& text);
  void OnDeliver(runs::Message message, bool last);
  void Push(runs::Message message);
  void DoTick();
  void OnTick(beast::error_code ec);
  void MaybeWrite();
  void OnWrite(beast::error_code ec, std::size_t bytes);
  void SendError(const std::string& code, const std::string& message, const std::string& path);

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  net::steady_timer timer_;
  std::shared_ptr<const SharedState> state_;
  api::StreamStart start_;
  const int fps_;

  std::deque<runs::Message> queue_;  // hello, status, end, error: all of them are sent
  runs::Message in_flight_;
  std::uint64_t sent_seq_ = 0;  // the newest frame sent
  bool frame_due_ = false;      // the fps timer has fired since the last frame
  bool ready_ = false;          // accepted: hello is first in the queue
  bool ended_ = false;          // `end` queued: close once the queue is empty
  bool closed_ = false;
};

}  // namespace guk::http
