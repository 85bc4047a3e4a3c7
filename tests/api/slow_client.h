#pragma once

// A plain socket with a small receive buffer that sends one GET and then reads only when told
// to: a client on a slow link, one that never reads the body, or a download held half-way. The
// server stops sending once the socket buffers are full.

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstddef>
#include <string>

namespace guk::apitest {

class SlowClient {
 public:
  // `headers`: more header lines, each ending in \r\n ("Connection: close\r\n").
  SlowClient(unsigned short port, const std::string& target, const std::string& headers = "") {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    const int small = 4096;
    setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(port);
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
    const std::string request =
        "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + headers + "\r\n";
    if (connected_) connected_ = send(fd_, request.data(), request.size(), MSG_NOSIGNAL) > 0;
  }
  ~SlowClient() {
    if (fd_ >= 0) close(fd_);
  }
  SlowClient(const SlowClient&) = delete;
  SlowClient& operator=(const SlowClient&) = delete;
  bool connected() const { return connected_; }
  // Reads what has arrived, up to `most` bytes, without waiting.
  std::size_t ReadSome(std::size_t most) {
    std::string buffer(most, '\0');
    const ssize_t n = recv(fd_, buffer.data(), most, MSG_DONTWAIT);
    if (n > 0) received_ += buffer.substr(0, static_cast<std::size_t>(n));
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  }
  // Blocks until the answer's status line has come, reading nothing past it; returns it.
  std::string StatusLine() {
    char c = 0;
    while (received_.find("\r\n") == std::string::npos && recv(fd_, &c, 1, 0) == 1) {
      received_ += c;
    }
    return received_.substr(0, received_.find("\r\n") + 2);
  }
  // Reads until `bytes` have come in all (or the server closed).
  void ReadAtLeast(std::size_t bytes) {
    char buffer[4096];
    while (received_.size() < bytes) {
      const ssize_t n = recv(fd_, buffer, sizeof buffer, 0);
      if (n <= 0) return;
      received_.append(buffer, static_cast<std::size_t>(n));
    }
  }
  void ReadToEnd() { ReadAtLeast(std::string::npos); }
  const std::string& received() const { return received_; }

 private:
  int fd_ = -1;
  bool connected_ = false;
  std::string received_;
};

}  // namespace guk::apitest
