// Every stack file of config/stacks against the topic table (issue 23): no process on a network
// participant profile reads an actuator topic (the topic table's `control` topics:
// nao/joint_command, nao/leds). Not from a list of who reads what: each naostack-node process of
// each stack is started for real with the profile its stack gives it, and the readers it creates
// are taken from DDS discovery by a probe participant.
#include <gtest/gtest.h>

#include <map>
#include <mutex>
#include <set>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "deploy/stack.hpp"
#include "services/runtime/participant.hpp"
#include "services/runtime/topics.hpp"
#include "test/support/process.hpp"

namespace fs = std::filesystem;
namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using naostack::test::Process;
using namespace std::chrono_literals;

namespace {

// Participant names ("<node>@<robot>") by GUID prefix, and the topics each participant reads.
class Discovered : public fdds::DomainParticipantListener {
public:
  void on_participant_discovery(fdds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) override
  {
    std::lock_guard lock(mu_);
    names_[info.info.m_guid.guidPrefix] = info.info.m_participantName.to_string();
  }
  void on_subscriber_discovery(fdds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override
  {
    if (info.status != rtps::ReaderDiscoveryInfo::DISCOVERED_READER) return;
    std::lock_guard lock(mu_);
    readers_[info.info.guid().guidPrefix].insert(info.info.topicName().to_string());
  }
  // Topics read by the participant whose name ends in "@<robot>".
  std::set<std::string> reads_of(const std::string& robot)
  {
    std::lock_guard lock(mu_);
    std::set<std::string> out;
    for (const auto& [prefix, topics] : readers_) {
      const auto n = names_.find(prefix);
      if (n == names_.end()) continue;
      const std::string suffix = "@" + robot;
      if (n->second.size() >= suffix.size() &&
          n->second.compare(n->second.size() - suffix.size(), suffix.size(), suffix) == 0) {
        out.insert(topics.begin(), topics.end());
      }
    }
    return out;
  }

private:
  std::mutex mu_;
  std::map<rtps::GuidPrefix_t, std::string> names_;
  std::map<rtps::GuidPrefix_t, std::set<std::string>> readers_;
};

std::set<std::string> actuator_topics()
{
  std::set<std::string> out;
  for (const auto& t : naostack::topics::table) {
    if (std::string(t.profile) == "control") out.insert(t.name);
  }
  return out;
}

}  // namespace

TEST(StackProfiles, TheTopicTablesActuatorTopicsAreTheCommandTopics)
{
  // What the check below guards: if the table grows another control topic, it is guarded too.
  const auto a = actuator_topics();
  EXPECT_TRUE(a.count(naostack::topics::joint_command.name));
  EXPECT_TRUE(a.count(naostack::topics::leds.name));
}

TEST(StackProfiles, NoProcessOnANetworkProfileReadsAnActuatorTopic)
{
  const fs::path config = std::getenv("NAOSTACK_CONFIG_DIR");
  const naostack::test::TempDir tmp("naostack-stack-profiles");
  // Test overlays (keys the base files have): a small logger buffer in a temporary folder, the
  // paced fake camera driver; everything else as the stack file says.
  tmp.write("overlay/logger.yaml", "directory: " + (tmp / "logs").string() + "\nbuffer_mb: 8\n");
  tmp.write("overlay/camera.yaml", "driver: fake\n");
  tmp.write("overlay/hal_nao.yaml",
            "socket_path: " + (tmp / "no-lola").string() + "\nrealtime_priority: 0\nlock_memory: false\n");
  fs::create_directories(tmp / "logs");

  naostack::runtime::ParticipantOptions po;
  po.domain = naostack::test::domain();
  po.name = "stack-profiles-probe";
  po.robot = "probe";
  Discovered discovered;
  naostack::runtime::Participant probe(po);
  probe.dds()->set_listener(&discovered, fdds::StatusMask::none());

  const auto actuators = actuator_topics();
  size_t stacks = 0, checked = 0;
  bool hal_seen_reading_commands = false;
  for (const auto& e : fs::directory_iterator(config / "stacks")) {
    if (e.path().extension() != ".yaml") continue;
    const auto stack = naostack::deploy::load_stack(e.path());
    ++stacks;
    struct Started {
      std::string robot, profile, what;
      std::unique_ptr<Process> proc;
    };
    std::vector<Started> started;
    for (size_t i = 0; i < stack.processes.size(); ++i) {
      const auto& p = stack.processes[i];
      if (p.nodes.empty()) continue;  // executables take no profile from the stack (the parser refuses one)
      std::string joined;
      for (const auto& n : p.nodes) joined += (joined.empty() ? "" : ",") + n;
      Started s;
      // One partition per process: its participant's name ends in it.
      s.robot = stack.name + "p" + std::to_string(i);
      s.profile = naostack::deploy::process_profile(p, stack.profile);
      s.what = e.path().filename().string() + ": process '" + p.name + "' (" + joined + ", profile " + s.profile + ")";
      // On loopback whatever the stack says: the profile's name is what is checked, and this test
      // sends nothing off the machine (DESIGN.md §7).
      std::vector<std::string> argv{naostack::test::bin("naostack-node"),
                                    "--robot",
                                    s.robot,
                                    "--domain",
                                    std::to_string(po.domain),
                                    "--profile",
                                    "loopback"};
      // The stack's overlays as the launcher applies them (those that exist here), then the test's.
      for (const auto& o : p.overlays) {
        fs::path dir = naostack::deploy::substitute(o, s.robot, config.string());
        if (dir.is_relative()) dir = config / dir;
        if (fs::is_directory(dir)) argv.insert(argv.end(), {"--overlay", dir.string()});
      }
      argv.insert(argv.end(), {"--overlay", (tmp / "overlay").string(), joined});
      s.proc = std::make_unique<Process>(argv, std::map<std::string, std::string>{});
      started.push_back(std::move(s));
    }
    // Every process has created its readers once the probe has seen some of each (a node makes
    // all of them in its constructor) and nothing new came for 3 s: discovery of one process's
    // readers takes a while, and a check that stops early passes what it has not seen.
    std::map<std::string, std::set<std::string>> reads;
    auto last_change = std::chrono::steady_clock::now();
    const bool all_seen = naostack::test::wait_until(
        [&] {
          bool all = true;
          for (const auto& s : started) {
            auto r = discovered.reads_of(s.robot);
            all = all && !r.empty();
            if (r != reads[s.robot]) last_change = std::chrono::steady_clock::now();
            reads[s.robot] = std::move(r);
          }
          return all && std::chrono::steady_clock::now() - last_change > 3s;
        },
        40s);
    for (const auto& s : started) {
      EXPECT_TRUE(all_seen && !reads[s.robot].empty()) << s.what << ": no reader seen\n" << s.proc->err();
      std::string list;
      for (const auto& t : reads[s.robot]) list += " " + t;
      std::cout << s.what << " reads:" << list << "\n";
      for (const auto& t : reads[s.robot]) {
        if (!actuators.count(t)) continue;
        EXPECT_FALSE(naostack::deploy::network_profile(s.profile))
            << s.what << " reads the actuator topic " << t << " on a network profile";
        if (s.what.find("(hal_nao,") != std::string::npos && t == naostack::topics::joint_command.name) {
          hal_seen_reading_commands = true;
        }
      }
      ++checked;
    }
  }
  EXPECT_GE(stacks, 2u);
  EXPECT_GE(checked, 10u);
  // The check sees actuator readers at all: hal_nao reads nao/joint_command (robot-local).
  EXPECT_TRUE(hal_seen_reading_commands);
}

TEST(StackProfiles, TheRobotStackPutsOnlyTeamFacingProcessesOnTheNetwork)
{
  const fs::path config = std::getenv("NAOSTACK_CONFIG_DIR");
  const auto stack = naostack::deploy::load_stack(config / "stacks" / "robot.yaml");
  std::map<std::string, std::string> profile;
  for (const auto& p : stack.processes) profile[p.name] = naostack::deploy::process_profile(p, stack.profile);
  EXPECT_EQ(stack.profile, "loopback") << "the launcher and any new process are robot-local by default";
  EXPECT_EQ(profile["hal_nao"], "loopback");
  EXPECT_EQ(profile["camera"], "loopback");
  EXPECT_EQ(profile["obstacle_model"], "loopback") << "it reads nao/joint_command";
  for (const char* team : {"health", "logger", "perception", "us_obstacles"}) {
    EXPECT_EQ(profile[team], "robot") << team << " is shown by the laptop's monitor";
  }
}

TEST(StackProfiles, AProcessProfileIsValidatedAndOnlyForNodeProcesses)
{
  const std::string head = "stack: t\nprocesses:\n";
  EXPECT_THROW(naostack::deploy::parse_stack(head + "  - {nodes: [health], profile: wifi}\n", "t.yaml"),
               naostack::deploy::StackError);
  EXPECT_THROW(naostack::deploy::parse_stack(head + "  - {exec: naostack-sim, profile: robot, ready: started}\n",
                                             "t.yaml"),
               naostack::deploy::StackError);
  const auto s =
      naostack::deploy::parse_stack(head + "  - {nodes: [health], profile: robot}\n  - {nodes: [hal_nao]}\n", "t.yaml");
  EXPECT_EQ(naostack::deploy::process_profile(s.processes[0], s.profile), "robot");
  EXPECT_EQ(naostack::deploy::process_profile(s.processes[1], s.profile), "loopback");
}
