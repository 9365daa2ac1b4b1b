// visual_obstacles over real Fast DDS on the loopback profile: the node runs as its own process
// (naostack-node visual_obstacles); the test publishes rendered sim images (sim/world +
// sim/render, a robot 2 m ahead) with their camera matrix, and nao/field_boundary from the
// renderer's ground truth, and reads nao/visual_obstacles.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <thread>

#include "services/runtime/clock.hpp"
#include "services/runtime/participant.hpp"
#include "services/runtime/topics.hpp"
#include "sim/render/render.hpp"
#include "test/support/dds.hpp"
#include "test/support/process.hpp"

#include "nao.h"

using namespace naostack;
using namespace std::chrono_literals;
using test::Process;

namespace {

const char* kRobot = "voint";

std::map<std::string, std::string> env(int offset)
{
  return test::dds_env(offset, kRobot);
}

runtime::ParticipantOptions participant(int offset)
{
  return test::participant_options(kRobot, "visual_obstacles_test", offset);
}

const char* kScenario = R"(
name: one_robot
seed: 7
duration_s: 10
robot:
  path:
    - {t: 0, x: 0.0, y: 0.0, theta: -1.5708}
robots:
  - {id: 1, jersey: red, arms: down, path: [{t: 0, x: 0.3, y: -2.0, theta: 1.57}]}
ball:
  path:
    - {t: 0, x: -1.0, y: 0.0}
)";

// One rendered upper image of the scenario, its message, and the ground-truth boundary.
struct Frame {
  Frame()
  {
    sim::World world(sim::parse_scenario(kScenario, "one_robot"));
    sim::Renderer renderer(world);
    sim::WorldState s;
    world.at(0.0, s);
    const geometry::CameraMatrix cm = world.camera_matrix(s, geometry::CameraId::Upper);
    image->camera(0);
    image->width(640);
    image->height(480);
    geometry::to_msg(cm, image->camera_matrix());
    renderer.render(s, cm, 0, image->data().data());
    renderer.ground_truth(s, cm, gt);
    boundary.camera(0);
    boundary.valid(true);
    for (int x = 0; x < 640; x += 32) {
      const int16_t r = gt.boundary_row[static_cast<size_t>(x)];
      boundary.hull_image().push_back(nao::Point2());
      boundary.hull_image().back().x(x + 0.5f);
      boundary.hull_image().back().y(static_cast<float>(r));
    }
    for (const auto& o : gt.obstacles)
      if (o.id == 1) truth = o.position_robot;
  }
  std::unique_ptr<nao::CameraImage> image = std::make_unique<nao::CameraImage>();
  nao::FieldBoundary boundary;
  sim::GroundTruthFrame gt;
  Eigen::Vector2d truth{0, 0};
};

// A raw writer of a table topic: its name, type and QoS profile from the topic table.
template <class T> eprosima::fastdds::dds::DataWriter* writer(runtime::Participant& p, const topics::Topic<T>& t)
{
  return p.create_writer(t.name, t.type_name, t.profile);
}

struct Reader {
  explicit Reader(runtime::Participant& p) : p_(p)
  {
    const auto& t = topics::visual_obstacles;
    reader = p.create_reader(t.name, t.type_name, t.profile);
  }
  ~Reader() { p_.destroy(reader); }
  void poll()
  {
    nao::VisualObstacles s;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      ++count;
      last = s;
    }
  }
  runtime::Participant& p_;
  eprosima::fastdds::dds::DataReader* reader = nullptr;
  nao::VisualObstacles last;
  long count = 0;
};

}  // namespace

TEST(VisualObstaclesDds, RobotInARenderedImageArrivesWithItsFootPointForEveryImage)
{
  Frame f;
  ASSERT_GT(f.truth.norm(), 1.5);
  Process node({test::bin("naostack-node"), "visual_obstacles"}, env(0));
  runtime::Participant p(participant(0));
  Reader reader(p);
  auto* images = writer(p, topics::camera_upper);
  auto* boundaries = writer(p, topics::field_boundary);
  uint32_t seq = 0;
  auto send = [&](bool with_boundary) {
    const uint64_t stamp = runtime::now_ns();
    f.image->header().stamp_ns(stamp);
    f.image->header().seq(++seq);
    images->write(f.image.get());
    if (with_boundary) {
      f.boundary.header().stamp_ns(stamp);
      f.boundary.image_stamp_ns(stamp);
      boundaries->write(&f.boundary);
    }
    return stamp;
  };
  // Until discovery is done, images may be lost: keep sending until one comes back.
  uint64_t stamp = 0;
  ASSERT_TRUE(test::wait_until(
      [&] {
        stamp = send(true);
        std::this_thread::sleep_for(50ms);
        reader.poll();
        return reader.count > 0;
      },
      20s))
      << node.err();
  // Now every image gives one message for that image, with the robot at its ground position.
  std::this_thread::sleep_for(300ms);  // the last discovery-phase images
  reader.poll();
  const long before = reader.count;
  int matched = 0;
  for (int i = 0; i < 10; ++i) {
    stamp = send(true);
    ASSERT_TRUE(test::wait_until(
        [&] {
          reader.poll();
          return reader.last.image_stamp_ns() == stamp;
        },
        2s))
        << "image " << i;
    EXPECT_EQ(reader.last.camera(), 0);
    EXPECT_EQ(reader.last.header().stamp_ns(), stamp);
    for (const auto& o : reader.last.obstacles()) {
      const double d = std::hypot(o.foot_field_m().x() - f.truth.x(), o.foot_field_m().y() - f.truth.y());
      if (d < 0.1 * f.truth.norm()) {
        ++matched;
        EXPECT_GT(o.height_m(), 0.2f);
        EXPECT_FALSE(o.stitched());
        EXPECT_EQ(o.camera(), 0);
      }
    }
    EXPECT_EQ(reader.last.obstacles().size(), 1u);
  }
  EXPECT_EQ(reader.count - before, 10);
  EXPECT_EQ(matched, 10);
  EXPECT_TRUE(node.running());
  EXPECT_EQ(node.stop(), 0);
}

TEST(VisualObstaclesDds, WithoutFieldBoundaryImagesGoAfterTheWaitAndBadImagesAreSkipped)
{
  Frame f;
  Process node({test::bin("naostack-node"), "visual_obstacles"}, env(1));
  runtime::Participant p(participant(1));
  Reader reader(p);
  auto* images = writer(p, topics::camera_upper);
  ASSERT_TRUE(test::wait_until(
      [&] {
        f.image->header().stamp_ns(runtime::now_ns());
        images->write(f.image.get());
        std::this_thread::sleep_for(100ms);
        reader.poll();
        return reader.count > 0;
      },
      20s))
      << node.err();
  // Scanned up to the horizon: still the robot at its ground position.
  bool robot = false;
  for (const auto& o : reader.last.obstacles())
    robot = robot || std::hypot(o.foot_field_m().x() - f.truth.x(), o.foot_field_m().y() - f.truth.y()) < 0.2;
  EXPECT_TRUE(robot);
  // An image that does not fit its payload is skipped with a message; the next good one works.
  const long before = reader.count;
  f.image->width(1280);
  f.image->height(960);
  f.image->header().stamp_ns(runtime::now_ns());
  images->write(f.image.get());
  std::this_thread::sleep_for(300ms);
  reader.poll();
  EXPECT_EQ(reader.count, before);
  f.image->width(640);
  f.image->height(480);
  const uint64_t stamp = runtime::now_ns();
  f.image->header().stamp_ns(stamp);
  images->write(f.image.get());
  EXPECT_TRUE(test::wait_until(
      [&] {
        reader.poll();
        return reader.last.image_stamp_ns() == stamp;
      },
      3s));
  EXPECT_TRUE(node.running());
  EXPECT_EQ(node.stop(), 0);
  EXPECT_NE(node.err().find("1280x960"), std::string::npos) << node.err();
}
