// Every topic type of the table, both ways between Fast DDS (naostack processes) and Cyclone DDS
// (naostack-cyclone-peer), with the QoS profile of each topic on both sides, checked field by
// field against the shared pattern. Assertions are on received samples, never on "matched".
#include <gtest/gtest.h>

#include <regex>

#include "services/runtime/topics.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;
using test::Process;

namespace {

std::map<std::string, std::string> env(int offset)
{
  return test::dds_env(offset, "interop");
}

// {"nao/sensors":{"received":3,"matched":3},...} from the Cyclone peer,
// {"nao/sensors":{"received":3,"matched":3,"mismatch":0},...} from topic_check.
std::map<std::string, std::pair<long, long>> counts(const std::string& json)
{
  std::map<std::string, std::pair<long, long>> out;
  static const std::regex re("\"([^\"]+)\":\\{\"received\":(\\d+),\"matched\":(\\d+)");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), re); it != std::sregex_iterator(); ++it) {
    out[(*it)[1]] = {std::stol((*it)[2]), std::stol((*it)[3])};
  }
  return out;
}

void expect_every_topic(const std::map<std::string, std::pair<long, long>>& c, long min, const std::string& context)
{
  EXPECT_EQ(c.size(), std::size(topics::table)) << context;
  for (const auto& t : topics::table) {
    auto it = c.find(t.name);
    ASSERT_NE(it, c.end()) << t.name << " missing\n" << context;
    EXPECT_GE(it->second.second, min) << t.name << " (" << t.type << ", profile " << t.profile
                                      << "): " << it->second.first << " received, " << it->second.second << " intact\n"
                                      << context;
  }
}

}  // namespace

TEST(Interop, CycloneReaderReceivesEveryTopicFromFastDdsIntact)
{
  const auto e = env(0);
  Process pub({test::bin("naostack-topic"), "pub", "all", "--seed", "5", "--rate", "20"}, e);
  Process peer({test::bin("naostack-cyclone-peer"), "read", "--topics", "all", "--seed", "5", "--min", "3", "--timeout",
                "60"},
               e);
  EXPECT_EQ(peer.wait(90s), 0) << peer.err();
  expect_every_topic(counts(peer.out()), 3, peer.out() + peer.err());
}

TEST(Interop, FastDdsReaderReceivesEveryTopicFromCycloneIntact)
{
  const auto e = env(1);
  test::TempDir dir;
  dir.write("overlay/topic_check.yaml", "seed: 6\nreport_file: " + (dir / "report.json").string() + "\n");
  Process check({test::bin("naostack-node"), "--no-status", "--overlay", (dir / "overlay").string(), "topic_check"}, e);
  Process peer({test::bin("naostack-cyclone-peer"), "write", "--topics", "all", "--seed", "6", "--rate", "20",
                "--duration", "80"},
               e);
  std::map<std::string, std::pair<long, long>> c;
  test::wait_until(
      [&] {
        c = counts(test::read_file(dir / "report.json"));
        if (c.size() != std::size(topics::table)) return false;
        for (const auto& [t, rc] : c) {
          if (rc.second < 3) return false;
        }
        return true;
      },
      80s);
  expect_every_topic(c, 3, check.err() + peer.err());
}
