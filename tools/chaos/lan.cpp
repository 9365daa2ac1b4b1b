#include "tools/chaos/lan.hpp"

#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <cstring>

namespace naostack::netns {

std::string ip_tool()
{
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (access(p, X_OK) == 0) return p;
  }
  return "";
}

int sh(const std::string& cmd)
{
  return std::system((cmd + " >/dev/null 2>&1").c_str());
}

namespace {

std::string capture(const std::string& cmd)
{
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> f(::popen(cmd.c_str(), "r"), ::pclose);
  if (!f) return out;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), f.get())) > 0) out.append(buf.data(), n);
  return out;
}

}  // namespace

Lan::Lan()
{
  ip_ = ip_tool();
  if (ip_.empty()) {
    unavailable_ = "no ip tool (iproute2): cannot make network namespaces here";
    return;
  }
  tag_ = std::to_string(getpid());
  sw_ = "nsw" + tag_;
  if (sh(ip_ + " netns add " + sw_) != 0) {
    unavailable_ = "cannot create network namespaces here (needs root / CAP_SYS_ADMIN)";
    return;
  }
  made_.push_back(sw_);
  if (sh(ip_ + " -n " + sw_ + " link add br0 type bridge") != 0 || sh(ip_ + " -n " + sw_ + " link set br0 up") != 0)
    unavailable_ = "cannot make a bridge in a namespace";
  net_ = "10.215." + std::to_string(getpid() % 200 + 1);
}

Lan::~Lan()
{
  for (auto it = made_.rbegin(); it != made_.rend(); ++it) {
    // Not this process: a caller that moved into one of the namespaces (Lan::enter) is listed too.
    sh(ip_ + " netns pids " + *it + " | grep -vx " + std::to_string(getpid()) + " | xargs -r kill -9");
    sh(ip_ + " netns del " + *it);
  }
}

const Lan::Host& Lan::add_host(const std::string& letter)
{
  Host h;
  const std::string id = letter + tag_;
  h.ns = "ns" + id;
  h.dev = "e" + id;
  h.ip = net_ + "." + std::to_string(hosts_.size() + 1);
  const std::string peer = "p" + id;
  auto fail = [&](const std::string& what) -> const Host& {
    error_ = what;
    return failed_;
  };
  if (sh(ip_ + " netns add " + h.ns) != 0) return fail("netns add " + h.ns);
  made_.push_back(h.ns);
  sh(ip_ + " netns exec " + h.ns + " sysctl -qw net.ipv6.conf.all.disable_ipv6=1");
  sh(ip_ + " netns exec " + h.ns + " sysctl -qw net.ipv6.conf.default.disable_ipv6=1");
  if (sh(ip_ + " link add " + h.dev + " netns " + h.ns + " type veth peer name " + peer + " netns " + sw_) != 0)
    return fail("veth " + h.dev);
  if (sh(ip_ + " -n " + sw_ + " link set " + peer + " master br0 up") != 0) return fail("bridge port " + peer);
  sh(ip_ + " netns exec " + h.ns + " sysctl -qw net.ipv6.conf." + h.dev + ".disable_ipv6=1");
  if (sh(ip_ + " -n " + h.ns + " addr add " + h.ip + "/24 brd + dev " + h.dev) != 0) return fail("address " + h.ip);
  if (sh(ip_ + " -n " + h.ns + " link set " + h.dev + " up") != 0 || sh(ip_ + " -n " + h.ns + " link set lo up") != 0)
    return fail("link up " + h.dev);
  // A default route over the LAN: 255.255.255.255 then goes out of the veth too.
  sh(ip_ + " -n " + h.ns + " route add default dev " + h.dev);
  hosts_.push_back(h);
  return hosts_.back();
}

std::vector<std::string> Lan::in(const Host& h, std::vector<std::string> argv) const
{
  std::vector<std::string> out{ip_, "netns", "exec", h.ns};
  out.insert(out.end(), argv.begin(), argv.end());
  return out;
}

int64_t Lan::tx_packets(const Host& h) const
{
  const std::string text = capture(ip_ + " -n " + h.ns + " -s -o link show " + h.dev + " 2>/dev/null");
  // One line: "... TX: bytes packets errors ... \    <bytes> <packets> ..."
  const auto tx = text.find("TX:");
  if (tx == std::string::npos) return -1;
  std::istringstream in(text.substr(tx));
  std::string word;
  // Skip the header words up to the backslash that starts the values.
  while (in >> word && word != "\\") {
  }
  int64_t bytes = -1, packets = -1;
  in >> bytes >> packets;
  return packets;
}

bool Lan::set_link(const Host& h, bool up) const
{
  if (sh(ip_ + " -n " + h.ns + " link set " + h.dev + (up ? " up" : " down")) != 0) return false;
  // The kernel drops the routes of a link that goes down: the default route comes back with it.
  if (up) sh(ip_ + " -n " + h.ns + " route replace default dev " + h.dev);
  return true;
}

bool Lan::enter(const Host& h, std::string& error)
{
  const std::string path = "/run/netns/" + h.ns;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return error = path + ": " + std::strerror(errno), false;
  const bool ok = ::setns(fd, CLONE_NEWNET) == 0;
  if (!ok) error = "setns " + path + ": " + std::strerror(errno);
  ::close(fd);
  return ok;
}

}  // namespace naostack::netns
