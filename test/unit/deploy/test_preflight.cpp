// Preflight decisions (plain C++): go/no-go per robot and the reason, from health reports,
// deploy manifests and the robots file. The DDS path is covered by the integration test.
#include <gtest/gtest.h>

#include <cmath>
#include <unistd.h>

#include <fstream>

#include "deploy/preflight.hpp"
#include "deploy/robots.hpp"

using namespace naostack::deploy;

namespace {

const char* kRobots = R"(
team_number: 5
domain: 3
network: {subnet: 10.0.5.0/24}
robots:
  - {name: a, address: 10.0.5.11, player: 1}
  - {name: b, address: 10.0.5.12, player: 2}
  - {name: c, address: 10.0.5.13, player: 3}
)";

HealthReport healthy(const std::string& name, int player)
{
  HealthReport h;
  h.robot_name = name;
  h.player = player;
  h.team = 5;
  h.battery_charge = 0.95f;
  h.joint_temperature_c.fill(35.f);
  h.software_version = "v1";
  h.config_hash = "cfg";
  return h;
}

Manifest manifest(const std::string& name, int player)
{
  Manifest m;
  m.robot = name;
  m.player = player;
  m.team = 5;
  m.domain = 3;
  m.version = "v1";
  m.config_hash = "c0ffee";
  m.calibration_hash = "cal-" + name;
  return m;
}

struct Fixture {
  RobotsFile rf = parse_robots(kRobots, "/cfg/robots.yaml");
  PreflightInput in;
  Fixture()
  {
    in.robots = &rf;
    in.domain = 3;
    in.played = {{"v1", "2026-01-01", "test game"}};
    int p = 1;
    for (const char* n : {"a", "b", "c"}) {
      in.health[n] = healthy(n, p);
      in.manifests[n] = manifest(n, p);
      in.local_calibration_hash[n] = std::string("cal-") + n;
      ++p;
    }
  }
  const Verdict& of(const std::vector<Verdict>& v, const std::string& n)
  {
    for (const auto& x : v)
      if (x.robot == n) return x;
    throw std::runtime_error("no verdict for " + n);
  }
  static bool has(const Verdict& v, const std::string& text)
  {
    for (const auto& r : v.reasons)
      if (r.find(text) != std::string::npos) return true;
    return false;
  }
};

}  // namespace

TEST(Preflight, AllGoWhenEverythingMatches)
{
  Fixture f;
  const auto v = evaluate(f.in);
  ASSERT_EQ(v.size(), 3u);
  for (const auto& x : v) EXPECT_TRUE(x.go) << x.robot << ": " << (x.reasons.empty() ? "" : x.reasons[0]);
  EXPECT_NE(format(v).find("3 of 3 robots go"), std::string::npos);
}

TEST(Preflight, OldBuildIsNoGo)
{
  Fixture f;
  f.in.health["b"].software_version = "v0";
  f.in.manifests["b"]->version = "v0";
  const auto v = evaluate(f.in);
  const auto& b = f.of(v, "b");
  EXPECT_FALSE(b.go);
  EXPECT_TRUE(Fixture::has(b, "build v0 differs from the team's v1")) << format(v);
  EXPECT_TRUE(Fixture::has(b, "never played"));
  EXPECT_TRUE(f.of(v, "a").go);
}

TEST(Preflight, BuildThatNeverPlayedIsNoGoForEveryone)
{
  Fixture f;
  f.in.played.clear();
  for (const auto& x : evaluate(f.in)) {
    EXPECT_FALSE(x.go);
    EXPECT_TRUE(Fixture::has(x, "build v1 never played a test game"));
  }
}

TEST(Preflight, LowBatteryIsNoGoWithTheValue)
{
  Fixture f;
  f.in.health["c"].battery_charge = 0.31f;
  const auto v = evaluate(f.in);
  EXPECT_FALSE(f.of(v, "c").go);
  EXPECT_TRUE(Fixture::has(f.of(v, "c"), "battery 31 % < 50 %")) << format(v);
  f.in.health["c"].battery_charge = NAN;
  EXPECT_TRUE(Fixture::has(f.of(evaluate(f.in), "c"), "battery charge unknown"));
}

TEST(Preflight, FieldColorNotConfidentIsNoGoWithTheConfidences)
{
  // Issue 17 / paper §5: a robot that cannot tell its field's colour is blind; caught before kick-off.
  Fixture f;
  f.in.health["b"].warning_names = {"field_color"};
  f.in.health["b"].field_color_confidence = {0.12f, NAN};
  const auto v = evaluate(f.in);
  EXPECT_FALSE(f.of(v, "b").go);
  EXPECT_TRUE(Fixture::has(f.of(v, "b"), "field-colour model not confident (upper 12 %, lower none)")) << format(v);
  EXPECT_TRUE(f.of(v, "a").go);
  f.in.health["b"].warning_names.clear();  // confident: no reason left
  EXPECT_TRUE(f.of(evaluate(f.in), "b").go);
}

TEST(Preflight, HotJointIsNoGoNamingTheJoint)
{
  Fixture f;
  f.in.health["a"].joint_temperature_c[10] = 71.5f;  // LKneePitch
  const auto v = evaluate(f.in);
  EXPECT_FALSE(f.of(v, "a").go);
  EXPECT_TRUE(Fixture::has(f.of(v, "a"), "LKneePitch 71.5 C > 60.0 C")) << format(v);
  EXPECT_EQ(f.of(v, "a").hottest_joint, "LKneePitch");
}

TEST(Preflight, SilentRobotIsNoGo)
{
  Fixture f;
  f.in.health.erase("b");
  const auto v = evaluate(f.in);
  EXPECT_TRUE(Fixture::has(f.of(v, "b"), "no team/health within 3 s"));
}

TEST(Preflight, WrongPlayerTeamOrDomainIsNoGo)
{
  Fixture f;
  f.in.health["a"].player = 4;
  f.in.health["b"].team = 6;
  f.in.manifests["c"]->domain = 0;
  const auto v = evaluate(f.in);
  EXPECT_TRUE(Fixture::has(f.of(v, "a"), "reports player 4, robots.yaml says 1"));
  EXPECT_TRUE(Fixture::has(f.of(v, "b"), "reports team 6"));
  EXPECT_TRUE(Fixture::has(f.of(v, "c"), "deployed for DDS domain 0"));
  f.in.domain = 0;
  EXPECT_TRUE(Fixture::has(evaluate(f.in)[0], "listened on DDS domain 0, robots.yaml says 3"));
}

TEST(Preflight, ConfigAndCalibrationHashes)
{
  Fixture f;
  f.in.manifests["a"]->config_hash = "other";
  f.in.local_calibration_hash["b"] = "cal-b-new";
  const auto v = evaluate(f.in);
  EXPECT_TRUE(Fixture::has(f.of(v, "a"), "config other differs from the team's c0ffee")) << format(v);
  EXPECT_TRUE(Fixture::has(f.of(v, "b"), "calibration cal-b is not the current one cal-b-new"));
  EXPECT_TRUE(f.of(v, "c").go);
}

TEST(Preflight, RunningBuildDiffersFromDeployedOne)
{
  Fixture f;
  f.in.manifests["a"]->version = "v2";
  EXPECT_TRUE(Fixture::has(evaluate(f.in)[0], "runs build v1 but v2 was deployed"));
}

TEST(Preflight, MissingManifestIsNoGoOnlyWhenRequired)
{
  Fixture f;
  f.in.manifests["a"] = std::nullopt;
  f.in.manifest_errors["a"] = "ssh failed";
  EXPECT_TRUE(Fixture::has(evaluate(f.in)[0], "no deploy manifest (ssh failed)"));
  f.rf.preflight.require_manifest = false;
  EXPECT_TRUE(evaluate(f.in)[0].go);
}

TEST(Preflight, NetworkSettingsOfTheRobotsFile)
{
  auto rf = parse_robots(R"(
team_number: 5
network: {subnet: 10.0.5.0/24}
robots:
  - {name: a, address: 10.0.6.11, player: 1}
  - {name: b, address: 10.0.5.12, player: 2}
  - {name: c, address: 10.0.5.12, player: 2}
  - {name: s, address: 10.0.5.19, player: 2, substitute: true}
)",
                         "r.yaml");
  EXPECT_NE(network_problems(rf, rf.robots[0]).at(0).find("outside the team subnet"), std::string::npos);
  const auto b = network_problems(rf, rf.robots[1]);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_NE(b[0].find("also c's"), std::string::npos);
  EXPECT_NE(b[1].find("player 2 is also c's"), std::string::npos);
  EXPECT_TRUE(network_problems(rf, rf.robots[3]).empty());  // the substitute shares a number
}

TEST(Robots, ErrorsNameFileAndEntry)
{
  auto err = [](const std::string& y) {
    try {
      parse_robots(y, "r.yaml");
    } catch (const RobotsError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("team_number: 0\nrobots: [{name: a, address: x, player: 1}]").find("team_number must be"),
            std::string::npos);
  EXPECT_NE(err("team_number: 5\nrobots: [{name: a, address: x, player: 21}]").find("robots[0] (a): player"),
            std::string::npos);
  EXPECT_NE(err("team_number: 5\nrobots: [{name: a, adress: x, player: 1}]").find("unknown key 'adress'"),
            std::string::npos);
  EXPECT_NE(err("team_number: 5\nrobots: []").find("non-empty"), std::string::npos);
}

TEST(Robots, ShippedRobotsFileLoadsAndIsConsistent)
{
  const char* dir = std::getenv("NAOSTACK_CONFIG_DIR");
  ASSERT_NE(dir, nullptr);
  const auto rf = load_robots(std::filesystem::path(dir) / "robots.yaml");
  EXPECT_EQ(rf.team_number, 5);
  EXPECT_GE(rf.robots.size(), 5u);
  for (const auto& r : rf.robots) EXPECT_TRUE(network_problems(rf, r).empty()) << r.name;
  EXPECT_NO_THROW(load_played(rf.played_builds));
}

TEST(Robots, PlayedRecordAppendsAndReads)
{
  const auto file =
      std::filesystem::temp_directory_path() / ("naostack-played-" + std::to_string(::getpid()) + ".yaml");
  std::filesystem::remove(file);
  append_played(file, {"abc123", "2026-12-12T08:00:00Z", "test kickoff, \"empty field\""});
  append_played(file, {"def456", "2026-12-12T09:00:00Z", ""});
  const auto p = load_played(file);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].note, "test kickoff, \"empty field\"");
  EXPECT_TRUE(was_played(p, "def456"));
  EXPECT_FALSE(was_played(p, "zzz"));
  EXPECT_FALSE(was_played(p, ""));
  std::filesystem::remove(file);
}

TEST(Manifest, RoundTripsAndRejectsGarbage)
{
  Manifest m = manifest("a", 1);
  m.deployed_at = "2026-12-12T08:00:00Z";
  const auto back = parse_manifest(manifest_yaml(m));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->calibration_hash, "cal-a");
  EXPECT_EQ(back->domain, 3);
  EXPECT_FALSE(parse_manifest("{{{"));
  EXPECT_FALSE(parse_manifest("robot: a\n"));  // no version
}

TEST(HashTree, ChangesWithContentAndNamesNotWithOrder)
{
  const auto d = std::filesystem::temp_directory_path() / ("naostack-hash-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d / "robots" / "a");
  std::ofstream(d / "x.yaml") << "a: 1\n";
  std::ofstream(d / "robots" / "a" / "cal.yaml") << "c: 1\n";
  const auto h1 = hash_tree(d, {"robots/"});
  std::ofstream(d / "robots" / "a" / "cal.yaml") << "c: 2\n";
  EXPECT_EQ(hash_tree(d, {"robots/"}), h1);  // excluded
  std::ofstream(d / "x.yaml") << "a: 2\n";
  EXPECT_NE(hash_tree(d, {"robots/"}), h1);
  EXPECT_EQ(hash_tree(d / "missing"), "none");
  EXPECT_EQ(hash_tree(d).size(), 16u);
  std::filesystem::remove_all(d);
}
