// Unit tests of the visual obstacle library (§2.2), with config/visual_obstacles.yaml's parameters:
// the clustering on ray-cast synthetic scenes: one obstacle per robot at its feet, none on an empty
// field or on the venue floor beyond the carpet.
#include <gtest/gtest.h>

#include <vector>

#include "services/visual_obstacles/visual_obstacles.hpp"
#include "test/unit/visual_obstacles/detector_test.hpp"
#include "test/unit/visual_obstacles/scene.hpp"

namespace vo = naostack::visual_obstacles;
namespace geo = naostack::geometry;
using namespace vo::test;  // the scene renderer and the detector helpers (detector_test.hpp)

TEST(Clustering, TwoRobotsGiveTwoObstaclesWithTheirCentresOfMass)
{
  const auto cm = upper();
  Scene s;
  add_robot(s, 2.0, -0.6);
  add_robot(s, 2.0, 0.6);
  std::vector<uint8_t> img;
  render(cm, s, img);
  vo::Detector d = detector();
  const auto& r = run(d, cm, 0, img);
  ASSERT_EQ(r.obstacles.size(), 2u);
  const auto& a = r.obstacles[0].foot_field.y() < r.obstacles[1].foot_field.y() ? r.obstacles[0] : r.obstacles[1];
  const auto& b = &a == &r.obstacles[0] ? r.obstacles[1] : r.obstacles[0];
  EXPECT_NEAR(a.foot_field.y(), reported_foot(cm, {1.94, -0.6}).y(), 0.05);
  EXPECT_NEAR(b.foot_field.y(), reported_foot(cm, {1.94, 0.6}).y(), 0.05);
  const auto pa = *geo::field_to_image(cm, Eigen::Vector2d(1.94, -0.6));
  EXPECT_NEAR(a.center_image.x(), pa.x(), 6.0);  // centre of mass of the spots, in the image
  EXPECT_LT(a.center_image.y(), a.foot_image.y());
}

TEST(Detection, EmptyFieldWithLinesAndJunctionsHasNoObstacles)
{
  for (const auto& cm : {upper(), lower()}) {
    Scene s;
    s.lines.push_back({{0.3, -3}, {6, -3}});  // side line
    s.lines.push_back({{0.3, 3}, {6, 3}});
    s.lines.push_back({{1.5, -3}, {1.5, 3}});  // a line across with T-junctions
    s.lines.push_back({{0.6, 0}, {3.5, 0}});   // crossing it: an X junction at (1.5, 0)
    s.lines.push_back({{3.0, -1}, {3.0, 1}});
    std::vector<uint8_t> img;
    render(cm, s, img);
    vo::Detector d = detector();
    const auto& r = run(d, cm, cm.height_m() > 0.48 ? 0 : 1, img);
    EXPECT_TRUE(r.obstacles.empty()) << "spots " << r.stats.spots;
    EXPECT_TRUE(d.stitch_buffer().empty());
  }
}

TEST(Clustering, VenueFloorAboveASlantedCarpetEdgeIsNoObstacleButARobotOnAFieldLineIs)
{
  const auto cm = upper();
  std::vector<uint8_t> img;
  Scene s;
  // The carpet ends at y = -1 m (to the right, seen slanted in the image); beyond it grey venue
  // floor up to a wall. No field boundary given: the floor is scanned, passes the height check
  // (floor, then wall, up to the horizon) and has a carpet-green row below its foot — but no green
  // beside its foot along the carpet's edge.
  s.boxes.push_back({{1.5, -4.0, 0.0}, {8.0, -1.0, 0.002}, vo::test::kGrey});
  s.boxes.push_back({{1.5, -4.1, 0.0}, {8.0, -4.0, 1.5}, vo::test::kGrey});
  // A robot standing on a field line, 2.5 m ahead.
  add_robot(s, 2.5, 0.4);
  s.lines.push_back({{2.44, -0.5}, {2.44, 1.5}});
  render(cm, s, img);
  vo::Detector d = detector();
  const auto& r = run(d, cm, 0, img);
  EXPECT_GT(r.stats.off_field, 0);
  ASSERT_EQ(r.obstacles.size(), 1u);
  const Eigen::Vector2d foot = reported_foot(cm, {2.5 - 0.06, 0.4});
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), foot.x(), 0.08);
  EXPECT_NEAR(r.obstacles[0].foot_field.y(), foot.y(), 0.06);
}

// The upper image's one cluster is dropped as too narrow by the shipped parameters, and with
// `width` (a minimum width) set to 0 it is the one obstacle.
void expect_narrow_unless_zero(const geo::CameraMatrix& cm, const std::vector<uint8_t>& img, double vo::Params::*width)
{
  vo::Params p = params();
  vo::Detector d = detector(p);
  const auto& r = run(d, cm, 0, img);
  EXPECT_TRUE(r.obstacles.empty());
  EXPECT_GT(r.stats.narrow, 0);
  p.*width = 0.0;
  vo::Detector all = detector(p);
  EXPECT_EQ(run(all, cm, 0, img).obstacles.size(), 1u);
}

TEST(Clustering, UpperImageClusterOfOneGridColumnCloseByIsDropped)
{
  const auto cm = upper();
  std::vector<uint8_t> img;
  Scene s;
  // 65 mm wide at 1.6 m: only one grid column's cross fits inside it, and one column (8 px)
  // spans less than min_width_m there.
  s.boxes.push_back({{1.6, 0.2, 0.0}, {1.63, 0.265, 0.6}});
  render(cm, s, img);
  expect_narrow_unless_zero(cm, img, &vo::Params::min_width_m);
}

TEST(Clustering, UpperImageClusterCutByTheImageSideNeedsBothLegsInView)
{
  const auto cm = upper();
  // The ground point at the image's right border, 1.6 m ahead.
  const auto centre = geo::field_to_image(cm, Eigen::Vector2d(1.6, 0.0));
  ASSERT_TRUE(centre);
  const auto border = geo::image_to_field(cm, {639.5, centre->y()});
  ASSERT_TRUE(border);
  const double yb = border->y();  // right of the image: smaller y
  auto scene_with = [&](double inside_m) {
    // A box reaching 0.3 m beyond the right side, inside_m of it in view.
    Scene s;
    s.boxes.push_back({{1.6, yb - 0.3, 0.0}, {1.63, yb + inside_m, 0.6}});
    std::vector<uint8_t> img;
    render(cm, s, img);
    return img;
  };
  // 0.09 m in view: wider than min_width_m, but what a close robot beyond the side shows of an
  // arm or of the gap under its torso, not both legs: dropped.
  ASSERT_GT(params().border_min_width_m, 0.09 + 0.02);
  expect_narrow_unless_zero(cm, scene_with(0.09), &vo::Params::border_min_width_m);
  // 0.25 m in view (a robot's legs): kept.
  vo::Detector d2 = detector();
  EXPECT_EQ(run(d2, cm, 0, scene_with(0.25)).obstacles.size(), 1u);
}
