#pragma once
// A tiny blocking HTTP/1.0 server on the loopback interface (127.0.0.1 only), enough to open a viewer
// page from a browser on the same machine. GET / (or /index.html) returns the page, anything else 404.
#include <cstddef>
#include <string>

namespace rpk::viz {

class LoopbackHttpServer {
 public:
  /// Binds 127.0.0.1:port (0 = any free port). Throws Error when the port cannot be bound.
  explicit LoopbackHttpServer(int port);
  ~LoopbackHttpServer();
  LoopbackHttpServer(const LoopbackHttpServer&) = delete;
  LoopbackHttpServer& operator=(const LoopbackHttpServer&) = delete;

  /// The bound port.
  int port() const { return port_; }
  /// Serves `html` until `max_requests` requests were answered (0 = forever). Blocking.
  /// Returns the number of requests answered.
  std::size_t serve(const std::string& html, std::size_t max_requests = 0);

 private:
  int fd_ = -1;
  int port_ = 0;
};

}  // namespace rpk::viz
