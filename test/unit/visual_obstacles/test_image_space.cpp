// The image-space path (Detector::process_image_space, for images without a trusted camera
// pose): synthetic scenes from scene.hpp, rendered with the standing upper camera but detected
// without it, the field boundary at the horizon (the far edge of an endless field).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "test/unit/visual_obstacles/detector_test.hpp"
#include "test/unit/visual_obstacles/scene.hpp"

namespace vo = naostack::visual_obstacles;
namespace geo = naostack::geometry;
using namespace naostack::visual_obstacles::test;

namespace {

// The boundary of an endless field: the horizon, per column (clipped to the image's top).
std::vector<float> horizon_boundary(const geo::CameraMatrix& cm)
{
  std::vector<float> rows(640);
  for (int x = 0; x < 640; ++x) {
    const auto h = geo::horizon_row(cm, x + 0.5);
    rows[static_cast<size_t>(x)] = std::max(0.0f, h ? static_cast<float>(*h) : 0.0f);
  }
  return rows;
}

const vo::Result& run_image_space(vo::Detector& d, const Scene& s, std::vector<uint8_t>& img)
{
  const auto cm = upper();
  render(cm, s, img);
  const auto boundary = horizon_boundary(cm);
  return d.process_image_space(view(img), 0, boundary);
}

// Image row of the near face of a robot's feet (add_robot: legs from x - 0.06), the lowest
// row where it touches the ground.
double foot_row(double x, double y)
{
  const auto px = geo::field_to_image(upper(), Eigen::Vector2d(x - 0.06, y));
  return px ? px->y() : -1;
}

}  // namespace

TEST(ImageSpace, RobotStandingOnTheFieldIsFoundAtItsFootRow)
{
  for (const double x : {2.0, 3.0, 4.5}) {
    ASSERT_LT(foot_row(x, 0.3), 470.0);  // the feet are in the upper image
    Scene s;
    add_robot(s, x, 0.3);
    vo::Detector d = detector();
    std::vector<uint8_t> img;
    const auto& r = run_image_space(d, s, img);
    ASSERT_EQ(r.obstacles.size(), 1u) << "robot at " << x << " m";
    const auto& o = r.obstacles[0];
    EXPECT_TRUE(o.image_only);
    EXPECT_TRUE(std::isnan(o.foot_field.x()));
    EXPECT_NEAR(o.foot_image.y(), foot_row(x, 0.3), 2.0) << "robot at " << x << " m";
    const auto centre = geo::field_to_image(upper(), Eigen::Vector2d(x - 0.06, 0.3));
    ASSERT_TRUE(centre);
    EXPECT_NEAR(o.foot_image.x(), centre->x(), 8.0) << "robot at " << x << " m";
  }
}

// Lines lying on the field (across, and one pointing away from the camera) and a ball-sized box
// are a small share of their rows below the boundary: no obstacle. The same box as tall as a
// robot is one.
TEST(ImageSpace, LinesAndALowBoxAreNoObstaclesATallOneIs)
{
  Scene s;
  s.lines.push_back({{1.5, -2.0}, {1.5, 2.0}});
  s.lines.push_back({{1.0, -0.6}, {4.0, -0.6}});
  s.boxes.push_back({{1.8, 0.35, 0.0}, {1.9, 0.45, 0.1}, kWhite});
  vo::Detector d = detector();
  std::vector<uint8_t> img;
  EXPECT_TRUE(run_image_space(d, s, img).obstacles.empty());
  s.boxes.back().hi.z() = 0.6;
  EXPECT_EQ(run_image_space(d, s, img).obstacles.size(), 1u);
}

TEST(ImageSpace, WithoutFieldBoundaryNothingIsFound)
{
  Scene s;
  add_robot(s, 2.0, 0.0);
  vo::Detector d = detector();
  std::vector<uint8_t> img;
  render(upper(), s, img);
  EXPECT_TRUE(d.process_image_space(view(img), 0, {}).obstacles.empty());
  const std::vector<float> bad(320, 0.0f);
  EXPECT_THROW(d.process_image_space(view(img), 0, bad), std::invalid_argument);
}

// A robot's arm raised beside its torso (up to above the camera's height, so that it is tall for
// the rows between its underside and the boundary): without hand removal it is an obstacle of
// its own; with it, one robot.
TEST(ImageSpace, ArmBesideARobotIsItsOwnObstacleOnlyWithoutHandRemoval)
{
  Scene s;
  add_robot(s, 2.5, 0.0);
  s.boxes.push_back({{2.46, 0.14, 0.2}, {2.54, 0.26, 0.62}, kWhite});  // the arm, joined to the torso
  std::vector<uint8_t> img;
  // Hand removal alone: the arm has the robot's body on one side, so the both-sides green rule
  // would drop it as well.
  vo::Params one_side = params();
  one_side.image_green_both_sides = false;
  vo::Params no_hands = one_side;
  no_hands.image_hand_reach_share = 0;  // bans only what lies within the robot's own columns
  vo::Detector without = detector(no_hands);
  EXPECT_EQ(run_image_space(without, s, img).obstacles.size(), 2u);
  vo::Detector by_default = detector();
  EXPECT_EQ(run_image_space(by_default, s, img).obstacles.size(), 1u);
  vo::Detector with = detector(one_side);
  const auto& r = run_image_space(with, s, img);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.obstacles[0].foot_image.y(), foot_row(2.5, 0.0), 2.0);
  EXPECT_EQ(r.stats.hands, 1);
}

// A robot whose legs are cut by the bottom border: its arms are not obstacles.
TEST(ImageSpace, ArmsOfARobotCutByTheBottomBorderAreRemoved)
{
  Scene s;
  add_robot(s, 0.55, 0.0);
  s.boxes.push_back({{0.52, 0.14, 0.25}, {0.58, 0.24, 0.45}, kWhite});
  s.boxes.push_back({{0.52, -0.24, 0.25}, {0.58, -0.14, 0.45}, kWhite});
  ASSERT_GT(foot_row(0.55, 0.0), 480.0);  // the feet are below the image
  vo::Detector d = detector();
  std::vector<uint8_t> img;
  const auto& r = run_image_space(d, s, img);
  EXPECT_TRUE(r.obstacles.empty()) << r.obstacles.size() << " obstacles, first at row "
                                   << (r.obstacles.empty() ? 0.0 : r.obstacles[0].foot_image.y());
}

// The gap between a robot's legs (green up to the crotch) does not split it.
TEST(ImageSpace, RobotWithItsLegsApartIsOneObstacle)
{
  Scene s;
  s.boxes.push_back({{1.94, -0.16, 0.0}, {2.06, -0.06, 0.30}, kWhite});
  s.boxes.push_back({{1.94, 0.06, 0.0}, {2.06, 0.16, 0.30}, kWhite});
  s.boxes.push_back({{1.93, -0.16, 0.30}, {2.07, 0.16, 0.58}, kWhite});
  vo::Detector d = detector();
  std::vector<uint8_t> img;
  EXPECT_EQ(run_image_space(d, s, img).obstacles.size(), 1u);
}
