#include "server/foxglove/foxglove_session.h"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <type_traits>

#include "engine/frame_fields.h"
#include "engine/scenario/json_text.h"

#include "server/runs/run_manager.h"

namespace guk::foxglove {

using nlohmann::json;

namespace {

// Binary opcode of a message on a subscribed channel (server to client).
constexpr std::uint8_t kMessageData = 0x01;
// The status levels of the protocol.
constexpr int kWarning = 1;
constexpr int kError = 2;

template <class T>
void PutLittleEndian(std::string& out, T value) {
  for (std::size_t k = 0; k < sizeof(T); ++k) {
    out += static_cast<char>(static_cast<std::uint64_t>(value) >> (8 * k) & 0xFF);
  }
}

// The frames a Feed takes: every field of the frame table as f64 columns (lossless, -0 kept).
constexpr runs::StreamFormat kFeedFormat{runs::StreamEncoding::kF64,
                                         (std::uint32_t{1} << kFrameFieldCount) - 1};

template <class T>
T ReadLittleEndian(const std::string& bytes, std::size_t at) {
  if (at + sizeof(T) > bytes.size()) throw std::runtime_error("a binary frame cut short");
  std::uint64_t value = 0;
  for (std::size_t k = 0; k < sizeof(T); ++k) {
    value |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[at + k])) << (8 * k);
  }
  if constexpr (std::is_same_v<T, double>) return std::bit_cast<double>(value);
  return static_cast<T>(value);
}

// A run's binary frame message in kFeedFormat (runs::BinaryFrameMessage) as a Frame; ‖e‖ is
// Σᵢ‖eᵢ‖ in robot order, as runs::FromFrameRow makes it of a stored frame.
Frame FrameOfMessage(const std::string& message) {
  Frame frame;
  frame.region_active = message.at(2) != 0;
  const auto robots = ReadLittleEndian<std::uint32_t>(message, 4);
  frame.index = static_cast<long>(ReadLittleEndian<std::int64_t>(message, 16));
  frame.t = ReadLittleEndian<double>(message, 24);
  frame.robots.resize(robots);
  for (std::size_t k = 0; k < kFrameFieldCount; ++k) {
    const std::size_t column = runs::kBinaryFrameHeader + k * robots * 8;
    for (std::size_t i = 0; i < robots; ++i) {
      frame.robots[i].*kFrameFields[k].member = ReadLittleEndian<double>(message, column + 8 * i);
    }
  }
  for (const RobotSample& r : frame.robots) frame.e_norm_total += r.e_norm;
  return frame;
}

runs::Message Text(const json& message) {
  return std::make_shared<const std::string>(
      message.dump(-1, ' ', false, json::error_handler_t::replace));
}

}  // namespace

// What the run knows of this session: a viewer of its JSON frames that hands them on.
class FoxgloveSession::Feed : public runs::Viewer {
 public:
  Feed(std::weak_ptr<FoxgloveSession> session, std::int64_t run)
      : session_(std::move(session)), run_(run) {}
  runs::StreamFormat format() const override { return kFeedFormat; }
  void DeliverFrame(runs::Message frame) override {
    if (auto session = session_.lock()) session->PostFrame(run_, std::move(frame));
  }
  void Deliver(runs::Message, bool last) override {
    if (!last) return;  // status and errors are the dashboard's; the end ends the channels
    if (auto session = session_.lock()) session->PostEnd(run_);
  }

 private:
  std::weak_ptr<FoxgloveSession> session_;
  std::int64_t run_;
};

std::optional<api::ApiResponse> CheckUpgrade(const http::Request& request) {
  // Sec-WebSocket-Protocol is a comma-separated list.
  const auto field = request[http::bhttp::field::sec_websocket_protocol];
  const std::string_view offered(field.data(), field.size());
  std::size_t at = 0;
  while (at <= offered.size()) {
    std::size_t end = offered.find(',', at);
    if (end == std::string_view::npos) end = offered.size();
    std::string_view item = offered.substr(at, end - at);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (item == kSubprotocol) return std::nullopt;
    at = end + 1;
  }
  return api::Error(400, "bad_request",
                    "the Foxglove WebSocket at /foxglove speaks the subprotocol " +
                        std::string(kSubprotocol) + "; the upgrade offered '" +
                        std::string(offered) + "'",
                    "");
}

FoxgloveSession::FoxgloveSession(http::tcp::socket&& socket,
                                 std::shared_ptr<const http::SharedState> state)
    : ws_(std::move(socket)), poll_timer_(ws_.get_executor()), state_(std::move(state)) {}

FoxgloveSession::~FoxgloveSession() {
  for (auto& [id, run] : runs_) {
    if (run.feed) run.active->Leave(run.feed.get());
  }
}

void FoxgloveSession::Run(http::Request request) {
  beast::get_lowest_layer(ws_).expires_never();
  websocket::stream_base::timeout timeout =
      websocket::stream_base::timeout::suggested(beast::role_type::server);
  timeout.idle_timeout = state_->options.idle_timeout;
  ws_.set_option(timeout);
  ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
    res.set(http::bhttp::field::server, "guk/" GUK_VERSION);
    res.set(http::bhttp::field::sec_websocket_protocol, std::string(kSubprotocol));
  }));
  ws_.read_message_max(state_->options.max_ws_message);
  ws_.async_accept(request,
                   beast::bind_front_handler(&FoxgloveSession::OnAccept, shared_from_this()));
}

void FoxgloveSession::OnAccept(beast::error_code ec) {
  if (ec) return;
  accepted_ = true;
  Push(Text({{"op", "serverInfo"},
             {"name", "guk " GUK_VERSION},
             {"capabilities", json::array()},
             {"supportedEncodings", json::array()},
             {"metadata", json::object()},
             {"sessionId", std::to_string(reinterpret_cast<std::uintptr_t>(this))}}),
       false);
  DoRead();
  OnPoll({});
}

void FoxgloveSession::DoPoll() {
  poll_timer_.expires_after(kPollInterval);
  poll_timer_.async_wait(beast::bind_front_handler(&FoxgloveSession::OnPoll, shared_from_this()));
}

void FoxgloveSession::OnPoll(beast::error_code ec) {
  if (ec || closed_) return;
  runs::RunManager* manager = state_->api.context().manager;
  if (manager) Advertise(manager->LiveRuns());
  DoPoll();
}

void FoxgloveSession::Advertise(const std::vector<std::shared_ptr<runs::ActiveRun>>& live) {
  std::set<std::int64_t> now;
  json channels = json::array();
  for (const auto& active : live) {
    now.insert(active->id());
    if (runs_.contains(active->id()) || ended_.contains(active->id())) continue;
    RunChannels& run = runs_[active->id()];
    run.active = active;
    const std::string name = std::to_string(active->id());
    for (std::size_t k = 0; k < kTopicKinds.size(); ++k) {
      const TopicInfo topic = Topic(name, kTopicKinds[k]);
      run.channel_ids[k] = next_channel_id_++;
      channels_[run.channel_ids[k]] = {active->id(), kTopicKinds[k]};
      channels.push_back({{"id", run.channel_ids[k]},
                          {"topic", topic.name},
                          {"encoding", "json"},
                          {"schemaName", topic.schema_name},
                          {"schema", topic.schema},
                          {"schemaEncoding", "jsonschema"}});
    }
  }
  if (!channels.empty())
    Push(Text({{"op", "advertise"}, {"channels", std::move(channels)}}), false);
  // A run that left the list without an end told to a feed (nobody subscribed to it).
  std::vector<std::int64_t> gone;
  for (const auto& [id, run] : runs_) {
    if (!now.contains(id)) gone.push_back(id);
  }
  for (const std::int64_t id : gone) Unadvertise(id);
}

void FoxgloveSession::Unadvertise(std::int64_t id) {
  const auto it = runs_.find(id);
  if (it == runs_.end()) return;
  RunChannels& run = it->second;
  if (run.feed) run.active->Leave(run.feed.get());
  json ids = json::array();
  for (const std::uint32_t channel_id : run.channel_ids) {
    ids.push_back(channel_id);
    channels_.erase(channel_id);
    std::erase_if(subscriptions_,
                  [&](const auto& entry) { return entry.second.channel_id == channel_id; });
  }
  runs_.erase(it);
  ended_.insert(id);
  Push(Text({{"op", "unadvertise"}, {"channelIds", std::move(ids)}}), false);
}

void FoxgloveSession::DoRead() {
  ws_.async_read(buffer_, beast::bind_front_handler(&FoxgloveSession::OnRead, shared_from_this()));
}

void FoxgloveSession::OnRead(beast::error_code ec, std::size_t) {
  if (ec) {
    // Closed by the peer, timed out, or a message over the limit (Beast closes with 1009).
    closed_ = true;
    poll_timer_.cancel();
    return;
  }
  const bool text = ws_.got_text();
  const std::string message = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  if (!text) {
    SendStatus(kError,
               "this server takes no client messages (binary opcodes); only subscribe "
               "and unsubscribe");
  } else {
    try {
      HandleText(message);
    } catch (const std::exception& e) {
      // No client message may end the server: what it got wrong is told to the client.
      SendStatus(kError, std::string("the message was not understood: ") + e.what());
    }
  }
  if (!closed_) DoRead();
}

void FoxgloveSession::HandleText(const std::string& text) {
  // No deeper than the API's bodies (--max-json-depth), with the line and column of an error.
  auto parsed = ParseJsonText(text, state_->options.max_json_depth);
  if (const auto* error = std::get_if<JsonTextError>(&parsed)) {
    return SendStatus(kError, "the message is not JSON: " + error->message);
  }
  const json& message = std::get<json>(parsed);
  const std::string op = message.at("op").get<std::string>();
  if (op == "subscribe") {
    for (const json& subscription : message.at("subscriptions")) {
      Subscribe(subscription.at("id").get<std::uint32_t>(),
                subscription.at("channelId").get<std::uint32_t>());
    }
  } else if (op == "unsubscribe") {
    for (const json& id : message.at("subscriptionIds")) Unsubscribe(id.get<std::uint32_t>());
  } else {
    SendStatus(kError, "the operation '" + op + "' is not supported here (capabilities: none)");
  }
}

void FoxgloveSession::Subscribe(std::uint32_t subscription_id, std::uint32_t channel_id) {
  const auto channel = channels_.find(channel_id);
  if (channel == channels_.end()) {
    return SendStatus(kWarning, "no channel " + std::to_string(channel_id) +
                                    " (never advertised, or its run has ended)");
  }
  if (subscriptions_.contains(subscription_id)) {
    return SendStatus(kError,
                      "subscription id " + std::to_string(subscription_id) + " is in use already");
  }
  subscriptions_[subscription_id] = {channel_id, false};
  JoinIfNeeded(channel->second.first);
}

void FoxgloveSession::Unsubscribe(std::uint32_t subscription_id) {
  const auto it = subscriptions_.find(subscription_id);
  if (it == subscriptions_.end()) return;
  const std::int64_t run = channels_.at(it->second.channel_id).first;
  subscriptions_.erase(it);
  LeaveIfUnused(run);
}

void FoxgloveSession::JoinIfNeeded(std::int64_t id) {
  RunChannels& run = runs_.at(id);
  if (!run.topics && !run.making_topics) {
    // The leader path needs the scenario's compiled references: made on the blocking pool.
    run.making_topics = true;
    net::post(state_->pool, [self = shared_from_this(), id, active = run.active] {
      std::shared_ptr<RunTopics> topics;
      try {
        topics = std::make_shared<RunTopics>(std::to_string(id), active->scenario());
      } catch (const std::exception&) {
        topics.reset();
      }
      net::post(self->ws_.get_executor(), [self, id, topics] {
        const auto it = self->runs_.find(id);
        if (it == self->runs_.end()) return;
        it->second.making_topics = false;
        if (!topics) return self->SendStatus(kError, "run " + std::to_string(id) + ": no scene");
        it->second.topics = topics;
        if (it->second.pending_frame) {
          self->OnFrame(id, std::exchange(it->second.pending_frame, nullptr));
        }
      });
    });
  }
  if (run.feed) return;
  run.feed = std::make_shared<Feed>(weak_from_this(), id);
  run.active->Join(run.feed, [self = shared_from_this(), id](runs::ViewerJoin join) {
    if (join.finished) return self->PostEnd(id);
    if (join.first_frame) self->PostFrame(id, join.first_frame);
  });
}

void FoxgloveSession::LeaveIfUnused(std::int64_t id) {
  const auto it = runs_.find(id);
  if (it == runs_.end() || !it->second.feed) return;
  for (const auto& [subscription_id, subscription] : subscriptions_) {
    if (channels_.at(subscription.channel_id).first == id) return;
  }
  it->second.active->Leave(it->second.feed.get());
  it->second.feed.reset();
}

void FoxgloveSession::PostFrame(std::int64_t run, runs::Message frame) {
  net::post(ws_.get_executor(),
            [self = shared_from_this(), run, frame = std::move(frame)]() mutable {
              self->OnFrame(run, std::move(frame));
            });
}

void FoxgloveSession::PostEnd(std::int64_t run) {
  net::post(ws_.get_executor(), [self = shared_from_this(), run] { self->Unadvertise(run); });
}

void FoxgloveSession::OnFrame(std::int64_t id, runs::Message frame_message) {
  const auto it = runs_.find(id);
  if (closed_ || it == runs_.end() || !it->second.feed) return;
  RunChannels& run = it->second;
  if (!run.topics) {
    run.pending_frame = std::move(frame_message);  // the newest wins until the topics are made
    return;
  }
  Frame frame;
  try {
    frame = FrameOfMessage(*frame_message);
  } catch (const std::exception& e) {
    return SendStatus(kError, "run " + std::to_string(id) + ": " + e.what());
  }
  if (frame.index <= run.last_index) return;
  run.last_index = frame.index;
  // The region the run's controls have now (a `set` may have moved it).
  if (auto snapshot = run.active->Snapshot(); snapshot->controls != run.controls) {
    run.controls = snapshot->controls;
    if (run.controls) run.topics->SetRegion(RegionOfControls(*run.controls));
  }
  const std::uint64_t ns = TimeNanoseconds(frame.t);
  std::array<std::optional<std::string>, kTopicKinds.size()> made;
  for (auto& [subscription_id, subscription] : subscriptions_) {
    const auto& [run_id, kind] = channels_.at(subscription.channel_id);
    if (run_id != id) continue;
    if (kind == TopicKind::kLeaderPath) {
      if (subscription.leader_path_sent) continue;
      subscription.leader_path_sent = true;
    }
    auto& payload = made[static_cast<std::size_t>(kind)];
    if (!payload) payload = run.topics->Message(kind, frame);
    std::string out;
    out.reserve(13 + payload->size());
    PutLittleEndian(out, kMessageData);
    PutLittleEndian(out, subscription_id);
    PutLittleEndian(out, ns);
    out += *payload;
    Push(std::make_shared<const std::string>(std::move(out)), true);
  }
}

void FoxgloveSession::SendStatus(int level, const std::string& message) {
  Push(Text({{"op", "status"}, {"level", level}, {"message", message}}), false);
}

void FoxgloveSession::Push(runs::Message message, bool binary) {
  if (closed_) return;
  if (binary) {
    // A client slower than the runs: its oldest messageData goes.
    std::size_t binaries = 0;
    for (const Out& out : queue_) binaries += out.binary ? 1 : 0;
    if (binaries >= kMaxQueued) {
      const auto oldest =
          std::find_if(queue_.begin(), queue_.end(), [](const Out& out) { return out.binary; });
      queue_.erase(oldest);
    }
  } else if (queue_.size() >= 16 * kMaxQueued) {
    // Not reading at all: drop the connection rather than grow.
    closed_ = true;
    poll_timer_.cancel();
    beast::get_lowest_layer(ws_).close();
    return;
  }
  queue_.push_back({std::move(message), binary});
  MaybeWrite();
}

void FoxgloveSession::MaybeWrite() {
  if (!accepted_ || in_flight_ || closed_ || queue_.empty()) return;
  in_flight_ = std::move(queue_.front().message);
  ws_.binary(queue_.front().binary);
  queue_.pop_front();
  ws_.async_write(net::buffer(*in_flight_),
                  beast::bind_front_handler(&FoxgloveSession::OnWrite, shared_from_this()));
}

void FoxgloveSession::OnWrite(beast::error_code ec, std::size_t) {
  in_flight_.reset();
  if (ec) {
    closed_ = true;
    poll_timer_.cancel();
    return;
  }
  MaybeWrite();
}

}  // namespace guk::foxglove
