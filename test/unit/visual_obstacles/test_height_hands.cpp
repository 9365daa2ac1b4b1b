// Unit tests of the visual obstacle library (§2.2), with config/visual_obstacles.yaml's parameters:
// the height check and the hand removal on ray-cast synthetic scenes with known geometry.
#include <gtest/gtest.h>

#include <vector>

#include "services/visual_obstacles/visual_obstacles.hpp"
#include "test/unit/visual_obstacles/detector_test.hpp"
#include "test/unit/visual_obstacles/scene.hpp"

namespace vo = naostack::visual_obstacles;
namespace geo = naostack::geometry;
using namespace vo::test;  // the scene renderer and the detector helpers (detector_test.hpp)

TEST(HeightCheck, TallObstacleHasItsFootAndHeightLowOneIsDiscarded)
{
  const auto cm = upper();
  Scene s;
  // A box whose front face is at x = 2.0 m, 0.4 m tall (below the camera: the scan ends in green).
  s.boxes.push_back({{2.0, -0.15, 0}, {2.3, 0.15, 0.4}});
  std::vector<uint8_t> img;
  render(cm, s, img);
  vo::Detector d = detector();
  const auto& r = run(d, cm, 0, img);
  int kept = 0;
  for (const auto& sp : r.spots) {
    if (sp.state != vo::Spot::State::kept) continue;
    ++kept;
    EXPECT_NEAR(sp.foot_field.x(), 2.0, 0.03);
    EXPECT_NEAR(sp.height_m, 0.4, 0.02);
    EXPECT_FALSE(sp.top_at_border);
  }
  EXPECT_GT(kept, 3);
  ASSERT_EQ(r.obstacles.size(), 1u);
  const Eigen::Vector2d foot = reported_foot(cm, {2.0, 0.0});
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), foot.x(), 0.05);
  EXPECT_NEAR(r.obstacles[0].foot_field.y(), foot.y(), 0.05);
  EXPECT_NEAR(r.obstacles[0].width_m, 0.3, 0.1);
  EXPECT_NEAR(r.obstacles[0].height_m, 0.4, 0.02);

  // Same footprint, 0.15 m tall: every spot fails the height check.
  Scene low;
  low.boxes.push_back({{2.0, -0.15, 0}, {2.3, 0.15, 0.15}});
  render(cm, low, img);
  const auto& r2 = run(d, cm, 0, img);
  EXPECT_GT(r2.stats.spots, 0);
  EXPECT_EQ(r2.stats.too_low, r2.stats.spots);
  EXPECT_TRUE(r2.obstacles.empty());
}

TEST(HeightCheck, ScanStopsAtTheHorizonForObstaclesTallerThanTheCamera)
{
  const auto cm = upper();
  Scene s;
  add_robot(s, 2.5, 0.0);  // 0.58 m, above the upper camera
  std::vector<uint8_t> img;
  render(cm, s, img);
  vo::Detector d = detector();
  const auto& r = run(d, cm, 0, img);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.obstacles[0].height_m, cm.height_m(), 0.02);
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), reported_foot(cm, {2.5 - 0.06, 0.0}).x(), 0.06);
}

TEST(HeightCheck, ShortGreenGapsDoNotEndTheScanALongGreenPatchDoes)
{
  const auto cm = upper();
  std::vector<uint8_t> img;
  vo::Detector d = detector();
  // A 1 cm green band inside a white box: shorter than a green patch, the scan goes through.
  Scene s;
  s.boxes.push_back({{2.0, -0.15, 0}, {2.3, 0.15, 0.40}});
  s.boxes.push_back({{1.99, -0.16, 0.2}, {1.995, 0.16, 0.204}, vo::test::kGreen});
  render(cm, s, img);
  const auto& r = run(d, cm, 0, img);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.obstacles[0].height_m, 0.40, 0.02);
  // A 15 cm green band (a jersey) ends the scan: the white part below is what counts.
  Scene j;
  j.boxes.push_back({{2.0, -0.15, 0}, {2.3, 0.15, 0.40}});
  j.boxes.push_back({{1.99, -0.16, 0.25}, {1.995, 0.16, 0.40}, vo::test::kJersey});
  render(cm, j, img);
  const auto& r2 = run(d, cm, 0, img);
  ASSERT_EQ(r2.obstacles.size(), 1u);
  EXPECT_NEAR(r2.obstacles[0].height_m, 0.25, 0.02);
}

TEST(Detection, RobotWithGreenJerseyIsFoundOnceAtItsFeet)
{
  const auto cm = upper();
  Scene s;
  add_robot(s, 2.0, 0.3, vo::test::kJersey);
  std::vector<uint8_t> img;
  render(cm, s, img);
  vo::Detector d = detector();
  const auto& r = run(d, cm, 0, img);
  ASSERT_EQ(r.obstacles.size(), 1u);
  const Eigen::Vector2d foot = reported_foot(cm, {2.0 - 0.06, 0.3});
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), foot.x(), 0.06);
  EXPECT_NEAR(r.obstacles[0].foot_field.y(), foot.y(), 0.05);
  EXPECT_NEAR(r.obstacles[0].height_m, 0.30, 0.03);  // legs up to the jersey
}

TEST(HandRemoval, HandSpotsAboveTheGroundAreBannedFromTheLowestSpot)
{
  const auto cm = upper();
  Scene s;
  add_robot(s, 1.6, 0.0);
  // An arm hanging beside the body, away from it at the bottom: a hand blob at 0.18..0.36 m
  // height, joined to the leg's side, reaching 0.24 m left of the body's centre.
  s.boxes.push_back({{1.55, 0.12, 0.18}, {1.65, 0.24, 0.36}});
  std::vector<uint8_t> img;
  render(cm, s, img);

  vo::Params no_ban = params();
  no_ban.hand_reach_m = 0.0;
  vo::Detector without = detector(no_ban);
  const auto& r0 = run(without, cm, 0, img);
  EXPECT_EQ(r0.stats.hands, 0);
  ASSERT_GE(r0.obstacles.size(), 2u);  // the hand is a (wrong, far) obstacle of its own
  double far = 0;
  for (const auto& o : r0.obstacles) far = std::max(far, o.foot_field.x());
  EXPECT_GT(far, 2.0);

  vo::Detector with = detector();
  const auto& r = run(with, cm, 0, img);
  EXPECT_GT(r.stats.hands, 0);
  EXPECT_GT(count_state(r, vo::Spot::State::hand), 0);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), reported_foot(cm, {1.6 - 0.06, 0.0}).x(), 0.05);
  for (const auto& sp : r.spots) {
    if (sp.state == vo::Spot::State::hand) {
      EXPECT_GT(sp.foot_field.x(), 2.0);
    }
  }
}

TEST(HandRemoval, AFartherRobotInsideTheBanAreaButSeparatedByGreenIsKept)
{
  const auto cm = upper();
  Scene s;
  add_robot(s, 1.6, 0.0);
  add_robot(s, 4.0, 0.7);  // in the image beside the near robot, within its hand area
  std::vector<uint8_t> img;
  render(cm, s, img);
  vo::Detector d = detector();
  const auto& r = run(d, cm, 0, img);
  ASSERT_EQ(r.obstacles.size(), 2u);
  const Eigen::Vector2d foot = reported_foot(cm, {3.94, 0.7});
  EXPECT_NEAR(r.obstacles[1].foot_field.x(), foot.x(), 0.15);
  EXPECT_NEAR(r.obstacles[1].foot_field.y(), foot.y(), 0.1);
  // It is inside the near robot's ban area: without the green between them it would be banned.
  const auto near_px = *geo::field_to_image(cm, Eigen::Vector2d(1.54, 0.0));
  const auto far_px = *geo::field_to_image(cm, Eigen::Vector2d(3.94, 0.7));
  EXPECT_LT(std::abs(far_px.x() - near_px.x()),
            0.3 * cm.intrinsics.focal_px_x / 1.54 + 0.14 * cm.intrinsics.focal_px_x / 1.54);
}

TEST(HandRemoval, ARobotBesideTheBanAreaIsKept)
{
  const auto cm = upper();
  Scene s;
  add_robot(s, 1.6, 0.0);
  add_robot(s, 2.6, 0.9);  // further away, well outside the first robot's hand area
  std::vector<uint8_t> img;
  render(cm, s, img);
  vo::Detector d = detector();
  const auto& r = run(d, cm, 0, img);
  ASSERT_EQ(r.obstacles.size(), 2u);
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), reported_foot(cm, {1.54, 0.0}).x(), 0.06);
  const Eigen::Vector2d beside = reported_foot(cm, {2.54, 0.9});
  EXPECT_NEAR(r.obstacles[1].foot_field.x(), beside.x(), 0.1);
  EXPECT_NEAR(r.obstacles[1].foot_field.y(), beside.y(), 0.08);
}
