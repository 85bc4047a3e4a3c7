// Denial of service by ordinary slowness (issue 8 items 2 and 3): clients that read a large
// answer slowly or never, connections past the descriptor limit and a SIGTERM during a
// download. No request handler may block a shared thread on a socket, so /api/health and the
// rest of the API keep answering, and the server stops promptly.

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <future>

#include "tests/api/api_fixture.h"
#include "tests/api/slow_client.h"

namespace guk::apitest {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// How long one GET takes.
Clock::duration Timed(unsigned short port, const std::string& target, int* status = nullptr) {
  const auto before = Clock::now();
  const int s = Get(port, target).status;
  if (status) *status = s;
  return Clock::now() - before;
}

// A batch run whose CSV is several MB: 201 robots × 201 frames.
std::int64_t LargeRun(unsigned short port) {
  const HttpResult r =
      Post(port, "/api/runs", json{{"scenario", json::parse(ChainScenario(200, 20))}}.dump());
  EXPECT_EQ(r.status, 201) << r.body;
  return r.json().value("id", std::int64_t{0});
}

TEST_F(ApiTest, SlowAndNeverReadingCsvClientsDelayNeitherHealthNorTheApi) {
  // Two pool threads: before, two clients that stopped reading held both for 30 s each.
  Start({"--blocking-threads", "2"});
  const std::int64_t id = LargeRun(port());
  ASSERT_EQ(WaitFinished(id)["status"], "completed");
  const std::string csv = "/api/runs/" + std::to_string(id) + "/samples?format=csv";
  std::vector<std::unique_ptr<SlowClient>> never, slow;
  for (int k = 0; k < 6; ++k) never.push_back(std::make_unique<SlowClient>(port(), csv));
  for (int k = 0; k < 4; ++k) slow.push_back(std::make_unique<SlowClient>(port(), csv));
  for (const auto& c : never) ASSERT_TRUE(c->connected());

  Clock::duration worst_health{}, worst_api{};
  const auto end = Clock::now() + 3s;
  while (Clock::now() < end) {
    for (auto& c : slow) c->ReadSome(2048);  // ~20 KB/s each
    int status = 0;
    worst_health = std::max(worst_health, Timed(port(), "/api/health", &status));
    EXPECT_EQ(status, 200);
    worst_api = std::max(worst_api, Timed(port(), "/api/runs/" + std::to_string(id), &status));
    EXPECT_EQ(status, 200);
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_LT(worst_health, 1s);
  // A pool request waits behind the pieces being made (CPU work, on a busy machine up to about
  // a second); one that waited on a never-reading socket took the 30 s write timeout.
  EXPECT_LT(worst_api, 5s) << "a pool thread waited on a socket";
  for (auto& c : slow) EXPECT_NE(c->received().find("200 OK"), std::string::npos);
  // And a reader that does read gets the whole CSV meanwhile.
  const HttpResult whole = Get(port(), csv);
  EXPECT_EQ(whole.status, 200);
  EXPECT_EQ(std::count(whole.body.begin(), whole.body.end(), '\n'), 1 + 201 * 201);
}

TEST_F(ApiTest, SigtermDuringASamplesDownloadExitsWithin5Seconds) {
  Start();
  const std::int64_t id = LargeRun(port());
  ASSERT_EQ(WaitFinished(id)["status"], "completed");
  SlowClient reader(port(), "/api/runs/" + std::to_string(id) + "/samples?format=csv");
  // Started: the header and a first piece arrive, then the client stops reading.
  std::size_t got = 0;
  for (int k = 0; k < 500 && got == 0; ++k) {
    got = reader.ReadSome(1024);
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_GT(got, 0u);
  std::this_thread::sleep_for(200ms);  // the server's writes are now blocked on a full socket
  const pid_t pid = server_->pid();
  const auto before = Clock::now();
  auto stopped = std::async(std::launch::async, [this] { return server_->Stop(SIGTERM); });
  if (stopped.wait_for(10s) != std::future_status::ready) {
    ADD_FAILURE() << "guk serve did not exit 10 s after SIGTERM";
    kill(pid, SIGKILL);
  }
  const int status = stopped.get();
  EXPECT_LT(Clock::now() - before, 5s);
  EXPECT_EQ(status, 0);
}

// The server's user + system CPU seconds (/proc/PID/stat fields 14 and 15).
double CpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(text.substr(text.rfind(')') + 2));
  std::string field;
  double ticks = 0;
  for (int k = 3; k <= 15 && fields >> field; ++k) {
    if (k >= 14) ticks += std::stod(field);
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

TEST_F(ApiTest, AcceptBacksOffAtTheDescriptorLimitAndHealthRecovers) {
  // The server inherits a soft limit of 128 descriptors; this process keeps its own.
  rlimit saved{};
  getrlimit(RLIMIT_NOFILE, &saved);
  rlimit low = saved;
  low.rlim_cur = 128;
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &low), 0);
  // Its stderr goes to a file, to count the lines it logs.
  const fs::path log = dir_ / "stderr.txt";
  const int saved_stderr = dup(STDERR_FILENO);
  const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(log_fd, STDERR_FILENO);
  close(log_fd);
  Start({"--io-threads", "1"});
  dup2(saved_stderr, STDERR_FILENO);
  close(saved_stderr);
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &saved), 0);
  if (saved.rlim_cur < 600) GTEST_SKIP() << "this process may open only " << saved.rlim_cur;

  std::vector<std::unique_ptr<SlowClient>> clients;
  for (int k = 0; k < 300; ++k) {
    clients.push_back(std::make_unique<SlowClient>(port(), "/api/health"));
  }
  // Past the limit accept fails; a retry loop without back-off burns a whole core meanwhile.
  const double cpu_before = CpuSeconds(server_->pid());
  const auto wall_before = Clock::now();
  std::this_thread::sleep_for(2s);
  const double cpu = CpuSeconds(server_->pid()) - cpu_before;
  const double wall = std::chrono::duration<double>(Clock::now() - wall_before).count();
  EXPECT_LT(cpu, 0.5 * wall) << "accept spins: " << cpu << " s of CPU in " << wall << " s";
  // And logs a line per failure: a few lines are fine, millions are not.
  std::ifstream lines(log);
  std::string line;
  int accept_lines = 0;
  while (std::getline(lines, line)) accept_lines += line.find("accept") != std::string::npos;
  EXPECT_GE(accept_lines, 1) << "the limit was never reached";
  EXPECT_LE(accept_lines, 5);

  clients.clear();
  // Once the clients are gone, health answers again (the back-off is at most a second).
  int status = 0;
  for (int k = 0; k < 100 && status != 200; ++k) {
    try {
      status = Get(port(), "/api/health").status;
    } catch (const std::exception&) {
      std::this_thread::sleep_for(100ms);
    }
  }
  EXPECT_EQ(status, 200);
}

}  // namespace
}  // namespace guk::apitest
