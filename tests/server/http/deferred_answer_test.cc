// A deferred answer (one that waits for the writer or a run, server/http/http_session.h) has a
// deadline: a writer that never completes gets the connection a 503 not_answered, and the late
// answer, when it comes, is dropped instead of being sent as the answer to the connection's
// next request. The server runs in the test's process, so the test can hold its writer.

#include <chrono>
#include <latch>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/api/api.h"
#include "server/http/beast.h"
#include "server/http/listener.h"
#include "server/http/shared_state.h"
#include "server/runs/run_manager.h"
#include "server/serve_options.h"
#include "server/storage/writer.h"
#include "tests/server/temp_db.h"
#include "tests/support/small_scenario.h"

namespace guk::http {
namespace {

using namespace std::chrono_literals;

// The HTTP part of `guk serve` on an ephemeral loopback port: one pool thread (so completion
// handlers and request handlers run in the order they were posted) and one I/O thread.
class Server {
 public:
  explicit Server(std::chrono::milliseconds deferred_answer_timeout)
      : writer_(db_.path()), manager_(runs::ManagerOptions{}, writer_) {
    api::ApiContext context;
    context.db_path = db_.path();
    context.writer = &writer_;
    context.manager = &manager_;
    api_.emplace(context);
    options_.web = db_.path() + ".no-web-root";
    auto state = std::make_shared<SharedState>(options_, *api_, pool_);
    state->deferred_answer_timeout = deferred_answer_timeout;
    listener_ = std::make_shared<Listener>(
        ioc_, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0), std::move(state));
    listener_->Run();
    io_ = std::thread([this] { ioc_.run(); });
  }
  ~Server() {
    ioc_.stop();
    io_.join();
    pool_.join();
    manager_.Shutdown();
  }

  unsigned short port() const { return listener_->local_endpoint().port(); }
  storage::StoreWriter& writer() { return writer_; }
  net::thread_pool& pool() { return pool_; }

 private:
  storage::TempDb db_;
  storage::StoreWriter writer_;
  runs::RunManager manager_;
  std::optional<api::Api> api_;
  ServeOptions options_;
  net::thread_pool pool_{1};
  net::io_context ioc_{1};
  std::shared_ptr<Listener> listener_;
  std::thread io_;
};

// One keep-alive connection; each answer is waited for at most 30 s.
class Connection {
 public:
  explicit Connection(unsigned short port) : port_(port), stream_(ioc_) {
    stream_.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  }

  bhttp::response<bhttp::string_body> Send(bhttp::verb method, const std::string& target,
                                           const std::string& body = "") {
    bhttp::request<bhttp::string_body> request{method, target, 11};
    request.set(bhttp::field::host, "127.0.0.1:" + std::to_string(port_));
    request.keep_alive(true);
    if (!body.empty()) {
      request.set(bhttp::field::content_type, "application/json");
      request.body() = body;
    }
    request.prepare_payload();
    bhttp::write(stream_, request);
    bhttp::response<bhttp::string_body> response;
    bool done = false;
    bhttp::async_read(stream_, buffer_, response,
                      [&done](beast::error_code, std::size_t) { done = true; });
    ioc_.restart();
    ioc_.run_for(30s);
    EXPECT_TRUE(done) << "no answer to " << target << " within 30 s";
    return response;
  }

 private:
  unsigned short port_;
  net::io_context ioc_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
};

TEST(DeferredAnswer, AWriterThatDoesNotCompleteIsAnswered503AndItsLateAnswerIsDropped) {
  Server server(200ms);
  // The writer is held inside a job: every write queued behind it waits.
  std::latch release(1);
  server.writer().Submit([&release](storage::Store&) { release.wait(); },
                         server.pool().get_executor(), [](std::exception_ptr) {});

  Connection connection(server.port());
  const std::string scenario =
      nlohmann::json{{"scenario", test_support::SmallScenarioDocument()}, {"name", "late"}}.dump();
  const auto refused = connection.Send(bhttp::verb::post, "/api/scenarios", scenario);
  EXPECT_EQ(refused.result_int(), 503);
  const nlohmann::json error = nlohmann::json::parse(refused.body())["error"];
  EXPECT_EQ(error["code"], "not_answered");
  EXPECT_EQ(error["message"],
            "no answer within 0.2 s: the database writer or the run is busy; the request may "
            "still take effect, look before repeating it");
  EXPECT_TRUE(refused.keep_alive());

  // The write goes through once the writer is free; its completion handler is on the pool
  // before the next request's handler, and its answer, 201, must not reach the connection.
  release.count_down();
  server.writer().Flush();
  const auto listed = connection.Send(bhttp::verb::get, "/api/scenarios");
  EXPECT_EQ(listed.result_int(), 200) << listed.body();
  const nlohmann::json list = nlohmann::json::parse(listed.body());
  ASSERT_EQ(list["total"], 1) << listed.body();
  EXPECT_EQ(list["scenarios"][0]["name"], "late");
}

TEST(DeferredAnswer, AnAnswerWithinTheDeadlineIsSentAsItIs) {
  Server server(30s);
  Connection connection(server.port());
  const std::string scenario = nlohmann::json{
      {"scenario", test_support::SmallScenarioDocument()},
      {"name", "on time"}}.dump();
  const auto created = connection.Send(bhttp::verb::post, "/api/scenarios", scenario);
  EXPECT_EQ(created.result_int(), 201) << created.body();
  EXPECT_EQ(nlohmann::json::parse(created.body())["name"], "on time");
  const auto listed = connection.Send(bhttp::verb::get, "/api/scenarios");
  EXPECT_EQ(nlohmann::json::parse(listed.body())["total"], 1) << listed.body();
}

}  // namespace
}  // namespace guk::http
