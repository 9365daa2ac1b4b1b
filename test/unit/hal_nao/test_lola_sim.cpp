// The LoLA simulator seen from a raw socket client: what LoLA sends, how it takes replies.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "hal_nao/lola_codec.hpp"
#include "sim/lola/lola_simulator.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;

using naostack::test::TempDir;

namespace {

int connect_to(const std::string& path)
{
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof(a.sun_path) - 1);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Reads one whole frame (LoLA writes it in one go).
std::vector<uint8_t> read_frame(int fd)
{
  std::vector<uint8_t> b(4096);
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, 1000) <= 0) return {};
  std::this_thread::sleep_for(1ms);
  const ssize_t n = ::recv(fd, b.data(), b.size(), MSG_DONTWAIT);
  b.resize(n > 0 ? static_cast<size_t>(n) : 0);
  return b;
}

struct SonarWorld : lola_sim::LolaWorld {
  float head_yaw_seen = -1;
  void update(uint64_t, const lola_sim::JointState& joints, lola_sim::SensorValues& out) override
  {
    head_yaw_seen = joints.position_rad[lola::HeadYaw];
    out.sonar_m = {0.77f, 1.23f};
    out.touch[lola::Head_Touch_Front] = 1.0f;
  }
};

}  // namespace

TEST(LolaSim, SendsExactly896ByteFramesThatDecode)
{
  TempDir dir;
  lola_sim::LolaSimOptions o;
  o.socket_path = (dir.path() / "robocup").string();
  lola_sim::LolaSimulator sim(o);
  sim.start();
  const int fd = connect_to(o.socket_path);
  ASSERT_GE(fd, 0);
  const auto frame = read_frame(fd);
  // One frame, or more if this thread was slow: each is one msgpack object of 896 bytes.
  ASSERT_GE(frame.size(), lola::kSensorFrameBytes);
  EXPECT_EQ(frame.size() % lola::kSensorFrameBytes, 0u);
  lola::SensorDecoder d;
  lola::SensorFrame f;
  const auto r = d.decode(frame.data(), frame.size(), f);
  ASSERT_TRUE(r.ok()) << lola::to_string(r.error) << " " << r.key;
  EXPECT_EQ(r.consumed, lola::kSensorFrameBytes);
  EXPECT_NEAR(f.accelerometer_mps2[2], -9.81f, 0.01f) << "standing robot: gravity on z";
  EXPECT_NEAR(f.position_rad[lola::LKneePitch], lola_sim::standing_pose()[lola::LKneePitch], 1e-6);
  EXPECT_NEAR(f.battery_charge, 1.0f, 1e-4) << "full, draining slowly";
  EXPECT_GT(f.fsr_kg[lola::LFoot_FL], 0.1f);
  EXPECT_EQ(f.body_id.view(), "P0000074A05S94F00014");
  ::close(fd);
}

TEST(LolaSim, AppliesRepliesAndCountsMissingOnes)
{
  TempDir dir;
  lola_sim::LolaSimOptions o;
  o.socket_path = (dir.path() / "robocup").string();
  o.battery_order = lola::BatteryOrder::ChargeCurrentStatusTemp;
  lola_sim::LolaSimulator sim(o);
  sim.start();
  const int fd = connect_to(o.socket_path);
  ASSERT_GE(fd, 0);
  // Reply to 5 frames with stiffness 1 and HeadYaw 0.4, then stop replying for 5 frames.
  lola::ActuatorCommand cmd;
  cmd.position_rad = lola_sim::standing_pose();
  cmd.position_rad[lola::HeadYaw] = 0.4f;
  cmd.stiffness.fill(1.0f);
  cmd.chest = {0.0f, 1.0f, 0.0f};
  std::array<uint8_t, lola::kMaxActuatorBytes> buf{};
  const size_t n = lola::encode_actuators(cmd, lola::kAllActuators, buf.data(), buf.size());
  lola::SensorDecoder d(lola::BatteryOrder::ChargeCurrentStatusTemp);
  lola::SensorFrame f;
  for (int i = 0; i < 5; ++i) {
    const auto frame = read_frame(fd);
    ASSERT_TRUE(d.decode(frame.data(), frame.size(), f).ok());
    ASSERT_EQ(::send(fd, buf.data(), n, 0), static_cast<ssize_t>(n));
  }
  for (int i = 0; i < 5; ++i) read_frame(fd);
  const auto s = sim.stats();
  EXPECT_EQ(s.replies, 5u);
  EXPECT_GE(s.missed_replies, 4u);
  EXPECT_EQ(s.reply_errors, 0u) << s.last_reply_error;
  EXPECT_FLOAT_EQ(sim.joints().commanded_position_rad[lola::HeadYaw], 0.4f);
  EXPECT_GT(sim.joints().position_rad[lola::HeadYaw], 0.1f) << "the joint moves towards the command";
  EXPECT_FLOAT_EQ(sim.actuators().chest[1], 1.0f);
  EXPECT_LT(f.battery_current_a, 0.0f) << "battery order honoured: discharging current";
  EXPECT_GT(sim.joints().current_a[lola::LKneePitch], 0.0f) << "stiff legs draw current";
  EXPECT_EQ(sim.reply_latency().count, 5u);
  ::close(fd);
}

TEST(LolaSim, WorldHookOverridesSensorsAndSeesTheJoints)
{
  TempDir dir;
  lola_sim::LolaSimOptions o;
  o.socket_path = (dir.path() / "robocup").string();
  SonarWorld world;
  lola_sim::LolaSimulator sim(o, &world);
  sim.start();
  const int fd = connect_to(o.socket_path);
  const auto frame = read_frame(fd);
  lola::SensorDecoder d;
  lola::SensorFrame f;
  ASSERT_TRUE(d.decode(frame.data(), frame.size(), f).ok());
  EXPECT_FLOAT_EQ(f.sonar_m[lola::Left], 0.77f);
  EXPECT_FLOAT_EQ(f.sonar_m[lola::Right], 1.23f);
  EXPECT_FLOAT_EQ(f.touch[lola::Head_Touch_Front], 1.0f);
  EXPECT_FLOAT_EQ(world.head_yaw_seen, 0.0f);
  EXPECT_FLOAT_EQ(sim.last_sensors().sonar_m[lola::Left], 0.77f);
  ::close(fd);
}

TEST(LolaSim, SonarModelSeesObstaclesInItsCone)
{
  const double max = 5.0;
  // Straight ahead at 1 m: both cones (axes +-22.5 deg, 90 deg opening).
  auto s = lola_sim::sonar_from_obstacles({{1.0, 0.0, 0.1}}, max);
  EXPECT_NEAR(s[0], std::hypot(1.0 - 0.0507, 0.03785) - 0.1, 1e-3);
  EXPECT_NEAR(s[1], s[0], 1e-3);
  // 60 degrees to the left: only the left cone reaches that far (22.5 + 45 = 67.5 deg).
  s = lola_sim::sonar_from_obstacles({{0.5 * std::cos(1.047), 0.5 * std::sin(1.047), 0.05}}, max);
  EXPECT_LT(s[0], 0.5);
  EXPECT_FLOAT_EQ(s[1], 5.0f);
  // Behind: nothing.
  s = lola_sim::sonar_from_obstacles({{-1.0, 0.0, 0.1}}, max);
  EXPECT_FLOAT_EQ(s[0], 5.0f);
  EXPECT_FLOAT_EQ(s[1], 5.0f);
  // The nearest of two.
  s = lola_sim::sonar_from_obstacles({{2.0, 0.0, 0.1}, {0.8, 0.0, 0.1}}, max);
  EXPECT_LT(s[0], 0.8);
}

TEST(LolaSim, ObstacleOptionParsing)
{
  const auto o = lola_sim::parse_obstacle("0.5,-0.25");
  EXPECT_DOUBLE_EQ(o.x_m, 0.5);
  EXPECT_DOUBLE_EQ(o.y_m, -0.25);
  EXPECT_DOUBLE_EQ(o.radius_m, 0.1);
  EXPECT_DOUBLE_EQ(lola_sim::parse_obstacle("1,2,0.3").radius_m, 0.3);
  EXPECT_THROW(lola_sim::parse_obstacle("1"), std::invalid_argument);
  EXPECT_THROW(lola_sim::parse_obstacle("1,x"), std::invalid_argument);
  EXPECT_THROW(lola_sim::parse_obstacle("1,2,3,4"), std::invalid_argument);
  EXPECT_THROW(lola_sim::parse_obstacle("1,2,-1"), std::invalid_argument);
  try {
    lola_sim::parse_obstacle("1,abc");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("abc"), std::string::npos) << e.what();
  }
}

TEST(LolaSim, BindFailureNamesThePath)
{
  lola_sim::LolaSimOptions o;
  o.socket_path = "/nonexistent-dir/robocup";
  lola_sim::LolaSimulator sim(o);
  try {
    sim.start();
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/robocup"), std::string::npos) << e.what();
  }
}
