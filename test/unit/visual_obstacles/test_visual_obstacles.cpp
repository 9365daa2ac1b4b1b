// Unit tests of the visual obstacle library (§2.2) on synthetic images with known geometry:
// sum-image neighbourhood counts, height check, hand removal, stitching, clustering.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <utility>

#include "services/visual_obstacles/visual_obstacles.hpp"
#include "test/unit/visual_obstacles/scene.hpp"

namespace vo = naostack::visual_obstacles;
namespace geo = naostack::geometry;
using naostack::color::GreenClassifier;
using naostack::color::YuyvView;
using vo::test::add_robot;
using vo::test::render;
using vo::test::Scene;

namespace {

geo::CameraMatrix upper()
{
  return geo::standing_camera_matrix(geo::CameraId::Upper);
}
geo::CameraMatrix lower()
{
  return geo::standing_camera_matrix(geo::CameraId::Lower);
}

YuyvView view(const std::vector<uint8_t>& img)
{
  return YuyvView(img.data(), 640, 480);
}

const vo::Result& run(vo::Detector& d, const geo::CameraMatrix& cm, int camera, const std::vector<uint8_t>& img,
                      geo::Pose2 odo = {}, uint64_t stamp = 1'000'000'000)
{
  return d.process(view(img), cm, camera, {}, odo, stamp);
}

int count_state(const vo::Result& r, vo::Spot::State s)
{
  int n = 0;
  for (const auto& sp : r.spots) n += sp.state == s;
  return n;
}

}  // namespace

TEST(GridRows, RowsAreProjectedGroundPoints100mmApartWithNHalfTheSpacing)
{
  const auto cm = upper();
  vo::Params p;
  std::vector<vo::GridRow> rows;
  vo::grid_rows(cm, p, rows);
  ASSERT_GT(rows.size(), 10u);
  EXPECT_EQ(rows.front().y, 479);
  const double horizon = *geo::horizon_row(cm);
  for (size_t i = 0; i + 1 < rows.size(); ++i) {
    EXPECT_LT(rows[i + 1].y, rows[i].y);
    EXPECT_GE(rows[i].y - rows[i + 1].y, p.min_row_spacing_px);
    EXPECT_EQ(rows[i].n, std::max(1, (rows[i].y - rows[i + 1].y) / 2));
    EXPECT_GT(rows[i].y + 0.5, horizon);
  }
  // Near rows (spacing above the minimum) are 100 mm apart on the ground (within a pixel's rounding).
  for (size_t i = 0; i + 1 < rows.size() && rows[i].y - rows[i + 1].y > 6; ++i) {
    EXPECT_NEAR(rows[i + 1].distance_m - rows[i].distance_m, 0.1, 0.02) << "row " << i;
  }
}

TEST(InitialDetection, SumImageCountsEqualBruteForceAndEveryPixelIsClassifiedOnce)
{
  // Random green / non-green pixels; every grid point's count must equal a brute-force count of
  // its cross, and the pixels classified must be exactly the union of all crosses.
  std::vector<uint8_t> img(640 * 480 * 2);
  std::mt19937 rng(7);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; u += 2) {
      uint8_t* m = img.data() + (v * 640 + u) * 2;
      const bool green = rng() % 8 == 0;                  // chroma decides green for the macro-pixel
      m[0] = static_cast<uint8_t>(rng() % 2 ? 100 : 30);  // luma 30 is below the box: non-green
      m[2] = static_cast<uint8_t>(rng() % 2 ? 100 : 30);
      m[1] = green ? 90 : 128;
      m[3] = green ? 90 : 128;
    }
  const GreenClassifier g;
  const YuyvView iv = view(img);
  vo::Detector d(vo::Params{}, g);
  const auto cm = lower();
  const auto& r = run(d, cm, 1, img);
  ASSERT_GT(r.points.size(), 100u);

  std::set<std::pair<int, int>> all;
  int prev_top = 480;
  size_t pi = 0;
  int spots = 0;
  for (const auto& row : r.rows) {
    for (; pi < r.points.size() && r.points[pi].y == row.y; ++pi) {
      const auto& gp = r.points[pi];
      std::set<std::pair<int, int>> harm, varm;
      for (int x = gp.x - row.nh; x <= gp.x + row.nh; ++x)
        if (x >= 0 && x < 640) harm.insert({x, row.y});
      for (int y = row.y - row.n; y <= std::min(row.y + row.n, prev_top - 1); ++y)
        if (y >= 0 && y < 480 && y != row.y) varm.insert({gp.x, y});
      int hng = 0, vng = 0;
      for (auto [x, y] : harm) hng += g.is_green(iv, x, y) ? 0 : 1;
      for (auto [x, y] : varm) vng += g.is_green(iv, x, y) ? 0 : 1;
      EXPECT_EQ(gp.h_total, static_cast<int>(harm.size())) << gp.x << "," << gp.y;
      EXPECT_EQ(gp.v_total, static_cast<int>(varm.size())) << gp.x << "," << gp.y;
      EXPECT_EQ(gp.h_non_green, hng) << gp.x << "," << gp.y;
      EXPECT_EQ(gp.v_non_green, vng) << gp.x << "," << gp.y;
      spots += hng > 0.93 * static_cast<int>(harm.size()) && vng > 0.93 * static_cast<int>(varm.size());
      all.insert(harm.begin(), harm.end());
      all.insert(varm.begin(), varm.end());
    }
    prev_top = row.y - row.n;
  }
  EXPECT_EQ(pi, r.points.size());
  EXPECT_EQ(r.stats.classified_pixels, static_cast<long>(all.size()));
  EXPECT_EQ(r.stats.spots, spots);
  EXPECT_GT(spots, 0);
}

TEST(InitialDetection, OnlyPointsBelowTheFieldBoundaryAreChecked)
{
  Scene s;
  std::vector<uint8_t> img;
  const auto cm = upper();
  render(cm, s, img);
  vo::Detector d(vo::Params{});
  const auto& free = d.process(view(img), cm, 0, {}, {}, 1);
  const int all_points = free.stats.grid_points;
  std::vector<float> boundary(640, 400.0f);
  const auto& r = d.process(view(img), cm, 0, boundary, {}, 2);
  ASSERT_GT(r.stats.grid_points, 0);
  EXPECT_LT(r.stats.grid_points, all_points);
  for (const auto& gp : r.points) EXPECT_GT(gp.y + 0.5, 400.0);
}

TEST(InitialDetection, FieldLineIsNoSpotButALargeNonGreenAreaIs)
{
  // A field line across the image: its cross is at most about half non-green, far below 93 %.
  Scene s;
  s.lines.push_back({{1.8, -5}, {1.8, 5}});
  std::vector<uint8_t> img;
  const auto cm = upper();
  render(cm, s, img);
  vo::Detector d(vo::Params{});
  EXPECT_EQ(run(d, cm, 0, img).stats.spots, 0);

  Scene b;
  b.boxes.push_back({{1.8, -0.3, 0}, {2.2, 0.3, 0.1}});  // low wide box: spots, but too low
  render(cm, b, img);
  const auto& r = run(d, cm, 0, img);
  EXPECT_GT(r.stats.spots, 5);
  EXPECT_EQ(r.stats.too_low, r.stats.spots);
  EXPECT_TRUE(r.obstacles.empty());
}

TEST(HeightCheck, TallObstacleHasItsFootAndHeightLowOneIsDiscarded)
{
  const auto cm = upper();
  Scene s;
  // A box whose front face is at x = 2.0 m, 0.4 m tall (below the camera: the scan ends in green).
  s.boxes.push_back({{2.0, -0.15, 0}, {2.3, 0.15, 0.4}});
  std::vector<uint8_t> img;
  render(cm, s, img);
  vo::Detector d(vo::Params{});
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
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), 2.0, 0.05);
  EXPECT_NEAR(r.obstacles[0].foot_field.y(), 0.0, 0.05);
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
  vo::Detector d(vo::Params{});
  const auto& r = run(d, cm, 0, img);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.obstacles[0].height_m, cm.height_m(), 0.02);
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), 2.5 - 0.06, 0.06);
}

TEST(HeightCheck, ShortGreenGapsDoNotEndTheScanALongGreenPatchDoes)
{
  const auto cm = upper();
  std::vector<uint8_t> img;
  vo::Detector d(vo::Params{});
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
  vo::Detector d(vo::Params{});
  const auto& r = run(d, cm, 0, img);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), 2.0 - 0.06, 0.06);
  EXPECT_NEAR(r.obstacles[0].foot_field.y(), 0.3, 0.05);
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

  vo::Params no_ban;
  no_ban.hand_reach_m = 0.0;
  vo::Detector without(no_ban);
  const auto& r0 = run(without, cm, 0, img);
  EXPECT_EQ(r0.stats.hands, 0);
  ASSERT_GE(r0.obstacles.size(), 2u);  // the hand is a (wrong, far) obstacle of its own
  double far = 0;
  for (const auto& o : r0.obstacles) far = std::max(far, o.foot_field.x());
  EXPECT_GT(far, 2.0);

  vo::Detector with(vo::Params{});
  const auto& r = run(with, cm, 0, img);
  EXPECT_GT(r.stats.hands, 0);
  EXPECT_GT(count_state(r, vo::Spot::State::hand), 0);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), 1.6 - 0.06, 0.05);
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
  vo::Detector d(vo::Params{});
  const auto& r = run(d, cm, 0, img);
  ASSERT_EQ(r.obstacles.size(), 2u);
  EXPECT_NEAR(r.obstacles[1].foot_field.x(), 3.94, 0.15);
  EXPECT_NEAR(r.obstacles[1].foot_field.y(), 0.7, 0.1);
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
  vo::Detector d(vo::Params{});
  const auto& r = run(d, cm, 0, img);
  ASSERT_EQ(r.obstacles.size(), 2u);
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), 1.54, 0.06);
  EXPECT_NEAR(r.obstacles[1].foot_field.x(), 2.54, 0.1);
  EXPECT_NEAR(r.obstacles[1].foot_field.y(), 0.9, 0.08);
}

TEST(Clustering, TwoRobotsGiveTwoObstaclesWithTheirCentresOfMass)
{
  const auto cm = upper();
  Scene s;
  add_robot(s, 2.0, -0.6);
  add_robot(s, 2.0, 0.6);
  std::vector<uint8_t> img;
  render(cm, s, img);
  vo::Detector d(vo::Params{});
  const auto& r = run(d, cm, 0, img);
  ASSERT_EQ(r.obstacles.size(), 2u);
  const auto& a = r.obstacles[0].foot_field.y() < r.obstacles[1].foot_field.y() ? r.obstacles[0] : r.obstacles[1];
  const auto& b = &a == &r.obstacles[0] ? r.obstacles[1] : r.obstacles[0];
  EXPECT_NEAR(a.foot_field.y(), -0.6, 0.05);
  EXPECT_NEAR(b.foot_field.y(), 0.6, 0.05);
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
    vo::Detector d(vo::Params{});
    const auto& r = run(d, cm, cm.height_m() > 0.48 ? 0 : 1, img);
    EXPECT_TRUE(r.obstacles.empty()) << "spots " << r.stats.spots;
    EXPECT_TRUE(d.stitch_buffer().empty());
  }
}

TEST(Stitching, LowerImageObstacleIsBufferedAndCompletedInTheNextUpperImage)
{
  const auto lo = lower();
  const auto up = upper();
  std::vector<uint8_t> img;
  vo::Detector d(vo::Params{});

  // A robot 0.9 m ahead: the lower image shows its feet but cuts it below the minimum height.
  Scene s;
  add_robot(s, 0.96, 0.0);
  render(lo, s, img);
  const auto& rl = run(d, lo, 1, img, {0, 0, 0}, 1'000'000'000);
  EXPECT_TRUE(rl.obstacles.empty());
  ASSERT_EQ(d.stitch_buffer().size(), 1u);
  const auto sc = d.stitch_buffer()[0];
  EXPECT_NEAR(sc.foot_robot.x(), 0.9, 0.04);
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
  EXPECT_NEAR(o.foot_field.x(), 0.8, 0.04);
  EXPECT_NEAR(o.foot_field.y(), 0.0, 0.04);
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
  vo::Detector d(vo::Params{});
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
  vo::Detector d(vo::Params{});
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
  vo::Detector d(vo::Params{});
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

TEST(Params, OutOfRangeValuesNameTheParameter)
{
  vo::Params p;
  p.non_green_share = 1.5;
  try {
    vo::Detector d(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("non_green_share"), std::string::npos);
  }
  vo::Detector d(vo::Params{});
  std::vector<uint8_t> img(640 * 480 * 2);
  std::vector<float> bad(10, 0.f);
  EXPECT_THROW(d.process(view(img), upper(), 0, bad, {}, 1), std::invalid_argument);
}

TEST(Boundary, HullIsInterpolatedPerColumn)
{
  std::vector<Eigen::Vector2f> hull{{0.5f, 100.f}, {320.5f, 200.f}, {639.5f, 100.f}};
  std::vector<float> rows;
  vo::boundary_rows_from_hull(hull, 640, rows);
  ASSERT_EQ(rows.size(), 640u);
  EXPECT_FLOAT_EQ(rows[0], 100.f);
  EXPECT_FLOAT_EQ(rows[320], 200.f);
  EXPECT_NEAR(rows[160], 150.f, 0.01);
  EXPECT_FLOAT_EQ(rows[639], 100.f);
  vo::boundary_rows_from_hull({}, 640, rows);
  EXPECT_FLOAT_EQ(rows[5], -1.f);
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
  vo::Detector d(vo::Params{});
  const auto& r = run(d, lo, 1, img);
  EXPECT_GT(count_state(r, vo::Spot::State::kept), 0);
  EXPECT_GT(count_state(r, vo::Spot::State::buffered), 0);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), 0.72, 0.03);
  EXPECT_TRUE(d.stitch_buffer().empty());
}

TEST(Stitching, UpperImageObstacleOfABufferedRobotIsReplacedByTheStitchedOne)
{
  const auto lo = lower();
  const auto up = upper();
  std::vector<uint8_t> img;
  vo::Detector d(vo::Params{});
  // Feet 1.3 m ahead: at the lower image's top border (buffered) and just inside the upper image,
  // which finds the robot itself. Found once, through stitching, at the lower image's foot point.
  Scene s;
  add_robot(s, 1.36, 0.0);
  render(lo, s, img);
  run(d, lo, 1, img, {}, 1'000'000'000);
  ASSERT_EQ(d.stitch_buffer().size(), 1u);
  render(up, s, img);
  vo::Detector alone(vo::Params{});
  ASSERT_EQ(run(alone, up, 0, img).obstacles.size(), 1u);  // the upper image alone finds it
  const auto& r = run(d, up, 0, img, {}, 1'016'000'000);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_TRUE(r.obstacles[0].stitched);
  EXPECT_EQ(r.obstacles[0].camera, 1);
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), 1.3, 0.04);
  EXPECT_EQ(r.stats.stitched, 1);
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
  vo::Detector d(vo::Params{});
  const auto& r = run(d, cm, 0, img);
  EXPECT_GT(r.stats.off_field, 0);
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_NEAR(r.obstacles[0].foot_field.x(), 2.5 - 0.06, 0.08);
  EXPECT_NEAR(r.obstacles[0].foot_field.y(), 0.4, 0.06);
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
  vo::Params p;
  vo::Detector d(p);
  const auto& r = run(d, cm, 0, img);
  EXPECT_TRUE(r.obstacles.empty());
  EXPECT_GT(r.stats.narrow, 0);
  p.min_width_m = 0.0;
  vo::Detector all(p);
  EXPECT_EQ(run(all, cm, 0, img).obstacles.size(), 1u);
}

TEST(Stitching, TwoCandidatesOfOneRobotTakeOverItsUpperImageObstacleOnce)
{
  const auto lo = lower();
  const auto up = upper();
  std::vector<uint8_t> img;
  // Clusters this small split one robot's lower-image spots into several candidates (its legs),
  // while the upper image still sees one obstacle.
  vo::Params p;
  p.cluster_distance_m = 0.08;
  vo::Detector d(p);
  Scene s;
  add_robot(s, 1.36, 0.0);
  render(lo, s, img);
  run(d, lo, 1, img, {}, 1'000'000'000);
  ASSERT_GE(d.stitch_buffer().size(), 2u);
  render(up, s, img);
  vo::Detector alone(p);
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
  vo::Detector d(vo::Params{});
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
  EXPECT_LT(sc.foot_image.x(), 2 * vo::Params{}.column_spacing_px);
  const auto middle =
      geo::field_to_image(up, Eigen::Vector3d(sc.foot_robot.x(), sc.foot_robot.y(), sc.visible_height_m));
  ASSERT_TRUE(middle.has_value());
  EXPECT_LT(middle->x(), -10.0);

  render(up, s, img);
  vo::Detector alone(vo::Params{});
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
  vo::Detector d(vo::Params{});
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
