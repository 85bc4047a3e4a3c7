#include "tests/api/api_client.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <regex>
#include <stdexcept>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

namespace guk::apitest {

namespace beast = boost::beast;
namespace bhttp = boost::beast::http;
namespace websocket = boost::beast::websocket;
namespace net = boost::asio;
using tcp = boost::asio::ip::tcp;

ServerProcess::ServerProcess(const std::filesystem::path& db, const std::filesystem::path& web,
                             const std::vector<std::string>& args) {
  std::vector<std::string> argv = {GUK_BINARY, "serve",     "--port", "0",
                                   "--db",     db.string(), "--web",  web.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  pid_ = fork();
  if (pid_ == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> raw;
    for (std::string& a : argv) raw.push_back(a.data());
    raw.push_back(nullptr);
    execv(raw[0], raw.data());
    _exit(127);
  }
  close(fds[1]);
  stdout_fd_ = fds[0];
  // Read until the URL line; the server prints it once it listens.
  const std::regex url(R"(listening on http://[^:]+:(\d+)/)");
  std::smatch match;
  char c;
  std::string line;
  while (read(stdout_fd_, &c, 1) == 1) {
    banner_ += c;
    if (c != '\n') continue;
    if (std::regex_search(banner_, match, url)) {
      port_ = static_cast<unsigned short>(std::stoi(match[1]));
      return;
    }
  }
  throw std::runtime_error("guk serve did not print its URL; it printed: " + banner_);
}

int ServerProcess::Stop(int signal_number) {
  if (pid_ <= 0) return -1;
  kill(pid_, signal_number);
  int status = 0;
  // Drain stdout so a last line never blocks it.
  char buffer[4096];
  while (read(stdout_fd_, buffer, sizeof buffer) > 0) {
  }
  waitpid(pid_, &status, 0);
  close(stdout_fd_);
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) Stop(SIGKILL);
}

long ServerProcess::ResidentKiB() const {
  std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      long kib = 0;
      in >> kib;
      return kib;
    }
    in.ignore(1 << 12, '\n');
  }
  return -1;
}

nlohmann::json HttpResult::json() const {
  auto out = nlohmann::json::parse(body, nullptr, false);
  return out.is_discarded() ? nlohmann::json() : out;
}

HttpResult Http(unsigned short port, const std::string& method, const std::string& target,
                const std::string& body,
                const std::vector<std::pair<std::string, std::string>>& headers) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  bhttp::request<bhttp::string_body> req{bhttp::string_to_verb(method), target, 11};
  req.set(bhttp::field::host, "127.0.0.1");
  for (const auto& [name, value] : headers) req.set(name, value);
  req.body() = body;
  req.prepare_payload();
  bhttp::write(stream, req);
  beast::flat_buffer buffer;
  bhttp::response_parser<bhttp::string_body> parser;
  parser.body_limit(std::uint64_t{1} << 32);
  parser.skip(method == "HEAD");  // a HEAD answer has a Content-Length but no body
  bhttp::read(stream, buffer, parser);
  const auto& res = parser.get();
  HttpResult out;
  out.status = static_cast<int>(res.result_int());
  for (const auto& field : res) {
    std::string name(field.name_string());
    for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    out.headers[name] = std::string(field.value());
  }
  out.body = res.body();
  beast::error_code ec;
  stream.socket().shutdown(tcp::socket::shutdown_both, ec);
  return out;
}

RawResult RawExchange(unsigned short port, const std::string& bytes,
                      std::chrono::milliseconds wait) {
  net::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  net::write(socket, net::buffer(bytes));
  RawResult out;
  std::array<char, 4096> chunk;
  const auto deadline = std::chrono::steady_clock::now() + wait;
  std::function<void()> read_more = [&] {
    socket.async_read_some(net::buffer(chunk), [&](beast::error_code ec, std::size_t n) {
      out.received.append(chunk.data(), n);
      if (ec) {
        out.closed = true;
        return;
      }
      read_more();
    });
  };
  read_more();
  ioc.run_until(deadline);
  return out;
}

struct WsClient::Impl {
  net::io_context ioc;
  websocket::stream<beast::tcp_stream> ws{ioc};
  beast::flat_buffer buffer;
  bool reading = false;  // an async_read is pending
  bool have = false;     // a message arrived and was not returned yet
  bool closed = false;
  bool binary = false;  // the message that arrived was binary
  std::string message;
};

WsClient::WsClient(unsigned short port, const std::string& target, int receive_buffer)
    : impl_(std::make_unique<Impl>()) {
  auto& socket = beast::get_lowest_layer(impl_->ws).socket();
  socket.open(tcp::v4());
  if (receive_buffer > 0) socket.set_option(net::socket_base::receive_buffer_size(receive_buffer));
  socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  impl_->ws.handshake("127.0.0.1:" + std::to_string(port), target);
}

WsClient::~WsClient() {
  beast::error_code ec;
  beast::get_lowest_layer(impl_->ws).socket().close(ec);
}

std::optional<nlohmann::json> WsClient::Read(std::chrono::milliseconds timeout) {
  Impl& s = *impl_;
  if (!s.have && !s.reading && !s.closed) {
    s.reading = true;
    s.ws.async_read(s.buffer, [&s](beast::error_code ec, std::size_t) {
      s.reading = false;
      if (ec) {
        s.closed = true;
        return;
      }
      s.message = beast::buffers_to_string(s.buffer.data());
      s.buffer.consume(s.buffer.size());
      s.binary = s.ws.got_binary();
      s.have = true;
    });
  }
  if (!s.have && s.reading) {
    s.ioc.restart();
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!s.have && s.reading && s.ioc.run_one_until(deadline) > 0) {
    }
  }
  if (!s.have) return std::nullopt;
  s.have = false;
  if (s.binary) {
    last_binary_ = s.message;
    return nlohmann::json{{"type", "binary"}, {"bytes", s.message.size()}};
  }
  return nlohmann::json::parse(s.message);
}

std::optional<std::pair<int, std::string>> WsClient::CloseReason() const {
  if (!impl_->closed) return std::nullopt;
  const websocket::close_reason& reason = impl_->ws.reason();
  return std::pair<int, std::string>(reason.code, std::string(reason.reason.c_str()));
}

void WsClient::Send(const std::string& text) {
  Impl& s = *impl_;
  bool sent = false;
  s.ws.async_write(net::buffer(text), [&sent](beast::error_code, std::size_t) { sent = true; });
  s.ioc.restart();
  while (!sent && s.ioc.run_one_for(std::chrono::seconds(5)) > 0) {
  }
}

bool WsClient::open() const { return !impl_->closed && impl_->ws.is_open(); }

int WsHandshakeStatus(unsigned short port, const std::string& target) {
  // The upgrade request by hand: a refused one is an ordinary HTTP answer.
  return Http(port, "GET", target, "",
              {{"Connection", "Upgrade"},
               {"Upgrade", "websocket"},
               {"Sec-WebSocket-Version", "13"},
               {"Sec-WebSocket-Key", "dGhlIHNhbXBsZSBub25jZQ=="}})
      .status;
}

}  // namespace guk::apitest
