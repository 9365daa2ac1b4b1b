// Rendered images and their ground truth: the image shows what the truth says, the truth is the
// projection of the world, and the same scenario and seed give the same bytes.
#include <cmath>
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>

#include "sim/render/render.hpp"

using namespace naostack;
using namespace naostack::sim;
using geometry::CameraId;

namespace {
std::filesystem::path scenarios_dir()
{
  const char* c = std::getenv("NAOSTACK_CONFIG_DIR");
  return std::filesystem::path(c ? c : "config") / "scenarios";
}

// Robot in its own half facing the left side line (no goal, ball or board in view), no noise:
// pixel classes are exact.
std::string clean_scenario(const std::string& head, const std::string& extra = "", double noise = 0.0)
{
  return "name: clean\nseed: 11\nlighting: {noise_sigma: " + std::to_string(noise) +
         "}\nrobot:\n  path: [{t: 0, x: -2.0, y: 0.3, theta: 1.2}]\n  head: " + head +
         "\nball: {path: [{t: 0, x: -4.3, y: -3.0}]}\n" + extra;
}

struct Frame {
  std::vector<uint8_t> yuyv;
  geometry::CameraMatrix cm;
  GroundTruthFrame gt;
  WorldState st;
};

Frame render(const World& w, Renderer& r, double t, CameraId cam, uint64_t index = 0)
{
  Frame f;
  w.at(t, f.st);
  f.cm = w.camera_matrix(f.st, cam);
  f.yuyv.resize(r.frame_bytes());
  r.render(f.st, f.cm, index, f.yuyv.data());
  r.ground_truth(f.st, f.cm, f.gt);
  return f;
}

// Y, U, V of pixel (c, r) of a 640-wide YUYV image.
std::array<int, 3> pixel(const std::vector<uint8_t>& img, int c, int r)
{
  const size_t base = (static_cast<size_t>(r) * 640 + static_cast<size_t>(c & ~1)) * 2;
  return {img[base + ((c & 1) ? 2 : 0)], img[base + 1], img[base + 3]};
}
bool is_green(const std::array<int, 3>& p)
{
  return p[1] < 118 && p[2] < 118;
}
bool is_white(const std::array<int, 3>& p)
{
  return p[0] > 170 && std::abs(p[1] - 128) < 12 && std::abs(p[2] - 128) < 12;
}
}  // namespace

TEST(SimRender, SameScenarioAndSeedGiveIdenticalBytes)
{
  const Scenario s = load_scenario(scenarios_dir() / "crowded_field.yaml");
  World w1(s), w2(load_scenario(scenarios_dir() / "crowded_field.yaml"));
  Renderer r1(w1), r2(w2);
  for (CameraId cam : {CameraId::Upper, CameraId::Lower}) {
    const Frame a = render(w1, r1, 3.7, cam, 17);
    const Frame b = render(w2, r2, 3.7, cam, 17);
    EXPECT_EQ(a.yuyv, b.yuyv);
    EXPECT_EQ(a.gt.boundary_row, b.gt.boundary_row);
    // Rendering again with the same renderer does not depend on the previous frame.
    render(w1, r1, 9.0, cam, 3);
    EXPECT_EQ(render(w1, r1, 3.7, cam, 17).yuyv, a.yuyv);
    // Another frame index: other noise.
    EXPECT_NE(render(w1, r1, 3.7, cam, 18).yuyv, a.yuyv);
  }
  // Another seed: other noise and crowd.
  Scenario s2 = s;
  s2.seed = s.seed + 1;
  World w3(s2);
  Renderer r3(w3);
  EXPECT_NE(render(w3, r3, 3.7, CameraId::Upper, 17).yuyv, render(w1, r1, 3.7, CameraId::Upper, 17).yuyv);
}

TEST(SimRender, GroundTruthBoundaryIsTheProjectionOfTheCarpetEdge)
{
  World w(parse_scenario(clean_scenario("{yaw_amplitude_rad: 0.9, yaw_period_s: 4, pitch_rad: 0.1}"), "inline"));
  Renderer r(w);
  for (double t : {0.0, 0.7, 1.5, 3.1}) {
    const Frame f = render(w, r, t, CameraId::Upper);
    int checked = 0;
    for (int c = 0; c < 640; c += 7) {
      const int row = f.gt.boundary_row[static_cast<size_t>(c)];
      ASSERT_GE(row, -1);
      ASSERT_LE(row, 480);
      auto on_carpet = [&](int rr) {
        const auto p = geometry::image_to_field(f.cm, {c + 0.5, rr + 0.5});
        return p && w.own_field().inside_carpet(f.st.robot.to_field(*p));
      };
      if (row > 0 && row < 480) {
        EXPECT_TRUE(on_carpet(row)) << "t " << t << " column " << c;
        EXPECT_FALSE(on_carpet(row - 1)) << "t " << t << " column " << c;
        ++checked;
      }
    }
    EXPECT_GT(checked, 50) << t;
  }
}

TEST(SimRender, RenderedGreenEndsAtTheGroundTruthBoundary)
{
  World w(parse_scenario(clean_scenario("{yaw_amplitude_rad: 0.9, yaw_period_s: 4, pitch_rad: 0.1}"), "inline"));
  Renderer r(w);
  for (double t : {0.0, 1.0, 2.5}) {
    const Frame f = render(w, r, t, CameraId::Upper);
    int good = 0, total = 0;
    for (int c = 0; c < 640; ++c) {
      const int gt = f.gt.boundary_row[static_cast<size_t>(c)];
      if (gt <= 0 || gt >= 479) continue;
      // Scan up from the bottom: the first row that is neither carpet green nor line white.
      int rr = 479;
      while (rr >= 0 && (is_green(pixel(f.yuyv, c, rr)) || is_white(pixel(f.yuyv, c, rr)))) --rr;
      ++total;
      if (std::abs((rr + 1) - gt) <= 1) ++good;
    }
    ASSERT_GT(total, 300);
    EXPECT_GE(good, total * 98 / 100) << "t " << t << ": " << good << " of " << total;
  }
}

TEST(SimRender, ObstacleFootPointIsWhereTheScenarioPutIt)
{
  World w(parse_scenario(
      clean_scenario("{pitch_rad: 0.3}",
                     "robots: [{id: 7, jersey: red, arms: down, path: [{t: 0, x: -1.45, y: 1.7, theta: 1.0}]}]\n"),
      "inline"));
  Renderer r(w);
  const Frame f = render(w, r, 0.0, CameraId::Upper);
  ASSERT_EQ(f.gt.obstacles.size(), 1u);
  const ObstacleTruth& o = f.gt.obstacles[0];
  EXPECT_EQ(o.id, 7u);
  EXPECT_NEAR(o.position_field.x(), -1.45, 1e-12);
  EXPECT_NEAR(o.position_field.y(), 1.7, 1e-12);
  const Eigen::Vector2d rel = f.st.robot.to_robot({-1.45, 1.7});
  EXPECT_NEAR(o.position_robot.x(), rel.x(), 1e-12);
  const auto foot = geometry::field_to_image(f.cm, rel);
  ASSERT_TRUE(foot);
  EXPECT_NEAR(o.foot_image.x(), foot->x(), 1e-6);
  EXPECT_NEAR(o.foot_image.y(), foot->y(), 1e-6);
  ASSERT_TRUE(o.in_image);
  EXPECT_TRUE(geometry::in_image(f.cm, o.foot_image));
  // The rendered robot is there: its left foot (0.055 m beside the centre) is white.
  const Pose2 ob{-1.45, 1.7, 1.0};
  const auto left_foot =
      geometry::field_to_image(f.cm, Eigen::Vector3d(f.st.robot.to_robot(ob.to_field({0.02, 0.055})).x(),
                                                     f.st.robot.to_robot(ob.to_field({0.02, 0.055})).y(), 0.02));
  ASSERT_TRUE(left_foot);
  EXPECT_TRUE(is_white(pixel(f.yuyv, static_cast<int>(left_foot->x()), static_cast<int>(left_foot->y()))));
  // The box's bottom is the lowest non-field pixel in its columns.
  int lowest = -1;
  for (int c = static_cast<int>(o.bbox_px[0]); c < static_cast<int>(o.bbox_px[2]); ++c)
    for (int rr = 479; rr >= 0; --rr)
      if (!is_green(pixel(f.yuyv, c, rr))) {
        lowest = std::max(lowest, rr);
        break;
      }
  EXPECT_NEAR(lowest + 1, o.bbox_px[3], 2.0);
  EXPECT_NEAR(o.visible_height_px, o.bbox_px[3] - o.bbox_px[1], 1e-4);
  EXPECT_GT(o.visible_height_px, 100);
}

TEST(SimRender, CloseObstacleSpansBothCameras)
{
  World w(load_scenario(scenarios_dir() / "close_obstacles.yaml"));
  Renderer r(w);
  const Frame up = render(w, r, 0.0, CameraId::Upper);
  const Frame lo = render(w, r, 0.0, CameraId::Lower);
  ASSERT_FALSE(up.gt.obstacles.empty());
  EXPECT_TRUE(up.gt.obstacles[0].in_image);
  EXPECT_TRUE(lo.gt.obstacles[0].in_image);
  // Feet in the lower image, not in the upper one (the upper box is cut at the bottom edge).
  EXPECT_TRUE(geometry::in_image(lo.cm, lo.gt.obstacles[0].foot_image));
  EXPECT_FALSE(geometry::in_image(up.cm, up.gt.obstacles[0].foot_image));
  EXPECT_FLOAT_EQ(up.gt.obstacles[0].bbox_px[3], 480.0f);
}

TEST(SimRender, LightingAndNoiseFollowTheScenario)
{
  auto mean_y = [](const std::vector<uint8_t>& img) {
    double s = 0;
    for (size_t i = 0; i < img.size(); i += 2) s += img[i];
    return s / static_cast<double>(img.size() / 2);
  };
  World w0(parse_scenario(clean_scenario("{pitch_rad: 0.4}"), "inline"));
  World wb(parse_scenario(clean_scenario("{pitch_rad: 0.4}") + "", "inline"));
  Renderer r0(w0);
  const Frame a = render(w0, r0, 0, CameraId::Lower, 1);
  // Without noise two frame indices give the same image.
  EXPECT_EQ(render(w0, r0, 0, CameraId::Lower, 2).yuyv, a.yuyv);
  // Noise sigma 3: luma differences between two frames have std sqrt(2) * 3.
  World wn(parse_scenario(clean_scenario("{pitch_rad: 0.4}", "", 3.0), "inline"));
  Renderer rn(wn);
  const Frame n1 = render(wn, rn, 0, CameraId::Lower, 1), n2 = render(wn, rn, 0, CameraId::Lower, 2);
  double ss = 0;
  for (size_t i = 0; i < n1.yuyv.size(); i += 2) {
    const double d = static_cast<double>(n1.yuyv[i]) - n2.yuyv[i];
    ss += d * d;
  }
  EXPECT_NEAR(std::sqrt(ss / static_cast<double>(n1.yuyv.size() / 2)), std::sqrt(2.0) * 3.0, 0.4);
  // Brightness 0.5 halves the luma.
  Scenario dark = parse_scenario(clean_scenario("{pitch_rad: 0.4}"), "inline");
  dark.lighting.brightness = 0.5;
  World wd(dark);
  Renderer rd(wd);
  EXPECT_NEAR(mean_y(render(wd, rd, 0, CameraId::Lower, 1).yuyv), 0.5 * mean_y(a.yuyv), 1.0);
}

TEST(SimRender, MotionBlurSmearsAlongRowsWhenTheHeadTurns)
{
  auto gradient = [](const std::vector<uint8_t>& img) {
    double g = 0;
    for (int r = 0; r < 480; ++r)
      for (int c = 0; c + 1 < 640; ++c) g += std::abs(pixel(img, c + 1, r)[0] - pixel(img, c, r)[0]);
    return g;
  };
  const std::string head = "{yaw_amplitude_rad: 1.0, yaw_period_s: 2, pitch_rad: 0.1}";
  World sharp(parse_scenario(clean_scenario(head), "inline"));
  World blurred(parse_scenario(clean_scenario(head, "motion_blur: true\nexposure_s: 0.02\n"), "inline"));
  Renderer rs(sharp), rb(blurred);
  // t = 0: head turning at full speed (pi rad/s): about 37 px of smear.
  EXPECT_LT(gradient(render(blurred, rb, 0.0, CameraId::Upper).yuyv),
            0.6 * gradient(render(sharp, rs, 0.0, CameraId::Upper).yuyv));
  // t = 0.5: head at the turning point, no blur.
  EXPECT_EQ(render(blurred, rb, 0.5, CameraId::Upper).yuyv, render(sharp, rs, 0.5, CameraId::Upper).yuyv);
}
