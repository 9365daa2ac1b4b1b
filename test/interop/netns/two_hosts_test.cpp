// Two hosts on one machine: a "robot" and a "laptop" network namespace joined by a veth pair,
// made and removed by the test itself (UDP only between them; no SHM across hosts).
// Shows that the participant profiles, not luck, decide what crosses the network:
//  - robot services on the `loopback` profile (SHM + 127.0.0.1) are invisible to the laptop,
//  - team-facing nodes on the `robot` profile (UDP to the configured peers) reach it,
//  - the health profile's flow controller caps the bandwidth,
//  - the same with a Fast DDS discovery server instead of initial peers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <regex>

#include <fastdds/dds/topic/TopicDataType.hpp>

#include "nao_reflect.hpp"
#include "test/support/netns.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;
using test::ip_tool;
using test::Process;
using test::sh;

namespace {

// Two namespaces, robot 10.213.<n>.1 and laptop 10.213.<n>.2, joined by veth.
class TwoHosts : public ::testing::Test {
protected:
  void SetUp() override
  {
    ip_ = ip_tool();
    if (ip_.empty()) GTEST_SKIP() << "no ip tool (iproute2): cannot make network namespaces here";
    const int n = static_cast<int>(getpid() % 200) + 1;
    tag_ = std::to_string(getpid());
    robot_ns_ = "naor" + tag_;
    laptop_ns_ = "naol" + tag_;
    robot_ip_ = "10.213." + std::to_string(n) + ".1";
    laptop_ip_ = "10.213." + std::to_string(n) + ".2";
    if (sh(ip_ + " netns add " + robot_ns_) != 0) {
      GTEST_SKIP() << "cannot create network namespaces here (needs root / CAP_SYS_ADMIN)";
    }
    made_ = true;
    ASSERT_EQ(sh(ip_ + " netns add " + laptop_ns_), 0);
    const std::string vr = "vr" + tag_, vl = "vl" + tag_;
    ASSERT_EQ(sh(ip_ + " link add " + vr + " type veth peer name " + vl), 0);
    ASSERT_EQ(sh(ip_ + " link set " + vr + " netns " + robot_ns_), 0);
    ASSERT_EQ(sh(ip_ + " link set " + vl + " netns " + laptop_ns_), 0);
    for (const auto& [ns, dev, addr] : {std::tuple{robot_ns_, vr, robot_ip_}, std::tuple{laptop_ns_, vl, laptop_ip_}}) {
      ASSERT_EQ(sh(ip_ + " -n " + ns + " addr add " + addr + "/24 dev " + dev), 0);
      ASSERT_EQ(sh(ip_ + " -n " + ns + " link set " + dev + " up"), 0);
      ASSERT_EQ(sh(ip_ + " -n " + ns + " link set lo up"), 0);
    }
  }
  void TearDown() override
  {
    if (!made_) return;
    sh(ip_ + " netns del " + robot_ns_);
    sh(ip_ + " netns del " + laptop_ns_);
  }
  std::vector<std::string> in(const std::string& ns, std::vector<std::string> argv)
  {
    std::vector<std::string> out{ip_, "netns", "exec", ns};
    out.insert(out.end(), argv.begin(), argv.end());
    return out;
  }
  std::map<std::string, std::string> env(const std::string& robot, const std::string& peer, int domain_offset)
  {
    const char* d = std::getenv("NAOSTACK_DOMAIN");
    std::map<std::string, std::string> e{{"NAOSTACK_DOMAIN", std::to_string((d ? std::atoi(d) : 190) + domain_offset)},
                                         {"NAOSTACK_ROBOT", robot}};
    if (!peer.empty()) e["NAOSTACK_PEERS"] = peer;
    return e;
  }

  std::string ip_, tag_, robot_ns_, laptop_ns_, robot_ip_, laptop_ip_;
  bool made_ = false;
};

double last_rate(const std::string& hz_output)
{
  double rate = -1;
  static const std::regex re("\"rate_hz\":([0-9.eE+-]+)");
  for (auto it = std::sregex_iterator(hz_output.begin(), hz_output.end(), re); it != std::sregex_iterator(); ++it) {
    rate = std::stod((*it)[1]);
  }
  return rate;
}

}  // namespace

TEST_F(TwoHosts, LaptopSeesTeamTopicsButNeverTheRobotsRealtimeTopics)
{
  const auto robot_env = env("nao1", laptop_ip_, 0);
  const auto laptop_env = env("laptop", robot_ip_, 0);
  const auto topic = test::bin("naostack-topic");
  // On the robot: a realtime publisher on the robot-local profile, team topics on the robot profile.
  Process sensors(in(robot_ns_, {topic, "pub", "nao/sensors", "--rate", "50"}), robot_env);
  Process health(in(robot_ns_, {topic, "pub", "team/health", "--rate", "5", "--profile", "robot"}), robot_env);
  Process thumbs(in(robot_ns_, {topic, "pub", "nao/thumbnail", "--rate", "5", "--profile", "robot"}), robot_env);
  // The robot's own local subscriber gets the realtime topic (it exists and flows on the robot).
  Process local(in(robot_ns_, {topic, "echo", "nao/sensors", "--count", "3", "--timeout", "20"}), robot_env);
  EXPECT_EQ(local.wait(25s), 0) << local.err();

  Process h(in(laptop_ns_,
               {topic, "echo", "team/health", "--all-robots", "--count", "3", "--timeout", "30", "--profile", "robot"}),
            laptop_env);
  Process t(in(laptop_ns_, {topic, "echo", "nao/thumbnail", "--all-robots", "--count", "2", "--timeout", "30",
                            "--profile", "robot"}),
            laptop_env);
  Process s(in(laptop_ns_, {topic, "echo", "nao/sensors", "--all-robots", "--timeout", "8", "--profile", "robot"}),
            laptop_env);
  EXPECT_EQ(h.wait(35s), 0) << "laptop got no team/health: " << h.err();
  EXPECT_NE(h.out().find("\"robot_name\""), std::string::npos);
  EXPECT_EQ(t.wait(35s), 0) << "laptop got no thumbnails: " << t.err();
  EXPECT_EQ(s.wait(15s), 1) << "a realtime topic crossed to the laptop:\n" << s.out().substr(0, 500);
  EXPECT_TRUE(s.out().empty());
}

TEST_F(TwoHosts, MonitorOnTheLaptopSeesTheRobotsHealthAndThumbnails)
{
  const auto robot_env = env("nao4", laptop_ip_, 3);
  const auto laptop_env = env("laptop", robot_ip_, 3);
  // The robot: the simulated cameras on the robot-local profile; the real health node and the
  // logger (whose thumbnails go to the laptop) on the team-facing profile.
  test::TempDir dir;
  dir.write("overlay/logger.yaml", "directory: " + (dir / "logs").string() + "\nbuffer_mb: 32\n");
  std::filesystem::create_directories(dir / "logs");
  Process sim(in(robot_ns_, {test::bin("naostack-sim"), "--no-lola", "--robot", "nao4"}), robot_env);
  Process logger(in(robot_ns_, {test::bin("naostack-node"), "--profile", "robot", "--overlay",
                                (dir / "overlay").string(), "logger"}),
                 robot_env);
  Process health(in(robot_ns_, {test::bin("naostack-node"), "--profile", "robot", "health"}), robot_env);
  // The laptop: the monitor, its page on the laptop's own 127.0.0.1.
  Process monitor(in(laptop_ns_, {test::bin("naostack-monitor"), "--profile", "robot", "--peer", robot_ip_, "--robot",
                                  "nao4", "--port", "18088"}),
                  laptop_env);
  std::string state;
  const bool seen = test::wait_until(
      [&] {
        Process get(in(laptop_ns_, {"/usr/bin/python3", "-c",
                                    "import urllib.request;print(urllib.request.urlopen("
                                    "'http://127.0.0.1:18088/api/state',timeout=2).read().decode())"}),
                    {});
        get.wait(5s);
        state = get.out();
        static const std::regex thumb("\"thumb_age_s\":[0-9]");
        return state.find("\"nao4\"") != std::string::npos && std::regex_search(state, thumb);
      },
      40s);
  EXPECT_TRUE(seen) << "monitor state: " << state.substr(0, 1500) << "\nmonitor: " << monitor.err().substr(0, 1000)
                    << "\nhealth: " << health.err().substr(0, 1000) << "\nlogger: " << logger.err().substr(0, 1000);
}

TEST_F(TwoHosts, HealthProfileFlowControllerCapsTheBandwidth)
{
  const auto robot_env = env("nao2", laptop_ip_, 1);
  const auto laptop_env = env("laptop", robot_ip_, 1);
  const auto topic = test::bin("naostack-topic");
  // The serialized size of the pattern sample the publisher sends.
  nao::RobotHealth sample;
  nao::reflect::fill_pattern(sample, 1);
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(nao::reflect::find_type("nao::RobotHealth")->make_type());
  const double bytes = type->getSerializedSizeProvider(&sample)();
  // Offered: 400 samples/s, far above the cap of config/qos/flow_controllers.yaml (50 kB/s).
  Process pub(in(robot_ns_, {topic, "pub", "team/health", "--rate", "400", "--profile", "robot"}), robot_env);
  Process hz(in(laptop_ns_,
                {topic, "hz", "team/health", "--all-robots", "--window", "3", "--timeout", "16", "--profile", "robot"}),
             laptop_env);
  EXPECT_EQ(hz.wait(25s), 0) << hz.err();
  const double rate = last_rate(hz.out());
  ASSERT_GT(rate, 0) << "nothing arrived: " << hz.out() << hz.err();
  const double bytes_per_s = rate * bytes;
  std::cout << "team/health over the veth: " << rate << " samples/s x " << bytes << " B = " << bytes_per_s
            << " B/s (cap 50000 B/s, offered 400 samples/s)" << std::endl;
  EXPECT_LE(bytes_per_s, 50000 * 1.3) << rate << " samples/s of " << bytes << " bytes";
  EXPECT_LT(rate, 400 * 0.5) << "the flow controller did not limit the writer";
}

TEST_F(TwoHosts, DiscoveryServerInPlaceOfInitialPeers)
{
  if (access("/usr/bin/fastdds", X_OK) != 0) GTEST_SKIP() << "fastdds (fastdds-tools) not installed";
  const std::string server = laptop_ip_ + ":11811";
  auto robot_env = env("nao3", "", 2);
  auto laptop_env = env("laptop", "", 2);
  robot_env["NAOSTACK_DISCOVERY_SERVER"] = server;
  laptop_env["NAOSTACK_DISCOVERY_SERVER"] = server;
  Process ds(in(laptop_ns_, {"/usr/bin/fastdds", "discovery", "-i", "0", "-l", laptop_ip_, "-p", "11811"}), {});
  const auto topic = test::bin("naostack-topic");
  Process health(in(robot_ns_, {topic, "pub", "team/health", "--rate", "5", "--profile", "robot"}), robot_env);
  Process h(in(laptop_ns_,
               {topic, "echo", "team/health", "--all-robots", "--count", "3", "--timeout", "30", "--profile", "robot"}),
            laptop_env);
  EXPECT_EQ(h.wait(35s), 0) << "no team/health through the discovery server: " << h.err() << ds.out() << ds.err();
}
