// Unit tests of the visual obstacle library (§2.2), with config/visual_obstacles.yaml's parameters:
// the scan grid and the initial detection on synthetic images (sum-image neighbourhood counts),
// the field boundary per column and the parameter checks.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "services/visual_obstacles/visual_obstacles.hpp"
#include "test/unit/visual_obstacles/detector_test.hpp"
#include "test/unit/visual_obstacles/scene.hpp"

namespace vo = naostack::visual_obstacles;
namespace geo = naostack::geometry;
using naostack::color::GreenClassifier;
using naostack::color::YuyvView;
using namespace vo::test;  // the scene renderer and the detector helpers (detector_test.hpp)

TEST(GridRows, RowsAreProjectedGroundPoints100mmApartWithNHalfTheSpacing)
{
  const auto cm = upper();
  vo::Params p = params();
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
  const GreenClassifier& g = green();
  const YuyvView iv = view(img);
  vo::Detector d = detector();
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
  vo::Detector d = detector();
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
  vo::Detector d = detector();
  EXPECT_EQ(run(d, cm, 0, img).stats.spots, 0);

  Scene b;
  b.boxes.push_back({{1.8, -0.3, 0}, {2.2, 0.3, 0.1}});  // low wide box: spots, but too low
  render(cm, b, img);
  const auto& r = run(d, cm, 0, img);
  EXPECT_GT(r.stats.spots, 5);
  EXPECT_EQ(r.stats.too_low, r.stats.spots);
  EXPECT_TRUE(r.obstacles.empty());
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

TEST(Params, OutOfRangeValuesNameTheParameter)
{
  vo::Params p = params();
  p.non_green_share = 1.5;
  try {
    vo::Detector d = detector(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("non_green_share"), std::string::npos);
  }
  vo::Detector d = detector();
  std::vector<uint8_t> img(640 * 480 * 2);
  std::vector<float> bad(10, 0.f);
  EXPECT_THROW(d.process(view(img), upper(), 0, bad, {}, 1), std::invalid_argument);
}
