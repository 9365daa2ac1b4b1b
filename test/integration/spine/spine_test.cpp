// The spine end to end over real Fast DDS on the loopback profile: every IDL type between two
// processes and composed in one, QoS mismatch reporting, the logging profile's universal reader,
// config errors at start-up, and the naostack-topic tool.
#include <gtest/gtest.h>

#include <algorithm>

#include <regex>

#include "services/runtime/any_endpoint.hpp"
#include "services/runtime/host.hpp"
#include "test/support/process.hpp"
#include "tools/topic/topic_nodes.hpp"

using namespace naostack;
using namespace std::chrono_literals;
using test::Process;
using test::TempDir;

namespace {

std::map<std::string, std::string> domain_env(int offset)
{
  return test::dds_env(offset, "spine");
}

// {"nao/sensors":{"received":3,"matched":3,"mismatch":0},...}
struct Counts {
  long received = 0, matched = 0, mismatch = 0;
};
std::map<std::string, Counts> parse_report(const std::string& json)
{
  std::map<std::string, Counts> out;
  static const std::regex re("\"([^\"]+)\":\\{\"received\":(\\d+),\"matched\":(\\d+),\"mismatch\":(\\d+)\\}");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), re); it != std::sregex_iterator(); ++it) {
    out[(*it)[1]] = {std::stol((*it)[2]), std::stol((*it)[3]), std::stol((*it)[4])};
  }
  return out;
}

bool all_topics_intact(const std::map<std::string, Counts>& r, long min_samples)
{
  if (r.size() != std::size(topics::table)) return false;
  for (const auto& [t, c] : r) {
    if (c.matched < min_samples || c.mismatch != 0) return false;
  }
  return true;
}

std::string describe(const std::map<std::string, Counts>& r)
{
  std::string s;
  for (const auto& [t, c] : r) {
    s += t + ": " + std::to_string(c.received) + " received, " + std::to_string(c.mismatch) + " mismatched\n";
  }
  return s;
}

}  // namespace

TEST(Spine, EveryTypeArrivesIntactBetweenTwoProcesses)
{
  TempDir dir;
  dir.write("overlay/topic_pub.yaml", "seed: 42\nrate_hz: 20\n");
  dir.write("overlay/topic_check.yaml", "seed: 42\nreport_file: " + (dir / "report.json").string() + "\n");
  const auto env = domain_env(0);
  const std::string overlay = (dir / "overlay").string();
  // --no-status: the pattern publisher owns nao/service_status in this test.
  Process check({test::bin("naostack-node"), "--no-status", "--overlay", overlay, "topic_check"}, env);
  Process pub({test::bin("naostack-node"), "--no-status", "--overlay", overlay, "topic_pub"}, env);
  std::map<std::string, Counts> report;
  const bool ok = test::wait_until(
      [&] {
        report = parse_report(test::read_file(dir / "report.json"));
        return all_topics_intact(report, 3);
      },
      30s);
  EXPECT_TRUE(ok) << describe(report) << "checker stderr:\n" << check.err() << "publisher stderr:\n" << pub.err();
  EXPECT_TRUE(pub.running());
  EXPECT_EQ(pub.stop(), 0);
  EXPECT_EQ(check.stop(), 0);
}

TEST(Spine, EveryTypeArrivesIntactWithBothNodesComposedInOneProcess)
{
  TempDir dir;
  dir.write("overlay/topic_pub.yaml", "seed: 9\nrate_hz: 20\n");
  dir.write("overlay/topic_check.yaml", "seed: 9\n");
  runtime::NodeRegistry registry;
  registry.add<topic_tool::TopicCheckNode>("topic_check");
  registry.add<topic_tool::TopicPubNode>("topic_pub");
  runtime::HostOptions opt;
  opt.participant.domain = test::domain(1);
  opt.participant.robot = "spine";
  opt.nodes = {"topic_check", "topic_pub"};
  opt.overlay_dirs = {dir / "overlay"};
  opt.publish_status = false;  // the pattern publisher owns nao/service_status here
  runtime::Host host(registry, opt);
  auto& check = dynamic_cast<topic_tool::TopicCheckNode&>(host.node(0));
  std::map<std::string, Counts> report;
  const bool ok = test::wait_until(
      [&] {
        report = parse_report(check.report_json());
        return all_topics_intact(report, 3);
      },
      30s);
  EXPECT_TRUE(ok) << describe(report);
}

TEST(Spine, ReliableReaderAgainstBestEffortWriterIsReportedAsQosMismatch)
{
  runtime::ParticipantOptions po;
  po.domain = test::domain(2);
  po.robot = "spine";
  runtime::Participant a(po), b(po);
  runtime::EventWriterListener wl(a.events(), "test/mismatch");
  runtime::EventReaderListener rl(b.events(), "test/mismatch");
  auto* w = a.create_writer("test/mismatch", "nao::Odometry", "realtime", &wl);
  auto* r = b.create_reader("test/mismatch", "nao::Odometry", "control", &rl);
  EXPECT_TRUE(
      test::wait_until([&] { return b.events().incompatible_qos > 0 && a.events().incompatible_qos > 0; }, 15s));
  bool named = false;
  for (const auto& m : b.events().snapshot()) named = named || m.find("RELIABILITY") != std::string::npos;
  EXPECT_TRUE(named) << "the report must name the policy";
  b.destroy(r);
  a.destroy(w);
}

TEST(Spine, LoggingReaderMatchesWritersOfEveryOtherProfile)
{
  runtime::ParticipantOptions po;
  po.domain = test::domain(3);
  po.robot = "spine";
  runtime::Participant writer_side(po), logger_side(po);
  for (const std::string profile : {"realtime", "sensors", "image", "control", "logging", "health", "latched"}) {
    const std::string topic = "test/profile_" + profile;
    const auto& type = *nao::reflect::find_type(profile == "image" ? "nao::CameraImage" : "nao::Odometry");
    std::atomic<int> got{0};
    runtime::AnySubscription sub(logger_side, topic, type, "logging",
                                 [&](const void*, const eprosima::fastdds::dds::SampleInfo&) { ++got; });
    runtime::AnyPublication pub(writer_side, topic, type, profile);
    std::unique_ptr<void, void (*)(void*)> sample(type.create(), type.destroy);
    type.fill(sample.get(), 3);
    const bool ok = test::wait_until(
        [&] {
          pub.publish(sample.get());
          return got > 0;
        },
        15s);
    EXPECT_TRUE(ok) << "a logging reader got nothing from a " << profile << " writer";
  }
  EXPECT_EQ(logger_side.events().incompatible_qos.load(), 0u);
  EXPECT_EQ(writer_side.events().incompatible_qos.load(), 0u);
}

TEST(Spine, ConfigWithWrongKeyOrTypeFailsStartUpNamingFileAndKey)
{
  TempDir dir;
  std::filesystem::create_directories(dir / "config");
  std::filesystem::create_directory_symlink(runtime::config_dir() / "qos", dir / "config" / "qos");
  const auto env = domain_env(4);
  struct Case {
    std::string yaml, expect;
  };
  const Case cases[] = {
      {"topics: [all]\nseed: 1\nrate_hz: fast\ncount: 0\n", "topic_pub.yaml: key 'rate_hz': expected a number"},
      {"topics: [all]\nseed: 1\nrate_hz: 10\ncount: 0\nrate_hzz: 3\n", "topic_pub.yaml: key 'rate_hzz': unknown key"},
      {"topics: [all]\nseed: 1\ncount: 0\n", "topic_pub.yaml: key 'rate_hz': missing"},
      {"topics: [nao/nonsense]\nseed: 1\nrate_hz: 10\ncount: 0\n", "unknown topic 'nao/nonsense'"},
  };
  for (const auto& c : cases) {
    dir.write("config/topic_pub.yaml", c.yaml);
    Process p({test::bin("naostack-node"), "--config-dir", (dir / "config").string(), "topic_pub"}, env);
    EXPECT_EQ(p.wait(20s), 1) << c.yaml;
    EXPECT_NE(p.err().find(c.expect), std::string::npos) << "stderr: " << p.err();
  }
  // An overlay may only change keys the base has.
  dir.write("overlay/topic_pub.yaml", "rate: 3\n");
  Process p({test::bin("naostack-node"), "--overlay", (dir / "overlay").string(), "topic_pub"}, env);
  EXPECT_EQ(p.wait(20s), 1);
  EXPECT_NE(p.err().find("overlay/topic_pub.yaml: key 'rate'"), std::string::npos) << p.err();
}

TEST(Spine, TopicToolEchoesSamplesAndMeasuresRate)
{
  const auto env = domain_env(5);
  Process help({test::bin("naostack-topic"), "--help"}, env);
  EXPECT_EQ(help.wait(10s), 0);
  EXPECT_NE(help.out().find("usage: naostack-topic"), std::string::npos);
  EXPECT_NE(help.out().find("echo TOPIC"), std::string::npos);

  Process pub({test::bin("naostack-topic"), "pub", "nao/sensors", "--rate", "20"}, env);
  Process echo({test::bin("naostack-topic"), "echo", "nao/sensors", "--count", "3", "--timeout", "20"}, env);
  EXPECT_EQ(echo.wait(25s), 0) << echo.err();
  const std::string out = echo.out();
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 3) << out;
  EXPECT_NE(out.find("\"position_rad\":["), std::string::npos);
  EXPECT_NE(out.find("\"battery_charge\":"), std::string::npos);

  Process hz({test::bin("naostack-topic"), "hz", "nao/sensors", "--timeout", "4"}, env);
  EXPECT_EQ(hz.wait(10s), 0);
  // One JSON line per 1 s window. The first windows may pass before the new reader has matched
  // the publisher (discovery on a loaded machine): the best window must show the 20 Hz.
  const std::string hz_out = hz.out();
  const std::regex rate_re("\"rate_hz\":([0-9.]+)");
  double best = -1;
  int windows = 0;
  for (auto it = std::sregex_iterator(hz_out.begin(), hz_out.end(), rate_re); it != std::sregex_iterator(); ++it) {
    best = std::max(best, std::stod((*it)[1]));
    ++windows;
  }
  ASSERT_GE(windows, 2) << hz_out;
  EXPECT_NEAR(best, 20.0, 5.0) << hz_out;

  Process bad({test::bin("naostack-topic"), "echo", "nao/nope"}, env);
  EXPECT_EQ(bad.wait(10s), 2);
  EXPECT_NE(bad.err().find("unknown topic 'nao/nope'"), std::string::npos);
}
