// The gamecontroller node on real UDP (127.0.0.1) and real DDS: packets built byte by byte to
// the published layout arrive as game/state (latched: a late subscriber gets the last one),
// penalties are counted per player, wrong packets are rejected and counted, and return packets
// ("RGrt" v4, 32 bytes) come back to the sender's address on the return port.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>

#include "services/gamecontroller/node.hpp"
#include "services/identity/node.hpp"
#include "services/runtime/host.hpp"

namespace fs = std::filesystem;
namespace rt = naostack::runtime;
using naostack::gamecontroller::GameControllerNode;

namespace {

std::vector<uint8_t> packet(uint8_t version, uint8_t packet_number, uint8_t pushing_player, uint8_t team_a = 5)
{
  const size_t ri = version == 20 ? 3 : 2;
  std::vector<uint8_t> b = {'R', 'G', 'm', 'e', version, packet_number, 5, 0, 0, 0, 3 /* playing */, 0, 1, team_a};
  b.push_back(0x2C);  // secsRemaining 300
  b.push_back(0x01);
  b.push_back(0);
  b.push_back(0);
  for (int t = 0; t < 2; ++t) {
    b.insert(b.end(),
             {static_cast<uint8_t>(t == 0 ? team_a : 9), 0, 1, 1, static_cast<uint8_t>(t), 0, 0, 0, 0xB0, 0x04});
    for (int i = 0; i < 20; ++i) {
      b.push_back(t == 0 && i + 1 == pushing_player ? 2 : 0);
      b.push_back(t == 0 && i + 1 == pushing_player ? 45 : 0);
      if (ri == 3) b.push_back(0);
    }
  }
  return b;
}

// True for a port that a DDS participant of some domain may send to (RTPS: 7400 + 250 x domain +
// 0/1 multicast, + 10 + 2 x participant id unicast): the kernel's ephemeral ports (32768-60999)
// are among them for domains 101-214, and the tests' own participants (and a stale one of an
// earlier test) send their announcements to those ports on 127.0.0.1. A fake GameController or
// a node bound there gets RTPS datagrams (CI once saw a 256-byte one instead of a return packet).
bool rtps_port(uint16_t port)
{
  return port >= 7400 && (port - 7400) % 250 < 200;
}

// A UDP socket on 127.0.0.1, on a kernel-chosen port that no DDS participant sends to; `port`
// is that port.
int bind_outside_rtps_ports(uint16_t& port)
{
  for (int tries = 0; tries < 1000; ++tries) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t l = sizeof a;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &l) == 0 && !rtps_port(ntohs(a.sin_port))) {
      port = ntohs(a.sin_port);
      return fd;
    }
    ::close(fd);
  }
  throw std::runtime_error("no UDP port outside the RTPS ports on 127.0.0.1");
}

// A port for the node to bind itself: free a moment ago, not an RTPS port.
uint16_t free_port_outside_rtps_ports()
{
  uint16_t port = 0;
  ::close(bind_outside_rtps_ports(port));
  return port;
}

class Udp {
public:
  Udp()
  {
    fd_ = bind_outside_rtps_ports(port_);
    timeval tv{0, 100000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~Udp() { ::close(fd_); }
  uint16_t port() const { return port_; }
  void send(uint16_t port, const std::vector<uint8_t>& b)
  {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(port);
    ::sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
  }
  std::vector<uint8_t> receive(double timeout_s)
  {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    uint8_t buf[256];
    while (std::chrono::steady_clock::now() < end) {
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n > 0) return {buf, buf + n};
    }
    return {};
  }

private:
  int fd_ = -1;
  uint16_t port_ = 0;
};

struct States {
  std::mutex mu;
  std::condition_variable cv;
  std::vector<nao::GameState> got;
  bool wait(size_t n, double timeout_s)
  {
    std::unique_lock l(mu);
    return cv.wait_for(l, std::chrono::duration<double>(timeout_s), [&] { return got.size() >= n; });
  }
};

struct Fixture {
  fs::path dir;
  Udp gc;  // plays the GameController: sends data, receives returns
  std::unique_ptr<rt::Host> host;
  explicit Fixture(int version)
  {
    char t[] = "/tmp/naostack-gc-XXXXXX";
    dir = ::mkdtemp(t);
    std::ofstream(dir / "gamecontroller.yaml")
        << "version: " << version << "\nport: " << free_port_outside_rtps_ports() << "\nlisten_address: \"127.0.0.1\"\n"
        << "return_port: " << gc.port() << "\nreturn_period_s: 0.5\n";
    // The numbers are the robot's identity (nao/identity from the identity node), not the bridge's.
    std::ofstream(dir / "identity.yaml") << "team_number: 5\nplayer_number: 3\n";
    rt::NodeRegistry reg;
    reg.add<naostack::identity::IdentityNode>("identity");
    reg.add<GameControllerNode>("gamecontroller");
    rt::HostOptions o;
    o.nodes = {"identity", "gamecontroller"};
    o.overlay_dirs = {dir};
    o.participant.robot = "gc" + std::to_string(::getpid());
    host = std::make_unique<rt::Host>(reg, o);
    // Packets are compared with the identity's team: wait until it is there.
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (node().team_number() == 0 && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  GameControllerNode& node() { return static_cast<GameControllerNode&>(host->node(1)); }
  ~Fixture()
  {
    host.reset();
    fs::remove_all(dir);
  }
  uint16_t port() { return node().port(); }
};

class Watcher {
public:
  Watcher(rt::Participant& p, States& s)
      : sub_(
            p, naostack::topics::game_state, "latched", counter_, mu_,
            [&s](const nao::GameState& g, const eprosima::fastdds::dds::SampleInfo&) {
              std::lock_guard l(s.mu);
              s.got.push_back(g);
              s.cv.notify_all();
            },
            "")
  {}

private:
  std::mutex mu_;
  rt::TopicCounter counter_;
  rt::Subscription<nao::GameState> sub_;
};

}  // namespace

TEST(GameControllerNode, PublishesAcceptedPacketsCountsPenaltiesAndRejects)
{
  Fixture f(18);
  States states;
  Watcher w(f.host->participant(), states);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  f.gc.send(f.port(), packet(18, 1, 0));
  ASSERT_TRUE(states.wait(1, 5));
  // Rejected: short, other version, other game, bad header. None is published.
  auto shortp = packet(18, 2, 0);
  shortp.resize(117);
  f.gc.send(f.port(), shortp);
  f.gc.send(f.port(), packet(20, 3, 0));
  f.gc.send(f.port(), packet(18, 4, 0, 44));
  auto bad = packet(18, 5, 0);
  bad[0] = 'X';
  f.gc.send(f.port(), bad);
  f.gc.send(f.port(), std::vector<uint8_t>(600, 0));
  // Player 2 pushing (counted once over two packets), then accepted again.
  f.gc.send(f.port(), packet(18, 6, 2));
  f.gc.send(f.port(), packet(18, 7, 2));
  ASSERT_TRUE(states.wait(3, 5));
  std::lock_guard l(states.mu);
  ASSERT_EQ(states.got.size(), 3u);
  const auto& s = states.got.back();
  EXPECT_EQ(s.version(), 18);
  EXPECT_EQ(s.packet_number(), 7);
  EXPECT_EQ(s.state(), 3);
  EXPECT_EQ(s.secs_remaining(), 300);
  EXPECT_EQ(s.teams()[0].team_number(), 5);
  EXPECT_EQ(s.teams()[0].message_budget(), 1200);
  EXPECT_EQ(s.teams()[0].players()[1].penalty(), 2);
  EXPECT_EQ(s.teams()[0].players()[1].secs_till_unpenalised(), 45);
  EXPECT_EQ(s.teams()[0].players()[1].penalty_count(), 1);
  EXPECT_EQ(s.teams()[0].players()[0].penalty_count(), 0);
  EXPECT_EQ(s.packets_accepted(), 3u);
  EXPECT_EQ(s.rejected_size(), 2u);  // 117 bytes and 600 bytes
  EXPECT_EQ(s.rejected_version(), 1u);
  EXPECT_EQ(s.rejected_team(), 1u);
  EXPECT_EQ(s.rejected_header(), 1u);
}

TEST(GameControllerNode, ReturnPacketsGoToTheGameControllerAt2Hz)
{
  Fixture f(18);
  f.gc.send(f.port(), packet(18, 1, 0));
  const auto first = f.gc.receive(2.0);
  ASSERT_EQ(first.size(), 32u);
  EXPECT_EQ(std::memcmp(first.data(), "RGrt", 4), 0);
  EXPECT_EQ(first[4], 4);  // version
  EXPECT_EQ(first[5], 3);  // player number from the identity
  EXPECT_EQ(first[6], 5);  // team number
  EXPECT_EQ(first[7], 0);  // not fallen
  const uint8_t minus_one[4] = {0x00, 0x00, 0x80, 0xBF};
  EXPECT_EQ(std::memcmp(first.data() + 20, minus_one, 4), 0);  // ballAge -1: never seen
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(f.gc.receive(2.0).size(), 32u);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(dt, 0.2);  // return_period_s 0.5, not a flood
}

TEST(GameControllerNode, ReturnsAndGameStateFollowTheIdentityAtRunTime)
{
  Fixture f(18);
  States states;
  Watcher w(f.host->participant(), states);
  f.gc.send(f.port(), packet(18, 1, 0));
  ASSERT_EQ(f.gc.receive(2.0).at(5), 3);
  // The laptop's `naostack replace`: player 7 for this robot, over DDS.
  rt::Participant laptop([] {
    rt::ParticipantOptions po;
    po.robot = "laptop";
    return po;
  }());
  rt::TopicCounter c;
  rt::Publication<nao::IdentityRequest> req(laptop, naostack::topics::identity_request, "", c);
  nao::IdentityRequest r;
  r.robot_name(f.host->participant().robot());
  r.team_number(5);
  r.player_number(7);
  r.request_id(1);
  r.requested_by("test");
  req.publish(r);
  bool seven = false;
  for (int i = 0; i < 20 && !seven; ++i) {
    const auto ret = f.gc.receive(1.0);
    seven = ret.size() == 32 && ret[5] == 7 && ret[6] == 5;
  }
  EXPECT_TRUE(seven) << "no return packet with player 7 after the request";
  f.gc.send(f.port(), packet(18, 2, 0));
  ASSERT_TRUE(states.wait(2, 5));
  std::lock_guard l(states.mu);
  EXPECT_EQ(states.got.back().return_player_number(), 7);
  EXPECT_EQ(states.got.back().return_team_number(), 5);
  // A request for another robot changes nothing here.
}

TEST(GameControllerNode, Version20WhenConfiguredAndLatchedForLateJoiners)
{
  Fixture f(20);
  f.gc.send(f.port(), packet(18, 1, 0));  // wrong version for this robot
  f.gc.send(f.port(), packet(20, 2, 4));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // Subscribed after the packet: transient local delivers the last state.
  States states;
  Watcher w(f.host->participant(), states);
  ASSERT_TRUE(states.wait(1, 5));
  std::lock_guard l(states.mu);
  const auto& s = states.got.back();
  EXPECT_EQ(s.version(), 20);
  EXPECT_EQ(s.packet_number(), 2);
  EXPECT_EQ(s.teams()[0].players()[3].penalty_count(), 1);
  EXPECT_EQ(s.rejected_version(), 1u);
}

TEST(GameControllerNode, BadConfigIsAParamErrorNamingTheKey)
{
  char t[] = "/tmp/naostack-gcbad-XXXXXX";
  const fs::path dir = ::mkdtemp(t);
  std::ofstream(dir / "gamecontroller.yaml") << "version: 19\nport: 0\n";
  rt::NodeRegistry reg;
  reg.add<GameControllerNode>("gamecontroller");
  rt::HostOptions o;
  o.nodes = {"gamecontroller"};
  o.overlay_dirs = {dir};
  try {
    rt::Host h(reg, o);
    FAIL() << "no error";
  } catch (const rt::ParamError& e) {
    EXPECT_EQ(e.key(), "version");
    EXPECT_NE(std::string(e.what()).find("not supported"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
