#pragma once

// One WebSocket viewer of a run (Beast chat-multi's websocket_session): joins the run, sends
// `hello` (whose history ends right before its first live frame), that frame, then the
// newest frame at the viewer's fps (a viewer slower than the run skips frames; frames its fps
// allowed that a slow write held back are kept, at most kMaxBacklog of them), `status`
// and `end`; reads commands and answers one it refuses with `error`. Frames are JSON text or
// binary columns (?encoding=f32|f64&fields=…), encoded by the run once per format. One write
// in flight; besides the newest frame, a short queue of the messages that must all arrive.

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
                   api::StreamStart start, int fps, runs::StreamFormat format);
  ~WebSocketSession() override;
  void Run(Request request);

  runs::StreamFormat format() const override { return format_; }
  void DeliverFrame(runs::Message frame) override;
  void Deliver(runs::Message message, bool last) override;

  // A viewer whose must-arrive messages pile up this high is not reading: it is dropped.
  static constexpr std::size_t kMaxQueued = 256;
  // A client whose commands are refused this often in a row is closed with 1008.
  static constexpr int kMaxRefusedInARow = 100;
  // Frames its fps allowed that a write in flight held back, kept so that a stall of the
  // connection shorter than this many frames loses none (200 viewers of a 1 000-robot run on a
  // loaded machine got 88 % of the frames with none kept); beyond it the oldest go.
  static constexpr std::size_t kMaxBacklog = 3;

 private:
  struct Out {
    runs::Message message;
    bool binary = false;
  };
  void OnAccept(beast::error_code ec);
  void OnJoined(runs::Message hello, runs::ViewerJoin join);
  void DoRead();
  void OnRead(beast::error_code ec, std::size_t bytes);
  void HandleCommand(const std::string& text);
  void OnVerdict(const runs::CommandVerdict& verdict);
  void OnDeliverFrame(runs::Message frame);
  void OnDeliver(runs::Message message, bool last);
  void Push(runs::Message message, bool binary = false);
  void DoTick();
  void OnTick(beast::error_code ec);
  void MaybeWrite();
  void OnWrite(beast::error_code ec, std::size_t bytes);
  void SendError(const std::string& code, const std::string& message, const std::string& path);
  void CountRefusal();
  void ClosePolicy(const std::string& reason);

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  net::steady_timer timer_;
  std::shared_ptr<const SharedState> state_;
  api::StreamStart start_;
  const int fps_;
  const runs::StreamFormat format_;
  const bool binary_;

  std::deque<Out> queue_;              // hello, first frame, status, end, error: all are sent
  runs::Message newest_frame_;         // the newest frame not yet sent (newest wins)
  std::deque<runs::Message> backlog_;  // due frames held back by a write, oldest first
  runs::Message in_flight_;
  std::size_t due_ = 0;          // fps ticks no frame has used yet, at most kMaxBacklog + 1
  bool ready_ = false;           // joined: hello is first in the queue
  bool pin_next_frame_ = false;  // the run had no frame at the join: its first one must arrive
  bool ended_ = false;           // `end` queued: close once the queue is empty
  bool closed_ = false;
  int refused_in_a_row_ = 0;
};

}  // namespace guk::http
