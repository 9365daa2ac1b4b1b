// Thumbnails (§4.2): every implementation against the block-by-block reference.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "services/logger/thumbnail.hpp"

using namespace naostack::logger;

namespace {

std::vector<uint8_t> random_frame(int w, int h, uint32_t seed)
{
  std::vector<uint8_t> f(static_cast<size_t>(w) * h * 2);
  std::mt19937 rng(seed);
  for (auto& b : f) b = static_cast<uint8_t>(rng());
  return f;
}

// A frame that looks like the SPL field from a robot: green carpet, white lines, a dark
// robot leg, sky-ish top rows, camera noise. YUYV bytes.
std::vector<uint8_t> field_frame(int w, int h, uint32_t seed)
{
  std::vector<uint8_t> f(static_cast<size_t>(w) * h * 2);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 4.0);
  auto clamp = [](double v) { return static_cast<uint8_t>(v < 0 ? 0 : v > 255 ? 255 : v); };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; x += 2) {
      double Y = 90, Cb = 100, Cr = 95;  // green carpet
      if (y < h / 5) {
        Y = 180;
        Cb = 140;
        Cr = 120;
      }  // wall above the field
      const bool line = std::abs(y - (h / 2 + (x - w / 2) / 6)) < 4 || std::abs(x - w / 3) < 5;
      if (line && y >= h / 5) {
        Y = 220;
        Cb = 128;
        Cr = 128;
      }
      if (x > 2 * w / 3 && x < 2 * w / 3 + 60 && y > h / 3) {
        Y = 40;
        Cb = 128;
        Cr = 128;
      }  // robot leg
      uint8_t* m = f.data() + (static_cast<size_t>(y) * w + x) * 2;
      m[0] = clamp(Y + noise(rng));
      m[1] = clamp(Cb + noise(rng) / 2);
      m[2] = clamp(Y + noise(rng));
      m[3] = clamp(Cr + noise(rng) / 2);
    }
  }
  return f;
}

std::vector<ThumbnailImpl> impls()
{
  std::vector<ThumbnailImpl> v{ThumbnailImpl::portable};
#if defined(__x86_64__)
  v.push_back(ThumbnailImpl::sse2);
  if (__builtin_cpu_supports("avx2")) v.push_back(ThumbnailImpl::avx2);
#endif
  return v;
}

}  // namespace

TEST(Thumbnail, SizeIsExactlyOne128thOfTheFrame)
{
  Thumbnailer t(640, 480);
  EXPECT_EQ(t.width(), 40);
  EXPECT_EQ(t.height(), 60);
  EXPECT_EQ(t.pixels() * sizeof(uint16_t), 4800u);
  EXPECT_EQ(640u * 480u * 2u, 128u * t.pixels() * sizeof(uint16_t));
  Thumbnailer big(1280, 960);
  EXPECT_EQ(big.pixels() * 2 * 128, 1280u * 960u * 2u);
}

TEST(Thumbnail, PacksYCbCrInto655Bits)
{
  EXPECT_EQ(pack655(255, 255, 255), 0xFFFF);
  EXPECT_EQ(pack655(0, 0, 0), 0);
  EXPECT_EQ(pack655(4, 8, 16), (1 << 10) | (1 << 5) | 2);
  uint8_t y, cb, cr;
  unpack655(pack655(200, 100, 50), y, cb, cr);
  EXPECT_EQ(y >> 2, 200 >> 2);
  EXPECT_EQ(cb >> 3, 100 >> 3);
  EXPECT_EQ(cr >> 3, 50 >> 3);
}

TEST(Thumbnail, ReferenceAveragesY1CbCrOfEachBlock)
{
  // One 16x8-pixel block of Y1 = 100, Y2 = 0 (dropped), Cb = 60, Cr = 200, one block of others.
  std::vector<uint8_t> f(32 * 8 * 2);
  for (int y = 0; y < 8; ++y) {
    for (int m = 0; m < 16; ++m) {
      uint8_t* p = f.data() + (y * 16 + m) * 4;
      p[0] = m < 8 ? 100 : 10;
      p[1] = 60;
      p[2] = 0;
      p[3] = m < 8 ? 200 : static_cast<uint8_t>(m);  // 8..15 averages to 11.5 -> 12
    }
  }
  uint16_t out[2];
  thumbnail_reference(f.data(), 32 * 2, 32, 8, 8, 8, out);
  EXPECT_EQ(out[0], pack655(100, 60, 200));
  EXPECT_EQ(out[1], pack655(10, 60, 12));
}

TEST(Thumbnail, EveryImplementationMatchesTheReferenceOnRandomFrames)
{
  for (const auto impl : impls()) {
    for (uint32_t seed = 1; seed <= 5; ++seed) {
      const auto f = random_frame(640, 480, seed);
      std::vector<uint16_t> ref(2400), got(2400, 0xdead);
      thumbnail_reference(f.data(), 1280, 640, 480, 8, 8, ref.data());
      Thumbnailer t(640, 480, 8, 8, impl);
      t.make(f.data(), 1280, got.data());
      ASSERT_EQ(ref, got) << to_string(impl) << " seed " << seed;
    }
  }
}

TEST(Thumbnail, EveryImplementationMatchesTheReferenceOnFieldLikeFrames)
{
  for (const auto impl : impls()) {
    const auto f = field_frame(640, 480, 7);
    std::vector<uint16_t> ref(2400), got(2400);
    thumbnail_reference(f.data(), 1280, 640, 480, 8, 8, ref.data());
    Thumbnailer t(640, 480, 8, 8, impl);
    t.make(f.data(), 1280, got.data());
    ASSERT_EQ(ref, got) << to_string(impl);
    // And the picture survives: the carpet is green-ish (Cb, Cr below 128) in the middle.
    uint8_t y, cb, cr;
    unpack655(got[45 * 40 + 5], y, cb, cr);
    EXPECT_LT(cb, 110);
    EXPECT_NEAR(y, 90, 8);
  }
}

TEST(Thumbnail, OtherBlockSizesAndStridesMatchTheReference)
{
  struct Case {
    int w, h, bx, by;
    size_t pad;
  };
  for (const Case c : {Case{640, 480, 4, 4, 0}, Case{640, 480, 16, 8, 64}, Case{320, 240, 5, 3, 6},
                       Case{1280, 960, 8, 8, 0}, Case{64, 16, 2, 16, 2}}) {
    const size_t stride = static_cast<size_t>(c.w) * 2 + c.pad;
    std::vector<uint8_t> f(stride * c.h);
    std::mt19937 rng(static_cast<uint32_t>(c.w * 31 + c.bx));
    for (auto& b : f) b = static_cast<uint8_t>(rng());
    const int ow = c.w / 2 / c.bx, oh = c.h / c.by;
    std::vector<uint16_t> ref(static_cast<size_t>(ow * oh));
    thumbnail_reference(f.data(), stride, c.w, c.h, c.bx, c.by, ref.data());
    for (const auto impl : impls()) {
      Thumbnailer t(c.w, c.h, c.bx, c.by, impl);
      std::vector<uint16_t> got(t.pixels());
      t.make(f.data(), stride, got.data());
      ASSERT_EQ(ref, got) << to_string(impl) << " " << c.w << "x" << c.h << " block " << c.bx << "x" << c.by;
    }
  }
}

TEST(Thumbnail, RejectsFramesThatAreNotWholeBlocks)
{
  EXPECT_THROW(Thumbnailer(640, 481), std::invalid_argument);
  EXPECT_THROW(Thumbnailer(650, 480), std::invalid_argument);
  EXPECT_THROW(Thumbnailer(640, 480, 0, 8), std::invalid_argument);
  EXPECT_THROW(Thumbnailer(640, 480, 32, 16), std::invalid_argument);  // sums overflow 16 bits
  Thumbnailer t(640, 480);
  std::vector<uint8_t> f(640 * 480 * 2);
  std::vector<uint16_t> out(t.pixels());
  EXPECT_THROW(t.make(f.data(), 100, out.data()), std::invalid_argument);
}
