// naostack-sim as a real process over real Fast DDS (loopback profile) and a real LoLA socket:
// both cameras stream with their camera matrices, ground truth matches the images, odometry
// flows, and the LoLA frames carry sonar from the same world as the images.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <sched.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include <gtest/gtest.h>
#include <msgpack.hpp>

#include "services/runtime/host.hpp"
#include "sim/render/render.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;

namespace {
struct ImageSeen {
  uint64_t stamp = 0;
  uint32_t camera = 0;
  uint32_t width = 0, height = 0;
  geometry::CameraMatrix cm;
  double green_share = 0;
  uint64_t driver_sequence = 0;
};

class Probe : public runtime::Node {
public:
  explicit Probe(runtime::NodeContext& ctx) : Node(ctx)
  {
    auto on_img = [this](const nao::CameraImage& i) {
      ImageSeen s{i.header().stamp_ns(), i.camera(), i.width(), i.height(), geometry::from_msg(i.camera_matrix()), 0};
      size_t green = 0;
      for (size_t k = 0; k + 3 < i.data().size(); k += 4 * 16)
        if (i.data()[k + 1] < 118 && i.data()[k + 3] < 118) ++green;
      s.green_share = static_cast<double>(green) / static_cast<double>(i.data().size() / 64);
      s.driver_sequence = i.driver_sequence();
      std::lock_guard lock(mu);
      images.push_back(s);
    };
    subscribe(topics::camera_upper, on_img);
    subscribe(topics::camera_lower, on_img);
    subscribe(topics::ground_truth, [this](const nao::GroundTruth& g) {
      std::lock_guard lock(mu);
      truth[{g.image_stamp_ns(), g.camera()}] = g;
    });
    subscribe(topics::odometry, [this](const nao::Odometry& o) {
      std::lock_guard lock(mu);
      odometry.push_back(o);
    });
    subscribe(topics::camera_status, [this](const nao::CameraStatus& s) {
      std::lock_guard lock(mu);
      camera_status = s;
      ++camera_statuses;
    });
  }
  std::mutex mu;
  std::vector<ImageSeen> images;
  std::map<std::pair<uint64_t, uint8_t>, nao::GroundTruth> truth;
  std::vector<nao::Odometry> odometry;
  nao::CameraStatus camera_status;
  size_t camera_statuses = 0;
};

// Reads one LoLA sensor frame (a msgpack map) from the socket; returns key -> float array.
std::map<std::string, std::vector<float>> read_lola_frame(int fd)
{
  msgpack::unpacker up;
  std::map<std::string, std::vector<float>> out;
  for (int tries = 0; tries < 200 && out.empty(); ++tries) {
    up.reserve_buffer(4096);
    const ssize_t n = ::read(fd, up.buffer(), 4096);
    if (n <= 0) break;
    up.buffer_consumed(static_cast<size_t>(n));
    msgpack::object_handle oh;
    while (up.next(oh)) {
      const auto& m = oh.get();
      if (m.type != msgpack::type::MAP) continue;
      for (uint32_t i = 0; i < m.via.map.size; ++i) {
        const auto& kv = m.via.map.ptr[i];
        if (kv.key.type != msgpack::type::STR || kv.val.type != msgpack::type::ARRAY) continue;
        std::vector<float> v;
        for (uint32_t j = 0; j < kv.val.via.array.size; ++j) {
          const auto& e = kv.val.via.array.ptr[j];
          if (e.type == msgpack::type::FLOAT32 || e.type == msgpack::type::FLOAT64)
            v.push_back(static_cast<float>(e.via.f64));
          else if (e.type == msgpack::type::POSITIVE_INTEGER)
            v.push_back(static_cast<float>(e.via.u64));
        }
        out[kv.key.as<std::string>()] = v;
      }
    }
  }
  return out;
}

// The scheduling policy and priority of the thread of process `pid` named `name`, from /proc;
// {-1, -1} when there is no such thread.
std::pair<int, int> thread_scheduling(pid_t pid, const std::string& name)
{
  const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
  std::error_code ec;
  for (const auto& t : std::filesystem::directory_iterator(tasks, ec)) {
    std::string comm;
    std::getline(std::ifstream(t.path() / "comm"), comm);
    if (comm != name) continue;
    const pid_t tid = std::stoi(t.path().filename().string());
    sched_param sp{};
    const int policy = sched_getscheduler(tid);
    if (policy < 0 || sched_getparam(tid, &sp) != 0) return {-1, -1};
    return {policy, sp.sched_priority};
  }
  return {-1, -1};
}

std::filesystem::path config_dir()
{
  const char* c = std::getenv("NAOSTACK_CONFIG_DIR");
  return c ? c : "config";
}
}  // namespace

TEST(SimProcess, StreamsCamerasTruthOdometryAndLola)
{
  test::TempDir dir("naostack-simtest");
  const std::string sock = (dir / "robocup").string();
  test::Process sim({test::bin("naostack-sim"), "--scenario", "close_obstacles", "--lola-socket", sock});

  runtime::NodeRegistry reg;
  reg.add<Probe>("probe");
  runtime::HostOptions opt;
  opt.nodes = {"probe"};
  opt.publish_status = false;
  opt.participant.name = "sim-probe";
  runtime::Host host(reg, opt);
  auto& probe = static_cast<Probe&>(host.node(0));

  ASSERT_TRUE(test::wait_until(
      [&] {
        std::lock_guard lock(probe.mu);
        return probe.images.size() >= 4;
      },
      20s))
      << sim.err();
  // Rate over a 3 s window: both cameras stream periodically (30 Hz nominal; bench_sim and
  // `naostack-topic hz` measure the rate itself, this only checks that both keep coming).
  size_t n0[2] = {0, 0}, n1[2] = {0, 0};
  {
    std::lock_guard lock(probe.mu);
    for (const auto& i : probe.images) ++n0[i.camera];
  }
  std::this_thread::sleep_for(3s);
  std::vector<ImageSeen> images;
  std::map<std::pair<uint64_t, uint8_t>, nao::GroundTruth> truth;
  size_t odo = 0;
  {
    std::lock_guard lock(probe.mu);
    images = probe.images;
    truth = probe.truth;
    odo = probe.odometry.size();
  }
  for (const auto& i : images) ++n1[i.camera];
  EXPECT_GE(n1[0] - n0[0], 30u) << "upper images in 3 s";
  EXPECT_GE(n1[1] - n0[1], 30u) << "lower images in 3 s";
  EXPECT_GT(odo, 60u);

  // Each image carries the camera matrix of the world at its time: NAO heights, valid, 640x480.
  sim::World world(sim::load_scenario(config_dir() / "scenarios" / "close_obstacles.yaml"));
  size_t with_truth = 0;
  for (const auto& i : images) {
    EXPECT_EQ(i.width, 640);
    EXPECT_EQ(i.height, 480);
    ASSERT_TRUE(i.cm.valid);
    const double expect_h =
        geometry::standing_camera_matrix(i.camera == 0 ? geometry::CameraId::Upper : geometry::CameraId::Lower)
            .height_m();
    EXPECT_NEAR(i.cm.height_m(), expect_h, 0.01);  // head pitch 0 and yaw sweep keep the height
    EXPECT_GT(i.green_share, 0.02);                // carpet in view (robots fill much of it)
    EXPECT_LT(i.green_share, 0.98);
    const auto it = truth.find({i.stamp, i.camera});
    if (it == truth.end()) continue;
    ++with_truth;
    const nao::GroundTruth& g = it->second;
    EXPECT_EQ(g.boundary_row().size(), 640u);
    ASSERT_EQ(g.obstacles().size(), 3u);
    EXPECT_NEAR(g.obstacles()[0].position_field_m().x(), 0.45, 1e-5);  // where the scenario put it
    // The boundary in the truth is the projection of the carpet edge with this image's matrix.
    sim::WorldState st;
    world.at(0, st);  // the robot does not move in this scenario
    for (int c = 0; c < 640; c += 80) {
      const int row = g.boundary_row()[static_cast<size_t>(c)];
      if (row <= 0 || row >= 480) continue;
      const auto p = geometry::image_to_field(i.cm, {c + 0.5, row + 0.5});
      ASSERT_TRUE(p);
      EXPECT_TRUE(world.own_field().inside_carpet(st.robot.to_field(*p)));
    }
  }
  EXPECT_GT(with_truth, images.size() / 2);
  // The simulated cameras report on nao/camera_status as the camera node does: both enabled and
  // streaming; driver_sequence counts camera periods and only grows (a period skipped because
  // rendering fell behind is a gap, which the status counts as not_rendered, never as dropped:
  // the simulator's load is no camera fault; sim_node.cpp).
  uint64_t last_sequence[2] = {0, 0};
  bool first[2] = {true, true};
  for (const auto& i : images) {
    if (!first[i.camera]) {
      EXPECT_GT(i.driver_sequence, last_sequence[i.camera]);
    }
    first[i.camera] = false;
    last_sequence[i.camera] = i.driver_sequence;
  }
  nao::CameraStatus cs;
  {
    std::lock_guard lock(probe.mu);
    EXPECT_GE(probe.camera_statuses, 2u) << "nao/camera_status at 1 Hz";
    cs = probe.camera_status;
  }
  ASSERT_EQ(cs.cameras().size(), 2u);
  for (uint8_t cam = 0; cam < 2; ++cam) {
    const auto& c = cs.cameras()[cam];
    EXPECT_EQ(c.camera(), cam);
    EXPECT_TRUE(c.enabled());
    EXPECT_TRUE(c.streaming());
    EXPECT_GE(c.frames(), 30u);
    EXPECT_GT(c.rate_hz(), 5.f);
    EXPECT_EQ(c.device().to_string(), cam == 0 ? "sim-upper" : "sim-lower");
    EXPECT_EQ(c.dropped(), 0u) << "render lag is not_rendered (" << c.not_rendered() << "), not a camera drop";
  }
  // Ground truth of the odometry cycles (camera 255): the obstacles relative to our robot.
  const auto cycle = truth.find({0, 255});
  ASSERT_NE(cycle, truth.end());
  ASSERT_EQ(cycle->second.obstacles().size(), 3u);
  EXPECT_NEAR(cycle->second.obstacles()[0].position_robot_m().x(), 0.45, 1e-5);
  EXPECT_TRUE(cycle->second.boundary_row().empty());

  // LoLA: the socket serves frames whose sonar hears the robot 0.45 m ahead (front 0.30 m, the
  // transducers 0.05 m forward of the torso).
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof(addr.sun_path), "%s", sock.c_str());
  ASSERT_TRUE(
      test::wait_until([&] { return ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0; }, 5s));
  const auto frame = read_lola_frame(fd);
  ::close(fd);
  ASSERT_TRUE(frame.count("Sonar")) << "no Sonar in the LoLA frame";
  ASSERT_EQ(frame.at("Sonar").size(), 2u);
  EXPECT_NEAR(frame.at("Sonar")[0], 0.45 - sim::World::kRobotRadius - 0.0507, 0.06);
  EXPECT_NEAR(frame.at("Sonar")[1], 0.45 - sim::World::kRobotRadius - 0.0507, 0.06);
  ASSERT_TRUE(frame.count("Position"));
  EXPECT_LE(std::abs(frame.at("Position")[0]), 0.5 + 1e-3);  // HeadYaw within the scenario's sweep
  ASSERT_TRUE(frame.count("Accelerometer"));
  EXPECT_NEAR(frame.at("Accelerometer")[2], -9.81, 0.2);

  // LoLA's serving thread is real-time as on the robot (config/sim.yaml lola.realtime_priority:
  // 60, above hal_nao's cycle), so the renderers beside it cannot delay a frame; where that is
  // not permitted (no CAP_SYS_NICE, no real-time budget) the sim says so and runs it normally.
  const auto [policy, priority] = thread_scheduling(sim.pid(), "lola_sim");
  if (sim.err().find("; normal scheduling") == std::string::npos) {
    EXPECT_EQ(policy, SCHED_FIFO) << sim.err();
    EXPECT_EQ(priority, 60);
  } else {
    EXPECT_EQ(policy, SCHED_OTHER) << sim.err();
  }

  host.shutdown();
  EXPECT_EQ(sim.stop(), 0) << sim.err();
}

TEST(SimProcess, RefusesALolaPriorityOutOfRangeAndNamesTheKey)
{
  test::TempDir dir("naostack-simtest");
  dir.write("overlay/sim.yaml", "lola:\n  socket: " + (dir / "robocup").string() + "\n  realtime_priority: 120\n");
  test::Process sim({test::bin("naostack-sim"), "--overlay", (dir / "overlay").string()});
  EXPECT_NE(sim.wait(20s), 0);
  EXPECT_NE(sim.err().find("lola.realtime_priority"), std::string::npos) << sim.err();
  EXPECT_NE(sim.err().find("0..99"), std::string::npos) << sim.err();
}
