// Loopback-only HTTP server for `rpk view --serve`: POSIX sockets, one request at a time, bound to
// 127.0.0.1 so the page is never exposed beyond this machine.
#include "rpk/viz/http_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "rpk/core/error.hpp"

namespace rpk::viz {
namespace {

void send_all(int fd, const std::string& data) {
  std::size_t sent = 0;
  while (sent < data.size()) {
    const ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) {
      if (n < 0 && errno == EINTR) continue;
      return;  // the client went away; nothing to do
    }
    sent += std::size_t(n);
  }
}

std::string response(int code, const char* reason, const char* type, const std::string& body) {
  return "HTTP/1.0 " + std::to_string(code) + " " + reason + "\r\nContent-Type: " + type +
         "\r\nContent-Length: " + std::to_string(body.size()) + "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n" + body;
}

}  // namespace

LoopbackHttpServer::LoopbackHttpServer(int port) {
  if (port < 0 || port > 65535) throw InvalidArgument("http server: port must be in [0, 65535], got " + std::to_string(port));
  fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd_ < 0) throw Error(std::string("http server: socket() failed: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(std::uint16_t(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd_, 8) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw Error("http server: cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + why);
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
}

LoopbackHttpServer::~LoopbackHttpServer() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t LoopbackHttpServer::serve(const std::string& html, std::size_t max_requests) {
  std::size_t answered = 0;
  while (max_requests == 0 || answered < max_requests) {
    const int client = ::accept(fd_, nullptr, nullptr);
    if (client < 0) {
      if (errno == EINTR) continue;
      throw Error(std::string("http server: accept() failed: ") + std::strerror(errno));
    }
    timeval timeout{5, 0};
    ::setsockopt(client, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    std::string request;
    char buf[4096];
    while (request.find("\r\n\r\n") == std::string::npos && request.size() < 65536) {
      const ssize_t n = ::recv(client, buf, sizeof buf, 0);
      if (n <= 0) break;
      request.append(buf, std::size_t(n));
    }
    const std::size_t sp1 = request.find(' '), sp2 = sp1 == std::string::npos ? sp1 : request.find(' ', sp1 + 1);
    const std::string method = sp1 == std::string::npos ? "" : request.substr(0, sp1);
    const std::string target = sp2 == std::string::npos ? "" : request.substr(sp1 + 1, sp2 - sp1 - 1);
    if (method != "GET" && method != "HEAD")
      send_all(client, response(405, "Method Not Allowed", "text/plain", "only GET\n"));
    else if (target == "/" || target == "/index.html" || target.rfind("/?", 0) == 0) {
      std::string r = response(200, "OK", "text/html; charset=utf-8", html);
      if (method == "HEAD") r.resize(r.size() - html.size());
      send_all(client, r);
    }
    else
      send_all(client, response(404, "Not Found", "text/plain", "not found\n"));
    ::close(client);
    ++answered;
  }
  return answered;
}

}  // namespace rpk::viz
