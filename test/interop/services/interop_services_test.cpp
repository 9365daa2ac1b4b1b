// Running naostack services against Cyclone DDS (naostack-cyclone-peer): what hal_nao publishes
// arrives at a Cyclone reader with the simulator's content, a Cyclone joint command reaches the
// LoLA simulator's joints, Cyclone camera images drive field_boundary.
#include <gtest/gtest.h>

#include <regex>

#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;
using test::Process;
using test::TempDir;

namespace {

std::map<std::string, std::string> env(int offset)
{
  return test::dds_env(offset, "interop");
}

std::vector<double> numbers(const std::string& list)
{
  std::vector<double> out;
  static const std::regex num("-?[0-9.]+(e[-+]?[0-9]+)?");
  for (auto it = std::sregex_iterator(list.begin(), list.end(), num); it != std::sregex_iterator(); ++it) {
    out.push_back(std::stod(it->str()));
  }
  return out;
}

// The last value of "key":[...] in JSON lines.
std::vector<double> last_array(const std::string& json, const std::string& key)
{
  std::vector<double> out;
  const std::regex re("\"" + key + "\":\\[([^\\]]*)\\]");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), re); it != std::sregex_iterator(); ++it) {
    out = numbers((*it)[1]);
  }
  return out;
}

class HalAgainstCyclone : public ::testing::Test {
protected:
  void SetUp() override
  {
    socket_ = (dir_ / "robocup").string();
    dir_.write("overlay/hal_nao.yaml", "socket_path: " + socket_ + "\nrealtime_priority: 0\nlock_memory: false\n");
  }
  std::unique_ptr<Process> sim()
  {
    return std::make_unique<Process>(std::vector<std::string>{test::bin("naostack-lola-sim"), "--socket", socket_}, e_);
  }
  std::unique_ptr<Process> hal()
  {
    return std::make_unique<Process>(std::vector<std::string>{test::bin("naostack-node"), "--overlay",
                                                              (dir_ / "overlay").string(), "hal_nao"},
                                     e_);
  }
  TempDir dir_;
  std::string socket_;
  std::map<std::string, std::string> e_ = env(0);
};

}  // namespace

TEST_F(HalAgainstCyclone, SensorFramesFromHalArriveAtCycloneWithTheSimulatorsValues)
{
  auto s = sim();
  ASSERT_TRUE(test::wait_until([&] { return std::filesystem::exists(socket_); }, 10s)) << s->err();
  auto h = hal();
  Process peer({test::bin("naostack-cyclone-peer"), "dump", "--topic", "nao/sensors", "--count", "20", "--timeout",
                "30"},
               e_);
  ASSERT_EQ(peer.wait(35s), 0) << peer.err() << h->err();
  const std::string out = peer.out();
  EXPECT_EQ(last_array(out, "position_rad").size(), 25u);
  EXPECT_EQ(last_array(out, "fsr_kg").size(), 8u);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("\"battery_charge\":([0-9.]+)")));
  EXPECT_GT(std::stod(m[1]), 0.0);
  EXPECT_LE(std::stod(m[1]), 1.0);
  ASSERT_TRUE(std::regex_search(out, m, std::regex("\"body_id\":\"([^\"]*)\"")));
  EXPECT_FALSE(m[1].str().empty()) << "RobotConfig strings from the simulator must come through";
  // Standing on the carpet: gravity on the accelerometer's z axis.
  const auto acc = last_array(out, "accelerometer_mps2");
  ASSERT_EQ(acc.size(), 3u);
  EXPECT_NEAR(std::abs(acc[2]), 9.81, 1.5);
}

TEST_F(HalAgainstCyclone, CycloneJointCommandReachesTheSimulatedJoints)
{
  auto s = sim();
  ASSERT_TRUE(test::wait_until([&] { return std::filesystem::exists(socket_); }, 10s)) << s->err();
  auto h = hal();
  // HeadYaw (joint 0) to 0.6 rad from a Cyclone writer at 100 Hz.
  Process cmd({test::bin("naostack-cyclone-peer"), "joint", "--joint", "0", "--position", "0.6", "--stiffness", "0.9",
               "--rate", "100", "--duration", "30"},
              e_);
  double head_yaw = 0;
  const bool reached = test::wait_until(
      [&] {
        Process peer({test::bin("naostack-cyclone-peer"), "dump", "--topic", "nao/sensors", "--count", "3", "--timeout",
                      "5"},
                     e_);
        peer.wait(8s);
        const auto pos = last_array(peer.out(), "position_rad");
        if (pos.size() == 25) head_yaw = pos[0];
        return std::abs(head_yaw - 0.6) < 0.05;
      },
      30s);
  EXPECT_TRUE(reached) << "HeadYaw measured " << head_yaw << " rad, commanded 0.6\n" << h->err();
}

TEST(ServicesAgainstCyclone, CycloneCameraImagesDriveFieldBoundary)
{
  const auto e = env(2);
  Process fb({test::bin("naostack-node"), "field_boundary"}, e);
  Process cam({test::bin("naostack-cyclone-peer"), "write", "--topics", "nao/camera/upper", "--seed", "3", "--rate",
               "15", "--duration", "40"},
              e);
  Process peer({test::bin("naostack-cyclone-peer"), "dump", "--topic", "nao/field_boundary", "--count", "5",
                "--timeout", "35"},
               e);
  EXPECT_EQ(peer.wait(40s), 0) << "no nao/field_boundary for Cyclone's images\n" << fb.err() << peer.err();
  // Each boundary answers an image: its image stamp is one the Cyclone writer sent (non-zero).
  std::smatch m;
  const std::string out = peer.out();
  ASSERT_TRUE(std::regex_search(out, m, std::regex("\"image_stamp_ns\":([0-9]+)")));
  EXPECT_GT(std::stoull(m[1]), 0ull);
}
