// Field boundary detector (§3): the scanline score, the 3.5 m penalty switch, hull iterations
// removing an outlier, best-hull selection, lower-camera carry-over, and whole synthetic images
// rendered through the real camera geometry (own field, gap, neighbouring field, a robot).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <stdexcept>
#include <vector>

#include "services/field_boundary/field_boundary.hpp"
#include "services/runtime/params.hpp"

namespace fb = naostack::field_boundary;
namespace geo = naostack::geometry;
using fb::Point;

namespace {

// config/field_boundary.yaml, what the robot runs (ctest sets NAOSTACK_CONFIG_DIR): the detector's
// parameters (the paper's reward 1, penalty 1, penalty 2 beyond 3.5 m, hull band 2 px above / 5 px
// below, 20 iterations) and its green box.
const naostack::runtime::Params& yaml()
{
  static const auto p = naostack::runtime::Params::load(naostack::runtime::config_dir() / "field_boundary.yaml");
  return p;
}
fb::Params yaml_params()
{
  return fb::params_table().read(yaml());
}
naostack::color::GreenClassifier yaml_green()
{
  return naostack::color::GreenClassifier(naostack::color::read_green_box(yaml(), "green"));
}
fb::FieldBoundaryDetector detector(const fb::Params& p = yaml_params())
{
  return fb::FieldBoundaryDetector(p, yaml_green());
}

constexpr uint8_t kGreen[3] = {100, 100, 95};
constexpr uint8_t kWhite[3] = {230, 128, 128};
constexpr uint8_t kGrey[3] = {120, 128, 128};

std::vector<uint8_t> column(std::initializer_list<std::pair<int, bool>> runs)
{
  std::vector<uint8_t> c;
  for (auto [n, g] : runs)
    for (int i = 0; i < n; ++i) c.push_back(g ? 1 : 0);
  return c;
}

enum class Px { Green, White, Grey };

struct Image {
  int w = 640, h = 480;
  std::vector<uint8_t> data = std::vector<uint8_t>(640 * 480 * 2);
  void paint(const std::function<Px(int x, int r)>& f)
  {
    for (int r = 0; r < h; ++r) {
      for (int x = 0; x < w; x += 2) {
        // One class per macro-pixel, from its left pixel: chroma is shared anyway.
        const Px c = f(x, r);
        const uint8_t* v = c == Px::Green ? kGreen : c == Px::White ? kWhite : kGrey;
        uint8_t* m = &data[static_cast<size_t>(r * w * 2 + x * 2)];
        m[0] = v[0];
        m[1] = v[1];
        m[2] = v[0];
        m[3] = v[2];
      }
    }
  }
  naostack::color::YuyvView view() const { return {data.data(), w, h}; }
};

// A straight own-field edge own_m ahead, a non-green gap (SPL: fields without a barrier are
// at least 3 m apart), a neighbouring field (9 m + 2 x 0.7 m border deep), grey beyond.
struct Scene {
  geo::CameraMatrix cm = geo::standing_camera_matrix(geo::CameraId::Upper);
  double own_m = 3.0;
  double gap_m = 3.0;
  double other_m = 10.4;

  Px classify(int x, int r) const
  {
    const auto g = geo::image_to_field(cm, {x + 0.5, r + 0.5});
    if (!g) return Px::Grey;
    const double d = g->x();
    if (d <= own_m) return Px::Green;
    if (d <= own_m + gap_m) return Px::Grey;
    if (d <= own_m + gap_m + other_m) return Px::Green;
    return Px::Grey;
  }
  // Ground-truth boundary row at column x: the first row from the top that is own field.
  int truth(int x) const
  {
    for (int r = 0; r < 480; ++r) {
      const auto g = geo::image_to_field(cm, {x + 0.5, r + 0.5});
      if (g && g->x() <= own_m) return r;
    }
    return 480;
  }
};

}  // namespace

TEST(ScoreColumn, SkipsAFieldLineAndStopsAtTheEdge)
{
  const fb::Params p = yaml_params();
  // Bottom-up: 80 green, a 4 px line, 40 green (own field ends), 100 non-green.
  const auto c = column({{80, true}, {4, false}, {40, true}, {100, false}});
  const int start = 400;
  const auto s = fb::score_column(c.data(), static_cast<int>(c.size()), start, 0, 0, p);
  EXPECT_EQ(s.spot_row, start - (80 + 4 + 40 - 1));
  EXPECT_EQ(s.score, 80 - 4 + 40);
}

TEST(ScoreColumn, NoGreenMeansNoSpot)
{
  const fb::Params p = yaml_params();
  const auto c = column({{50, false}});
  const auto s = fb::score_column(c.data(), 50, 300, 0, 0, p);
  EXPECT_EQ(s.spot_row, 301);
  // A little green after a lot of non-green does not pay off either.
  const auto c2 = column({{50, false}, {20, true}});
  EXPECT_EQ(fb::score_column(c2.data(), 70, 300, 0, 0, p).spot_row, 301);
}

TEST(ScoreColumn, InitialDeficitFromCarriedBoundaryHoldsTheSpotBack)
{
  const fb::Params p = yaml_params();
  const auto c = column({{100, true}});
  EXPECT_EQ(fb::score_column(c.data(), 100, 479, 0, 0, p).spot_row, 380);
  // 150 rows of known non-field below the image outweigh 100 green pixels.
  EXPECT_EQ(fb::score_column(c.data(), 100, 479, 0, -150, p).spot_row, 480);
}

TEST(ScoreColumn, FarPenaltySwitchSeparatesTheNeighbouringField)
{
  // Own field 100 px, a 6 px gap, then 10 px of the neighbouring field, then non-green.
  const auto c = column({{100, true}, {6, false}, {10, true}, {50, false}});
  const int start = 400;
  const int own_top = start - 99;
  const int other_top = start - 115;
  const fb::Params p = yaml_params();
  // Everything nearer than 3.5 m (far_row at the top): the gap costs 6, the next field pays 10,
  // the spot jumps onto the neighbouring field.
  EXPECT_EQ(fb::score_column(c.data(), static_cast<int>(c.size()), start, 0, 0, p).spot_row, other_top);
  // Gap and beyond project farther than 3.5 m: penalty 2, the gap costs 12 > 10.
  EXPECT_EQ(fb::score_column(c.data(), static_cast<int>(c.size()), start, own_top, 0, p).spot_row, own_top);
  // The switch is the far row: one row too low and the first gap pixel still costs only 1... yet
  // the rest cost 2: 1 + 5*2 = 11 > 10, still own field. Penalty 1 beyond: neighbour again.
  fb::Params flat = p;
  flat.far_non_green_penalty = 1;  // the far penalty switched off
  EXPECT_EQ(fb::score_column(c.data(), static_cast<int>(c.size()), start, own_top, 0, flat).spot_row, other_top);
}

TEST(Hull, UpperHullLiesOnOrAboveEveryPoint)
{
  std::vector<Point> pts{{0, 200}, {10, 210}, {20, 190}, {30, 250}, {40, 195}, {50, 200}};
  std::vector<Point> hull;
  fb::upper_hull(pts, hull);
  ASSERT_GE(hull.size(), 2u);
  EXPECT_EQ(hull.front(), Point(0, 200));
  EXPECT_EQ(hull.back(), Point(50, 200));
  for (const auto& q : pts) EXPECT_LE(fb::polyline_row(hull, q.x()), q.y() + 1e-4) << q.transpose();
  // (10,210) and (30,250) are below: not on the hull.
  for (const auto& q : hull) {
    EXPECT_NE(q, Point(10, 210));
    EXPECT_NE(q, Point(30, 250));
  }
}

TEST(Hull, IterationRemovesTheUpwardOutlier)
{
  // Spots on the true boundary row 200, one outlier (neighbouring field green) at row 120.
  std::vector<Point> spots;
  for (int x = 4; x < 640; x += 8) spots.emplace_back(x, x == 300 ? 120 : 200);
  std::vector<Point> hull;
  fb::upper_hull(spots, hull);
  bool has_outlier = false;
  for (const auto& q : hull) has_outlier |= q == Point(300, 120);
  ASSERT_TRUE(has_outlier);
  const int worst = fb::worst_hull_point(hull);
  EXPECT_EQ(hull[static_cast<size_t>(worst)], Point(300, 120));
  // The first hull is pulled up around x = 300: spots there are not near it.
  const int before = fb::hull_score(hull, spots, 2, 5);
  std::vector<Point> rest;
  for (const auto& s : spots)
    if (!(s == Point(300, 120))) rest.push_back(s);
  std::vector<Point> hull2;
  fb::upper_hull(rest, hull2);
  const int after = fb::hull_score(hull2, spots, 2, 5);
  EXPECT_GT(after, before);
  EXPECT_EQ(after, static_cast<int>(spots.size()) - 1);
}

TEST(Hull, IterationsDropBothOutliersAndBestHullIgnoresRobotSpots)
{
  // True boundary: a field corner, highest at the centre (convex, as a convex field projects).
  // Two upward outliers (green beyond the edge) at x = 100 and 500, and a robot's spots 60 px
  // below the edge at 250..330.
  auto edge = [](double x) { return 180.0 + 0.08 * std::abs(x - 320.0); };
  std::vector<Point> spots;
  int robot = 0;
  for (int x = 4; x < 640; x += 8) {
    float y = static_cast<float>(std::round(edge(x)));
    if (x == 100) y = 120;
    if (x == 500) y = 110;
    if (x >= 250 && x <= 330) {
      y = static_cast<float>(std::round(edge(x) + 60));
      ++robot;
    }
    spots.emplace_back(static_cast<float>(x), y);
  }
  const fb::Params p = yaml_params();
  std::vector<Point> work;
  std::vector<std::vector<Point>> hulls;
  const auto c = fb::choose_hull(spots, p, work, hulls);
  EXPECT_EQ(c.computed, p.max_hull_iterations);
  auto has = [](const std::vector<Point>& h, float x) {
    return std::any_of(h.begin(), h.end(), [&](const Point& q) { return q.x() == x; });
  };
  // Hull 0 has both outliers, hull 1 one of them, hull 2 none: the first without outliers wins.
  EXPECT_TRUE(has(hulls[0], 100) && has(hulls[0], 500));
  EXPECT_EQ(c.best, 2);
  const auto& best = hulls[static_cast<size_t>(c.best)];
  EXPECT_FALSE(has(best, 100));
  EXPECT_FALSE(has(best, 500));
  // Everything but the two outliers and the robot's spots is near the best hull.
  EXPECT_EQ(c.score, static_cast<int>(spots.size()) - 2 - robot);
  for (int x = 8; x < 640; x += 40) EXPECT_NEAR(fb::polyline_row(best, x), edge(x), 1.5) << x;
  // The hulls with outliers are pulled up around them and score worse.
  EXPECT_LT(fb::hull_score(hulls[0], spots, 2, 5), c.score);
  EXPECT_LT(fb::hull_score(hulls[1], spots, 2, 5), c.score);
}

// The best hull of spots, straightened at its ends (what fit_hull does).
std::vector<Point> best_hull(const std::vector<Point>& spots, const fb::Params& p, int* straightened)
{
  std::vector<Point> work;
  std::vector<std::vector<Point>> hulls;
  const auto c = fb::choose_hull(spots, p, work, hulls);
  std::vector<Point> h = hulls[static_cast<size_t>(c.best)];
  *straightened = fb::straighten_ends(h, spots, p);
  return h;
}

TEST(Hull, EndsAtRobotsAtTheImageSidesFollowTheEdgeNotTheirFeet)
{
  // The edge slopes gently (row 100 at the left, 90 at the right). A robot fills the last 6
  // scanlines on the right (its feet, rows 180-260, jagged), a person's leg the first one on the
  // left (row 300): the upper hull must end at them and drops to them.
  auto edge = [](double x) { return 100.0 - x / 64.0; };
  std::vector<Point> spots;
  for (int x = 4; x < 640; x += 8) {
    double y = edge(x);
    if (x == 4) y = 300;
    if (x >= 596) y = 180 + (x % 24) * 3;
    spots.emplace_back(static_cast<float>(x), static_cast<float>(std::round(y)));
  }
  const fb::Params p = yaml_params();
  std::vector<Point> work;
  std::vector<std::vector<Point>> hulls;
  const auto c = fb::choose_hull(spots, p, work, hulls);
  const auto& raw = hulls[static_cast<size_t>(c.best)];
  ASSERT_GT(raw.back().y(), edge(raw.back().x()) + 50) << "the hull alone ends at the robot's feet";
  ASSERT_GT(raw.front().y(), edge(raw.front().x()) + 50) << "and at the leg";
  int straightened = 0;
  const auto h = best_hull(spots, p, &straightened);
  EXPECT_EQ(straightened, 2);
  for (int x = 4; x < 640; x += 8) EXPECT_NEAR(fb::polyline_row(h, x), edge(x), 1.5) << x;
}

TEST(Hull, AMeasuredBendAtTheImageSideStays)
{
  // A field corner near the right side: the edge turns down by 0.5 px per px at x 500, and the
  // spots follow it. Also a bend of only 0.2 px/px over two scanlines stays (below end_max_bend).
  const fb::Params p = yaml_params();
  auto corner = [](double x) { return x < 500 ? 100.0 : 100.0 + 0.5 * (x - 500); };
  std::vector<Point> spots;
  for (int x = 4; x < 640; x += 8) spots.emplace_back(static_cast<float>(x), static_cast<float>(std::round(corner(x))));
  int straightened = -1;
  auto h = best_hull(spots, p, &straightened);
  EXPECT_EQ(straightened, 0);
  for (int x = 4; x < 640; x += 8) EXPECT_NEAR(fb::polyline_row(h, x), corner(x), 1.5) << x;

  auto slight = [](double x) { return x < 620 ? 100.0 : 100.0 + 0.2 * (x - 620); };
  spots.clear();
  for (int x = 4; x < 640; x += 8) spots.emplace_back(static_cast<float>(x), static_cast<float>(slight(x)));
  h = best_hull(spots, p, &straightened);
  EXPECT_EQ(straightened, 0);
  EXPECT_NEAR(h.back().y(), slight(636), 1e-3);
}

TEST(ScoreColumn, SolidGreenMovesASpotOffABlurredEdgeOnly)
{
  const fb::Params p = yaml_params();  // 4 green in a row, at most 8 px down
  ASSERT_EQ(p.spot_solid_green_px, 4);
  ASSERT_EQ(p.spot_solid_max_px, 8);
  // Bottom-up columns; the spot is the last (top) pixel, index size - 1.
  auto moved = [&](const std::vector<uint8_t>& c) {
    return static_cast<int>(c.size()) - 1 - fb::solid_green_index(c.data(), static_cast<int>(c.size()) - 1, p);
  };
  // A sharp edge: the spot stays.
  EXPECT_EQ(moved(column({{30, true}})), 0);
  // A blurred edge, green and not mixed over 5 rows on top of the carpet: down to where 4 green
  // rows start (under the mixed rows).
  EXPECT_EQ(moved(column({{30, true}, {1, false}, {1, true}, {1, false}, {2, true}})), 5);
  // A field line 3 rows under the spot's 3 green rows: the move would cross the line into the
  // carpet below (6 rows, within 8), so it does.
  EXPECT_EQ(moved(column({{30, true}, {3, false}, {3, true}})), 6);
  // No solid green within 8 rows: the spot stays.
  EXPECT_EQ(moved(column({{30, true}, {8, false}, {2, true}})), 0);
}

TEST(Hull, ScoreCountsSpotsInTheBand)
{
  std::vector<Point> hull{{0, 100}, {100, 100}};
  std::vector<Point> spots{{10, 100}, {20, 98}, {30, 97}, {40, 105}, {50, 106}, {60, 101}};
  // On: 100; above by 2: ok; above by 3: no; below by 5: ok; by 6: no; by 1: ok.
  EXPECT_EQ(fb::hull_score(hull, spots, 2, 5), 4);
  EXPECT_EQ(fb::hull_score(hull, spots, 3, 6), 6);
}

TEST(Hull, PolylineRowInterpolatesAndExtends)
{
  std::vector<Point> hull{{10, 100}, {20, 110}, {40, 110}};
  EXPECT_NEAR(fb::polyline_row(hull, 15), 105, 1e-6);
  EXPECT_NEAR(fb::polyline_row(hull, 30), 110, 1e-6);
  EXPECT_NEAR(fb::polyline_row(hull, 0), 90, 1e-6);
  EXPECT_NEAR(fb::polyline_row(hull, 50), 110, 1e-6);
}

TEST(Detector, BestHullIgnoresRobotBelowAndOutlierAbove)
{
  Scene sc;
  Image img;
  // A robot (grey block) below the boundary in columns 200..260, and a green blob (a green
  // shirt / neighbouring field patch) reaching above the boundary in columns 400..407.
  const int edge_at_center = sc.truth(320);
  img.paint([&](int x, int r) {
    if (x >= 200 && x < 260 && r >= edge_at_center - 40 && r < edge_at_center + 60) return Px::Grey;
    if (x >= 400 && x < 408 && r >= edge_at_center - 50 && r < edge_at_center) return Px::Green;
    return sc.classify(x, r);
  });
  fb::FieldBoundaryDetector det = detector();
  const auto& b = det.detect(img.view(), sc.cm, geo::CameraId::Upper);
  ASSERT_TRUE(b.valid);
  EXPECT_GT(b.hulls_computed, 1);
  int within = 0;
  int total = 0;
  for (int x = 0; x < 640; ++x, ++total) within += std::abs(b.row_at(x, 480) - sc.truth(x)) <= 4 ? 1 : 0;
  EXPECT_GE(within, total * 95 / 100);
  // Hull points project to the ground about own_m ahead.
  ASSERT_FALSE(b.hull_field_m.empty());
  for (const auto& f : b.hull_field_m) EXPECT_NEAR(f.x(), sc.own_m, 0.15) << f.transpose();
}

TEST(Detector, NeighbouringFieldBeyondGapFoolsNaiveNotScore)
{
  Scene sc;
  sc.own_m = 4.0;
  Image img;
  img.paint([&](int x, int r) { return sc.classify(x, r); });
  fb::FieldBoundaryDetector det = detector();
  const auto& b = det.detect(img.view(), sc.cm, geo::CameraId::Upper);
  ASSERT_TRUE(b.valid);
  for (int x = 0; x < 640; x += 16) EXPECT_NEAR(b.row_at(x, 480), sc.truth(x), 2.0) << "column " << x;
  const auto& n = det.detect_naive(img.view(), sc.cm, geo::CameraId::Upper);
  ASSERT_TRUE(n.valid);
  // The naive top-down scan stops on the neighbouring field, well above the own edge.
  EXPECT_LT(n.row_at(320, 480), sc.truth(320) - 5);
}

TEST(Detector, FarPenaltyMattersOnTheImage)
{
  // With a gap of 1.5 m seen from 4 m, the neighbouring field has more rows than the gap but
  // fewer than twice as many: penalty 1 everywhere lets spots jump to it, penalty 2 does not.
  Scene sc;
  sc.own_m = 4.0;
  sc.gap_m = 1.5;
  Image img;
  img.paint([&](int x, int r) { return sc.classify(x, r); });
  fb::Params flat = yaml_params();
  flat.far_non_green_penalty = 1;  // the far penalty switched off: no higher cost beyond 3.5 m
  fb::FieldBoundaryDetector with = detector();
  fb::FieldBoundaryDetector without = detector(flat);
  const double truth = sc.truth(320);
  EXPECT_NEAR(with.detect(img.view(), sc.cm, geo::CameraId::Upper).row_at(320, 480), truth, 2.0);
  EXPECT_LT(without.detect(img.view(), sc.cm, geo::CameraId::Upper).row_at(320, 480), truth - 5);
}

TEST(Detector, AllNonGreenIsInvalid)
{
  Image img;
  img.paint([](int, int) { return Px::Grey; });
  fb::FieldBoundaryDetector det = detector();
  const auto& b = det.detect(img.view(), geo::standing_camera_matrix(geo::CameraId::Upper), geo::CameraId::Upper);
  EXPECT_FALSE(b.valid);
  EXPECT_TRUE(b.spots.empty());
  EXPECT_EQ(b.row_at(100, 480), 480);
}

TEST(Detector, ScansOnlyBelowTheHorizon)
{
  // All green, even above the horizon (a green wall): spots stop at the horizon.
  Image img;
  img.paint([](int, int) { return Px::Green; });
  auto cm = geo::standing_camera_matrix(geo::CameraId::Upper, 0.0, -0.3);  // head up: horizon in the image
  const auto h = geo::horizon_row(cm);
  ASSERT_TRUE(h);
  ASSERT_GT(*h, 10);
  fb::FieldBoundaryDetector det = detector();
  const auto& b = det.detect(img.view(), cm, geo::CameraId::Upper);
  ASSERT_TRUE(b.valid);
  for (const auto& s : b.spots) EXPECT_GE(s.y(), *h - 1);
  for (const auto& l : det.scanlines()) EXPECT_GE(l.end_row, *h - 1);
}

TEST(Detector, LowerCameraSpotNeedsGreenBelow)
{
  // Bottom-up: 20 green rows, 3 non-green, 3 green, then non-green. The score ties at the top
  // green run, so the score's spot is there, with only 3 green pixels in the 7 below it. An upper
  // spot moves down to the solid green (spot_solid_green_px 4 in a row: the 3-row strip is not).
  Image img;
  img.paint([](int, int r) { return r >= 460 || (r >= 454 && r < 457) ? Px::Green : Px::Grey; });
  fb::FieldBoundaryDetector det = detector();
  const auto upper = det.detect(img.view(), geo::standing_camera_matrix(geo::CameraId::Upper), geo::CameraId::Upper);
  ASSERT_FALSE(upper.spots.empty());
  EXPECT_EQ(upper.spots.front().y(), 460);
  fb::Params no_move = yaml_params();
  no_move.spot_solid_green_px = 1;
  fb::FieldBoundaryDetector plain = detector(no_move);
  EXPECT_EQ(plain.detect(img.view(), geo::standing_camera_matrix(geo::CameraId::Upper), geo::CameraId::Upper)
                .spots.front()
                .y(),
            454);
  // The lower camera sees the robot's own feet and body there: such a spot is rejected.
  const auto& lower = det.detect(img.view(), geo::standing_camera_matrix(geo::CameraId::Lower), geo::CameraId::Lower);
  EXPECT_TRUE(lower.spots.empty());
  // With a solid green run below the spot it is kept.
  img.paint([](int, int r) { return r >= 440 ? Px::Green : Px::Grey; });
  const auto& lower2 = det.detect(img.view(), geo::standing_camera_matrix(geo::CameraId::Lower), geo::CameraId::Lower);
  ASSERT_FALSE(lower2.spots.empty());
  EXPECT_EQ(lower2.spots.front().y(), 440);
}

TEST(LowerCameraMemory, MovesPointsByOdometryAndExpires)
{
  fb::LowerCameraMemory mem;
  mem.remember({Point(1.0f, 0.5f), Point(1.0f, -0.5f)}, geo::Pose2{2.0, 1.0, 0.0}, 1'000'000'000);
  // 0.2 m forward: the points are 0.2 m closer.
  const auto& c = mem.carried(geo::Pose2{2.2, 1.0, 0.0}, 1'030'000'000, 0.1);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_NEAR(c[0].x(), 0.8, 1e-5);
  EXPECT_NEAR(c[0].y(), 0.5, 1e-5);
  // Turned left by 90 deg: a point ahead is now on the right.
  const auto& t = mem.carried(geo::Pose2{2.0, 1.0, M_PI / 2}, 1'030'000'000, 0.1);
  EXPECT_NEAR(t[0].x(), 0.5, 1e-5);
  EXPECT_NEAR(t[0].y(), -1.0, 1e-5);
  EXPECT_TRUE(mem.carried(geo::Pose2{2.0, 1.0, 0.0}, 1'200'000'000, 0.1).empty());
}

TEST(Detector, CarriedLowerBoundaryStopsUpperFromTakingTheNextField)
{
  // Robot at the edge of its field, facing out: the upper image shows only the neighbouring
  // field (green from its bottom row up), the lower camera saw the own field end 0.4 m ahead.
  Scene sc;
  sc.own_m = 0.4;
  sc.gap_m = 1.0;
  Image img;
  img.paint([&](int x, int r) {
    const auto g = geo::image_to_field(sc.cm, {x + 0.5, r + 0.5});
    return g && g->x() > 1.0 && g->x() < 7.0 ? Px::Green : Px::Grey;
  });
  fb::FieldBoundaryDetector det = detector();
  EXPECT_TRUE(det.detect(img.view(), sc.cm, geo::CameraId::Upper).valid);  // fooled without memory
  std::vector<Point> lower_hull{{0.4f, 0.6f}, {0.4f, 0.0f}, {0.4f, -0.6f}};
  const auto& b = det.detect(img.view(), sc.cm, geo::CameraId::Upper, &lower_hull);
  EXPECT_GE(b.carried_points, 2);  // collinear middle point is not on the hull
  EXPECT_FALSE(b.valid);
  // A carried boundary inside the upper image starts the scanlines there.
  std::vector<Point> inside{{2.0f, 1.0f}, {2.0f, 0.0f}, {2.0f, -1.0f}};
  det.detect(img.view(), sc.cm, geo::CameraId::Upper, &inside);
  const auto px = geo::field_to_image(sc.cm, Eigen::Vector2d(2.0, 0.0));
  ASSERT_TRUE(px);
  for (const auto& l : det.scanlines()) {
    if (std::abs(l.x - px->x()) < 20) {
      EXPECT_NEAR(l.start_row, px->y(), 3.0);
    }
  }
}

TEST(Detector, CarriedBoundaryOnACloseRobotIsNoSpot)
{
  // A close robot spans both cameras in the right part of the image: in the upper image it
  // covers its columns from the bottom to 8 rows below the own edge (3 m ahead), so the green
  // strip above it cannot pay its rows back. The lower camera's hull bridged over the robot:
  // carried 1.5 m ahead, behind the robot's feet, i.e. on the robot's body in the upper image.
  Scene sc;
  const int edge = sc.truth(320);
  const auto carried_px = geo::field_to_image(sc.cm, Eigen::Vector2d(1.5, 0.0));
  ASSERT_TRUE(carried_px);
  ASSERT_GT(carried_px->y(), edge + 100);
  ASSERT_LT(carried_px->y(), 470);
  constexpr int kRobotLeft = 400;
  Image img;
  img.paint([&](int x, int r) {
    if (x >= kRobotLeft && r >= sc.truth(x) + 8) return Px::White;
    return sc.classify(x, r);
  });
  std::vector<Point> lower_hull{{1.5f, 2.0f}, {1.5f, 0.0f}, {1.5f, -2.0f}};
  fb::FieldBoundaryDetector det = detector();
  const auto& b = det.detect(img.view(), sc.cm, geo::CameraId::Upper, &lower_hull);
  ASSERT_TRUE(b.valid);
  ASSERT_GE(b.carried_points, 2);
  // No spot on the robot: with no field under the carried row, it is not kept as a spot ...
  for (const auto& s : b.spots) {
    EXPECT_LT(s.x(), kRobotLeft) << "spot on the robot at " << s.transpose();
  }
  // ... so the hull does not dive to it, and the edge seen above the robot is where the
  // boundary is.
  for (int x = kRobotLeft; x < 640; x += 8) {
    EXPECT_NEAR(b.row_at(x, 480), sc.truth(x), 4.0) << "column " << x;
  }
  // Where field is under the carried row (the own field does end there), a scan that finds no
  // field above it still keeps the carried row as its spot (B-Human 2013).
  const int carried_row = static_cast<int>(std::lround(carried_px->y()));
  img.paint([&](int, int r) { return r > carried_row ? Px::Green : Px::Grey; });
  const auto& k = det.detect(img.view(), sc.cm, geo::CameraId::Upper, &lower_hull);
  ASSERT_TRUE(k.valid);
  EXPECT_NEAR(k.row_at(320, 480), carried_row, 2.0);

  // So does a carried row in the image's last rows, with fewer rows under it than the check's
  // run of 7: the same share of them must be green (2 of the 3 here).
  double near_m = 0;
  for (double d = 0.3; d < 3.0 && near_m == 0; d += 0.002) {
    const auto p = geo::field_to_image(sc.cm, Eigen::Vector2d(d, 0.0));
    if (p && p->y() >= 476.6 && p->y() < 477.4) near_m = d;
  }
  ASSERT_GT(near_m, 0) << "no ground point projects to row 477";
  std::vector<Point> low_hull{{static_cast<float>(near_m), 2.0f},
                              {static_cast<float>(near_m), 0.0f},
                              {static_cast<float>(near_m), -2.0f}};
  img.paint([&](int, int r) { return r > 477 ? Px::Green : Px::Grey; });
  const auto& low = det.detect(img.view(), sc.cm, geo::CameraId::Upper, &low_hull);
  ASSERT_TRUE(low.valid);
  EXPECT_NEAR(low.row_at(320, 480), 477, 2.0);
}

TEST(Params, ValidationNamesTheParameter)
{
  fb::Params p = yaml_params();
  p.scan_spacing_px = 0;  // below its limit (>= 1)
  try {
    fb::validate(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scan_spacing_px"), std::string::npos);
  }
  p = yaml_params();
  p.min_spots = 1;  // below its limit (>= 2): a hull needs two spots
  EXPECT_THROW(detector(p), std::invalid_argument);
}

TEST(Params, OutOfRangeValueInTheFileNamesFileAndKey)
{
  // An overlay as a robot's or scenario's would set it: the table's limits apply to the file.
  const auto dir = std::filesystem::temp_directory_path() / ("test_field_boundary_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto overlay = dir / "field_boundary.yaml";
  auto expect_error = [&](const std::string& yaml_text, const std::string& key) {
    std::ofstream(overlay) << yaml_text;
    const auto params =
        naostack::runtime::Params::load(naostack::runtime::config_dir() / "field_boundary.yaml", {overlay});
    try {
      fb::params_table().read(params);
      naostack::color::read_green_box(params, "green");
      ADD_FAILURE() << "no error for " << yaml_text;
    } catch (const naostack::runtime::ParamError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_NE(std::string(e.what()).find(overlay.string()), std::string::npos) << e.what();
    }
  };
  expect_error("max_hull_iterations: 161\n", "max_hull_iterations");
  expect_error("far_distance_m: 0\n", "far_distance_m");
  expect_error("green:\n  cr_min: 200\n", "green.cr_min");
  std::filesystem::remove_all(dir);
}

TEST(Detector, DetectorMatchesScoreColumn)
{
  // The detector scores all scanlines row by row; on random blobby images its spots must be
  // exactly score_column() on each scanline's pixels (bottom-up from start_row to end_row).
  std::mt19937 rng(5);
  for (int trial = 0; trial < 6; ++trial) {
    Image img;
    std::uniform_int_distribution<int> blob(0, 9);
    std::vector<int> cells(40 * 30);
    for (auto& c : cells) c = blob(rng);
    img.paint([&](int x, int r) {
      const int c = cells[static_cast<size_t>((r / 16) * 40 + x / 16)];
      return r > 300 - 20 * trial ? (c < 8 ? Px::Green : Px::White) : (c < 3 ? Px::Green : Px::Grey);
    });
    const auto cm = geo::standing_camera_matrix(geo::CameraId::Upper, 0.0, -0.1 + 0.05 * trial);
    fb::FieldBoundaryDetector det = detector();
    const auto& b = det.detect(img.view(), cm, geo::CameraId::Upper);
    const naostack::color::GreenClassifier g = yaml_green();
    size_t k = 0;
    for (const auto& l : det.scanlines()) {
      std::vector<uint8_t> col;
      for (int r = l.start_row; r >= l.end_row; --r) col.push_back(g.is_green(img.view(), l.x, r) ? 1 : 0);
      const auto s =
          fb::score_column(col.data(), static_cast<int>(col.size()), l.start_row, l.far_row, 0, yaml_params());
      if (s.spot_row > l.start_row) continue;  // no spot on this scanline
      ASSERT_LT(k, b.spots.size());
      EXPECT_EQ(b.spots[k].x(), l.x);
      EXPECT_EQ(b.spots[k].y(), s.spot_row) << "trial " << trial << " x " << l.x;
      ++k;
    }
    EXPECT_EQ(k, b.spots.size());
  }
}

TEST(Detector, FarRowIsTheFirstRowWithin3_5mOnEveryScanline)
{
  // A rolled, yawed camera: the 3.5 m row differs from scanline to scanline.
  auto joints = geo::standing_joint_angles();
  joints[geo::HeadYaw] = 0.3f;
  joints[geo::HeadPitch] = 0.1f;
  for (double roll : {0.0, 0.08, -0.12}) {
    const auto cm = geo::camera_matrix(geo::CameraId::Upper, joints, roll, 0.0);
    Image img;
    img.paint([](int, int) { return Px::Green; });
    fb::FieldBoundaryDetector det = detector();
    det.detect(img.view(), cm, geo::CameraId::Upper);
    ASSERT_FALSE(det.scanlines().empty());
    int first = -1, last = -1;
    for (const auto& l : det.scanlines()) {
      int expect = 480;
      for (int r = l.end_row; r < 480; ++r) {
        const auto g = geo::image_to_field(cm, {l.x + 0.5, r + 0.5});
        if (g && g->norm() <= 3.5) {
          expect = r;
          break;
        }
      }
      EXPECT_EQ(l.far_row, expect) << "roll " << roll << " x " << l.x;
      if (first < 0) first = l.far_row;
      last = l.far_row;
    }
    if (roll != 0.0) {
      EXPECT_GT(std::abs(first - last), 10) << roll;
    }
  }
}
