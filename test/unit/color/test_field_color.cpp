// The field-colour model (services/common/color/field_color.hpp) on real NAO pixels: the HULKs
// images with per-pixel labels, parts of real images that show no field, and the model's rules.
// The images are read from ../shared/realimages (NAOSTACK_REALIMAGES), never copied here.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "services/common/color/field_color.hpp"
#include "services/field_boundary/field_boundary.hpp"
#include "test/support/params.hpp"
#include "tools/eval_real/labels.hpp"
#include "tools/perceive/image_io.hpp"
#include "tools/perceive/pose.hpp"

namespace naostack::color {
namespace {

namespace fs = std::filesystem;

const fs::path kData = NAOSTACK_REALIMAGES;

FieldColorParams params()
{
  return test::service_params(field_color_table(), "field_color");
}

field_boundary::Params boundary_params()
{
  return test::service_params(field_boundary::params_table(), "field_boundary");
}

// The upper camera in naostack-perceive's fallback pose (the hulks images have no pose).
geometry::CameraMatrix fallback_upper()
{
  return perceive::camera_matrix(perceive::fallback_pose(geometry::CameraId::Upper, 640, 480),
                                 geometry::CameraId::Upper, 640, 480);
}

cv::Mat read_bgr(const fs::path& p)
{
  cv::Mat m = cv::imread(p.string(), cv::IMREAD_COLOR);
  if (m.empty()) throw std::runtime_error("cannot read " + p.string());
  return m;
}

#define NEED_DATA()                                                                                       \
  if (!fs::exists(kData / "hulks" / "labelled")) {                                                        \
    GTEST_SKIP() << "real images not found at " << kData << " (../shared/realimages beside the project)"; \
  }

// Rows from `row` down are the region (the lower half: where the own field is in these images).
auto rows_from(int row)
{
  return [row](int) { return row; };
}

struct PixelScore {
  double recall = 0;     // labelled field pixels classified as field
  double false_pos = 0;  // pixels labelled as anything else (uncertain left out) classified as field
};

PixelScore score(const GreenClassifier& g, const perceive::YuyvImage& img, const cv::Mat& mask_bgr)
{
  const YuyvView v(img.data.data(), img.width, img.height);
  long field = 0, field_hit = 0, other = 0, other_hit = 0;
  for (int r = 0; r < img.height; ++r) {
    for (int x = 0; x < img.width; ++x) {
      const cv::Vec3b m = mask_bgr.at<cv::Vec3b>(r, x);  // B, G, R
      const bool is_field = m[2] == 245 && m[1] == 41 && m[0] == 5;
      const bool uncertain = m[0] == 0 && m[1] == 0 && m[2] == 0;
      if (uncertain) continue;
      const bool hit = g.is_green(v, x, r);
      if (is_field) {
        ++field;
        field_hit += hit;
      } else {
        ++other;
        other_hit += hit;
      }
    }
  }
  return {field ? double(field_hit) / field : 0, other ? double(other_hit) / other : 0};
}

const char* kLabelled[] = {"00122", "00148", "00165", "00268"};

TEST(FieldColor, RealLabelledImagesClassifyTheirField)
{
  NEED_DATA();
  FieldColorEstimator est(params());
  const GreenClassifier box(
      green_box_table().read(runtime::Params::load(runtime::config_dir() / "field_boundary.yaml"), "green."));
  for (const char* id : kLabelled) {
    SCOPED_TRACE(id);
    const auto dir = kData / "hulks" / "labelled";
    const auto img = perceive::bgr_to_yuyv(read_bgr(dir / (std::string(id) + "_RGB.png")));
    const cv::Mat mask = read_bgr(dir / (std::string(id) + "_mask.png"));
    std::string why;
    const FieldColor fc = est.estimate(YuyvView(img.data.data(), img.width, img.height), rows_from(240), &why);
    ASSERT_TRUE(fc.field) << why;
    EXPECT_GT(fc.quality, 0.5);
    const PixelScore m = score(classifier_from(fc), img, mask);
    const PixelScore b = score(box, img, mask);
    // Over-exposed (00122), dark (00148), shadowed and sunlit carpets: the model finds >= 93 % of
    // the field, the fixed box as low as 84 %; the model takes little else.
    EXPECT_GE(m.recall, 0.93) << "box: " << b.recall;
    EXPECT_GE(m.recall, b.recall - 0.01);
    EXPECT_LE(m.false_pos, 0.16);
  }
}

// Real pixels without field: the upper parts of real images (a hall with people and robots'
// spectators, a window front), scaled to a full image.
TEST(FieldColor, RealImagesWithoutFieldHaveNoField)
{
  NEED_DATA();
  FieldColorEstimator est(params());
  struct Crop {
    fs::path file;
    cv::Rect rect;
  };
  const Crop crops[] = {
      {kData / "hulks" / "unlabelled" / "00285_RGB.png", {0, 0, 640, 230}},  // hall, people, banners
      {kData / "uva" / "red1_punt3_top.jpg", {0, 0, 640, 300}},              // windows, sky, flags
      {kData / "uva" / "black1_point2_top.jpg", {0, 0, 640, 280}},           // lab, curtains, goal
      {kData / "hulks" / "labelled" / "00122_RGB.png", {0, 0, 640, 100}},    // over-exposed hall, legs
  };
  for (const Crop& c : crops) {
    SCOPED_TRACE(c.file.string());
    cv::Mat part = read_bgr(c.file)(c.rect);
    cv::Mat full;
    cv::resize(part, full, cv::Size(640, 480), 0, 0, cv::INTER_LINEAR);
    const auto img = perceive::bgr_to_yuyv(full);
    std::string why;
    const FieldColor fc = est.estimate(YuyvView(img.data.data(), img.width, img.height), rows_from(0), &why);
    EXPECT_FALSE(fc.field) << "share " << fc.share << " hue " << fc.hue_deg;
    EXPECT_FALSE(why.empty());
  }
}

// The robot saw its field (the model is confident), then looks at the hall: the detector with the
// field's model finds no boundary there (min_field_share), and on the field image it does.
TEST(FieldColor, NoBoundaryOnRealImagesWithoutFieldWithTheFieldsModel)
{
  NEED_DATA();
  FieldColorEstimator est(params());
  const auto fbp = runtime::Params::load(runtime::config_dir() / "field_boundary.yaml");
  field_boundary::FieldBoundaryDetector det(field_boundary::params_table().read(fbp),
                                            GreenClassifier(green_box_table().read(fbp, "green.")));
  const auto cm = fallback_upper();
  struct Case {
    fs::path file;
    cv::Rect no_field;  // the part above the field
  };
  const Case cases[] = {
      {kData / "hulks" / "unlabelled" / "00285_RGB.png", {0, 0, 640, 230}},
      {kData / "uva" / "black1_point2_top.jpg", {0, 0, 640, 280}},
      // Not here: red1_punt3's window front with trees and green flags outside. Its own estimate
      // finds no carpet, but with the lab carpet's model 20 % of it is green, above
      // min_field_share (0.1, which close robots covering the image need): a known limit.
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file.string());
    const cv::Mat bgr = read_bgr(c.file);
    const auto whole = perceive::bgr_to_yuyv(bgr);
    const YuyvView wv(whole.data.data(), whole.width, whole.height);
    const FieldColor fc = est.estimate(wv, rows_from(c.no_field.height + 40));
    ASSERT_TRUE(fc.field);
    det.set_classifier(classifier_from(fc));
    EXPECT_TRUE(det.detect(wv, cm, geometry::CameraId::Upper).valid) << "the image with its field";
    cv::Mat full;
    cv::resize(bgr(c.no_field), full, cv::Size(640, 480), 0, 0, cv::INTER_LINEAR);
    const auto hall = perceive::bgr_to_yuyv(full);
    const auto& b = det.detect(YuyvView(hall.data.data(), 640, 480), cm, geometry::CameraId::Upper);
    EXPECT_FALSE(b.valid) << "a boundary on the hall: field share " << b.field_share << ", " << b.spots.size()
                          << " spots, " << b.best_hull_score << " near the hull";
  }
}

// Real images with something standing at the image's side (field_boundary::straighten_ends): a
// robot at the right border of 00326 (its feet at row 345) and a person's white trouser leg at the
// left border of 00558 (down to row 404). Without the rule the hull's end follows them down; with
// it the boundary beside them stays near the carpet's edge (the rows of
// tools/eval_real/labels/hulks_unlabelled.yaml there: 00326 60 at x 520, the label's last point;
// 00558 157 at x 4).
TEST(FieldColor, RealHullEndsStayAtTheEdgeBesideOccludersAtTheImageSide)
{
  NEED_DATA();
  FieldColorEstimator est(params());
  const auto fbp = boundary_params();
  auto without = fbp;
  without.end_max_bend = 1e6;
  const auto cm = fallback_upper();
  struct Case {
    const char* image;
    int x;        // beside the occluder
    double edge;  // the labelled carpet edge's row there
  };
  for (const Case& c : {Case{"00326", 520, 60}, Case{"00558", 4, 157}}) {
    SCOPED_TRACE(c.image);
    const auto img =
        perceive::bgr_to_yuyv(read_bgr(kData / "hulks" / "unlabelled" / (std::string(c.image) + "_RGB.png")));
    const YuyvView v(img.data.data(), img.width, img.height);
    field_boundary::FieldBoundaryDetector old_rule(without, GreenClassifier());
    const auto before = field_boundary::detect_with_field_color(old_rule, est, v, cm, geometry::CameraId::Upper);
    ASSERT_TRUE(before.boundary.valid);
    EXPECT_GT(before.boundary.row_at(c.x, img.height), c.edge + 80) << "the hull alone follows the occluder down";
    field_boundary::FieldBoundaryDetector det(fbp, GreenClassifier());
    const auto after = field_boundary::detect_with_field_color(det, est, v, cm, geometry::CameraId::Upper);
    ASSERT_TRUE(after.boundary.valid);
    EXPECT_GE(after.boundary.straightened_ends, 1);
    EXPECT_NEAR(after.boundary.row_at(c.x, img.height), c.edge, 16);
  }
}

// A blurred real edge (00189: motion blur, a dark hall with a tint of the carpet's hue above it):
// the score's spots land on the mixed rows 4-8 px above the carpet; moved down to solid green
// (field_boundary::solid_green_index) most columns are within 4 px of the labelled edge
// (tools/eval_real/labels/hulks_unlabelled.yaml), without it few are.
TEST(FieldColor, RealBlurredEdgeSpotsGoDownToSolidGreen)
{
  NEED_DATA();
  const auto labels = eval_real::read_labels(NAOSTACK_LABELS);
  const auto it = std::find_if(labels.images.begin(), labels.images.end(),
                               [](const eval_real::LabelledImage& i) { return i.image == "00189_RGB.png"; });
  ASSERT_NE(it, labels.images.end());
  const auto truth = eval_real::boundary_from_polyline(it->boundary, 640, 480);
  FieldColorEstimator est(params());
  const auto fbp = boundary_params();
  auto without = fbp;
  without.spot_solid_green_px = 1;
  const auto cm = fallback_upper();
  const auto img = perceive::bgr_to_yuyv(read_bgr(kData / "hulks" / "unlabelled" / it->image));
  const YuyvView v(img.data.data(), img.width, img.height);
  auto within4 = [&](const field_boundary::Params& p) {
    field_boundary::FieldBoundaryDetector det(p, GreenClassifier());
    const auto b = field_boundary::detect_with_field_color(det, est, v, cm, geometry::CameraId::Upper).boundary;
    EXPECT_TRUE(b.valid);
    int n = 0, ok = 0;
    for (int x = 4; x < 640; x += 8) {
      if (!truth.known(x)) continue;
      ++n;
      ok += truth.error(x, b.row_at(x, 480)) <= 4 ? 1 : 0;
    }
    return n ? double(ok) / n : 0.0;
  };
  const double plain = within4(without), solid = within4(fbp);
  EXPECT_LT(plain, 0.4);
  EXPECT_GT(solid, 0.65);
}

TEST(FieldColor, ShadowsStayFieldWhiteStaysOut)
{
  NEED_DATA();
  FieldColorEstimator est(params());
  const auto img = perceive::bgr_to_yuyv(read_bgr(kData / "hulks" / "labelled" / "00268_RGB.png"));
  const FieldColor fc = est.estimate(YuyvView(img.data.data(), img.width, img.height), rows_from(240));
  ASSERT_TRUE(fc.field);
  // A carpet pixel of the model's typical colour, then the same surface in a shadow at a third of
  // the light: chroma and luma scale together.
  const double a = fc.hue_deg * 3.14159265358979 / 180.0;
  const double c = fc.chroma_ratio / params().chroma_k * fc.luma_ref;  // the carpet's median chroma
  auto pixel = [&](double scale) {
    const auto cb = static_cast<uint8_t>(std::lround(128 + scale * c * std::cos(a)));
    const auto cr = static_cast<uint8_t>(std::lround(128 + scale * c * std::sin(a)));
    return fc.is_field(static_cast<uint8_t>(std::lround(scale * fc.luma_ref)), cb, cr);
  };
  EXPECT_TRUE(pixel(1.0));
  EXPECT_TRUE(pixel(0.5));
  EXPECT_TRUE(pixel(0.35));
  // White and grey (a line, a wall, a robot) never, bright or dark.
  for (int y : {40, 120, 200, 250}) EXPECT_FALSE(fc.is_field(static_cast<uint8_t>(y), 128, 128)) << y;
  EXPECT_FALSE(fc.is_field(250, 126, 126));
  // A red and a blue jersey.
  EXPECT_FALSE(fc.is_field(90, 100, 190));
  EXPECT_FALSE(fc.is_field(60, 180, 110));
}

TEST(FieldColor, ClassifierTableDecidesLikeTheRule)
{
  FieldColor fc;
  fc.field = true;
  fc.hue_deg = 220;
  fc.hue_half_width_deg = 14;
  fc.chroma_floor = 6;
  fc.chroma_ratio = 0.15;
  fc.luma_ref = 120;
  fc.luma_min = 25;
  const GreenClassifier g = classifier_from(fc);
  EXPECT_TRUE(g.calibrated());
  int field = 0;
  for (int y = 0; y < 256; y += 3) {
    for (int cb = 0; cb < 256; cb += 5) {
      for (int cr = 0; cr < 256; cr += 5) {
        const bool want = fc.is_field(uint8_t(y), uint8_t(cb), uint8_t(cr));
        ASSERT_EQ(g.is_green(uint8_t(y), uint8_t(cb), uint8_t(cr)), want) << y << " " << cb << " " << cr;
        field += want;
      }
    }
  }
  EXPECT_GT(field, 100);
  // No field: nothing is green.
  EXPECT_FALSE(classifier_from(FieldColor{}).is_green(100, 100, 100));
}

TEST(FieldColor, ModelFollowsEstimatesAndLosesConfidenceWithoutField)
{
  const FieldColorParams p = params();
  FieldColorModel m(p);
  EXPECT_FALSE(m.confident());
  FieldColor e;
  e.field = true;
  e.hue_deg = 220;
  e.hue_half_width_deg = 12;
  e.chroma_ratio = 0.2;
  e.luma_ref = 100;
  e.luma_min = 20;
  e.quality = 1;
  m.add(e);
  EXPECT_TRUE(m.state().field);
  EXPECT_DOUBLE_EQ(m.state().hue_deg, 220);
  EXPECT_NEAR(m.state().confidence, p.smoothing, 1e-9);
  int n = 1;
  while (!m.confident() && n < 50) {
    m.add(e);
    ++n;
  }
  EXPECT_TRUE(m.confident());
  EXPECT_LE(n, 5);  // 0.3 per good estimate: two or three
  // A new carpet colour: the model moves towards it.
  FieldColor e2 = e;
  e2.hue_deg = 200;
  m.add(e2);
  EXPECT_NEAR(m.state().hue_deg, 220 - p.smoothing * 20, 1e-9);
  // Images without field (the robot looks at the hall): the carpet is kept, the confidence falls.
  FieldColor none;
  none.share = 0.05;
  for (int i = 0; i < 10; ++i) m.add(none);
  EXPECT_TRUE(m.state().field);
  EXPECT_FALSE(m.confident());
  EXPECT_NEAR(m.state().hue_deg, 220 - p.smoothing * 20, 1e-9);
  EXPECT_EQ(m.estimates(), static_cast<uint64_t>(n + 11));
}

TEST(FieldColor, ConsumersKeepTheStartBoxUntilConfident)
{
  const GreenClassifier start(GreenBox{40, 220, 0, 118, 0, 118});
  FieldColorClassifiers cls(start);
  FieldColor fc;
  fc.field = true;
  fc.hue_deg = 260;  // a bluish carpet the box does not take
  fc.hue_half_width_deg = 10;
  fc.chroma_floor = 6;
  fc.chroma_ratio = 0.1;
  fc.luma_ref = 100;
  fc.luma_min = 20;
  const uint8_t cb = static_cast<uint8_t>(128 + 30 * std::cos(260 * 3.14159265358979 / 180));
  const uint8_t cr = static_cast<uint8_t>(128 + 30 * std::sin(260 * 3.14159265358979 / 180));
  EXPECT_FALSE(cls.update(1, fc, false));
  EXPECT_FALSE(cls.classifier(1).is_green(100, cb, cr));
  EXPECT_TRUE(cls.update(1, fc, true));
  EXPECT_TRUE(cls.using_model(1));
  EXPECT_FALSE(cls.using_model(0));
  EXPECT_TRUE(cls.classifier(1).is_green(100, cb, cr));
  EXPECT_FALSE(cls.update(1, fc, true));  // unchanged: no new table
  EXPECT_EQ(cls.rebuilds(), 1u);
  EXPECT_TRUE(cls.update(1, fc, false));  // confidence lost: back to the box
  EXPECT_FALSE(cls.classifier(1).is_green(100, cb, cr));
}

TEST(FieldColor, BadParametersNameTheKey)
{
  FieldColorParams p = params();
  p.hue_max_deg = p.hue_min_deg - 1;
  EXPECT_THROW(
      {
        try {
          validate(p);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("hue_max_deg"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  p = params();
  p.step_px = 0;
  EXPECT_THROW(FieldColorEstimator{p}, std::invalid_argument);
}

TEST(FieldColor, TooSmallARegionGivesNoEstimate)
{
  std::vector<uint8_t> px(640 * 480 * 2, 100);
  FieldColorEstimator est(params());
  std::string why;
  const FieldColor fc = est.estimate(YuyvView(px.data(), 640, 480), rows_from(475), &why);
  EXPECT_FALSE(fc.field);
  EXPECT_NE(why.find("min_samples"), std::string::npos) << why;
}

}  // namespace
}  // namespace naostack::color
