// Rendered images and their ground truth: the image shows what the truth says, the truth is the
// projection of the world, and the same scenario and seed give the same bytes.
#include <algorithm>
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

// ---- the scenario's look (NAO robots, shadows, light, camera effects) ----------------------------

namespace {
// The clean scene with a look and robots; no noise.
World look_world(const std::string& look, const std::string& robots, const std::string& head = "{pitch_rad: 0.3}",
                 const std::string& lighting = "")
{
  std::string s = clean_scenario(head, "look: " + look + "\n" + (robots.empty() ? "" : "robots:\n" + robots));
  if (!lighting.empty()) s.replace(s.find("lighting: {"), 11, "lighting: {" + lighting + ", ");
  return World(parse_scenario(s, "inline"));
}
double mean_of(const std::vector<uint8_t>& img, size_t offset, size_t stride)
{
  double s = 0;
  size_t n = 0;
  for (size_t i = offset; i < img.size(); i += stride, ++n) s += img[i];
  return s / static_cast<double>(n);
}
}  // namespace

TEST(SimRenderLook, SameScenarioAndSeedGiveIdenticalBytes)
{
  const Scenario s = load_scenario(scenarios_dir() / "nao_crowded.yaml");
  ASSERT_TRUE(s.look.enabled);
  World w1(s), w2(s);
  Renderer r1(w1), r2(w2);
  for (auto cam : {CameraId::Upper, CameraId::Lower}) {
    const Frame a = render(w1, r1, 3.7, cam, 17), b = render(w2, r2, 3.7, cam, 17);
    EXPECT_EQ(a.yuyv, b.yuyv);
    EXPECT_EQ(a.gt.boundary_hidden, b.gt.boundary_hidden);
  }
  Scenario other = s;
  other.seed = 99;  // carpet, people and noise follow the seed
  World w3(other);
  Renderer r3(w3);
  EXPECT_NE(render(w3, r3, 3.7, CameraId::Upper, 17).yuyv, render(w1, r1, 3.7, CameraId::Upper, 17).yuyv);
}

TEST(SimRenderLook, NaoRobotIsExactlyInsideItsTruthBoxInEveryPosture)
{
  // 1.2 m ahead of the camera; the image with the robot minus the image without it is the robot:
  // every changed pixel lies inside the truth box, and each side of the box touches one.
  World empty = look_world("{robots: nao}", "");
  Renderer re(empty);
  const Frame bare = render(empty, re, 0.1, CameraId::Upper);
  for (const char* pose : {"standing", "walking", "fallen_front", "fallen_back", "fallen_side"}) {
    World w = look_world("{robots: nao}", std::string("  - {id: 3, jersey: red, arms: wide, pose: ") + pose +
                                              ", path: [{t: 0, x: -1.565, y: 1.418, theta: 0.5}]}\n");
    Renderer r(w);
    const Frame f = render(w, r, 0.1, CameraId::Upper);
    ASSERT_EQ(f.gt.obstacles.size(), 1u);
    const ObstacleTruth& o = f.gt.obstacles[0];
    ASSERT_TRUE(o.in_image) << pose;
    int lo_c = 640, hi_c = -1, lo_r = 480, hi_r = -1, outside = 0, changed = 0;
    for (int rr = 0; rr < 480; ++rr)
      for (int c = 0; c < 640; ++c) {
        if (pixel(f.yuyv, c, rr)[0] == pixel(bare.yuyv, c, rr)[0]) continue;
        ++changed;
        lo_c = std::min(lo_c, c), hi_c = std::max(hi_c, c), lo_r = std::min(lo_r, rr), hi_r = std::max(hi_r, rr);
        if (c < o.bbox_px[0] - 1 || c > o.bbox_px[2] || rr < o.bbox_px[1] - 1 || rr > o.bbox_px[3]) ++outside;
      }
    EXPECT_GT(changed, 1500) << pose;
    EXPECT_EQ(outside, 0) << pose;
    EXPECT_NEAR(lo_c, o.bbox_px[0], 2.0) << pose;
    EXPECT_NEAR(hi_c + 1, o.bbox_px[2], 2.0) << pose;
    EXPECT_NEAR(lo_r, o.bbox_px[1], 2.0) << pose;
    EXPECT_NEAR(hi_r + 1, o.bbox_px[3], 2.0) << pose;
    const bool fallen = std::string(pose).rfind("fallen", 0) == 0;
    EXPECT_EQ(o.posture == RobotPose::FallenFront || o.posture == RobotPose::FallenBack ||
                  o.posture == RobotPose::FallenSide,
              fallen);
    // The foot point: a robot lying on its front or back covers its ground position (on its side
    // the floor may show between hip and shoulder); a standing one stands on it.
    if (fallen) {
      EXPECT_GT(o.foot_image.x(), o.bbox_px[0]) << pose;
      EXPECT_LT(o.foot_image.x(), o.bbox_px[2]) << pose;
      EXPECT_GT(o.foot_image.y(), o.bbox_px[1]) << pose;
      EXPECT_LT(o.foot_image.y(), o.bbox_px[3]) << pose;
      if (o.posture != RobotPose::FallenSide) {
        EXPECT_NE(pixel(f.yuyv, static_cast<int>(o.foot_image.x()), static_cast<int>(o.foot_image.y()))[0],
                  pixel(bare.yuyv, static_cast<int>(o.foot_image.x()), static_cast<int>(o.foot_image.y()))[0])
            << pose;
      }
      EXPECT_LT(o.visible_height_px, 200) << pose;
    } else {
      // The centre of the footprint, above the nearer toes.
      EXPECT_GT(o.foot_image.x(), o.bbox_px[0]) << pose;
      EXPECT_LT(o.foot_image.x(), o.bbox_px[2]) << pose;
      EXPECT_LT(o.foot_image.y(), o.bbox_px[3]) << pose;
      EXPECT_GT(o.foot_image.y(), o.bbox_px[3] - 40) << pose;
      EXPECT_GT(o.visible_height_px, 280) << pose;
    }
  }
}

TEST(SimRenderLook, WalkingLegsSwingAndAFallenRobotLiesOnTheFloor)
{
  World w = look_world("{robots: nao}",
                       "  - {id: 1, jersey: red, pose: walking, path: [{t: 0, x: 0, y: 0}]}\n"
                       "  - {id: 2, jersey: red, pose: fallen_back, path: [{t: 0, x: 1, y: 0}]}\n"
                       "  - {id: 3, jersey: red, path: [{t: 0, x: 2, y: 0}]}\n");
  WorldState a, b;
  w.at(0.0, a);
  w.at(0.25, b);  // half a 2 Hz step later: the other leg ahead
  std::vector<Solid> sa, sb;
  w.solids(a, sa);
  w.solids(b, sb);
  ASSERT_EQ(sa.size(), sb.size());
  double moved[3] = {0, 0, 0}, lowest = 1e9, highest = -1e9;
  for (size_t i = 0; i < sa.size(); ++i) {
    if (sa[i].obstacle < 0) continue;
    moved[sa[i].obstacle] = std::max(moved[sa[i].obstacle], (sa[i].centre - sb[i].centre).norm());
    if (sa[i].obstacle == 1) {
      const Eigen::Vector3d e = (sa[i].rot * sa[i].half.asDiagonal()).rowwise().norm();
      lowest = std::min(lowest, sa[i].centre.z() - e.z());
      highest = std::max(highest, sa[i].centre.z() + e.z());
    }
  }
  EXPECT_GT(moved[0], 0.02);  // the walker's feet and hands
  EXPECT_EQ(moved[1], 0.0);
  EXPECT_EQ(moved[2], 0.0);
  EXPECT_NEAR(lowest, 0.0, 0.005);  // lying on the floor (boxes' corners are below their ellipse bound)
  EXPECT_LT(highest, 0.3);
}

TEST(SimRenderLook, ShadowsDarkenTheCarpetButLeaveTheBoundaryWhereTheEdgeIs)
{
  // Low light from beyond the left side line: people there throw long shadows over the edge.
  const std::string light = "{robots: nao, people: 40, light: {azimuth_deg: 100, elevation_deg: 25, shadows: ";
  World ws = look_world(light + "0.55}}", "", "{pitch_rad: 0.05}");
  World wn = look_world(light + "0.0}}", "", "{pitch_rad: 0.05}");
  Renderer rs(ws), rn(wn);
  int shadowed_edge = 0, checked = 0, beyond = 0;
  for (double t : {0.0, 1.0}) {
    const Frame s = render(ws, rs, t, CameraId::Upper), n = render(wn, rn, t, CameraId::Upper);
    EXPECT_EQ(s.gt.boundary_row, n.gt.boundary_row);
    for (int c = 0; c < 640; ++c) {
      const int row = s.gt.boundary_row[static_cast<size_t>(c)];
      if (row <= 0 || row >= 478 || s.gt.boundary_hidden[static_cast<size_t>(c)]) continue;
      ++checked;
      const auto below = pixel(s.yuyv, c, row + 1), lit = pixel(n.yuyv, c, row + 1);
      EXPECT_TRUE(is_green(below)) << "t " << t << " column " << c;  // still carpet green
      if (!is_green(pixel(s.yuyv, c, row - 1))) ++beyond;            // the floor (or a green shirt)
      if (below[0] < 0.7 * lit[0]) ++shadowed_edge;
    }
  }
  EXPECT_GT(checked, 600);
  EXPECT_GT(beyond, checked * 95 / 100);
  EXPECT_GT(shadowed_edge, 40);  // the edge does lie in shadows
}

TEST(SimRenderLook, BoundaryHiddenWhereASolidCoversTheEdge)
{
  // A robot on the border between us and the edge hides the edge in its columns, only there.
  World w = look_world("{robots: nao}", "  - {id: 1, jersey: blue, path: [{t: 0, x: -1.5, y: 3.3, theta: 0}]}\n",
                       "{pitch_rad: 0.05}");
  World e = look_world("{robots: nao}", "", "{pitch_rad: 0.05}");
  Renderer r(w), re(e);
  const Frame f = render(w, r, 0.0, CameraId::Upper), bare = render(e, re, 0.0, CameraId::Upper);
  const ObstacleTruth& o = f.gt.obstacles.at(0);
  ASSERT_TRUE(o.in_image);
  int hidden = 0;
  for (int c = 0; c < 640; ++c) {
    const int row = f.gt.boundary_row[static_cast<size_t>(c)];
    if (!f.gt.boundary_hidden[static_cast<size_t>(c)]) {
      if (row >= 0 && row < 480 && (c < o.bbox_px[0] - 1 || c > o.bbox_px[2])) {
        EXPECT_EQ(pixel(f.yuyv, c, row), pixel(bare.yuyv, c, row)) << c;
      }
      continue;
    }
    ++hidden;
    EXPECT_GE(c, o.bbox_px[0] - 1);
    EXPECT_LE(c, o.bbox_px[2]);
    EXPECT_NE(pixel(f.yuyv, c, row)[0], pixel(bare.yuyv, c, row)[0]) << c;  // the robot is drawn there
  }
  EXPECT_GT(hidden, 15);
  EXPECT_EQ(std::count(bare.gt.boundary_hidden.begin(), bare.gt.boundary_hidden.end(), 1), 0);
}

TEST(SimRenderLook, ExposureAndWhiteBalanceDrift)
{
  World w = look_world(
      "{robots: nao, exposure_drift: {amplitude: 0.3, period_s: 5}, "
      "white_balance_drift: {amplitude: 12, period_s: 7}}",
      "", "{pitch_rad: 0.4}");
  World still = look_world("{robots: nao}", "", "{pitch_rad: 0.4}");
  Renderer r(w), rs(still);
  double y_min = 1e9, y_max = 0, u_min = 1e9, u_max = 0;
  const double y0 = mean_of(render(still, rs, 0, CameraId::Lower).yuyv, 0, 2);
  for (double t = 0; t < 7; t += 0.5) {
    const Frame f = render(w, r, t, CameraId::Lower);
    const double y = mean_of(f.yuyv, 0, 2), u = mean_of(f.yuyv, 1, 4);
    y_min = std::min(y_min, y), y_max = std::max(y_max, y), u_min = std::min(u_min, u), u_max = std::max(u_max, u);
    EXPECT_NEAR(y, y0 * f.st.brightness, 1.5) << t;  // the gain the state names
    EXPECT_EQ(mean_of(render(still, rs, t, CameraId::Lower).yuyv, 0, 2), y0);
  }
  EXPECT_GT(y_max / y_min, 1.25);
  EXPECT_GT(u_max - u_min, 12);
}

TEST(SimRenderLook, OverExposedWhiteLosesItsColour)
{
  // Looking up at white walls with a white balance offset: at gain 2 the walls clip and their
  // chroma fades to neutral; at gain 1 the offset shows.
  const std::string look = "{robots: nao, walls: white}";
  World bright = look_world(look, "", "{pitch_rad: -0.5}", "brightness: 2.0, white_balance_u: 10");
  World normal = look_world(look, "", "{pitch_rad: -0.5}", "white_balance_u: 10");
  Renderer rb(bright), rn(normal);
  const Frame b = render(bright, rb, 0, CameraId::Upper), n = render(normal, rn, 0, CameraId::Upper);
  int clipped = 0, offset = 0;
  for (int rr = 0; rr < 480; ++rr)
    for (int c = 0; c < 640; c += 2) {
      const auto pb = pixel(b.yuyv, c, rr), pn = pixel(n.yuyv, c, rr);
      if (pb[0] == 255 && pixel(b.yuyv, c + 1, rr)[0] == 255) {
        ++clipped;
        EXPECT_NEAR(pb[1], 128, 1) << c << " " << rr;
        if (pn[1] >= 137) ++offset;
      }
    }
  EXPECT_GT(clipped, 5000);
  EXPECT_GT(offset, clipped / 2);
}

TEST(SimRenderLook, JpegBlocksQuantiseEachBlocksMeanLuma)
{
  World j = look_world("{robots: nao, carpet: {texture: 0.1}, jpeg: {step: 8}}", "", "{pitch_rad: 0.4}");
  World p = look_world("{robots: nao, carpet: {texture: 0.1}}", "", "{pitch_rad: 0.4}");
  Renderer rj(j), rp(p);
  auto on_grid = [](const std::vector<uint8_t>& img) {
    int n = 0, total = 0;
    for (int br = 0; br < 480; br += 8)
      for (int bc = 0; bc < 640; bc += 8, ++total) {
        int s = 0;
        for (int rr = br; rr < br + 8; ++rr)
          for (int c = bc; c < bc + 8; ++c) s += pixel(img, c, rr)[0];
        if (std::fmod(s / 64.0, 8.0) < 1.0) ++n;
      }
    return static_cast<double>(n) / total;
  };
  EXPECT_GT(on_grid(render(j, rj, 0, CameraId::Lower).yuyv), 0.99);
  EXPECT_LT(on_grid(render(p, rp, 0, CameraId::Lower).yuyv), 0.3);
}
