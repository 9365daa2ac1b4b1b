// Unit tests of the visual obstacle library (§2.2), with config/visual_obstacles.yaml's parameters:
// the stitching of lower-image obstacles into the next upper image, on ray-cast synthetic scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "services/visual_obstacles/visual_obstacles.hpp"
#include "test/unit/visual_obstacles/detector_test.hpp"
#include "test/unit/visual_obstacles/scene.hpp"

namespace vo = naostack::visual_obstacles;
namespace geo = naostack::geometry;
using namespace vo::test;  // the scene renderer and the detector helpers (detector_test.hpp)

TEST(Stitching, LowerImageObstacleIsBufferedAndCompletedInTheNextUpperImage)
{
  const auto lo = lower();
  const auto up = upper();
  std::vector<uint8_t> img;
  vo::Detector d = detector();

  // A robot 0.9 m ahead: the lower image shows its feet but cuts it below the minimum height.
  Scene s;
  add_robot(s, 0.96, 0.0);
  render(lo, s, img);
  const auto& rl = run(d, lo, 1, img, {0, 0, 0}, 1'000'000'000);
  EXPECT_TRUE(rl.obstacles.empty());
  ASSERT_EQ(d.stitch_buffer().size(), 1u);
  const auto sc = d.stitch_buffer()[0];
  const Eigen::Vector2d foot = reported_foot(lo, {0.9, 0.0});
  EXPECT_NEAR(sc.foot_robot.x(), foot.x(), 0.04);
  EXPECT_LT(sc.visible_height_m, 0.2);

  // The robot walked 0.1 m forward before the upper image: the obstacle is now 0.8 m ahead.
  Scene s2;
  add_robot(s2, 0.86, 0.0);
  render(up, s2, img);
  const auto& ru = run(d, up, 0, img, {0.1, 0, 0}, 1'016'000'000);
  ASSERT_EQ(ru.obstacles.size(), 1u);
  const auto& o = ru.obstacles[0];
  EXPECT_TRUE(o.stitched);
  EXPECT_EQ(o.camera, 1);
  EXPECT_NEAR(o.foot_field.x(), foot.x() - 0.1, 0.04);  // the lower image's foot point, 0.1 m walked
  EXPECT_NEAR(o.foot_field.y(), foot.y(), 0.04);
  EXPECT_GE(o.height_m, 0.2);
  EXPECT_EQ(ru.stats.stitched, 1);
  EXPECT_TRUE(d.stitch_buffer().empty());  // used once
}

TEST(Stitching, UpperImageAloneDoesNotReportAnObstacleWhoseFootIsCut)
{
  const auto up = upper();
  std::vector<uint8_t> img;
  Scene s;
  add_robot(s, 0.86, 0.0);
  render(up, s, img);
  vo::Detector d = detector();
  const auto& r = run(d, up, 0, img);
  EXPECT_GT(r.stats.spots, 0);
  EXPECT_TRUE(r.obstacles.empty());
  EXPECT_EQ(r.stats.no_foot + r.stats.hands, r.stats.spots);  // cut feet, and what they ban
}

TEST(Stitching, ShortObstacleEndingBetweenTheImagesIsNotStitched)
{
  const auto lo = lower();
  const auto up = upper();
  std::vector<uint8_t> img;
  vo::Detector d = detector();
  Scene s;
  // 0.14 m tall at 1.1 m: cut by the lower image's top border, ends low in the upper image.
  s.boxes.push_back({{1.1, -0.15, 0}, {1.13, 0.15, 0.14}});
  render(lo, s, img);
  run(d, lo, 1, img);
  ASSERT_EQ(d.stitch_buffer().size(), 1u);
  render(up, s, img);
  const auto& r = run(d, up, 0, img, {}, 1'010'000'000);
  EXPECT_EQ(r.stats.stitch_tried, 1);
  EXPECT_TRUE(r.obstacles.empty());
}

TEST(Stitching, StaleCandidatesAreDropped)
{
  const auto lo = lower();
  const auto up = upper();
  std::vector<uint8_t> img;
  vo::Detector d = detector();
  Scene s;
  add_robot(s, 0.96, 0.0);
  render(lo, s, img);
  run(d, lo, 1, img, {}, 1'000'000'000);
  ASSERT_EQ(d.stitch_buffer().size(), 1u);
  render(up, s, img);
  const auto& r = run(d, up, 0, img, {}, 2'000'000'000);  // 1 s later
  EXPECT_EQ(r.stats.stitch_tried, 0);
  EXPECT_TRUE(r.obstacles.empty());
}

TEST(Stitching, RobotWhoseNearLegPassesInTheLowerImageIsOneObstacleAndNoCandidate)
{
  const auto lo = lower();
  std::vector<uint8_t> img;
  Scene s;
  // Legs 0.2 m apart in depth: the near one is seen tall enough below the lower image's top
  // border, the far one is cut below the minimum height. One robot: one obstacle at the near
  // leg, nothing buffered for the upper image.
  s.boxes.push_back({{0.72, -0.10, 0.0}, {0.80, -0.02, 0.5}});
  s.boxes.push_back({{0.90, 0.02, 0.0}, {0.98, 0.10, 0.5}});
  render(lo, s, img);
  vo::Detector d = detector();
  const auto& r = run(d, lo, 1, img);
  EXPECT_GT(count_state(r, vo::Spot::State::kept), 0);
  EXPECT_GT(count_state(r, vo::Spot::State::buffered), 0);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), reported_foot(lo, {0.72, -0.06}).x(), 0.03);
  EXPECT_TRUE(d.stitch_buffer().empty());
}

TEST(Stitching, UpperImageObstacleOfABufferedRobotIsReplacedByTheStitchedOne)
{
  const auto lo = lower();
  const auto up = upper();
  std::vector<uint8_t> img;
  vo::Detector d = detector();
  // Feet 1.3 m ahead: at the lower image's top border (buffered) and just inside the upper image,
  // which finds the robot itself. Found once, through stitching, at the lower image's foot point.
  Scene s;
  add_robot(s, 1.36, 0.0);
  render(lo, s, img);
  run(d, lo, 1, img, {}, 1'000'000'000);
  ASSERT_EQ(d.stitch_buffer().size(), 1u);
  render(up, s, img);
  vo::Detector alone = detector();
  ASSERT_EQ(run(alone, up, 0, img).obstacles.size(), 1u);  // the upper image alone finds it
  const auto& r = run(d, up, 0, img, {}, 1'016'000'000);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_TRUE(r.obstacles[0].stitched);
  EXPECT_EQ(r.obstacles[0].camera, 1);
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), reported_foot(lo, {1.3, 0.0}).x(), 0.04);
  EXPECT_EQ(r.stats.stitched, 1);
}

TEST(Stitching, TwoCandidatesOfOneRobotTakeOverItsUpperImageObstacleOnce)
{
  const auto lo = lower();
  const auto up = upper();
  std::vector<uint8_t> img;
  // Clusters this small split one robot's lower-image spots into several candidates (its legs),
  // while the upper image still sees one obstacle.
  vo::Params p = params();
  p.cluster_distance_m = 0.08;
  vo::Detector d = detector(p);
  Scene s;
  add_robot(s, 1.36, 0.0);
  render(lo, s, img);
  run(d, lo, 1, img, {}, 1'000'000'000);
  ASSERT_GE(d.stitch_buffer().size(), 2u);
  render(up, s, img);
  vo::Detector alone = detector(p);
  const size_t own = run(alone, up, 0, img).obstacles.size();
  ASSERT_GE(own, 1u);
  const auto& r = run(d, up, 0, img, {}, 1'016'000'000);
  // Every candidate lands on one of the upper image's own obstacles: none is added beside them.
  EXPECT_EQ(r.obstacles.size(), own);
  int stitched = 0;
  for (const auto& o : r.obstacles) stitched += o.stitched;
  EXPECT_GE(stitched, 1);
  EXPECT_EQ(r.stats.stitched, stitched);
}

TEST(Stitching, RobotAtTheLowerImagesSideBorderIsStitchedWhereItsBodyIsInTheUpperImage)
{
  const auto lo = lower();
  const auto up = upper();
  std::vector<uint8_t> img;
  vo::Detector d = detector();
  // A robot 0.95 m ahead, 0.6 m to the left: the lower image shows its right leg at its left
  // border, cut by the top border below the minimum height; the columns beside fail the height
  // check early (the leg's edges lean outwards there). The lower image's top corners look further
  // sideways than the upper image's bottom corners: the candidate's middle is left of the upper
  // image, while the robot's inner side is in it.
  Scene s;
  add_robot(s, 0.95, 0.6);
  render(lo, s, img);
  const auto& rl = run(d, lo, 1, img, {}, 1'000'000'000);
  EXPECT_TRUE(rl.obstacles.empty());
  ASSERT_EQ(d.stitch_buffer().size(), 1u);
  const auto sc = d.stitch_buffer()[0];
  EXPECT_LT(sc.foot_image.x(), 2 * params().column_spacing_px);
  const auto middle =
      geo::field_to_image(up, Eigen::Vector3d(sc.foot_robot.x(), sc.foot_robot.y(), sc.visible_height_m));
  ASSERT_TRUE(middle.has_value());
  EXPECT_LT(middle->x(), -10.0);

  render(up, s, img);
  vo::Detector alone = detector();
  EXPECT_TRUE(run(alone, up, 0, img).obstacles.empty());  // its feet are below the upper image
  const auto& r = run(d, up, 0, img, {}, 1'016'000'000);
  ASSERT_EQ(r.obstacles.size(), 1u);
  const auto& o = r.obstacles[0];
  EXPECT_TRUE(o.stitched);
  EXPECT_EQ(o.camera, 1);
  EXPECT_NEAR((o.foot_field - sc.foot_robot).norm(), 0.0, 1e-9);        // the lower image's foot point
  EXPECT_LT((o.foot_field - Eigen::Vector2d(0.95, 0.6)).norm(), 0.15);  // at the leg it saw
  EXPECT_GE(o.height_m, 0.2);
  EXPECT_EQ(r.stats.stitched, 1);
}

TEST(Stitching, FieldLineAtTheLowerImagesCornerIsNotStitchedBesideTheUpperImage)
{
  const auto lo = lower();
  const auto up = upper();
  std::vector<uint8_t> img;
  vo::Detector d = detector();
  // A line running away to the left leaves the lower image through its top-left corner: one grid
  // column's spot there reaches the top border and is buffered. A single column has no sides to
  // continue on where its middle is just left of the upper image (the line goes on up there).
  Scene s;
  s.lines.push_back({{0.2, 0.05}, {0.2 + 4 * std::cos(0.5), 0.05 + 4 * std::sin(0.5)}});
  render(lo, s, img);
  run(d, lo, 1, img, {}, 1'000'000'000);
  ASSERT_EQ(d.stitch_buffer().size(), 1u);
  EXPECT_EQ(d.stitch_buffer()[0].spots, 1);
  render(up, s, img);
  const auto& r = run(d, up, 0, img, {}, 1'016'000'000);
  EXPECT_EQ(r.stats.stitch_tried, 1);
  EXPECT_TRUE(r.obstacles.empty());
}
