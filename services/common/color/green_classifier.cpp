#include "services/common/color/green_classifier.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <vector>

namespace naostack::color {

namespace {

// The rule "lo <= hi" of one pair of bounds, named by the lower one's key.
std::function<std::string(const GreenBox&)> ordered(int GreenBox::*lo, int GreenBox::*hi, const char* hi_name)
{
  return [lo, hi, hi_name](const GreenBox& b) {
    return b.*lo <= b.*hi ? std::string()
                          : "must not exceed " + std::string(hi_name) + " (" + std::to_string(b.*hi) + ")";
  };
}

}  // namespace

const runtime::ParamTable<GreenBox>& green_box_table()
{
  using runtime::in;
  static const auto t =
      runtime::ParamTable<GreenBox>()
          .number("y_min", &GreenBox::y_min, in(0, 255), "", "lowest luma that is green (inclusive)")
          .number("y_max", &GreenBox::y_max, in(0, 255), "", "highest luma that is green (inclusive)")
          .number("cb_min", &GreenBox::cb_min, in(0, 255), "", "lowest Cb that is green (neutral 128)")
          .number("cb_max", &GreenBox::cb_max, in(0, 255), "", "highest Cb that is green (carpet: below neutral)")
          .number("cr_min", &GreenBox::cr_min, in(0, 255), "", "lowest Cr that is green (neutral 128)")
          .number("cr_max", &GreenBox::cr_max, in(0, 255), "", "highest Cr that is green (carpet: below neutral)")
          .rule("y_min", ordered(&GreenBox::y_min, &GreenBox::y_max, "y_max"))
          .rule("cb_min", ordered(&GreenBox::cb_min, &GreenBox::cb_max, "cb_max"))
          .rule("cr_min", ordered(&GreenBox::cr_min, &GreenBox::cr_max, "cr_max"));
  return t;
}

GreenClassifier::GreenClassifier(const GreenBox& box) : bounds_(box)
{
  // The table's limits and rules, also on a box built in code.
  if (const std::string what = green_box_table().check(box); !what.empty()) {
    throw std::invalid_argument("green box: " + what);
  }
  auto t = std::make_shared<Table>();
  for (int cb = box.cb_min; cb <= box.cb_max; ++cb) {
    for (int cr = box.cr_min; cr <= box.cr_max; ++cr) {
      auto& r = (*t)[(cb << 8) | cr];
      r.lo = static_cast<uint8_t>(box.y_min);
      r.hi = static_cast<uint8_t>(box.y_max);
    }
  }
  table_ = std::move(t);
  lut_ = table_->data();
}

GreenClassifier::GreenClassifier(std::shared_ptr<const Table> table, const GreenBox& bounds, bool calibrated)
    : table_(std::move(table)), bounds_(bounds), calibrated_(calibrated)
{
  if (!table_) throw std::invalid_argument("green classifier: null table");
  lut_ = table_->data();
}

void GreenClassifier::classify_row(const YuyvView& img, int row, uint8_t* mask) const
{
  const uint8_t* p = img.row(row);
  for (int x = 0; x < img.width; x += 2, p += 4) {
    const Range r = lut_[(static_cast<unsigned>(p[1]) << 8) | p[3]];
    mask[x] = (p[0] >= r.lo && p[0] <= r.hi) ? 1 : 0;
    mask[x + 1] = (p[2] >= r.lo && p[2] <= r.hi) ? 1 : 0;
  }
}

int GreenClassifier::count_green_column(const YuyvView& img, int x, int row_begin, int row_end) const
{
  int n = 0;
  const int luma = (x & 1) * 2;
  const uint8_t* p = img.row(row_begin) + (x & ~1) * 2;
  for (int r = row_begin; r < row_end; ++r, p += img.stride) {
    const Range g = lut_[(static_cast<unsigned>(p[1]) << 8) | p[3]];
    n += (p[luma] >= g.lo && p[luma] <= g.hi) ? 1 : 0;
  }
  return n;
}

std::optional<GreenClassifier> GreenClassifier::calibrate(const YuyvView& img, int row_begin,
                                                          const CalibrationParams& params, std::string* why)
{
  auto fail = [&](const std::string& reason) -> std::optional<GreenClassifier> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (!img.valid()) return fail("invalid image");
  if (params.step_px < 1 || params.chroma_bin < 1 || params.chroma_bin > 64) {
    return fail("bad calibration parameters (step_px >= 1, chroma_bin 1..64)");
  }
  row_begin = std::clamp(row_begin, 0, img.height);
  if (row_begin >= img.height) return fail("no rows below the horizon to calibrate from");

  // 1. Chroma histogram of the samples (bins of chroma_bin x chroma_bin).
  const int bins = (256 + params.chroma_bin - 1) / params.chroma_bin;
  std::vector<int> hist(static_cast<size_t>(bins * bins), 0);
  int samples = 0;
  for (int r = row_begin; r < img.height; r += params.step_px) {
    for (int x = 0; x < img.width; x += params.step_px) {
      const int b = (img.cb(x, r) / params.chroma_bin) * bins + img.cr(x, r) / params.chroma_bin;
      ++hist[static_cast<size_t>(b)];
      ++samples;
    }
  }
  if (samples == 0) return fail("no samples");

  // 2. The largest bin whose chroma is not neutral: white lines, robots and grey surroundings
  // sit at (128, 128) and are never green (§3 counts them as non-green).
  // "neutral" here: never green, either too close to grey or outside green's hue sector.
  auto neutral = [&](int bcb, int bcr) {
    const double ccb = (bcb + 0.5) * params.chroma_bin - 128.0;
    const double ccr = (bcr + 0.5) * params.chroma_bin - 128.0;
    if (std::hypot(ccb, ccr) < params.neutral_distance) return true;
    double hue = std::atan2(ccr, ccb) * 180.0 / M_PI;
    if (hue < 0) hue += 360.0;
    return hue < params.hue_min_deg || hue > params.hue_max_deg;
  };
  int peak = -1;
  for (int b = 0; b < bins * bins; ++b) {
    if (neutral(b / bins, b % bins)) continue;
    if (peak < 0 || hist[static_cast<size_t>(b)] > hist[static_cast<size_t>(peak)]) peak = b;
  }
  if (peak < 0 || hist[static_cast<size_t>(peak)] == 0) return fail("no chroma of green hue in the image");

  // A flat chroma distribution has no green to find: the peak bin itself must stand out.
  const double peak_share = static_cast<double>(hist[static_cast<size_t>(peak)]) / samples;
  if (peak_share < params.min_peak_share) {
    return fail("largest chroma bin holds " + std::to_string(peak_share * 100) + " % of the samples, below " +
                std::to_string(params.min_peak_share * 100) + " %");
  }
  // 3. Bins 8-connected to the peak with at least bin_fraction of its count: the green cluster.
  const int join = std::max(1, static_cast<int>(std::ceil(hist[static_cast<size_t>(peak)] * params.bin_fraction)));
  std::vector<uint8_t> in(hist.size(), 0);
  std::vector<int> stack{peak};
  in[static_cast<size_t>(peak)] = 1;
  int cluster = 0;
  while (!stack.empty()) {
    const int b = stack.back();
    stack.pop_back();
    cluster += hist[static_cast<size_t>(b)];
    const int bcb = b / bins;
    const int bcr = b % bins;
    for (int dcb = -1; dcb <= 1; ++dcb) {
      for (int dcr = -1; dcr <= 1; ++dcr) {
        const int ncb = bcb + dcb;
        const int ncr = bcr + dcr;
        if (ncb < 0 || ncr < 0 || ncb >= bins || ncr >= bins) continue;
        const int nb = ncb * bins + ncr;
        if (in[static_cast<size_t>(nb)] || neutral(ncb, ncr) || hist[static_cast<size_t>(nb)] < join) continue;
        in[static_cast<size_t>(nb)] = 1;
        stack.push_back(nb);
      }
    }
  }
  const double share = static_cast<double>(cluster) / samples;
  if (share < params.min_share) {
    return fail("dominant chroma holds " + std::to_string(static_cast<int>(share * 100)) + " % of the samples, below " +
                std::to_string(static_cast<int>(params.min_share * 100)) + " %");
  }

  // 4. Luma range (2nd..98th percentile) of the samples inside the cluster.
  std::array<int, 256> luma{};
  for (int r = row_begin; r < img.height; r += params.step_px) {
    for (int x = 0; x < img.width; x += params.step_px) {
      const int b = (img.cb(x, r) / params.chroma_bin) * bins + img.cr(x, r) / params.chroma_bin;
      if (in[static_cast<size_t>(b)]) ++luma[img.y(x, r)];
    }
  }
  auto percentile = [&](double q) {
    const int target = static_cast<int>(q * cluster);
    int acc = 0;
    for (int v = 0; v < 256; ++v) {
      acc += luma[static_cast<size_t>(v)];
      if (acc > target) return v;
    }
    return 255;
  };
  const int y_lo = std::max(0, percentile(0.02) - params.luma_margin);
  const int y_hi = std::min(255, percentile(0.98) + params.luma_margin);

  // 5. The table: every chroma within chroma_margin of a cluster bin is green in [y_lo, y_hi].
  auto t = std::make_shared<Table>();
  GreenBox bounds{y_lo, y_hi, 255, 0, 255, 0};
  for (int cb = 0; cb < 256; ++cb) {
    for (int cr = 0; cr < 256; ++cr) {
      bool green = false;
      const int lo_cb = std::max(0, (cb - params.chroma_margin) / params.chroma_bin);
      const int hi_cb = std::min(bins - 1, (cb + params.chroma_margin) / params.chroma_bin);
      const int lo_cr = std::max(0, (cr - params.chroma_margin) / params.chroma_bin);
      const int hi_cr = std::min(bins - 1, (cr + params.chroma_margin) / params.chroma_bin);
      for (int bcb = lo_cb; bcb <= hi_cb && !green; ++bcb) {
        for (int bcr = lo_cr; bcr <= hi_cr && !green; ++bcr) green = in[static_cast<size_t>(bcb * bins + bcr)] != 0;
      }
      // The margin never reaches into neutral chroma or out of green's hue sector.
      if (!green || neutral(cb / params.chroma_bin, cr / params.chroma_bin)) continue;
      auto& r = (*t)[(cb << 8) | cr];
      r.lo = static_cast<uint8_t>(y_lo);
      r.hi = static_cast<uint8_t>(y_hi);
      bounds.cb_min = std::min(bounds.cb_min, cb);
      bounds.cb_max = std::max(bounds.cb_max, cb);
      bounds.cr_min = std::min(bounds.cr_min, cr);
      bounds.cr_max = std::max(bounds.cr_max, cr);
    }
  }
  if (why) why->clear();
  return GreenClassifier(std::move(t), bounds, true);
}

}  // namespace naostack::color
