// The image-space path on real NAO images without a pose (../shared/realimages/hulks/unlabelled,
// NAOSTACK_REALIMAGES; never copied here), as naostack-eval-real runs it: the field-colour model,
// the field boundary with it, then the obstacles, scored against the project's hand-made labels
// (tools/eval_real/labels/hulks_unlabelled.yaml) by the evaluation's own rule. Skipped with a
// message when the images are not there.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "services/common/color/field_color.hpp"
#include "services/field_boundary/field_boundary.hpp"
#include "services/runtime/params.hpp"
#include "services/visual_obstacles/visual_obstacles.hpp"
#include "test/support/params.hpp"
#include "tools/eval_real/labels.hpp"
#include "tools/perceive/image_io.hpp"
#include "tools/perceive/pose.hpp"

namespace {

namespace fs = std::filesystem;
namespace color = naostack::color;
namespace fb = naostack::field_boundary;
namespace vo = naostack::visual_obstacles;
namespace er = naostack::eval_real;
namespace pc = naostack::perceive;
namespace geo = naostack::geometry;

const fs::path kData = NAOSTACK_REALIMAGES;

#define NEED_DATA()                                                                                       \
  if (!fs::exists(kData / "hulks" / "unlabelled")) {                                                      \
    GTEST_SKIP() << "real images not found at " << kData << " (../shared/realimages beside the project)"; \
  }

const er::LabelledImage& labels(const std::string& image)
{
  static const er::LabelsFile file = er::read_labels(NAOSTACK_LABELS);
  const auto it = std::find_if(file.images.begin(), file.images.end(),
                               [&](const er::LabelledImage& i) { return i.image == image; });
  if (it == file.images.end()) throw std::runtime_error("no labels for " + image);
  return *it;
}

// One image as naostack-eval-real detects it; image_space false: the metric path with the
// fallback pose (what the tool did before the image-space path).
vo::Params obstacle_params()
{
  return naostack::test::service_params(vo::params_table(), "visual_obstacles");
}

er::ObstacleScore detect(const std::string& image, bool image_space, const vo::Params& params = obstacle_params())
{
  const auto img = pc::load_image(kData / "hulks" / "unlabelled" / image);
  const color::YuyvView view(img.data.data(), img.width, img.height);
  const auto cm = pc::camera_matrix(pc::fallback_pose(geo::CameraId::Upper, img.width, img.height),
                                    geo::CameraId::Upper, img.width, img.height);
  const auto fbp = naostack::runtime::Params::load(naostack::runtime::config_dir() / "field_boundary.yaml");
  fb::FieldBoundaryDetector det(fb::params_table().read(fbp),
                                color::GreenClassifier(color::read_green_box(fbp, "green")));
  color::FieldColorEstimator est(naostack::test::service_params(color::field_color_table(), "field_color"));
  const auto b = fb::detect_with_field_color(det, est, view, cm, geo::CameraId::Upper).boundary;
  EXPECT_TRUE(b.valid) << image;
  std::vector<float> rows;
  vo::boundary_rows_from_hull(b.hull, img.width, rows);
  vo::Detector od(params, det.classifier());
  const auto& r = image_space ? od.process_image_space(view, 0, rows) : od.process(view, cm, 0, rows, {}, 1);
  std::vector<std::array<double, 2>> feet;
  for (const auto& o : r.obstacles) {
    EXPECT_EQ(o.image_only, image_space);
    feet.push_back({o.foot_image.x(), o.foot_image.y()});
  }
  return er::score_obstacles(labels(image), feet);
}

}  // namespace

// 00285: seven robots 4-6 m away at the far goal, 15-40 px wide, their feet 10-20 rows below the
// carpet's far edge. The metric rules with a guessed pose make crosses wider than their legs and
// find one; the image-space path, whose scale is the rows below the boundary, finds most of them
// at their labelled feet.
TEST(ImageSpaceReal, FarRobotsAreFoundWithoutAPose)
{
  NEED_DATA();
  const auto metric = detect("00285_RGB.png", false);
  EXPECT_LE(metric.matched, 1);
  const auto s = detect("00285_RGB.png", true);
  EXPECT_EQ(s.robots_visible_feet, 7);
  EXPECT_GE(s.matched, 4);
  EXPECT_EQ(s.false_obstacles, 0);
  for (const double e : s.foot_row_errors) EXPECT_LE(e, 8.0);
}

// 00256 (dark carpet, three robots near and far, a ball and lines in front) and 00189 (a blurred
// edge, three robots, goal posts): every robot with visible feet, nothing false; 00341 (lines,
// a ball, goal posts, people's legs, no robots): nothing false.
TEST(ImageSpaceReal, RobotsFoundLinesAndBallNot)
{
  NEED_DATA();
  for (const char* image : {"00256_RGB.png", "00189_RGB.png"}) {
    SCOPED_TRACE(image);
    const auto s = detect(image, true);
    EXPECT_EQ(s.matched, s.robots_visible_feet);
    EXPECT_EQ(s.false_obstacles, 0);
  }
  EXPECT_EQ(detect("00341_RGB.png", true).false_obstacles, 0);
}

// 00558: no robots; people's shoes, a bag and a shadowed strip along the carpet's far edge,
// 5-12 rows below the boundary, each with carpet below it and on one side: obstacles with one
// green side, none when the carpet must be seen on both sides (image_space.green_both_sides).
TEST(ImageSpaceReal, StripAlongTheFarEdgeNeedsCarpetOnBothSides)
{
  NEED_DATA();
  auto one_side = obstacle_params();
  one_side.image_green_both_sides = false;
  EXPECT_GE(detect("00558_RGB.png", true, one_side).false_obstacles, 2);
  EXPECT_EQ(detect("00558_RGB.png", true).false_obstacles, 0);
}
