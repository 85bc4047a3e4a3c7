// libFuzzer: an HTTP request, raw bytes, through what the server does with it: Beast's parser
// with the server's limits (header 8 KiB, body 16 MiB, chunk extensions counted), the header
// checks of request_checks.h, then the router and its handlers against a real database. The
// run queue has no places, so no input starts a simulation (scenario parsing, validation,
// storage reads and writes all run). A streamed answer is read to its end; an answer that waits
// is polled. No input may crash, hang, leak or hit undefined behaviour.

#include <unistd.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <thread>

#include "server/api/api.h"
#include "server/http/beast.h"
#include "server/http/request_checks.h"
#include "server/runs/run_manager.h"
#include "server/storage/writer.h"

namespace {

namespace bhttp = guk::http::bhttp;

struct Server {
  Server()
      : dir(std::filesystem::temp_directory_path() / ("guk_fuzz_http_" + std::to_string(getpid()))),
        writer((std::filesystem::create_directories(dir), (dir / "guk.db").string())),
        manager({1, 0, 256}, writer),
        api({(dir / "guk.db").string(), &writer, &manager, {}, 64, 100000}) {}
  ~Server() {
    manager.Shutdown();
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
  }
  std::filesystem::path dir;
  guk::storage::StoreWriter writer;
  guk::runs::RunManager manager;
  guk::api::Api api;
};

Server& TheServer() {
  static auto* server = new Server();  // lives as long as the process: libFuzzer exits
  return *server;
}

void Drain(guk::api::ApiResponse& answer) {
  if (answer.poll) {
    guk::api::ApiResponse out;
    const auto deadline = std::chrono::steady_clock::now() + answer.poll_deadline;
    while (!answer.poll(std::chrono::steady_clock::now() >= deadline, out)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return Drain(out);
  }
  if (answer.pieces) {
    for (int k = 0; k < 64 && answer.pieces(); ++k) {
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Server& server = TheServer();
  bhttp::request_parser<bhttp::string_body> parser;
  parser.header_limit(8 << 10);
  parser.body_limit(16 << 20);
  parser.eager(true);
  std::size_t extension_bytes = 0;
  auto count = [&](std::uint64_t, guk::http::beast::string_view ext,
                   guk::http::beast::error_code& ec) {
    extension_bytes += ext.size();
    if (extension_bytes > 1024) ec = bhttp::error::bad_chunk_extension;
  };
  parser.on_chunk_header(count);
  guk::http::beast::error_code ec;
  std::size_t offset = 0;
  while (offset < size && !parser.is_done()) {
    const std::size_t used = parser.put(boost::asio::buffer(data + offset, size - offset), ec);
    if (ec || used == 0) break;
    offset += used;
    if (!ec && parser.is_header_done() && !parser.is_done() && offset == size) break;
  }
  if (!parser.is_header_done()) return 0;
  if (guk::http::CheckRequestHeader(parser.get())) return 0;
  if (!parser.is_done()) return 0;
  const auto& request = parser.get();
  const std::string method =
      request.method() == bhttp::verb::head ? "GET" : std::string(request.method_string());
  guk::api::ApiResponse answer =
      server.api.Handle({method, std::string(request.target()), request.body()});
  Drain(answer);
  return 0;
}
