// The field-colour model (issue 17): what the own field's carpet looks like to one camera now,
// estimated again and again from the camera's images, and the GreenClassifier made from it.
// One model serves all perception (field_boundary §3 and visual_obstacles §2.2): the paper (§5)
// names a wrong colour calibration first among the mistakes that make all robots blind.
//
// The carpet is described by its chroma direction and strength, not by a fixed YCbCr box:
//   hue    atan2(Cr - 128, Cb - 128) in degrees: the carpet's tint. Shadows, sun patches and
//          exposure change it little (they scale the chroma vector, they do not turn it).
//   chroma |(Cb - 128, Cr - 128)|: a surface's chroma grows with its brightness, so the chroma a
//          pixel needs grows with its luma up to the carpet's typical luma (a shadowed carpet
//          pixel is dark and weakly coloured, yet green); above it the need stays flat (white
//          lines, walls and over-exposed spots are bright and hardly coloured, so they stay out).
// A pixel is field when its hue lies within hue_half_width of the carpet's hue, its chroma is at
// least max(chroma_floor, chroma_ratio * min(luma, luma_ref)) and its luma at least luma_min.
//
// Estimation (estimate()): pixels of the region expected to be field (below the last boundary,
// else below the horizon), sampled on a grid; those with some chroma in the broad green sector
// give a hue histogram; its dominant peak (and the bins joined to it) is the carpet; robust
// statistics of the peak's pixels (median hue and its MAD, median chroma and luma, low luma
// percentile) give the rule. Too small a share of the region in that peak: "no field" (a hall, a
// ceiling, people), and the model keeps what it had. DDS-free; the field_color node wraps it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "services/common/color/green_classifier.hpp"
#include "services/common/color/yuyv.hpp"
#include "services/runtime/param_table.hpp"

namespace naostack::color {

// Estimation settings; keys, limits and meaning in field_color_table(), values in
// config/field_color.yaml (the same file for the sim and every real field: nothing per image).
struct FieldColorParams {
  int step_px;                        // sample every step_px-th pixel of every step_px-th row of the region
  int min_samples;                    // fewer samples in the region: no estimate
  double chroma_floor;                // chroma below this is grey or white, never field
  double hue_min_deg;                 // the broad green sector where a carpet's hue may lie...
  double hue_max_deg;                 // ...(yellow-green to cyan-green; red and blue jerseys are outside)
  double hue_bin_deg;                 // hue histogram bin width
  double bin_fraction;                // a bin joins the peak while it holds this share of the peak bin
  double hue_width_k;                 // half width of the field's hue range: this many robust sigmas...
  double hue_width_min_deg;           // ...at least this...
  double hue_width_max_deg;           // ...at most this
  double chroma_k;                    // a pixel needs this share of the carpet's chroma-per-luma
  double luma_margin;                 // luma_min is the peak's 1st luma percentile minus this...
  double luma_min_of_ref;             // ...but at least this share of the carpet's median luma (dark noise is no field)
  double min_carpet_chroma;           // a carpet is clearly coloured: its median chroma reaches this...
  double min_carpet_chroma_per_luma;  // ...or (a dark carpet) this much chroma per luma; else no field
  double min_share;                   // the peak must hold this share of the region's samples: else no field
  double good_share;                  // a share this high makes a frame's quality 1
  double smoothing;                   // weight of a new frame in the model (exponential average)
  double confident;                   // model confidence from which it replaces the start value
};
const runtime::ParamTable<FieldColorParams>& field_color_table();
// Throws std::invalid_argument naming the key when a value is outside the table's limits or the
// hue sector is empty.
void validate(const FieldColorParams& p);

// The rule of one camera's carpet (see the top of this file) with what it was made from.
struct FieldColor {
  bool field = false;  // the estimate found field (for a model: it has seen field)
  double hue_deg = 0;  // carpet hue
  double hue_half_width_deg = 0;
  double chroma_floor = 0;
  double chroma_ratio = 0;  // chroma needed per luma, up to luma_ref
  double luma_ref = 0;      // the carpet's median luma
  double luma_min = 0;
  double share = 0;       // share of the region's samples that are carpet (last estimate)
  double quality = 0;     // 0..1 from share (min_share -> 0, good_share -> 1)
  double confidence = 0;  // model: smoothed quality, 0 until field was seen
  int samples = 0;        // samples of the region (last estimate)

  // The pixel rule itself (the classifier's table holds the same decision for every pixel).
  bool is_field(uint8_t y, uint8_t cb, uint8_t cr) const;
};

// Hue in degrees (0..360) and chroma of a (Cb, Cr) pair, from a table built once.
double chroma_hue_deg(uint8_t cb, uint8_t cr);
double chroma_strength(uint8_t cb, uint8_t cr);

// The classifier that decides exactly like `fc.is_field`.
GreenClassifier classifier_from(const FieldColor& fc);

// One estimate from one image. first_row(x) is the first row (from the top) of column x that the
// region holds (>= height: none of the column). Reuses its buffers: no allocation after the
// first calls. `why` says what was missing when the result has field == false.
class FieldColorEstimator {
public:
  explicit FieldColorEstimator(const FieldColorParams& p);
  FieldColor estimate(const YuyvView& img, const std::function<int(int x)>& first_row, std::string* why = nullptr);
  const FieldColorParams& params() const { return p_; }

private:
  FieldColorParams p_;
  std::vector<int> hist_;
  std::vector<float> hue_, chroma_, luma_;
  std::vector<float> work_;
};

// The model of one camera: estimates folded in over time. Until an estimate with field arrives it
// has none (confidence 0; the caller keeps its start value, the configured green box); then the
// rule moves towards each new estimate by `smoothing`, and the confidence is the smoothed
// quality, so frames without field (a look at the hall) lower it without forgetting the carpet.
class FieldColorModel {
public:
  explicit FieldColorModel(const FieldColorParams& p) : p_(p) {}
  void add(const FieldColor& estimate);
  const FieldColor& state() const { return state_; }
  bool confident() const { return state_.field && state_.confidence >= p_.confident; }
  uint64_t estimates() const { return estimates_; }

private:
  FieldColorParams p_;
  FieldColor state_;
  uint64_t estimates_ = 0;
};

}  // namespace naostack::color

namespace naostack::color {

// The classifiers of a consumer of the model (field_boundary, visual_obstacles), one per camera:
// the configured green box until that camera's model is confident, then the model's table, made
// anew only when the rule moved noticeably (a table is 128 KiB: not for every message).
class FieldColorClassifiers {
public:
  explicit FieldColorClassifiers(const GreenClassifier& start) : start_(start), current_{start, start} {}
  // A model message for `camera` (0 upper, 1 lower); true when that camera's classifier changed.
  bool update(int camera, const FieldColor& fc, bool confident);
  const GreenClassifier& classifier(int camera) const { return current_[camera == 1 ? 1 : 0]; }
  bool using_model(int camera) const { return used_[camera == 1 ? 1 : 0].field; }
  uint64_t rebuilds() const { return rebuilds_; }

private:
  GreenClassifier start_;
  GreenClassifier current_[2];
  FieldColor used_[2];  // the rule current_ was made from (field false: the start box)
  uint64_t rebuilds_ = 0;
};

// FieldColor <-> the nao::FieldColor message, without depending on the IDL here.
template <class Msg> FieldColor from_msg(const Msg& m)
{
  FieldColor fc;
  fc.field = m.field();
  fc.hue_deg = m.hue_deg();
  fc.hue_half_width_deg = m.hue_half_width_deg();
  fc.chroma_floor = m.chroma_floor();
  fc.chroma_ratio = m.chroma_ratio();
  fc.luma_ref = m.luma_ref();
  fc.luma_min = m.luma_min();
  fc.share = m.share();
  fc.confidence = m.confidence();
  return fc;
}
template <class Msg> void to_msg(const FieldColor& fc, Msg& m)
{
  m.field(fc.field);
  m.hue_deg(static_cast<float>(fc.hue_deg));
  m.hue_half_width_deg(static_cast<float>(fc.hue_half_width_deg));
  m.chroma_floor(static_cast<float>(fc.chroma_floor));
  m.chroma_ratio(static_cast<float>(fc.chroma_ratio));
  m.luma_ref(static_cast<float>(fc.luma_ref));
  m.luma_min(static_cast<float>(fc.luma_min));
  m.share(static_cast<float>(fc.share));
  m.confidence(static_cast<float>(fc.confidence));
}

}  // namespace naostack::color
