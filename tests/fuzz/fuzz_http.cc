// libFuzzer: raw bytes as one connection of the server receives them, read and answered by the
// server's own code: the requests are read from the bytes with Beast's read_header/read, the
// parser limits and bounded buffer of request_reading.h (header 8 KiB, body 16 MiB, chunk
// extensions counted) and the default ServeOptions; a failed read gets ReadRefusal's answer;
// the header checks of request_checks.h and access.h; then Route (request_route.h): the API
// handlers against a real SQLite database in a temporary folder, or the web root; ToResponse
// makes the Beast response and it is serialised. Keep-alive requests that follow in the bytes
// are read and answered in turn, as a pipelining client's would be.
//
// The database holds one finished run (id 1, two robots, 11 frames) for the run routes to read.
// No input starts a simulation: the queue has no places and no live run is allowed (scenario
// parsing, validation, storage reads and writes all run). A streamed answer is read to its end;
// an answer that waits is polled. No input may crash, hang, leak or hit undefined behaviour,
// and no answer may hold the bytes of a file outside the web root.

#include <unistd.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>

#include <boost/asio/thread_pool.hpp>

#include "server/api/api.h"
#include "server/http/access.h"
#include "server/http/beast.h"
#include "server/http/request_checks.h"
#include "server/http/request_reading.h"
#include "server/http/request_route.h"
#include "server/http/static_files.h"
#include "server/runs/run_manager.h"
#include "server/serve_options.h"
#include "server/storage/write_and_wait.h"
#include "server/storage/writer.h"

namespace {

namespace beast = guk::http::beast;
namespace bhttp = guk::http::bhttp;
namespace net = guk::http::net;

// In a file next to the web root: no answer may contain it (path traversal) unless the input
// did (a header is echoed in an error). Made at start, so the fuzzer cannot read it off the
// binary's comparisons.
const std::string& Secret() {
  static const std::string secret = [] {
    std::random_device random;
    return "guk-secret-" + std::to_string(random()) + "-" + std::to_string(random());
  }();
  return secret;
}

// The fuzz input as a socket that has received it: read_some hands out what is left, then eof.
class BytesStream {
 public:
  explicit BytesStream(std::string_view bytes) : rest_(bytes) {}

  template <class MutableBuffers>
  std::size_t read_some(const MutableBuffers& buffers, beast::error_code& ec) {
    if (rest_.empty()) {
      ec = net::error::eof;
      return 0;
    }
    ec = {};
    const std::size_t n = net::buffer_copy(buffers, net::buffer(rest_.data(), rest_.size()));
    rest_.remove_prefix(n);
    return n;
  }
  template <class MutableBuffers>
  std::size_t read_some(const MutableBuffers& buffers) {
    beast::error_code ec;
    const std::size_t n = read_some(buffers, ec);
    if (ec) throw beast::system_error(ec);
    return n;
  }

 private:
  std::string_view rest_;
};

guk::ServeOptions FuzzOptions(const std::filesystem::path& dir) {
  guk::ServeOptions options;  // every limit at its default
  options.db = (dir / "guk.db").string();
  options.web = (dir / "web").string();
  options.workers = 1;
  options.max_queued = 0;
  options.max_live_runs = 0;
  return options;
}

guk::runs::ManagerOptions ManagerOptionsOf(const guk::ServeOptions& options) {
  guk::runs::ManagerOptions out;
  out.workers = options.workers;
  out.max_queued = options.max_queued;
  out.max_live_runs = options.max_live_runs;
  out.run.max_events = options.max_events_per_run;
  return out;
}

std::filesystem::path MakeFolder() {
  // In memory where the machine has it: the database's writes then cost no disk.
  const std::filesystem::path base = std::filesystem::is_directory("/dev/shm")
                                         ? "/dev/shm"
                                         : std::filesystem::temp_directory_path();
  const auto dir = base / ("guk_fuzz_http_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir / "web" / "sub");
  std::ofstream(dir / "web" / "index.html") << "<!doctype html><title>guk</title>";
  std::ofstream(dir / "web" / "sub" / "app.js") << "export {};";
  std::ofstream(dir / "secret.txt") << Secret();
  return dir;
}

// A leader and one follower for 1 s: small, so that each request that reads the run is cheap.
constexpr const char* kStoredScenario = R"json({"version": 1,
  "robots": {"initial": [{"x": 0}, {"x": 1, "m": 2}]},
  "topology": {"leader": [{"to": 1, "weight": 1}]}, "leader": {"q": ["0.1*t", "0", "0"]},
  "formation": {"h": [["2*cos(t)", "2*sin(t)", "t"]]}, "gains": {"alpha": 2, "beta": 1},
  "sim": {"t_end": 1, "dt_out": 0.1}})json";

void AddFinishedRun(guk::storage::StoreWriter& writer) {
  guk::storage::NewRun run;
  run.name = "fuzz";
  run.scenario = kStoredScenario;
  run.engine_version = GUK_VERSION;
  run.robots = 2;
  const std::int64_t id =
      guk::storage::SubmitAndWait(writer, [&](guk::storage::Store& s) { return s.CreateRun(run); });
  for (long k = 0; k <= 10; ++k) {
    guk::storage::FrameRow frame;
    frame.index = k;
    frame.t = 0.1 * static_cast<double>(k);
    frame.values.assign(2 * 14, 0.01 * static_cast<double>(k));
    writer.AppendFrame(id, std::move(frame));
  }
  writer.FinishRun(id, guk::storage::RunStatus::kCompleted, std::nullopt, std::nullopt);
  writer.Flush();
}

struct Server {
  Server()
      : dir(MakeFolder()),
        options(FuzzOptions(dir)),
        writer(options.db),
        manager(ManagerOptionsOf(options), writer),
        api({options.db, &writer, &manager, options.limits, options.max_json_depth,
             options.max_sample_rows, nullptr, options.max_run_bytes, options.max_db_bytes}),
        files(options.web) {
    AddFinishedRun(writer);
  }
  std::filesystem::path dir;
  guk::ServeOptions options;
  guk::storage::StoreWriter writer;
  guk::runs::RunManager manager;
  guk::api::Api api;
  guk::http::StaticFiles files;
};

Server& TheServer() {
  // Lives as long as the process (libFuzzer exits from anywhere); its folder goes at exit.
  static auto* server = [] {
    auto* made = new Server();
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(TheServer().dir, ignored);
    });
    return made;
  }();
  return *server;
}

// The whole answer, as the session would send it: a deferred one waited for (its completion
// handlers on a pool of the fuzzer's own), a streamed one read piece by piece to its end, a
// file read whole.
guk::api::Ready Settle(guk::api::ApiResponse answer) {
  if (auto* deferred = std::get_if<guk::api::Deferred>(&answer)) {
    static boost::asio::thread_pool pool(1);
    std::promise<guk::api::ApiResponse> later;
    auto result = later.get_future();
    deferred->start(pool.get_executor(),
                    [&later](guk::api::ApiResponse late) { later.set_value(std::move(late)); });
    return Settle(result.get());
  }
  if (auto* streamed = std::get_if<guk::api::Streamed>(&answer)) {
    guk::api::Ready out;
    static_cast<guk::api::Head&>(out) = *streamed;
    if (auto* pieces = std::get_if<guk::api::BodyPieces>(&streamed->body)) {
      while (auto piece = (*pieces)()) out.body += *piece;
    } else {  // a web root file, which the session streams from disk
      std::ifstream in(std::get<guk::api::FileBody>(streamed->body).path, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      out.body = std::move(text).str();
    }
    return out;
  }
  return std::get<guk::api::Ready>(std::move(answer));
}

// GUK_FUZZ_HTTP_VERBOSE=1: each answer's status and the start of its body on stderr (to see
// what a corpus reaches; libFuzzer's -runs=0 over it).
bool Verbose() {
  static const bool verbose = std::getenv("GUK_FUZZ_HTTP_VERBOSE") != nullptr;
  return verbose;
}

// The input as an answer may echo it: percent-decoded and lower-cased (a Host header is echoed
// lower-cased in an error). The fuzzer learns the secret from the comparison below, so an input
// may carry it in another case or encoded.
std::string Folded(std::string_view input) {
  std::string out;
  out.reserve(input.size());
  const auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t k = 0; k < input.size(); ++k) {
    char c = input[k];
    if (c == '%' && k + 2 < input.size() && hex(input[k + 1]) >= 0 && hex(input[k + 2]) >= 0) {
      c = static_cast<char>(hex(input[k + 1]) * 16 + hex(input[k + 2]));
      k += 2;
    }
    out += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  }
  return out;
}

// Serialises the response as the session writes it; traps on what must never be sent.
void Send(std::string_view input, guk::api::Ready answer, unsigned version, bool keep_alive,
          bool head) {
  if (answer.body.find(Secret()) != std::string::npos &&
      Folded(input).find(Secret()) == std::string::npos) {
    __builtin_trap();
  }
  if (Verbose()) std::fprintf(stderr, "%d %.100s\n", answer.status, answer.body.c_str());
  std::ostringstream wire;
  wire << guk::http::ToResponse(std::move(answer), version, keep_alive, head);
}

void Refuse(std::string_view input, const guk::http::HeaderRefusal& refusal) {
  Send(input, Settle(guk::api::Error(refusal.status, refusal.code, refusal.message, "")), 11, false,
       false);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Server& server = TheServer();
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  BytesStream stream(input);
  beast::flat_buffer buffer(guk::http::BufferLimit(server.options));
  guk::http::RequestLimits limits(server.options);
  std::optional<guk::http::RequestParser> parser;
  // A pipelining client's requests, each answered before the next is read (at most 8).
  for (int k = 0; k < 8; ++k) {
    limits.Start(parser);
    beast::error_code ec;
    bhttp::read_header(stream, buffer, *parser, ec);
    if (!ec) {
      if (auto refusal = guk::http::CheckRequestHeader(parser->get())) {
        Refuse(input, *refusal);
        return 0;
      }
      const auto& header = parser->get();
      if (auto refusal =
              guk::http::CheckAccess(server.options, guk::http::ReadAccess(parser->get()))) {
        Send(input, Settle(std::move(*refusal)), header.version(), false, false);
        return 0;
      }
      if (!parser->is_done()) bhttp::read(stream, buffer, *parser, ec);
    }
    if (ec) {
      if (auto refusal = guk::http::ReadRefusal(ec, server.options, buffer.max_size())) {
        Refuse(input, *refusal);
      }
      return 0;
    }
    guk::http::Request request = parser->release();
    if (guk::http::websocket::is_upgrade(request)) return 0;  // a WebSocket: not fuzzed here
    const bool head = request.method() == bhttp::verb::head;
    const bool keep_alive = request.keep_alive();
    const std::string method = head ? "GET" : std::string(request.method_string());
    guk::api::Ready answer =
        Settle(guk::http::Route(server.api, server.files, method, std::string(request.target()),
                                std::move(request.body())));
    Send(input, std::move(answer), request.version(), keep_alive, head);
    if (!keep_alive) return 0;
  }
  return 0;
}
