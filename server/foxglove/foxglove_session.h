#pragma once

// One Foxglove client on /foxglove (the Foxglove WebSocket protocol, subprotocol
// foxglove.websocket.v1, github.com/foxglove/ws-protocol docs/spec.md): `serverInfo`, then an
// `advertise` of the channels of run_topics.h for each live run that has started (the run
// manager's list, looked at every kPollInterval) and an `unadvertise` once it ends. A
// `subscribe` joins the run as a viewer of its binary f64 frames (runs/viewer.h); each frame then
// goes out as one binary messageData per subscribed channel (opcode 1, subscription id, simulated
// time in ns, the JSON message), the leader path once per subscription. The last
// `unsubscribe` of a run leaves it. The Host, Origin and token checks of access.h are made on
// the upgrade request, as for /api/runs/ID/stream.
//
// One write in flight; a client slower than the runs loses messageData (the oldest first) once
// kMaxQueued messages wait, never an advertise or unadvertise.

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "server/foxglove/run_topics.h"
#include "server/http/beast.h"
#include "server/http/request_route.h"
#include "server/http/shared_state.h"
#include "server/runs/active_run.h"

namespace guk::foxglove {

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = boost::beast::websocket;

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
inline constexpr std::string_view kPath = "/foxglove";

// nullopt when the upgrade offers the subprotocol; else the 400 that says so.
std::optional<api::ApiResponse> CheckUpgrade(const http::Request& request);

class FoxgloveSession : public std::enable_shared_from_this<FoxgloveSession> {
 public:
  FoxgloveSession(http::tcp::socket&& socket, std::shared_ptr<const http::SharedState> state);
  ~FoxgloveSession();
  void Run(http::Request request);

  // From a run's viewer (any thread): posted onto the session's strand.
  void PostFrame(std::int64_t run, runs::Message frame);
  void PostEnd(std::int64_t run);

  static constexpr std::size_t kMaxQueued = 256;
  static constexpr std::chrono::milliseconds kPollInterval{100};

 private:
  class Feed;
  struct RunChannels {
    std::shared_ptr<runs::ActiveRun> active;
    std::array<std::uint32_t, kTopicKinds.size()> channel_ids{};
    std::shared_ptr<Feed> feed;         // joined while a channel of the run is subscribed
    std::shared_ptr<RunTopics> topics;  // made on the pool at the first subscribe
    bool making_topics = false;
    runs::Message pending_frame;  // the newest frame that came before the topics were made
    std::shared_ptr<const nlohmann::json> controls;  // the controls the region was drawn from
    long last_index = -1;  // the newest frame sent: time never goes back on a channel
  };
  struct Subscription {
    std::uint32_t channel_id = 0;
    bool leader_path_sent = false;
  };
  struct Out {
    runs::Message message;
    bool binary = false;
  };

  void OnAccept(beast::error_code ec);
  void DoPoll();
  void OnPoll(beast::error_code ec);
  void Advertise(const std::vector<std::shared_ptr<runs::ActiveRun>>& live);
  void Unadvertise(std::int64_t run);
  void DoRead();
  void OnRead(beast::error_code ec, std::size_t bytes);
  void HandleText(const std::string& text);
  void Subscribe(std::uint32_t subscription_id, std::uint32_t channel_id);
  void Unsubscribe(std::uint32_t subscription_id);
  void JoinIfNeeded(std::int64_t run);
  void LeaveIfUnused(std::int64_t run);
  void OnFrame(std::int64_t run, runs::Message frame);
  void SendStatus(int level, const std::string& message);
  void Push(runs::Message message, bool binary);
  void MaybeWrite();
  void OnWrite(beast::error_code ec, std::size_t bytes);

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  net::steady_timer poll_timer_;
  std::shared_ptr<const http::SharedState> state_;

  std::map<std::int64_t, RunChannels> runs_;
  std::map<std::uint32_t, std::pair<std::int64_t, TopicKind>> channels_;  // id → run, topic
  std::map<std::uint32_t, Subscription> subscriptions_;                   // the client's ids
  std::set<std::int64_t> ended_;  // runs unadvertised: a poll never brings them back
  std::uint32_t next_channel_id_ = 1;

  std::deque<Out> queue_;
  runs::Message in_flight_;
  bool accepted_ = false;
  bool closed_ = false;
};

}  // namespace guk::foxglove
