#pragma once

// What the API tests talk with: the real `guk serve` as a subprocess on an ephemeral port and
// a fresh database, and Beast's HTTP and WebSocket clients behind plain functions (Beast is
// compiled once, in api_client.cc).

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace guk::apitest {

// `guk serve --port 0 --db DB --web WEB ARGS…`; the port is read from the line it prints.
class ServerProcess {
 public:
  ServerProcess(const std::filesystem::path& db, const std::filesystem::path& web,
                const std::vector<std::string>& args = {});
  ~ServerProcess();
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  unsigned short port() const { return port_; }
  pid_t pid() const { return pid_; }
  const std::string& banner() const { return banner_; }  // what it printed up to the URL
  // Sends the signal and waits; returns the exit status (or 128 + signal).
  int Stop(int signal_number);
  // The server's resident memory (VmRSS of /proc/PID/status) in KiB.
  long ResidentKiB() const;

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  unsigned short port_ = 0;
  std::string banner_;
};

struct HttpResult {
  int status = 0;
  std::map<std::string, std::string> headers;  // lower-case names
  std::string body;
  nlohmann::json json() const;  // the body parsed (null when it is not JSON)
};

HttpResult Http(unsigned short port, const std::string& method, const std::string& target,
                const std::string& body = "",
                const std::vector<std::pair<std::string, std::string>>& headers = {});
inline HttpResult Get(unsigned short port, const std::string& target) {
  return Http(port, "GET", target);
}
inline HttpResult Post(unsigned short port, const std::string& target, const std::string& body) {
  return Http(port, "POST", target, body, {{"Content-Type", "application/json"}});
}

// Writes raw bytes, then reads until the server closes or `wait` passes. closed tells which.
struct RawResult {
  std::string received;
  bool closed = false;
};
RawResult RawExchange(unsigned short port, const std::string& bytes,
                      std::chrono::milliseconds wait);

// One WebSocket connection (Beast's client). receive_buffer > 0 sets SO_RCVBUF, so that a
// client that never reads fills its window quickly.
class WsClient {
 public:
  WsClient(unsigned short port, const std::string& target, int receive_buffer = 0);
  ~WsClient();
  // The next message, or nullopt when none came within the timeout (the read stays pending
  // and the next call continues it) or the connection is closed.
  // A binary message comes as {"type": "binary", "bytes": N}, its bytes in last_binary().
  std::optional<nlohmann::json> Read(std::chrono::milliseconds timeout);
  const std::string& last_binary() const { return last_binary_; }
  void Send(const std::string& text);
  bool open() const;
  // Once closed: the close frame's code and reason the server sent (code 0 without one).
  std::optional<std::pair<int, std::string>> CloseReason() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string last_binary_;
};

// The HTTP status a refused WebSocket handshake gets (only for refusals: a 101 would hang).
int WsHandshakeStatus(unsigned short port, const std::string& target);

}  // namespace guk::apitest
