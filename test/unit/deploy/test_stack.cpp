// Stack files: what the launcher reads, and the errors that name file, entry and key.
#include <gtest/gtest.h>

#include "deploy/stack.hpp"

using namespace naostack::deploy;

namespace {
std::string error_of(const std::string& yaml)
{
  try {
    parse_stack(yaml, "test.yaml");
  } catch (const StackError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Stack, ParsesProcessesWithDefaultsAndOverrides)
{
  const auto s = parse_stack(R"(
stack: t
robot: r1
domain: 7
restart: {initial_backoff_s: 0.2, max_restarts: 3}
processes:
  - nodes: [a, b]
    cpus: [1, 2]
    nice: 5
    overlays: ["robots/${robot}"]
  - name: sim
    exec: naostack-sim
    args: [--scenario, x]
    services: [sim]
    optional: true
    restart: {max_restarts: 9}
  - exec: /bin/true
    ready: started
    restart: false
)",
                             "test.yaml");
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.robot, "r1");
  EXPECT_EQ(s.domain, 7);
  ASSERT_EQ(s.processes.size(), 3u);
  const auto& a = s.processes[0];
  EXPECT_EQ(a.name, "a,b");
  EXPECT_EQ(a.nodes, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(a.services, a.nodes);
  EXPECT_EQ(a.ready, ReadyKind::status);
  EXPECT_EQ(a.cpus, (std::vector<int>{1, 2}));
  EXPECT_EQ(a.nice, 5);
  EXPECT_DOUBLE_EQ(a.restart.initial_backoff_s, 0.2);
  EXPECT_EQ(a.restart.max_restarts, 3);
  const auto& sim = s.processes[1];
  EXPECT_EQ(sim.exec, "naostack-sim");
  EXPECT_EQ(sim.ready, ReadyKind::status);
  EXPECT_TRUE(sim.optional);
  EXPECT_EQ(sim.restart.max_restarts, 9);
  EXPECT_DOUBLE_EQ(sim.restart.initial_backoff_s, 0.2);  // stack default kept
  const auto& t = s.processes[2];
  EXPECT_EQ(t.name, "true");
  EXPECT_EQ(t.ready, ReadyKind::started);
  EXPECT_FALSE(t.restart.enabled);
}

TEST(Stack, NodeListMayBeCommaSeparated)
{
  const auto s = parse_stack("stack: t\nprocesses:\n  - nodes: a,b\n", "x");
  EXPECT_EQ(s.processes[0].nodes, (std::vector<std::string>{"a", "b"}));
}

TEST(Stack, ErrorsNameTheEntryAndTheKey)
{
  EXPECT_NE(error_of("stack: t\nprocesses:\n  - nodes: [a]\n    nise: 3\n").find("processes[0] (a): key 'nise'"),
            std::string::npos);
  EXPECT_NE(error_of("stack: t\nprocesses:\n  - nodes: [a]\n    nice: high\n").find("key 'nice': expected an integer"),
            std::string::npos);
  EXPECT_NE(error_of("stack: t\nprocesses:\n  - nodes: [a]\n    exec: x\n").find("exactly one of"), std::string::npos);
  EXPECT_NE(error_of("stack: t\nprocesses:\n  - nodes: [a]\n  - nodes: [a]\n").find("used twice"), std::string::npos);
  EXPECT_NE(error_of("stack: t\nprocesses:\n  - exec: x\n    ready: status\n").find("'services'"), std::string::npos);
  EXPECT_NE(error_of("stack: t\nprocesses:\n  - exec: x\n    ready: topic\n").find("ready_topic"), std::string::npos);
  EXPECT_NE(error_of("stack: t\nprocesses: []\n").find("non-empty"), std::string::npos);
  EXPECT_NE(error_of("stack: t\nprofile: wifi\nprocesses:\n  - exec: x\n").find("loopback or robot"),
            std::string::npos);
  EXPECT_NE(error_of("stack: [\n").find("YAML error"), std::string::npos);
  EXPECT_NE(error_of("stack: t\nprocesses:\n  - nodes: [a]\n    realtime_priority: 120\n").find("0..99"),
            std::string::npos);
  EXPECT_EQ(error_of("stack: t\nprocesses:\n  - nodes: [a]\n").size(), 0u);
}

TEST(Stack, StopSignalsAreHeldForNodeProcessesAndForExecutablesThatSaySo)
{
  const auto s = parse_stack(
      "stack: t\nprocesses:\n  - nodes: [a]\n  - exec: /bin/sleep\n"
      "  - exec: naostack-sim\n    hold_stop_signals: true\n",
      "t.yaml");
  ASSERT_EQ(s.processes.size(), 3u);
  EXPECT_TRUE(s.processes[0].hold_stop_signals);   // naostack-node collects them
  EXPECT_FALSE(s.processes[1].hold_stop_signals);  // a program that may not: it must see SIGTERM
  EXPECT_TRUE(s.processes[2].hold_stop_signals);
  EXPECT_NE(error_of("stack: t\nprocesses:\n  - nodes: [a]\n    hold_stop_signals: false\n")
                .find("processes[0] (a): key 'hold_stop_signals': naostack-node always collects"),
            std::string::npos)
      << error_of("stack: t\nprocesses:\n  - nodes: [a]\n    hold_stop_signals: false\n");
}

TEST(Stack, SubstitutesRobotAndConfig)
{
  EXPECT_EQ(substitute("robots/${robot}/x", "nao3", "/c"), "robots/nao3/x");
  EXPECT_EQ(substitute("${config}/../identity", "nao3", "/c"), "/c/../identity");
}

TEST(Stack, ShippedStacksLoad)
{
  const char* dir = std::getenv("NAOSTACK_CONFIG_DIR");
  ASSERT_NE(dir, nullptr);
  for (const char* f : {"stacks/sim.yaml", "stacks/robot.yaml"}) {
    const auto s = load_stack(std::filesystem::path(dir) / f);
    EXPECT_FALSE(s.processes.empty()) << f;
  }
}
