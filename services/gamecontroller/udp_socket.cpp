#include "services/gamecontroller/udp_socket.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace naostack::gamecontroller {

std::string Endpoint::str() const
{
  char buf[INET_ADDRSTRLEN] = {};
  in_addr a{};
  a.s_addr = address;
  inet_ntop(AF_INET, &a, buf, sizeof buf);
  return std::string(buf) + ":" + std::to_string(port);
}

Endpoint make_endpoint(const std::string& address, uint16_t port, const std::string& what)
{
  Endpoint e;
  in_addr a{};
  if (inet_pton(AF_INET, address.c_str(), &a) != 1) {
    throw std::runtime_error(what + ": '" + address + "' is not an IPv4 address");
  }
  e.address = a.s_addr;
  e.port = port;
  return e;
}

UdpSocket::UdpSocket()
{
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("UDP socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  ::setsockopt(fd_, SOL_SOCKET, SO_BROADCAST, &one, sizeof one);
}

UdpSocket::~UdpSocket()
{
  if (fd_ >= 0) ::close(fd_);
}

void UdpSocket::bind(const Endpoint& local)
{
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = local.address;
  sa.sin_port = htons(local.port);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0) {
    throw std::runtime_error("UDP bind " + local.str() + ": " + std::strerror(errno));
  }
}

uint16_t UdpSocket::local_port() const
{
  sockaddr_in sa{};
  socklen_t len = sizeof sa;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&sa), &len) != 0) return 0;
  return ntohs(sa.sin_port);
}

long UdpSocket::receive(uint8_t* buffer, size_t capacity, Endpoint& from, int timeout_ms)
{
  pollfd p{fd_, POLLIN, 0};
  const int n = ::poll(&p, 1, timeout_ms);
  if (n == 0) return 0;
  if (n < 0) return errno == EINTR ? 0 : -1;
  sockaddr_in sa{};
  socklen_t len = sizeof sa;
  // MSG_TRUNC: the real size of an oversized datagram, so it is rejected as too long.
  const ssize_t r = ::recvfrom(fd_, buffer, capacity, MSG_TRUNC, reinterpret_cast<sockaddr*>(&sa), &len);
  if (r < 0) return errno == EINTR || errno == EAGAIN ? 0 : -1;
  from.address = sa.sin_addr.s_addr;
  from.port = ntohs(sa.sin_port);
  // A zero-length datagram is still a datagram (a short one): report it as such.
  return r == 0 ? -2 : static_cast<long>(r);
}

bool UdpSocket::send_to(const Endpoint& to, const uint8_t* data, size_t size)
{
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = to.address;
  sa.sin_port = htons(to.port);
  return ::sendto(fd_, data, size, 0, reinterpret_cast<sockaddr*>(&sa), sizeof sa) == static_cast<ssize_t>(size);
}

}  // namespace naostack::gamecontroller
