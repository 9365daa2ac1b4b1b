// us_obstacles over real Fast DDS on the loopback profile: the node runs as its own process
// (naostack-node us_obstacles); the test feeds nao/sensors and nao/odometry like hal_nao and
// motion would, and reads nao/us_obstacles. With the LoLA simulator and hal_nao as real
// processes, the obstacle the simulator's sonar hears shows up on nao/us_obstacles.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <thread>

#include "services/runtime/clock.hpp"
#include "services/runtime/participant.hpp"
#include "test/support/dds.hpp"
#include "test/support/process.hpp"

#include "nao.h"

using namespace naostack;
using namespace std::chrono_literals;
using test::Process;
using test::TempDir;

namespace {

const char* kRobot = "usint";

std::map<std::string, std::string> env(int offset)
{
  return test::dds_env(offset, kRobot);
}

runtime::ParticipantOptions participant(int offset)
{
  return test::participant_options(kRobot, "us_obstacles_test", offset);
}

// Feeds nao/sensors (sonar of a disc 0.15 m in radius straight ahead, both cones) and
// nao/odometry at the LoLA rate from a thread of its own.
class Feeder {
public:
  Feeder(runtime::Participant& p, double ahead_m) : ahead_m_(ahead_m)
  {
    sensors_ = p.create_writer("nao/sensors", "nao::SensorFrame", "sensors");
    odometry_ = p.create_writer("nao/odometry", "nao::Odometry", "realtime");
    thread_ = std::thread([this] { run(); });
  }
  ~Feeder()
  {
    stop_ = true;
    thread_.join();
  }
  std::atomic<double> ahead_m_;

private:
  void run()
  {
    nao::SensorFrame s;
    nao::Odometry o;
    uint32_t seq = 0;
    const auto start = std::chrono::steady_clock::now();
    while (!stop_) {
      const double a = ahead_m_;
      // Distance from the cone origin (50.7, +-37.85) mm to the disc's front; 5 m: no echo.
      const float d = a > 0 ? static_cast<float>(std::hypot(a - 0.0507, 0.03785) - 0.15) : 5.0f;
      s.header().seq(++seq);
      s.header().stamp_ns(runtime::now_ns());
      s.sonar_m({d, d});
      o.header() = s.header();
      sensors_->write(&s);
      odometry_->write(&o);
      std::this_thread::sleep_until(start + seq * 12ms);
    }
  }
  eprosima::fastdds::dds::DataWriter* sensors_ = nullptr;
  eprosima::fastdds::dds::DataWriter* odometry_ = nullptr;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Takes every nao/us_obstacles sample into `last` (and counts them).
struct Reader {
  explicit Reader(runtime::Participant& p) : p_(p)
  {
    reader = p.create_reader("nao/us_obstacles", "nao::UsObstacles", "realtime");
  }
  ~Reader() { p_.destroy(reader); }
  int poll()
  {
    nao::UsObstacles s;
    eprosima::fastdds::dds::SampleInfo info;
    int n = 0;
    while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      ++n;
      ++count;
      if (!s.grid().empty()) ++snapshots, last_grid_size = s.grid().size();
      max_obstacles = std::max(max_obstacles, s.obstacles().size());
      for (uint8_t c : s.grid()) max_cell = std::max<int>(max_cell, c);
      last = s;
    }
    return n;
  }
  bool has_obstacle_near(double x, double y, double tol) const
  {
    for (const auto& o : last.obstacles()) {
      if (std::hypot(o.center_m().x() - x, o.center_m().y() - y) < tol) return true;
    }
    return false;
  }
  runtime::Participant& p_;
  eprosima::fastdds::dds::DataReader* reader = nullptr;
  nao::UsObstacles last;
  long count = 0, snapshots = 0;
  size_t last_grid_size = 0;
  size_t max_obstacles = 0;  // over every sample taken
  int max_cell = 0;          // highest occupied count in any snapshot
};

}  // namespace

TEST(UsObstaclesDds, ObstacleAheadArrivesOnUsObstaclesAtTheSonarRateWithSnapshots)
{
  Process node({test::bin("naostack-node"), "us_obstacles"}, env(0));
  runtime::Participant p(participant(0));
  Reader reader(p);
  Feeder feeder(p, 0.6);
  const bool found = test::wait_until(
      [&] {
        reader.poll();
        return reader.last.obstacles().size() == 1 && reader.has_obstacle_near(0.6, 0.0, 0.1);
      },
      20s);
  ASSERT_TRUE(found) << "last sample: " << reader.last.obstacles().size() << " obstacles; node stderr:\n" << node.err();
  // Rate: one sample per 8 frames of 12 ms, about 10.4 Hz.
  reader.poll();
  const long before = reader.count;
  const long snaps_before = reader.snapshots;
  // The reader keeps only the newest sample (realtime profile): poll faster than it comes.
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < until) {
    reader.poll();
    std::this_thread::sleep_for(5ms);
  }
  const double hz = (reader.count - before) / 3.0;
  EXPECT_GT(hz, 8.0);
  EXPECT_LT(hz, 12.0);
  // Snapshots at 2 Hz (snapshot_period_ms 500), 80 x 80 counts.
  EXPECT_GE(reader.snapshots - snaps_before, 4);
  EXPECT_LE(reader.snapshots - snaps_before, 8);
  EXPECT_EQ(reader.last_grid_size, 6400u);
  EXPECT_EQ(reader.last.grid_cells(), 80);
  EXPECT_NEAR(reader.last.cell_size_m(), 2.7 / 80, 1e-6);
  // The obstacle leaves: the cones read "no echo" and free it within a second or two.
  feeder.ahead_m_ = -1;
  EXPECT_TRUE(test::wait_until(
      [&] {
        reader.poll();
        return reader.count > before && reader.last.obstacles().empty();
      },
      10s));
  EXPECT_TRUE(node.running());
  EXPECT_EQ(node.stop(), 0);
}

TEST(UsObstaclesDds, ClearedWhilePenalizedFromGameState)
{
  TempDir dir;
  // Player 2 of team 5: the robot's identity (the identity node beside it), not a key of its own.
  dir.write("overlay/identity.yaml", "team_number: 5\nplayer_number: 2\n");
  Process node({test::bin("naostack-node"), "--overlay", (dir / "overlay").string(), "identity,us_obstacles"}, env(1));
  runtime::Participant p(participant(1));
  Reader reader(p);
  auto* gc = p.create_writer("game/state", "nao::GameState", "latched");
  nao::GameState g;
  g.teams()[1].team_number(5);
  auto send_penalty = [&](uint8_t penalty) {
    g.header().stamp_ns(runtime::now_ns());
    g.teams()[1].players()[1].penalty(penalty);
    gc->write(&g);
  };
  send_penalty(0);
  Feeder feeder(p, 0.8);
  ASSERT_TRUE(test::wait_until(
      [&] {
        reader.poll();
        return reader.has_obstacle_near(0.8, 0.0, 0.1);
      },
      20s))
      << node.err();
  send_penalty(5);  // PENALTY_SPL_PLAYER_PUSHING
  ASSERT_TRUE(test::wait_until(
      [&] {
        reader.poll();
        return reader.last.obstacles().empty();
      },
      5s));
  // While penalized nothing is entered: it stays empty although the sonar still hears it.
  std::this_thread::sleep_for(1500ms);
  reader.poll();
  EXPECT_TRUE(reader.last.obstacles().empty());
  long n = 0;
  for (auto c : reader.last.grid()) n += c;
  EXPECT_EQ(n, 0) << "grid snapshot not empty while penalized";
  // Another team's penalty for the same number is not ours.
  g.teams()[0].players()[1].penalty(5);
  send_penalty(0);
  EXPECT_TRUE(test::wait_until(
      [&] {
        reader.poll();
        return reader.has_obstacle_near(0.8, 0.0, 0.1);
      },
      20s));
  EXPECT_EQ(node.stop(), 0);
}

TEST(UsObstaclesDds, BadSonarValuesAreReportedAndTheServiceKeepsRunning)
{
  Process node({test::bin("naostack-node"), "us_obstacles"}, env(2));
  runtime::Participant p(participant(2));
  Reader reader(p);
  auto* w = p.create_writer("nao/sensors", "nao::SensorFrame", "sensors");
  nao::SensorFrame s;
  s.sonar_m({std::nanf(""), -1.0f});
  ASSERT_TRUE(test::wait_until(
      [&] {
        s.header().stamp_ns(runtime::now_ns());
        w->write(&s);
        std::this_thread::sleep_for(12ms);
        reader.poll();
        return reader.count > 0 && node.err().find("skipped") != std::string::npos;
      },
      20s))
      << node.err();
  EXPECT_NE(node.err().find("left_to_left: echo distance is not finite"), std::string::npos) << node.err();
  EXPECT_NE(node.err().find("right_to_right: echo distance is not positive"), std::string::npos) << node.err();
  EXPECT_TRUE(node.running());
  EXPECT_EQ(node.stop(), 0);
}

TEST(UsObstaclesDds, ObstacleOfTheLolaSimulatorReachesUsObstaclesThroughHalNao)
{
  // The whole chain as on the robot: LoLA (simulated, its sonar model hears a NAO-sized
  // cylinder 0.7 m ahead) -> hal_nao -> nao/sensors -> us_obstacles, composed in one process.
  TempDir dir;
  const std::string socket = (dir / "lola.sock").string();
  dir.write("overlay/hal_nao.yaml", "socket_path: " + socket + "\nrealtime_priority: 0\nlock_memory: false\n");
  Process lola({test::bin("naostack-lola-sim"), "--socket", socket, "--obstacle", "0.7,0.0,0.15"}, env(3));
  ASSERT_TRUE(test::wait_until([&] { return std::filesystem::exists(socket); }, 10s)) << lola.err();
  Process node({test::bin("naostack-node"), "--overlay", (dir / "overlay").string(), "hal_nao,us_obstacles"}, env(3));
  runtime::Participant p(participant(3));
  Reader reader(p);
  const bool found = test::wait_until(
      [&] {
        reader.poll();
        return reader.last.obstacles().size() == 1 && reader.has_obstacle_near(0.7, 0.0, 0.1);
      },
      30s);
  EXPECT_TRUE(found) << reader.last.obstacles().size() << " obstacles in the last sample; node stderr:\n"
                     << node.err() << "\nsimulator stderr:\n"
                     << lola.err();
  EXPECT_TRUE(node.running());
  EXPECT_EQ(node.stop(), 0);
  lola.stop();
}

TEST(UsObstaclesDds, ScenarioObstaclesOfTheSimShowOnUsObstacles)
{
  // naostack-sim serves LoLA with the world's sonar (and publishes odometry); hal_nao and
  // us_obstacles run composed as on the robot. Scenario: two robots 0.5 m apart.
  TempDir dir;
  const std::string socket = (dir / "lola.sock").string();
  dir.write("overlay/hal_nao.yaml", "socket_path: " + socket + "\nrealtime_priority: 0\nlock_memory: false\n");
  dir.write("overlay/sim.yaml", "camera:\n  upper: false\n  lower: false\n");  // sonar only: spare the CPU
  const std::string scenario = std::string(NAOSTACK_US_SCENARIOS) + "/us_two_robots.yaml";
  Process sim({test::bin("naostack-sim"), "--scenario", scenario, "--lola-socket", socket, "--overlay",
               (dir / "overlay").string()},
              env(4));
  ASSERT_TRUE(test::wait_until([&] { return std::filesystem::exists(socket); }, 15s)) << sim.err();
  Process node({test::bin("naostack-node"), "--overlay", (dir / "overlay").string(), "hal_nao,us_obstacles"}, env(4));
  runtime::Participant p(participant(4));
  Reader reader(p);
  // Robot 1 of the scenario: 0.5 m ahead, 0.45 m left (heard by the left cone only).
  const bool found = test::wait_until(
      [&] {
        reader.poll();
        return reader.last.obstacles().size() == 2 && reader.has_obstacle_near(0.5, 0.45, 0.1);
      },
      30s);
  EXPECT_TRUE(found) << reader.last.obstacles().size() << " obstacles in the last sample; node stderr:\n"
                     << node.err() << "\nsim stderr:\n"
                     << sim.err();
  EXPECT_EQ(node.stop(), 0);
  sim.stop();
}

TEST(UsObstaclesDds, FallenSimRobotsGridStaysFreeOfTheFloor)
{
  // naostack-sim: our robot walks, falls forward at t = 4 s and lies on its front; nothing is in
  // the sonar's range, so every echo is the floor (config/sim.yaml). Through LoLA's torso angles
  // hal_nao and us_obstacles see the fall: nothing enters the grid, and the node says why.
  TempDir dir;
  const std::string socket = (dir / "lola.sock").string();
  dir.write("overlay/hal_nao.yaml", "socket_path: " + socket + "\nrealtime_priority: 0\nlock_memory: false\n");
  dir.write("overlay/sim.yaml", "camera:\n  upper: false\n  lower: false\nloop: false\n");
  const std::string scenario = std::string(NAOSTACK_US_SCENARIOS) + "/us_fall_forward.yaml";
  Process sim({test::bin("naostack-sim"), "--scenario", scenario, "--lola-socket", socket, "--overlay",
               (dir / "overlay").string()},
              env(5));
  ASSERT_TRUE(test::wait_until([&] { return std::filesystem::exists(socket); }, 15s)) << sim.err();
  Process node({test::bin("naostack-node"), "--overlay", (dir / "overlay").string(), "hal_nao,us_obstacles"}, env(5));
  runtime::Participant p(participant(5));
  Reader reader(p);
  // Until the robot has lain for several seconds (the scenario's t >= 10 s).
  const auto start = std::chrono::steady_clock::now();
  bool said = false;
  while (std::chrono::steady_clock::now() - start < 11s) {
    reader.poll();
    said = said || node.err().find("sonar not entered") != std::string::npos;
    std::this_thread::sleep_for(100ms);
  }
  reader.poll();
  EXPECT_GT(reader.count, 50) << node.err();
  EXPECT_GT(reader.snapshots, 10);
  EXPECT_EQ(reader.max_obstacles, 0u) << node.err();
  EXPECT_LT(reader.max_cell, 10);  // no cell reached the threshold (10 of 16) at any snapshot
  EXPECT_TRUE(said) << "node stderr:\n" << node.err();
  EXPECT_EQ(node.stop(), 0);
  sim.stop();
}
