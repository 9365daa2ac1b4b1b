// The green classifier: box bounds are exact, YUYV indexing picks the right luma/chroma,
// calibration finds the dominant green and refuses images without one.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <vector>

#include "services/common/color/green_classifier.hpp"

using naostack::color::CalibrationParams;
using naostack::color::GreenBox;
using naostack::color::GreenClassifier;
using naostack::color::YuyvView;

namespace {

struct Image {
  int w, h;
  std::vector<uint8_t> data;
  Image(int w_, int h_) : w(w_), h(h_), data(static_cast<size_t>(w_ * h_ * 2), 0) {}
  // Sets both pixels of the macro-pixel containing x.
  void set(int x, int r, uint8_t y, uint8_t cb, uint8_t cr)
  {
    uint8_t* m = &data[static_cast<size_t>(r * w * 2 + (x & ~1) * 2)];
    m[0] = y;
    m[1] = cb;
    m[2] = y;
    m[3] = cr;
  }
  void fill_rows(int r0, int r1, uint8_t y, uint8_t cb, uint8_t cr)
  {
    for (int r = r0; r < r1; ++r)
      for (int x = 0; x < w; x += 2) set(x, r, y, cb, cr);
  }
  YuyvView view() const { return YuyvView(data.data(), w, h); }
};

}  // namespace

TEST(GreenClassifier, BoxBoundsAreInclusiveAndExact)
{
  GreenBox box{50, 200, 10, 110, 20, 115};
  GreenClassifier g(box);
  EXPECT_TRUE(g.is_green(50, 10, 20));
  EXPECT_TRUE(g.is_green(200, 110, 115));
  EXPECT_FALSE(g.is_green(49, 60, 60));
  EXPECT_FALSE(g.is_green(201, 60, 60));
  EXPECT_FALSE(g.is_green(100, 9, 60));
  EXPECT_FALSE(g.is_green(100, 111, 60));
  EXPECT_FALSE(g.is_green(100, 60, 19));
  EXPECT_FALSE(g.is_green(100, 60, 116));
  EXPECT_FALSE(g.calibrated());
}

TEST(GreenClassifier, DefaultSeparatesGreenFromWhiteAndGrey)
{
  GreenClassifier g;
  EXPECT_TRUE(g.is_green(110, 100, 95));    // carpet green
  EXPECT_FALSE(g.is_green(230, 128, 128));  // white line
  EXPECT_FALSE(g.is_green(120, 128, 128));  // grey surroundings
  EXPECT_FALSE(g.is_green(20, 100, 95));    // black, whatever the chroma
}

TEST(GreenClassifier, RejectsBadBoxNamingTheValue)
{
  try {
    GreenClassifier g(GreenBox{0, 255, 120, 100, 0, 255});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cb_min"), std::string::npos) << e.what();
  }
  EXPECT_THROW(GreenClassifier(GreenBox{0, 256, 0, 10, 0, 10}), std::invalid_argument);
  EXPECT_THROW(GreenClassifier(GreenBox{-1, 20, 0, 10, 0, 10}), std::invalid_argument);
}

TEST(GreenClassifier, YuyvIndexingUsesOwnLumaAndSharedChroma)
{
  Image img(4, 1);
  // Macro-pixel 0: Y1 green luma, Y2 too dark; shared green chroma.
  img.data = {100, 100, 10, 95, 230, 128, 230, 128};
  GreenClassifier g;
  const auto v = img.view();
  EXPECT_TRUE(g.is_green(v, 0, 0));
  EXPECT_FALSE(g.is_green(v, 1, 0));
  EXPECT_FALSE(g.is_green(v, 2, 0));
  uint8_t mask[4];
  g.classify_row(v, 0, mask);
  EXPECT_EQ(mask[0], 1);
  EXPECT_EQ(mask[1], 0);
  EXPECT_EQ(mask[2], 0);
  EXPECT_EQ(mask[3], 0);
}

TEST(GreenClassifier, CountGreenColumn)
{
  Image img(8, 10);
  img.fill_rows(0, 4, 230, 128, 128);
  img.fill_rows(4, 10, 110, 100, 95);
  GreenClassifier g;
  EXPECT_EQ(g.count_green_column(img.view(), 3, 0, 10), 6);
  EXPECT_EQ(g.count_green_column(img.view(), 3, 2, 6), 2);
}

TEST(GreenClassifier, CopiesShareTheTable)
{
  GreenClassifier a(GreenBox{0, 255, 0, 50, 0, 50});
  GreenClassifier b = a;
  EXPECT_TRUE(b.is_green(10, 40, 40));
  EXPECT_FALSE(b.is_green(10, 60, 40));
}

TEST(GreenClassifier, CalibrationFindsTheImagesGreen)
{
  // A green unusual for the default box (cb 124, cr 70: outside cb_max 118), with noise,
  // white lines and a grey band above.
  Image img(320, 240);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 3.0);
  auto px = [&](int v) { return static_cast<uint8_t>(std::clamp(static_cast<int>(v + noise(rng)), 0, 255)); };
  for (int r = 0; r < img.h; ++r) {
    for (int x = 0; x < img.w; x += 2) {
      if (r < 60)
        img.set(x, r, px(150), px(128), px(128));
      else if (x % 40 < 4)
        img.set(x, r, px(235), px(128), px(128));
      else
        img.set(x, r, px(90), px(124), px(70));
    }
  }
  GreenClassifier def;
  EXPECT_FALSE(def.is_green(90, 124, 70));
  std::string why;
  auto g = GreenClassifier::calibrate(img.view(), 60, CalibrationParams{}, &why);
  ASSERT_TRUE(g.has_value()) << why;
  EXPECT_TRUE(g->calibrated());
  EXPECT_TRUE(g->is_green(90, 124, 70));
  EXPECT_TRUE(g->is_green(85, 121, 74));
  EXPECT_FALSE(g->is_green(235, 128, 128));
  EXPECT_FALSE(g->is_green(150, 128, 128));
  EXPECT_FALSE(g->is_green(90, 100, 150));  // far chroma
  EXPECT_FALSE(g->is_green(250, 124, 70));  // luma well above the carpet's range
  EXPECT_LE(g->bounds().cb_min, 124);
  EXPECT_GE(g->bounds().cb_max, 124);
}

TEST(GreenClassifier, CalibrationRefusesImageWithoutDominantGreen)
{
  // Uniform random chroma: no peak holds a quarter of the samples.
  Image img(320, 240);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> any(0, 255);
  for (int r = 0; r < img.h; ++r)
    for (int x = 0; x < img.w; x += 2)
      img.set(x, r, static_cast<uint8_t>(any(rng)), static_cast<uint8_t>(any(rng)), static_cast<uint8_t>(any(rng)));
  std::string why;
  auto g = GreenClassifier::calibrate(img.view(), 0, CalibrationParams{}, &why);
  EXPECT_FALSE(g.has_value());
  EXPECT_NE(why.find("below"), std::string::npos) << why;
  // All-neutral image (white/grey only).
  Image grey(64, 64);
  grey.fill_rows(0, 64, 128, 128, 128);
  EXPECT_FALSE(GreenClassifier::calibrate(grey.view(), 0, CalibrationParams{}, &why).has_value());
  // No rows below the horizon.
  EXPECT_FALSE(GreenClassifier::calibrate(grey.view(), 64, CalibrationParams{}, &why).has_value());
}

TEST(GreenClassifier, CalibrationNeverTakesARedRobotForTheCarpet)
{
  // A red jersey fills 60 % of the rows below the horizon, the carpet 40 %: red is the largest
  // chroma peak but outside green's hue sector; the carpet is found.
  Image img(320, 240);
  for (int r = 0; r < img.h; ++r)
    for (int x = 0; x < img.w; x += 2) {
      if (x < 192)
        img.set(x, r, 80, 100, 220);  // red
      else
        img.set(x, r, 96, 99, 88);  // carpet
    }
  CalibrationParams p;
  p.min_share = 0.3;
  std::string why;
  auto g = GreenClassifier::calibrate(img.view(), 0, p, &why);
  ASSERT_TRUE(g.has_value()) << why;
  EXPECT_TRUE(g->is_green(96, 99, 88));
  EXPECT_FALSE(g->is_green(80, 100, 220));
  EXPECT_LT(g->bounds().cr_max, 128);
  // Only a blue robot and grey: no green hue at all.
  Image blue(64, 64);
  blue.fill_rows(0, 64, 70, 200, 100);
  EXPECT_FALSE(GreenClassifier::calibrate(blue.view(), 0, p, &why).has_value());
  EXPECT_NE(why.find("green hue"), std::string::npos) << why;
}
