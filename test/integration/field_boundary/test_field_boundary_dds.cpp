// The field_boundary node over real Fast DDS (loopback profile): a probe participant publishes
// sim-rendered camera images and odometry, the node (its own participant) answers every image
// with nao/field_boundary, matching stamp and camera, near the renderer's ground truth; bad
// images get an invalid boundary and the node keeps going.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <thread>

#include "services/field_boundary/node.hpp"
#include "services/runtime/host.hpp"
#include "sim/render/render.hpp"
#include "test/integration/field_boundary/probe.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;

namespace {

runtime::HostOptions options(const std::string& node)
{
  return fbtest::host_options("fbtest", node);
}

// The field_boundary node's options with config/field_boundary.yaml overlaid by `yaml` (in dir).
runtime::HostOptions overlaid(test::TempDir& dir, const std::string& yaml)
{
  dir.write("overlay/field_boundary.yaml", yaml);
  auto o = options("field_boundary");
  o.overlay_dirs = {dir / "overlay"};
  return o;
}

const fbtest::Seen* find(fbtest::Probe& p, uint64_t stamp, uint8_t cam)
{
  for (const auto& s : p.boundaries)
    if (s.image_stamp_ns == stamp && s.camera == cam) return &s;
  return nullptr;
}

}  // namespace

TEST(FieldBoundaryDds, EveryImageGetsItsBoundaryNearGroundTruth)
{
  const auto reg = fbtest::registry();
  runtime::Host node_host(reg, options("field_boundary"));
  runtime::Host probe_host(reg, options("fb_probe"));
  auto& probe = dynamic_cast<fbtest::Probe&>(probe_host.node(0));
  ASSERT_TRUE(test::wait_until([&] { return probe.upper_.matched() > 0 && probe.lower_.matched() > 0; }, 10s));

  sim::World world(sim::load_scenario(std::string(NAOSTACK_CONFIG) + "/scenarios/neighbour_field.yaml"));
  sim::Renderer renderer(world);
  sim::WorldState s;
  sim::GroundTruthFrame gt;
  auto img = std::make_unique<nao::CameraImage>();
  struct Sent {
    uint64_t stamp;
    uint8_t cam;
    std::vector<int16_t> truth;
  };
  std::vector<Sent> sent;
  const uint64_t t0 = runtime::now_ns();
  for (int i = 0; i < 24; ++i) {
    const double t = i * 0.25;
    world.at(t, s);
    nao::Odometry o;
    o.header().stamp_ns(t0 + static_cast<uint64_t>(t * 1e9));
    o.pose().x_m(static_cast<float>(s.robot.x));
    o.pose().y_m(static_cast<float>(s.robot.y));
    o.pose().theta_rad(static_cast<float>(s.robot.theta));
    probe.odo_.publish(o);
    const auto cam = i % 2 ? geometry::CameraId::Upper : geometry::CameraId::Lower;
    const auto cm = world.camera_matrix(s, cam);
    renderer.render(s, cm, static_cast<uint64_t>(i), img->data().data());
    renderer.ground_truth(s, cm, gt);
    img->header().stamp_ns(t0 + static_cast<uint64_t>(t * 1e9) + 1);
    img->camera(static_cast<uint8_t>(cam));
    img->width(640);
    img->height(480);
    geometry::to_msg(cm, img->camera_matrix());
    (cam == geometry::CameraId::Upper ? probe.upper_ : probe.lower_).publish(*img);
    sent.push_back({img->header().stamp_ns(), static_cast<uint8_t>(cam), gt.boundary_row});
    // Camera pace, and the next image only once this one has its boundary: the node's readers
    // keep the last image only (by design an overloaded node skips stale images), so on a loaded
    // machine a faster sender would test the machine, not the answer to every image.
    std::this_thread::sleep_for(30ms);
    const uint64_t stamp = sent.back().stamp;
    const uint8_t camera = sent.back().cam;
    ASSERT_TRUE(test::wait_until(
        [&] {
          std::lock_guard lock(probe.mu);
          return find(probe, stamp, camera) != nullptr;
        },
        10s))
        << "no boundary for image " << i;
  }
  ASSERT_TRUE(test::wait_until(
      [&] {
        std::lock_guard lock(probe.mu);
        return std::all_of(sent.begin(), sent.end(), [&](const Sent& x) { return find(probe, x.stamp, x.cam); });
      },
      10s))
      << "boundaries received: " << probe.boundaries.size() << " of " << sent.size();

  std::lock_guard lock(probe.mu);
  std::vector<double> err;
  for (const auto& x : sent) {
    const auto* b = find(probe, x.stamp, x.cam);
    ASSERT_NE(b, nullptr);
    if (x.cam != 0) continue;
    EXPECT_TRUE(b->valid) << "upper image " << x.stamp;
    for (int c = 0; c < 640; c += 4) {
      const double g = std::clamp<double>(x.truth[static_cast<size_t>(c)], 0, 480);
      err.push_back(std::abs(std::clamp(fbtest::row_on(b->hull, c), 0.0, 480.0) - g));
    }
  }
  std::sort(err.begin(), err.end());
  ASSERT_FALSE(err.empty());
  EXPECT_LE(err[err.size() / 2], 2.0);
  const double within = std::count_if(err.begin(), err.end(), [](double e) { return e <= 4; }) / double(err.size());
  EXPECT_GE(within, 0.95);
}

TEST(FieldBoundaryDds, BadImageGetsInvalidBoundaryAndNodeKeepsRunning)
{
  const auto reg = fbtest::registry();
  runtime::Host node_host(reg, options("field_boundary"));
  runtime::Host probe_host(reg, options("fb_probe"));
  auto& probe = dynamic_cast<fbtest::Probe&>(probe_host.node(0));
  auto& fbnode = dynamic_cast<field_boundary::FieldBoundaryNode&>(node_host.node(0));
  ASSERT_TRUE(test::wait_until([&] { return probe.upper_.matched() > 0; }, 10s));

  auto img = std::make_unique<nao::CameraImage>();
  // An all-green upper image from the standing pose: a valid boundary.
  for (size_t i = 0; i < img->data().size(); i += 4) {
    img->data()[i] = 100;
    img->data()[i + 1] = 100;
    img->data()[i + 2] = 100;
    img->data()[i + 3] = 95;
  }
  geometry::to_msg(geometry::standing_camera_matrix(geometry::CameraId::Upper), img->camera_matrix());
  img->camera(0);
  img->width(641);  // odd width: not YUYV
  img->height(480);
  img->header().stamp_ns(1000);
  probe.upper_.publish(*img);
  std::this_thread::sleep_for(40ms);
  img->width(640);
  img->header().stamp_ns(2000);
  probe.upper_.publish(*img);
  ASSERT_TRUE(test::wait_until(
      [&] {
        std::lock_guard lock(probe.mu);
        return find(probe, 1000, 0) && find(probe, 2000, 0);
      },
      10s));
  std::lock_guard lock(probe.mu);
  EXPECT_FALSE(find(probe, 1000, 0)->valid);
  EXPECT_TRUE(find(probe, 2000, 0)->valid);
  EXPECT_EQ(fbnode.bad_images(), 1u);
}

TEST(FieldBoundaryDds, AutoCalibrationRecoversAShiftedGreen)
{
  // A warm white balance shifts the carpet's Cb to ~129, outside the configured box (cb_max 118):
  // with the box alone the upper boundary is invalid; green.auto_calibrate re-derives the table
  // from lower images on the node's calibration thread and the boundary comes back.
  test::TempDir dir;
  const auto reg = fbtest::registry();
  runtime::Host node_host(reg, overlaid(dir, "green:\n  auto_calibrate: true\n  calibrate_period_s: 0.05\n"));
  runtime::Host probe_host(reg, options("fb_probe"));
  auto& probe = dynamic_cast<fbtest::Probe&>(probe_host.node(0));
  auto& fbnode = dynamic_cast<field_boundary::FieldBoundaryNode&>(node_host.node(0));
  EXPECT_TRUE(fbnode.calibration_thread());
  ASSERT_TRUE(test::wait_until([&] { return probe.upper_.matched() > 0 && probe.lower_.matched() > 0; }, 10s));

  auto sc = sim::load_scenario(std::string(NAOSTACK_CONFIG) + "/scenarios/empty_field.yaml");
  sc.lighting.white_balance_u = 30;
  sim::World world(sc);
  sim::Renderer renderer(world);
  sim::WorldState s;
  world.at(1.0, s);
  auto upper = std::make_unique<nao::CameraImage>();
  auto lower = std::make_unique<nao::CameraImage>();
  auto fill = [&](nao::CameraImage& img, geometry::CameraId cam) {
    const auto cm = world.camera_matrix(s, cam);
    renderer.render(s, cm, static_cast<uint64_t>(cam), img.data().data());
    img.camera(static_cast<uint8_t>(cam));
    img.width(640);
    img.height(480);
    geometry::to_msg(cm, img.camera_matrix());
  };
  fill(*upper, geometry::CameraId::Upper);
  fill(*lower, geometry::CameraId::Lower);
  // The configured box does not see this carpet as green.
  {
    const naostack::color::GreenClassifier box(
        naostack::color::read_green_box(runtime::Params::load(std::string(NAOSTACK_CONFIG) + "/field_boundary.yaml"),
                                        "green"));
    EXPECT_FALSE(box.is_green(upper->data()[(400 * 640 + 320) * 2], upper->data()[(400 * 640 + 320) * 2 + 1],
                              upper->data()[(400 * 640 + 320) * 2 + 3]));
  }
  uint64_t stamp = 1'000'000;
  auto send_upper = [&] {
    upper->header().stamp_ns(++stamp);
    probe.upper_.publish(*upper);
    return stamp;
  };
  const uint64_t first = send_upper();
  ASSERT_TRUE(test::wait_until(
      [&] {
        std::lock_guard l(probe.mu);
        return find(probe, first, 0) != nullptr;
      },
      10s));
  {
    std::lock_guard l(probe.mu);
    EXPECT_FALSE(find(probe, first, 0)->valid);
  }
  // Lower images until a calibration has been taken.
  ASSERT_TRUE(test::wait_until(
      [&] {
        lower->header().stamp_ns(stamp += 100'000'000);
        probe.lower_.publish(*lower);
        std::this_thread::sleep_for(30ms);
        return fbnode.calibrations() > 0;
      },
      20s));
  std::this_thread::sleep_for(50ms);
  const uint64_t after = send_upper();
  ASSERT_TRUE(test::wait_until(
      [&] {
        std::lock_guard l(probe.mu);
        return find(probe, after, 0) != nullptr;
      },
      10s));
  std::lock_guard l(probe.mu);
  EXPECT_TRUE(find(probe, after, 0)->valid);
}

TEST(FieldBoundaryDds, BadParametersFailAtStartNamingFileAndKey)
{
  const auto reg = fbtest::registry();
  auto expect_error = [&](const std::string& yaml, const std::string& key) {
    test::TempDir dir;
    try {
      runtime::Host h(reg, overlaid(dir, yaml));
      ADD_FAILURE() << "no error for " << yaml;
    } catch (const runtime::ParamError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_NE(std::string(e.what()).find("field_boundary.yaml"), std::string::npos) << e.what();
    }
  };
  expect_error("scan_spacing_px: 0\n", "scan_spacing_px");
  expect_error("min_spots: 1\n", "min_spots");
  expect_error("green:\n  cb_min: 200\n", "green.cb_min");  // above cb_max: the key itself is named
  expect_error("green:\n  calibrate_period_s: 0\n", "green.calibrate_period_s");
}

TEST(FieldBoundaryDds, DescribeRecordsEndpointsAndEveryParameter)
{
  // naostack-node --describe constructs the node with describe_only: with auto-calibration on
  // it still declares everything, and starts no calibration thread (the node must not fail or
  // hang on shutdown).
  test::TempDir dir;
  const auto reg = fbtest::registry();
  auto o = overlaid(dir, "green:\n  auto_calibrate: true\n");
  o.describe_only = true;
  runtime::Host h(reg, o);
  const auto& d = h.node(0).description();
  std::vector<std::string> inputs, outputs, keys;
  for (const auto& e : d.inputs) inputs.push_back(e.topic + " " + e.type + " " + e.profile);
  for (const auto& e : d.outputs) outputs.push_back(e.topic + " " + e.type + " " + e.profile);
  for (const auto& p : d.params) keys.push_back(p.key);
  std::sort(inputs.begin(), inputs.end());
  EXPECT_EQ(inputs, (std::vector<std::string>{"nao/camera/lower nao::CameraImage image",
                                              "nao/camera/upper nao::CameraImage image",
                                              "nao/odometry nao::Odometry realtime"}));
  EXPECT_EQ(outputs, (std::vector<std::string>{"nao/field_boundary nao::FieldBoundary realtime"}));
  // Every key of config/field_boundary.yaml, each once.
  const auto yaml = runtime::Params::load(std::string(NAOSTACK_CONFIG) + "/field_boundary.yaml").keys();
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys, (std::vector<std::string>(yaml.begin(), yaml.end())));
  for (const auto& p : d.params) EXPECT_FALSE(p.doc.empty()) << p.key;
  EXPECT_FALSE(dynamic_cast<field_boundary::FieldBoundaryNode&>(h.node(0)).calibration_thread());
}
