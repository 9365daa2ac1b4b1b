// A LAN of network namespaces made by the caller itself (needs root): one switch namespace with a
// bridge, and hosts on it, each a namespace with a veth on the bridge and an address of
// net.0/24. Traffic stays inside these namespaces. Teardown kills every process left in them (a
// child that ignored SIGTERM outlives its parent) and deletes them. The network tests and
// naostack-chaos (a robot and the laptop on two hosts, the link between them dropped) use it.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace naostack::netns {

// The iproute2 `ip` binary, "" when there is none.
std::string ip_tool();
// Runs a shell command quietly; its exit status.
int sh(const std::string& cmd);

class Lan {
public:
  struct Host {
    std::string ns, dev, ip;
  };

  // Namespaces are named after the pid: concurrent tests do not meet.
  Lan();
  ~Lan();
  Lan(const Lan&) = delete;
  Lan& operator=(const Lan&) = delete;

  // "" when namespaces can be made here, else why not (a test skips with it).
  const std::string& unavailable() const { return unavailable_; }
  // A host on the LAN: namespace, veth, address net + "." + (hosts so far + 1); IPv6 off, so the
  // kernel sends nothing of its own (neighbour discovery) and a host's transmit counter counts
  // only what its processes sent. Empty ns on failure (see error()).
  const Host& add_host(const std::string& letter);
  const std::string& error() const { return error_; }
  // "a.b.c.255" of the LAN.
  std::string broadcast() const { return net_ + ".255"; }
  const std::string& net() const { return net_; }
  // argv run inside `h`'s namespace (ip netns exec).
  std::vector<std::string> in(const Host& h, std::vector<std::string> argv) const;
  // Packets `h`'s veth has sent (ip -s link), -1 when unknown.
  int64_t tx_packets(const Host& h) const;
  // Brings `h`'s link down or up (a dropped Wi-Fi link).
  bool set_link(const Host& h, bool up) const;
  // Moves the calling thread into `h`'s namespace: sockets it opens from then on, and threads it
  // starts, are on that host. False with the reason in `error`.
  static bool enter(const Host& h, std::string& error);

private:
  std::string ip_, tag_, sw_, net_, unavailable_, error_;
  std::vector<std::string> made_;
  std::deque<Host> hosts_;  // add_host's references stay valid
  Host failed_;
};

}  // namespace naostack::netns
