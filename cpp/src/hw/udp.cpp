#include "seaic/hw/udp.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace seaic::hw {

std::string Endpoint::to_string() const {
  return std::to_string(address >> 24) + "." + std::to_string((address >> 16) & 0xFF) + "." +
         std::to_string((address >> 8) & 0xFF) + "." + std::to_string(address & 0xFF) + ":" + std::to_string(port);
}

Endpoint parse_endpoint(const std::string& text) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw std::invalid_argument("'" + text + "': expected HOST:PORT (e.g. 127.0.0.1:49938)");
  const std::string host = text.substr(0, colon) == "localhost" ? "127.0.0.1" : text.substr(0, colon);
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) != 1)
    throw std::invalid_argument("'" + text + "': the host is not an IPv4 address");
  std::size_t used = 0;
  unsigned long port = 0;
  try {
    port = std::stoul(text.substr(colon + 1), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() - colon - 1 || port == 0 || port > 65535)
    throw std::invalid_argument("'" + text + "': the port must be a number in 1..65535");
  return {ntohl(a.s_addr), static_cast<std::uint16_t>(port)};
}

UdpSocket::UdpSocket(std::uint16_t port, std::uint32_t address) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "socket(AF_INET, SOCK_DGRAM)");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(address);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::system_error(e, std::generic_category(), "bind to UDP port " + std::to_string(port));
  }
  socklen_t length = sizeof a;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &length) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw std::system_error(e, std::generic_category(), "getsockname");
  }
  port_ = ntohs(a.sin_port);
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept : fd_(other.fd_), port_(other.port_) {
  other.fd_ = -1;
}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    port_ = other.port_;
    other.fd_ = -1;
  }
  return *this;
}

Received UdpSocket::receive(std::uint8_t* buffer, std::size_t capacity, double timeout) noexcept {
  using clock = std::chrono::steady_clock;
  Received r;
  const auto deadline = clock::now() + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(
                                           std::isfinite(timeout) && timeout > 0 ? timeout : 0.0));
  pollfd p{fd_, POLLIN, 0};
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - clock::now()).count();
    const int ms = left <= 0 ? 0 : static_cast<int>((left + 999) / 1000);
    const int n = ::poll(&p, 1, ms);
    if (n > 0) break;
    if (n == 0) return r;  // timeout
    if (errno != EINTR) return {ReceiveStatus::error, 0, {}, errno};
  }
  sockaddr_in from{};
  socklen_t length = sizeof from;
  const ssize_t n =
      ::recvfrom(fd_, buffer, capacity, MSG_TRUNC | MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &length);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return r;
    return {ReceiveStatus::error, 0, {}, errno};
  }
  r.status = ReceiveStatus::datagram;
  r.size = static_cast<std::size_t>(n);
  r.from = {ntohl(from.sin_addr.s_addr), ntohs(from.sin_port)};
  return r;
}

bool UdpSocket::send(const std::uint8_t* bytes, std::size_t size, const Endpoint& to) noexcept {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(to.port);
  a.sin_addr.s_addr = htonl(to.address);
  const ssize_t n = ::sendto(fd_, bytes, size, 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  return n == static_cast<ssize_t>(size);
}

}  // namespace seaic::hw
