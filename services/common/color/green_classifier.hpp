// The "is this pixel green?" decision of the perception services, as one replaceable piece
// (issue 6; used by field_boundary §3 and visual_obstacles §2.2).
//
// A GreenClassifier is a lookup table over chroma (Cb, Cr), full resolution, holding for each
// chroma the luma interval that counts as green. A YCbCr box (the configurable start, from
// config/<node>.yaml) and the auto-calibration from an image both produce such a table, so
// callers never care which one made it. Lookups are two loads and two compares, no allocation.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "services/common/color/yuyv.hpp"
#include "services/runtime/param_table.hpp"

namespace naostack::color {

// Inclusive YCbCr box of field green. A node reads it from its config/<node>.yaml through
// green_box_table(). The defaults here are only GreenClassifier()'s (the same values as the
// services' YAML files): the green of a lit SPL carpet as the NAO V6 camera (and naostack's sim)
// sees it: chroma clearly below neutral 128 on both axes, luma neither black nor saturated.
struct GreenBox {
  int y_min = 40;
  int y_max = 220;
  int cb_min = 0;
  int cb_max = 118;
  int cr_min = 0;
  int cr_max = 118;
};

// Auto-calibration settings (see GreenClassifier::calibrate).
struct CalibrationParams {
  int step_px = 4;               // sample every step_px-th pixel of every step_px-th row
  int chroma_bin = 4;            // histogram bin width in Cb and Cr
  double min_share = 0.25;       // the green peak must hold this share of the samples...
  double min_peak_share = 0.01;  // ...its largest bin at least this share (a flat histogram has no green)...
  double bin_fraction = 0.05;    // ...and a bin joins the peak when it has this share of the peak bin
  int chroma_margin = 6;         // widen the found chroma region by this much
  int luma_margin = 20;          // widen the found luma range (2nd..98th percentile) by this much
  int neutral_distance = 10;     // bins this close to neutral (128,128) are never green (white, grey)
  // Hue sector of green in the (Cb-128, Cr-128) plane, degrees (atan2(Cr, Cb), 0..360): pure
  // green is at 232, yellow at 171, cyan at 289; red (~100) and blue (~340) jerseys are outside,
  // so a robot filling the image is never taken for the carpet. A warm white balance moves the
  // carpet towards 270.
  double hue_min_deg = 180.0;
  double hue_max_deg = 300.0;
};

class GreenClassifier {
public:
  // The default box.
  GreenClassifier() : GreenClassifier(GreenBox{}) {}
  // Throws std::invalid_argument naming the bad value when a bound is outside 0..255 or min > max.
  explicit GreenClassifier(const GreenBox& box);

  bool is_green(uint8_t y, uint8_t cb, uint8_t cr) const
  {
    const Range r = lut_[(static_cast<unsigned>(cb) << 8) | cr];
    return y >= r.lo && y <= r.hi;
  }
  bool is_green(const YuyvView& img, int x, int row) const
  {
    const uint8_t* m = img.row(row) + (x & ~1) * 2;
    return is_green(m[(x & 1) * 2], m[1], m[3]);
  }

  // mask[x] = 1 for green, 0 otherwise, for every pixel of one row (mask has img.width bytes).
  void classify_row(const YuyvView& img, int row, uint8_t* mask) const;
  // Number of green pixels among rows [row_begin, row_end) of column x.
  int count_green_column(const YuyvView& img, int x, int row_begin, int row_end) const;

  // Auto-calibration from an image (the "welcome" part of issue 6): samples pixels in rows
  // [row_begin, height) (the caller passes the rows below the horizon, where the own field
  // dominates), histograms their chroma, takes the dominant non-neutral chroma peak and the
  // bins connected to it, and the luma range of the samples in those bins. nullopt, with the
  // reason in *why, when no dominant green is found (the caller keeps its configured table).
  static std::optional<GreenClassifier> calibrate(const YuyvView& img, int row_begin,
                                                  const CalibrationParams& params = {}, std::string* why = nullptr);

  // The box this classifier was made from, or the bounding box of the calibrated region.
  const GreenBox& bounds() const { return bounds_; }
  bool calibrated() const { return calibrated_; }

  // Green luma interval of a chroma; empty when lo > hi.
  struct Range {
    uint8_t lo = 255;
    uint8_t hi = 0;
  };
  using Table = std::array<Range, 65536>;  // index (cb << 8) | cr
  // Any table: a replacement classifier (another calibration) builds one and wraps it here.
  GreenClassifier(std::shared_ptr<const Table> table, const GreenBox& bounds, bool calibrated);

private:
  // 128 KiB, immutable once built: copies of a classifier share it (cheap to copy and hand
  // to a node's handler); lut_ is the raw view the lookups use.
  std::shared_ptr<const Table> table_;
  const Range* lut_ = nullptr;
  GreenBox bounds_{};
  bool calibrated_ = false;
};

// Keys (relative: a node nests them, e.g. under "green."), limits and meaning of a GreenBox.
const runtime::ParamTable<GreenBox>& green_box_table();

// Reads a GreenBox from a node's parameters under `prefix` ("green" -> green.y_min, ...), through
// green_box_table(): range errors name the file and the key.
template <class ParamsT> GreenBox read_green_box(const ParamsT& params, const std::string& prefix)
{
  return green_box_table().read(params, prefix + ".");
}

}  // namespace naostack::color
