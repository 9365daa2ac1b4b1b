// The team_comm node over DDS and a real UDP socket (issue 18): it sends the robot's message on
// the team port within the planner, hears a teammate, and counts and drops every malformed, short,
// oversized, foreign-team and wrong-version datagram by reason on nao/team_messages, and keeps
// running.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "services/identity/node.hpp"
#include "services/runtime/host.hpp"
#include "services/team_comm/message.hpp"
#include "services/team_comm/node.hpp"

namespace fs = std::filesystem;
namespace rt = naostack::runtime;
namespace tc = naostack::team_comm;

namespace {

void send_to(uint16_t port, const std::vector<uint8_t>& bytes)
{
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  ::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
  ::close(fd);
}

std::vector<uint8_t> packed(uint8_t team, uint8_t player)
{
  tc::TeamMessage m;
  m.team = team;
  m.player = player;
  m.battery = 0.7f;
  m.hottest_joint_c = 48.f;
  std::array<uint8_t, tc::kMaxPayload> b{};
  const size_t n = tc::pack(m, b.data(), b.size());
  return {b.begin(), b.begin() + static_cast<long>(n)};
}

}  // namespace

TEST(TeamCommNode, SendsHearsATeammateAndCountsEveryBadDatagramByReason)
{
  char t[] = "/tmp/naostack-tc-XXXXXX";
  const fs::path dir = ::mkdtemp(t);
  const char* d = std::getenv("NAOSTACK_DOMAIN");
  const uint16_t port = static_cast<uint16_t>(23000 + (d ? std::atoi(d) : 0));
  std::ofstream(dir / "identity.yaml") << "team_number: 5\nplayer_number: 2\n";
  std::ofstream(dir / "team_comm.yaml") << "port: " << port << "\nbroadcast_address: \"127.255.255.255\"\n"
                                        << "status_period_s: 0.2\n";
  rt::NodeRegistry reg;
  reg.add<naostack::identity::IdentityNode>("identity");
  reg.add<tc::TeamCommNode>("team_comm");
  rt::HostOptions o;
  o.nodes = {"identity", "team_comm"};
  o.overlay_dirs = {dir};
  o.participant.robot = "tc" + std::to_string(::getpid());
  rt::Host host(reg, o);

  std::mutex mu;
  std::condition_variable cv;
  nao::TeamMessages last;
  bool have = false;
  rt::TopicCounter counter;
  std::mutex node_mu;
  rt::Subscription<nao::TeamMessages> sub(
      host.participant(), naostack::topics::team_messages, "", counter, node_mu,
      [&](const nao::TeamMessages& m, const eprosima::fastdds::dds::SampleInfo&) {
        std::lock_guard l(mu);
        last = m;
        have = true;
        cv.notify_all();
      },
      "");
  auto wait_for = [&](const std::function<bool(const nao::TeamMessages&)>& pred) {
    std::unique_lock l(mu);
    return cv.wait_for(l, std::chrono::seconds(10), [&] { return have && pred(last); });
  };
  // Listening on the team port once the identity (team 5) arrived.
  ASSERT_TRUE(wait_for([](const nao::TeamMessages& m) { return m.team_number() == 5 && m.player_number() == 2; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  send_to(port, {'N', 'S', 1});                    // short
  send_to(port, std::vector<uint8_t>(200, 0x4e));  // oversized (> 128 B)
  auto header = packed(5, 3);
  header[0] = 'X';
  send_to(port, header);  // not our magic
  auto version = packed(5, 3);
  version[2] = 7;
  send_to(port, version);       // another version
  send_to(port, packed(6, 3));  // another team's
  auto malformed = packed(5, 3);
  malformed[4] = 0;  // team 5, player 0 is nobody
  send_to(port, malformed);
  send_to(port, packed(5, 3));  // teammate 3

  ASSERT_TRUE(wait_for([](const nao::TeamMessages& m) {
    return m.rejected_short() >= 1 && m.rejected_oversized() >= 1 && m.rejected_header() >= 1 &&
           m.rejected_version() >= 1 && m.rejected_foreign_team() >= 1 && m.rejected_malformed() >= 1 &&
           !m.teammates().empty() && m.sent() > 0 && m.own_echoes() > 0;
  })) <<
      [&] {
        std::lock_guard l(mu);
        return "short " + std::to_string(last.rejected_short()) + ", oversized " +
               std::to_string(last.rejected_oversized()) + ", header " + std::to_string(last.rejected_header()) +
               ", version " + std::to_string(last.rejected_version()) + ", foreign " +
               std::to_string(last.rejected_foreign_team()) + ", malformed " +
               std::to_string(last.rejected_malformed()) + ", teammates " + std::to_string(last.teammates().size()) +
               ", sent " + std::to_string(last.sent()) + ", echoes " + std::to_string(last.own_echoes());
      }();
  std::lock_guard l(mu);
  EXPECT_EQ(last.rejected_short(), 1u);
  EXPECT_EQ(last.rejected_oversized(), 1u);
  EXPECT_EQ(last.rejected_header(), 1u);
  EXPECT_EQ(last.rejected_version(), 1u);
  EXPECT_EQ(last.rejected_foreign_team(), 1u);
  EXPECT_EQ(last.rejected_malformed(), 1u);
  ASSERT_EQ(last.teammates().size(), 1u);
  EXPECT_EQ(last.teammates()[0].player_number(), 3);
  EXPECT_EQ(last.teammates()[0].received(), 1u);
  EXPECT_NEAR(last.teammates()[0].battery_charge(), 0.7f, 0.01f);
  fs::remove_all(dir);
}
