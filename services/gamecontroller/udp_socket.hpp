// A small IPv4 UDP socket for the GameController bridge (POSIX, no DDS): bind, receive with a
// timeout, send to an address. Errors are std::runtime_error naming the address and errno text.
#pragma once

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace naostack::gamecontroller {

struct Endpoint {
  uint32_t address = 0;  // network byte order
  uint16_t port = 0;     // host byte order
  std::string str() const;
};

// "a.b.c.d" -> Endpoint; throws std::runtime_error naming `what` for a bad address.
Endpoint make_endpoint(const std::string& address, uint16_t port, const std::string& what);

class UdpSocket {
public:
  UdpSocket();
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  // Binds (SO_REUSEADDR, SO_BROADCAST); port 0 picks a free port (tests).
  void bind(const Endpoint& local);
  uint16_t local_port() const;
  // Waits up to timeout_ms; returns the datagram size (0 on timeout, -2 for an empty datagram),
  // -1 on error. Datagrams
  // larger than `capacity` are truncated and reported with their real size.
  long receive(uint8_t* buffer, size_t capacity, Endpoint& from, int timeout_ms);
  bool send_to(const Endpoint& to, const uint8_t* data, size_t size);
  int fd() const { return fd_; }

private:
  int fd_ = -1;
};

}  // namespace naostack::gamecontroller
