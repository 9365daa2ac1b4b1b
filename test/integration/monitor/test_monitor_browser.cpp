// Browser test (issue 8 acceptance): headless Debian Chromium, driven over the DevTools protocol
// by browser_check.mjs, loads naostack-monitor's page with two simulated robots, sees both rows,
// sees one go offline when its stack is stopped, survives many reloads, shows a robot's restarts
// and not-ready processes in the live view, and saves a screenshot of the live view. Skips (saying
// why) only when chromium or node >= 20.10 is not installed.
#include <gtest/gtest.h>

#include <cstdio>
#include <utility>

#include <httplib.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "test/support/process.hpp"

using naostack::test::Process;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

std::string find_program(const char* env, std::initializer_list<const char*> paths)
{
  if (const char* e = std::getenv(env); e && *e && fs::exists(e)) return e;
  for (const char* p : paths) {
    if (fs::exists(p)) return p;
  }
  return "";
}

// node's version as (major, minor); (0, 0) when it cannot be run.
std::pair<int, int> node_version(const std::string& node)
{
  FILE* p = popen((node + " --version 2>/dev/null").c_str(), "r");
  if (!p) return {0, 0};
  int major = 0, minor = 0;
  if (std::fscanf(p, "v%d.%d", &major, &minor) != 2) major = minor = 0;
  pclose(p);
  return {major, minor};
}

}  // namespace

TEST(MonitorBrowser, ShowsTwoRobotsSeesOneGoOfflineSurvivesReloadsAndSavesTheLiveView)
{
  const std::string chromium = find_program("CHROMIUM", {"/usr/bin/chromium", "/usr/bin/chromium-browser"});
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (apt-get install chromium): browser test skipped";
  const std::string node = find_program("NODE", {"/usr/bin/node", "/usr/local/bin/node"});
  if (node.empty()) GTEST_SKIP() << "node is not installed: browser test skipped";
  // The check script speaks Chromium's DevTools protocol over node's WebSocket, which needs
  // --experimental-websocket (node >= 20.10; Debian 12's own nodejs is 18).
  if (const auto [major, minor] = node_version(node); major < 20 || (major == 20 && minor < 10)) {
    GTEST_SKIP() << node << " is version " << major << "." << minor
                 << ", the browser check needs node >= 20.10 (WebSocket): browser test skipped";
  }

  const int port = naostack::test::free_port();
  const naostack::test::TempDir dir("naostack-browser");
  const fs::path shots = NAOSTACK_SCREENSHOT_DIR;
  fs::create_directories(shots);

  Process monitor({naostack::test::bin("naostack-monitor"), "--port", std::to_string(port), "--protocol",
                   (dir / "protocol.csv").string()});
  // alpha's perception reached the launcher's restart limit: the live view must say so.
  Process alpha({naostack::test::bin("naostack-sim-robots"), "--robot", "alpha", "--player", "1", "--perception",
                 "--game", "--restarts", "4", "--restarts-window", "2", "--not-ready", "perception:failed"});
  Process bravo({naostack::test::bin("naostack-sim-robots"), "--robot", "bravo", "--player", "2", "--battery", "0.12",
                 "--falls-every", "3"});
  ASSERT_EQ(alpha.next_line_starting("ready", 20000ms), "ready");
  ASSERT_EQ(bravo.next_line_starting("ready", 20000ms), "ready");

  Process check({node, "--experimental-websocket", "--no-warnings", NAOSTACK_BROWSER_CHECK, chromium,
                 "http://127.0.0.1:" + std::to_string(port) + "/", shots.string(), "alpha", "bravo"},
                {}, {.feed_stdin = true});
  const std::string rows = check.next_line_starting("ROWS ", 60000ms);
  ASSERT_FALSE(rows.empty()) << "the page never showed both robots";
  EXPECT_NE(rows.find("[\"alpha\",\"online\"]"), std::string::npos) << rows;
  EXPECT_NE(rows.find("[\"bravo\",\"online\"]"), std::string::npos) << rows;
  ASSERT_EQ(check.next_line_starting("READY", 10000ms), "READY");

  bravo.stop();  // bravo's stack is stopped
  check.write_line("stopped");
  const std::string off = check.next_line_starting("OFFLINE ", 15000ms);
  ASSERT_FALSE(off.empty()) << "bravo's row never turned offline";
  const double seconds = std::stod(off.substr(8));
  EXPECT_LE(seconds, 3.0) << "offline after " << seconds << " s";

  EXPECT_EQ(check.next_line_starting("RELOADS ", 60000ms), "RELOADS 25");
  const std::string procs = check.next_line_starting("PROCESSES ", 30000ms);
  EXPECT_EQ(procs, "PROCESSES [\"restarts: 4 since launch, 2 in the last 60 s\",[[\"perception\",\"failed\"]]]");
  const std::string shot = check.next_line_starting("SCREENSHOT ", 30000ms);
  ASSERT_FALSE(shot.empty()) << "no live view screenshot";
  EXPECT_EQ(check.next_line_starting("ERRORS ", 5000ms), "ERRORS 0");
  EXPECT_EQ(check.next_line_starting("DONE", 10000ms), "DONE");
  EXPECT_EQ(check.wait(20s), 0) << check.err();

  for (const char* f : {"monitor.png", "monitor_live.png"}) {
    std::ifstream png(shots / f, std::ios::binary);
    char magic[8] = {};
    png.read(magic, 8);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << f;
    EXPECT_GT(fs::file_size(shots / f), 10000u) << f;
  }
  EXPECT_TRUE(monitor.running()) << "the monitor died";
}
