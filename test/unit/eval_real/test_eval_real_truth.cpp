// naostack-eval-real's ground truth: the mask rule (robots standing on the field do not push the
// boundary down, uncertain pixels make a tolerance band, no field gives no boundary), the
// hand-made labels file (parses, names only images that exist), obstacle matching, pose files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test/support/process.hpp"
#include "tools/eval_real/ground_truth.hpp"
#include "tools/eval_real/labels.hpp"
#include "tools/perceive/pose.hpp"

using namespace naostack;
using er_class = eval_real::MaskClass;

namespace {

// Background above row `edge`, field below; a robot standing on the field at columns
// [rx0, rx1) from row 10 down to its feet at row `feet` (> edge).
eval_real::Mask field_mask(int w, int h, int edge)
{
  eval_real::Mask m;
  m.width = w;
  m.height = h;
  m.cls.assign(static_cast<size_t>(w) * h, er_class::Other);
  for (int y = edge; y < h; ++y)
    for (int x = 0; x < w; ++x) m.cls[static_cast<size_t>(y) * w + x] = er_class::Field;
  return m;
}

void paint(eval_real::Mask& m, int x0, int y0, int x1, int y1, er_class c)
{
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) m.cls[static_cast<size_t>(y) * m.width + x] = c;
}

}  // namespace

TEST(EvalRealTruth, RobotStandingOnTheFieldDoesNotPushTheBoundaryDown)
{
  auto m = field_mask(200, 120, 30);
  paint(m, 80, 5, 120, 90, er_class::Robot);  // feet at row 89, far below the edge at row 30
  const auto t = eval_real::boundary_from_mask(m);
  ASSERT_TRUE(t.has_field);
  for (int x = 0; x < 200; ++x) {
    ASSERT_TRUE(t.known(x)) << x;
    EXPECT_NEAR(t.row[x], 30, 0.01) << x;
  }
  EXPECT_TRUE(t.bridged[100]);
  EXPECT_FALSE(t.bridged[20]);
  EXPECT_EQ(t.error(100, 30), 0.0);
  EXPECT_EQ(t.error(100, 89), 59.0);  // a detection at the robot's feet is wrong by the robot's height
}

TEST(EvalRealTruth, SlopedEdgeAndAGoalPostAreBridgedAlongTheHull)
{
  // Edge from row 40 (left) to row 20 (right), a goal post down to row 70 at columns 50..60.
  eval_real::Mask m = field_mask(101, 100, 100);
  for (int x = 0; x <= 100; ++x) paint(m, x, 40 - x / 5, x + 1, 100, er_class::Field);
  paint(m, 50, 0, 60, 70, er_class::Goal);
  const auto t = eval_real::boundary_from_mask(m);
  EXPECT_NEAR(t.row[55], 40 - 55 / 5.0, 1.0);
  EXPECT_TRUE(t.bridged[55]);
}

TEST(EvalRealTruth, UncertainPixelsAboveTheEdgeMakeAToleranceBand)
{
  auto m = field_mask(100, 100, 40);
  paint(m, 0, 35, 100, 40, er_class::Uncertain);  // five uncertain rows above the edge
  paint(m, 0, 10, 100, 11, er_class::Uncertain);  // a stray uncertain row far above: not part of it
  const auto t = eval_real::boundary_from_mask(m);
  EXPECT_NEAR(t.row[50], 40, 0.01);
  EXPECT_EQ(t.band_top[50], 35);
  EXPECT_EQ(t.band_bottom[50], 40);
  EXPECT_EQ(t.error(50, 36), 0.0);
  EXPECT_EQ(t.error(50, 35), 0.0);
  EXPECT_EQ(t.error(50, 33), 2.0);
  EXPECT_EQ(t.error(50, 43), 3.0);
}

TEST(EvalRealTruth, UncertainOutlinesDoNotCutTheFieldApart)
{
  // A line (class Line) outlined by uncertain pixels separates the far field strip from the
  // near field: the strip still belongs to the field, the edge stays at its top.
  auto m = field_mask(100, 100, 20);
  paint(m, 0, 49, 100, 50, er_class::Uncertain);
  paint(m, 0, 50, 100, 55, er_class::Line);
  paint(m, 0, 55, 100, 56, er_class::Uncertain);
  const auto t = eval_real::boundary_from_mask(m);
  EXPECT_NEAR(t.row[10], 20, 0.01);
}

TEST(EvalRealTruth, NoFieldGivesNoBoundary)
{
  auto m = field_mask(100, 100, 100);         // background everywhere
  paint(m, 10, 10, 20, 20, er_class::Field);  // a green patch in the air, not connected to the bottom
  const auto t = eval_real::boundary_from_mask(m);
  EXPECT_FALSE(t.has_field);
  for (int x = 0; x < 100; ++x) EXPECT_FALSE(t.known(x));
}

TEST(EvalRealTruth, MaskColoursAreTheReadmeClasses)
{
  EXPECT_EQ(eval_real::mask_class(245, 41, 5), er_class::Field);
  EXPECT_EQ(eval_real::mask_class(10, 193, 199), er_class::Robot);
  EXPECT_EQ(eval_real::mask_class(0, 0, 0), er_class::Uncertain);
  EXPECT_FALSE(eval_real::mask_class(1, 2, 3).has_value());
}

TEST(EvalRealTruth, PolylineIsLinearAndUnknownOutsideItsRange)
{
  eval_real::Polyline p;
  p.points = {{10, 100}, {110, 50}};
  const auto t = eval_real::boundary_from_polyline(p, 200, 150);
  EXPECT_FALSE(t.known(5));
  EXPECT_NEAR(t.row[60], 75, 1e-4);
  EXPECT_FALSE(t.known(111));
  EXPECT_EQ(t.error(60, 78), 3.0);
}

TEST(EvalRealLabels, ObstacleMatchingFollowsTheWrittenRule)
{
  eval_real::LabelledImage li;
  li.robots.push_back({{100, 50, 160, 200}, 130, 198, true});
  li.robots.push_back({{300, 50, 340, 120}, 320, 118, false});
  li.others.push_back({500, 0, 560, 90});
  // A hit 10 px beside the box and 12 rows off; a second one on the same robot (neutral); one on
  // the robot without visible feet (neutral); one at the person (neutral); one on open field.
  const auto s = eval_real::score_obstacles(li, {{{170, 210}}, {{130, 150}}, {{320, 100}}, {{530, 85}}, {{420, 300}}});
  EXPECT_EQ(s.robots_visible_feet, 1);
  EXPECT_EQ(s.matched, 1);
  ASSERT_EQ(s.foot_row_errors.size(), 1u);
  EXPECT_EQ(s.foot_row_errors[0], 12.0);
  EXPECT_EQ(s.neutral, 3);
  EXPECT_EQ(s.false_obstacles, 1);
  // 13 px beside the box is too far.
  EXPECT_EQ(eval_real::score_obstacles(li, {{{173, 198}}}).matched, 0);
}

TEST(EvalRealLabels, LabelsFileParsesAndNamesOnlyExistingImages)
{
  const auto labels = eval_real::read_labels(NAOSTACK_EVAL_REAL_LABELS);
  EXPECT_EQ(labels.set, "hulks/unlabelled");
  EXPECT_EQ(labels.images.size(), 10u);
  int robots = 0;
  for (const auto& li : labels.images) {
    if (li.has_field) {
      EXPECT_GE(li.boundary.points.size(), 2u) << li.image;
    }
    for (const auto& r : li.robots) {
      ++robots;
      EXPECT_GE(r.foot_x, r.box[0] - 1) << li.image;
      EXPECT_LE(r.foot_x, r.box[2] + 1) << li.image;
      EXPECT_LE(r.foot_row, r.box[3]) << li.image;
      EXPECT_LT(r.foot_row, labels.height) << li.image;
    }
  }
  EXPECT_GT(robots, 20);
  const std::filesystem::path dir = std::filesystem::path(NAOSTACK_REALIMAGES) / "hulks" / "unlabelled";
  if (!std::filesystem::is_directory(dir))
    GTEST_SKIP() << "real images not found at " << dir << " (../shared/realimages beside the project)";
  for (const auto& li : labels.images) EXPECT_TRUE(std::filesystem::exists(dir / li.image)) << li.image;
}

TEST(EvalRealLabels, MalformedLabelsNameTheFileAndTheEntry)
{
  test::TempDir dir;
  dir.write(
      "l.yaml",
      "set: s\nwidth: 640\nheight: 480\nprecision_px: 3\nimages:\n  a.png:\n    boundary: [[0, 10], [700, 20]]\n");
  try {
    eval_real::read_labels(dir / "l.yaml");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("l.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("images.a.png.boundary[1]"), std::string::npos) << e.what();
  }
  dir.write("m.yaml",
            "set: s\nwidth: 640\nheight: 480\nprecision_px: 3\nimages:\n  b.png:\n    boundary: none\n"
            "    robots:\n      - {box: [1, 2, 3, 4], foot: [2, x]}\n");
  try {
    eval_real::read_labels(dir / "m.yaml");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("images.b.png.robots[0].foot[1]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(eval_real::read_labels(dir / "missing.yaml"), std::runtime_error);
}

TEST(PerceivePose, PoseFileAndFallback)
{
  test::TempDir dir;
  dir.write("p.yaml",
            "head_yaw: 0.1\nhead_pitch: 0.3\ntorso_angle_x: 0\ntorso_angle_y: -0.05\nx: 1\ny: 2\nheading: 0.5\n");
  const auto p = perceive::read_pose_file(dir / "p.yaml");
  EXPECT_DOUBLE_EQ(p.head_pitch_rad, 0.3);
  ASSERT_TRUE(p.field_place.has_value());
  EXPECT_DOUBLE_EQ(p.field_place->theta, 0.5);
  dir.write("q.json", "{\"head_yaw\": 0, \"head_pitch\": 0.2, \"torso_angle_x\": 0, \"torso_angle_y\": 0}");
  EXPECT_FALSE(perceive::read_pose_file(dir / "q.json").field_place.has_value());
  dir.write("bad.yaml", "head_yaw: 0\nhead_pich: 0.2\ntorso_angle_x: 0\ntorso_angle_y: 0\n");
  try {
    perceive::read_pose_file(dir / "bad.yaml");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("head_pich"), std::string::npos) << e.what();
  }
  dir.write("part.yaml", "head_yaw: 0\nhead_pitch: 0\ntorso_angle_x: 0\ntorso_angle_y: 0\nx: 1\n");
  EXPECT_THROW(perceive::read_pose_file(dir / "part.yaml"), std::runtime_error);
  // The fallback scans the whole image: the horizon lies above the top row, just.
  for (const auto cam : {geometry::CameraId::Upper, geometry::CameraId::Lower}) {
    const auto f = perceive::fallback_pose(cam, 640, 480);
    const auto h = geometry::horizon_row(perceive::camera_matrix(f, cam, 640, 480));
    ASSERT_TRUE(h.has_value());
    EXPECT_LE(*h, -perceive::kFallbackHorizonMarginPx + 0.01);
    if (cam == geometry::CameraId::Upper) {
      EXPECT_GT(*h, -perceive::kFallbackHorizonMarginPx - 2);  // the smallest such pitch
      EXPECT_GT(f.head_pitch_rad, 0.2);
    }
  }
}
