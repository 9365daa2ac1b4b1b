// obstacle_model over real Fast DDS on the loopback profile: the node runs as its own process
// (naostack-node obstacle_model); the test publishes what us_obstacles, visual_obstacles,
// hal_nao and motion would (nao/us_obstacles, nao/visual_obstacles, nao/sensors,
// nao/joint_command) and reads nao/obstacle_model.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "hal_nao/lola_layout.hpp"
#include "services/runtime/clock.hpp"
#include "services/runtime/participant.hpp"
#include "test/support/dds.hpp"
#include "test/support/process.hpp"

#include "nao.h"

using namespace naostack;
using namespace std::chrono_literals;
using test::Process;

namespace {

const char* kRobot = "omint";

std::map<std::string, std::string> env(int offset)
{
  return test::dds_env(offset, kRobot);
}

runtime::ParticipantOptions participant(int offset)
{
  return test::participant_options(kRobot, "obstacle_model_test", offset);
}

struct Reader {
  explicit Reader(runtime::Participant& p) : p_(p)
  {
    reader = p.create_reader("nao/obstacle_model", "nao::ObstacleModel", "realtime");
  }
  ~Reader() { p_.destroy(reader); }
  void poll()
  {
    nao::ObstacleModel s;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      ++count;
      last = s;
    }
  }
  const nao::TrackedObstacle* near(double x, double y, double tol) const
  {
    for (const auto& o : last.obstacles())
      if (std::hypot(o.position_m().x() - x, o.position_m().y() - y) < tol) return &o;
    return nullptr;
  }
  runtime::Participant& p_;
  eprosima::fastdds::dds::DataReader* reader = nullptr;
  nao::ObstacleModel last;
  long count = 0;
};

nao::UsObstacles sonar_at(double x, double y)
{
  nao::UsObstacles m;
  m.header().stamp_ns(runtime::now_ns());
  nao::UsObstacle o;
  o.center_m().x(static_cast<float>(x));
  o.center_m().y(static_cast<float>(y));
  o.covariance().xx(0.01f);
  o.covariance().yy(0.04f);
  o.cells(12);
  m.obstacles().push_back(o);
  return m;
}

nao::VisualObstacles vision_at(double x, double y)
{
  nao::VisualObstacles m;
  const uint64_t t = runtime::now_ns();
  m.header().stamp_ns(t);
  m.image_stamp_ns(t);
  nao::VisualObstacle o;
  o.foot_field_m().x(static_cast<float>(x));
  o.foot_field_m().y(static_cast<float>(y));
  o.width_m(0.3f);
  o.height_m(0.5f);
  m.obstacles().push_back(o);
  return m;
}

}  // namespace

TEST(ObstacleModelDds, SonarVisionAndBothGiveOneTrackEachAndUnseenTracksAreForgotten)
{
  Process node({test::bin("naostack-node"), "obstacle_model"}, env(0));
  runtime::Participant p(participant(0));
  Reader reader(p);
  auto* sonar = p.create_writer("nao/us_obstacles", "nao::UsObstacles", "realtime");
  auto* vision = p.create_writer("nao/visual_obstacles", "nao::VisualObstacles", "realtime");
  ASSERT_TRUE(test::wait_until(
      [&] {
        reader.poll();
        return reader.count > 0;
      },
      20s))
      << node.err();
  EXPECT_TRUE(reader.last.obstacles().empty());

  // Sonar only: one track, source sonar.
  auto feed = [&](bool s, bool v, double x, double y, std::chrono::milliseconds for_how_long) {
    const auto end = std::chrono::steady_clock::now() + for_how_long;
    while (std::chrono::steady_clock::now() < end) {
      if (s) {
        auto m = sonar_at(x - 0.05, y + 0.05);
        sonar->write(&m);
      }
      if (v) {
        auto m = vision_at(x + 0.05, y - 0.05);
        vision->write(&m);
      }
      std::this_thread::sleep_for(33ms);
    }
    reader.poll();
  };
  feed(true, false, 1.0, 0.3, 600ms);
  ASSERT_EQ(reader.last.obstacles().size(), 1u);
  EXPECT_EQ(reader.last.obstacles()[0].sources(), nao::SOURCE_SONAR);
  EXPECT_NE(reader.near(1.0, 0.3, 0.15), nullptr);

  // Both: still one track, now with both sources.
  feed(true, true, 1.0, 0.3, 600ms);
  ASSERT_EQ(reader.last.obstacles().size(), 1u);
  EXPECT_EQ(reader.last.obstacles()[0].sources(), nao::SOURCE_SONAR | nao::SOURCE_VISION);
  const uint32_t id = reader.last.obstacles()[0].id();

  // Nothing sees it any more: forgotten after forget_after_s (2 s).
  std::this_thread::sleep_for(1500ms);
  reader.poll();
  EXPECT_EQ(reader.last.obstacles().size(), 1u);
  EXPECT_TRUE(test::wait_until(
      [&] {
        reader.poll();
        return reader.last.obstacles().empty();
      },
      3s));

  // Vision only, somewhere else: one new track, source vision.
  feed(false, true, 2.5, -0.8, 600ms);
  ASSERT_EQ(reader.last.obstacles().size(), 1u);
  EXPECT_EQ(reader.last.obstacles()[0].sources(), nao::SOURCE_VISION);
  EXPECT_NE(reader.last.obstacles()[0].id(), id);
  EXPECT_NE(reader.near(2.5, -0.8, 0.2), nullptr);
  EXPECT_GT(reader.last.obstacles()[0].last_seen_ns(), 0u);
  EXPECT_TRUE(node.running());
  EXPECT_EQ(node.stop(), 0);
}

TEST(ObstacleModelDds, BumperPressAndPushedArmGiveObstaclesBesideThatFootAndShoulder)
{
  Process node({test::bin("naostack-node"), "obstacle_model"}, env(1));
  runtime::Participant p(participant(1));
  Reader reader(p);
  auto* sensors = p.create_writer("nao/sensors", "nao::SensorFrame", "sensors");
  auto* commands = p.create_writer("nao/joint_command", "nao::JointCommand", "control");
  nao::SensorFrame s;
  nao::JointCommand c;
  for (auto& v : c.stiffness()) v = 0.8f;
  c.position_rad()[lola::LShoulderPitch] = 1.5f;
  c.position_rad()[lola::RShoulderPitch] = 1.5f;
  s.position_rad() = c.position_rad();
  auto cycle = [&](int frames) {
    for (int i = 0; i < frames; ++i) {
      const uint64_t t = runtime::now_ns();
      c.header().stamp_ns(t);
      s.header().stamp_ns(t);
      commands->write(&c);
      sensors->write(&s);
      std::this_thread::sleep_for(12ms);
    }
    reader.poll();
  };
  ASSERT_TRUE(test::wait_until(
      [&] {
        cycle(5);
        return reader.count > 0;
      },
      20s))
      << node.err();
  cycle(40);
  EXPECT_TRUE(reader.last.obstacles().empty()) << "arms following their command, no bumper";

  // Right foot bumper pressed: an obstacle just ahead of the right foot.
  s.touch()[lola::RFoot_Bumper_Left] = 1.0f;
  cycle(20);
  ASSERT_EQ(reader.last.obstacles().size(), 1u);
  EXPECT_EQ(reader.last.obstacles()[0].sources(), nao::SOURCE_BUMPER);
  EXPECT_NE(reader.near(0.15, -0.05, 0.05), nullptr);
  s.touch()[lola::RFoot_Bumper_Left] = 0.0f;
  // Released: forgotten after forget_after_s (2 s).
  EXPECT_TRUE(test::wait_until(
      [&] {
        cycle(10);
        return reader.last.obstacles().empty();
      },
      4s));

  // Left arm held back by something in front (measured pitch 0.4 rad behind the command).
  s.position_rad()[lola::LShoulderPitch] = 1.9f;
  cycle(30);
  const nao::TrackedObstacle* arm = reader.near(0.15, 0.2, 0.1);
  ASSERT_NE(arm, nullptr) << reader.last.obstacles().size() << " obstacles";
  EXPECT_EQ(arm->sources() & nao::SOURCE_ARM, nao::SOURCE_ARM);
  EXPECT_TRUE(node.running());
  EXPECT_EQ(node.stop(), 0);
}
