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
#include "services/field_color/node.hpp"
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
  // The node's image readers keep the newest image only: the next goes out once this one has its
  // (invalid) boundary, so a loaded machine cannot drop it (CI at 7e22796: 10 s waited out).
  ASSERT_TRUE(test::wait_until(
      [&] {
        std::lock_guard lock(probe.mu);
        return find(probe, 1000, 0) != nullptr;
      },
      10s));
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

TEST(FieldBoundaryDds, FieldColorModelRecoversFromAWrongStartColour)
{
  // Issue 17: a robot whose configured green is wrong (a box around magenta, nothing like any
  // carpet) on a field seen through a warm white balance (the carpet's Cb shifted to ~129).
  // With the box alone no boundary is valid; the field_color node (in the same process, as in
  // the stacks) estimates the carpet from the images and field_boundary takes the model's table
  // once it is confident: the boundary comes back within seconds.
  test::TempDir dir;
  auto reg = fbtest::registry();
  reg.add<field_color::FieldColorNode>("field_color");
  auto o =
      overlaid(dir, "green:\n  y_min: 40\n  y_max: 220\n  cb_min: 200\n  cb_max: 255\n  cr_min: 200\n  cr_max: 255\n");
  o.nodes = {"field_color", "field_boundary"};
  runtime::Host node_host(reg, o);
  runtime::Host probe_host(reg, options("fb_probe"));
  auto& probe = dynamic_cast<fbtest::Probe&>(probe_host.node(0));
  auto& fbnode = dynamic_cast<field_boundary::FieldBoundaryNode&>(node_host.node(1));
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
  uint64_t stamp = 1'000'000;
  auto send = [&](nao::CameraImage& img) {
    img.header().stamp_ns(stamp += 33'000'000);
    (img.camera() == 0 ? probe.upper_ : probe.lower_).publish(img);
    return stamp;
  };
  const uint64_t first = send(*upper);
  ASSERT_TRUE(test::wait_until(
      [&] {
        std::lock_guard l(probe.mu);
        return find(probe, first, 0) != nullptr;
      },
      10s));
  {
    std::lock_guard l(probe.mu);
    EXPECT_FALSE(find(probe, first, 0)->valid) << "the wrong start box found a boundary";
  }
  EXPECT_FALSE(fbnode.using_model(0));
  // Both cameras at camera pace until field_boundary uses the model for the upper camera.
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(test::wait_until(
      [&] {
        send(*upper);
        send(*lower);
        std::this_thread::sleep_for(33ms);
        return fbnode.using_model(0) && fbnode.using_model(1);
      },
      10s));
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(took_s, 5.0) << "the model took " << took_s << " s";  // about 0.3 s: three estimates per camera
  std::this_thread::sleep_for(50ms);
  const uint64_t after = send(*upper);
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
  expect_error("min_field_share: 1.5\n", "min_field_share");
}

TEST(FieldBoundaryDds, DescribeRecordsEndpointsAndEveryParameter)
{
  // naostack-node --describe constructs the node with describe_only: it declares everything
  // (the node must not fail or hang on shutdown).
  test::TempDir dir;
  const auto reg = fbtest::registry();
  auto o = overlaid(dir, "");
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
                                              "nao/field_color nao::FieldColor realtime",
                                              "nao/odometry nao::Odometry realtime"}));
  EXPECT_EQ(outputs, (std::vector<std::string>{"nao/field_boundary nao::FieldBoundary realtime"}));
  // Every key of config/field_boundary.yaml, each once.
  const auto yaml = runtime::Params::load(std::string(NAOSTACK_CONFIG) + "/field_boundary.yaml").keys();
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys, (std::vector<std::string>(yaml.begin(), yaml.end())));
  for (const auto& p : d.params) EXPECT_FALSE(p.doc.empty()) << p.key;
}
