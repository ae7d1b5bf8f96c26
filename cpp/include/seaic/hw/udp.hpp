// seaic: a UDP socket for a robot link (IPv4, POSIX): bind, wait for a datagram with a timeout, answer it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace seaic::hw {

/// An IPv4 address and port, both in host byte order.
struct Endpoint {
  std::uint32_t address = 0;  ///< e.g. 0x7F000001 for 127.0.0.1
  std::uint16_t port = 0;
  bool operator==(const Endpoint& o) const noexcept { return address == o.address && port == o.port; }
  bool operator!=(const Endpoint& o) const noexcept { return !(*this == o); }
  /// "a.b.c.d:port". @throws std::bad_alloc only.
  std::string to_string() const;
};

/// "a.b.c.d:port" (numeric IPv4; "localhost" is 127.0.0.1). @throws std::invalid_argument naming the text.
Endpoint parse_endpoint(const std::string& text);

/// What receive() found.
enum class ReceiveStatus : std::uint8_t {
  datagram,  ///< one datagram: Received::size bytes (more than the buffer held if it was truncated)
  timeout,   ///< none within the timeout
  error,     ///< the socket failed (Received::error_number says why)
};
struct Received {
  ReceiveStatus status = ReceiveStatus::timeout;
  std::size_t size = 0;  ///< the datagram's full size, bytes (> capacity: truncated, the buffer holds its start)
  Endpoint from;
  int error_number = 0;
};

/// One bound IPv4 UDP socket. receive() and send() are noexcept and allocate nothing (a real-time loop's calls);
/// construction throws. Not copyable; movable.
class UdpSocket {
 public:
  /// Binds to `port` (0: one the system picks, see port()) on `address` (0: every interface).
  /// @throws std::system_error naming the call that failed and the port.
  explicit UdpSocket(std::uint16_t port, std::uint32_t address = 0);
  ~UdpSocket();
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  /// The bound port (the system's choice when constructed with 0).
  std::uint16_t port() const noexcept { return port_; }
  /// Waits up to `timeout` s (≥ 0; 0: only what is queued) for one datagram, copied into `buffer` (at most
  /// `capacity` bytes). An interrupted wait (EINTR) is resumed with the time left.
  Received receive(std::uint8_t* buffer, std::size_t capacity, double timeout) noexcept;
  /// Sends `size` bytes to `to`. @return true if the whole datagram was handed to the system.
  bool send(const std::uint8_t* bytes, std::size_t size, const Endpoint& to) noexcept;

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace seaic::hw
