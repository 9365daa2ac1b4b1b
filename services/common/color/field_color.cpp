#include "services/common/color/field_color.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace naostack::color {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Hue (degrees) and chroma of every (Cb, Cr), built once: estimation and table building look up.
struct ChromaTable {
  std::array<float, 65536> hue{};
  std::array<float, 65536> chroma{};
  ChromaTable()
  {
    for (int cb = 0; cb < 256; ++cb) {
      for (int cr = 0; cr < 256; ++cr) {
        const double u = cb - 128.0, v = cr - 128.0;
        double h = std::atan2(v, u) * 180.0 / kPi;
        if (h < 0) h += 360.0;
        const size_t i = (static_cast<size_t>(cb) << 8) | static_cast<size_t>(cr);
        hue[i] = static_cast<float>(h);
        chroma[i] = static_cast<float>(std::hypot(u, v));
      }
    }
  }
};

const ChromaTable& chroma_table()
{
  static const ChromaTable t;
  return t;
}

size_t chroma_index(uint8_t cb, uint8_t cr)
{
  return (static_cast<size_t>(cb) << 8) | cr;
}

double hue_distance(double a, double b)
{
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

// The q-quantile of v (0..1), v reordered.
float quantile(std::vector<float>& v, double q)
{
  const auto k = static_cast<size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

const runtime::ParamTable<FieldColorParams>& field_color_table()
{
  using runtime::above;
  using runtime::at_least;
  using runtime::in;
  static const auto t =
      runtime::ParamTable<FieldColorParams>()
          .number("step_px", &FieldColorParams::step_px, in(1, 32), "px",
                  "sample every step_px-th pixel of every step_px-th row of the region")
          .number("min_samples", &FieldColorParams::min_samples, at_least(10), "samples",
                  "fewer samples in the region: no estimate")
          .number("chroma_floor", &FieldColorParams::chroma_floor, in(0, 128), "",
                  "chroma |(Cb-128, Cr-128)| below this is grey or white, never field")
          .number("hue_min_deg", &FieldColorParams::hue_min_deg, in(0, 360), "deg",
                  "the broad green sector a carpet's hue may lie in: from (atan2(Cr-128, Cb-128))")
          .number("hue_max_deg", &FieldColorParams::hue_max_deg, in(0, 360), "deg", "... to")
          .number("hue_bin_deg", &FieldColorParams::hue_bin_deg, in(0.5, 30), "deg", "hue histogram bin width")
          .number("bin_fraction", &FieldColorParams::bin_fraction, in(0, 1), "",
                  "a hue bin joins the carpet's peak while it holds this share of the peak bin")
          .number("hue_width_k", &FieldColorParams::hue_width_k, above(0), "sigma",
                  "half width of the field's hue range in robust sigmas (1.4826 MAD) of the peak")
          .number("hue_width_min_deg", &FieldColorParams::hue_width_min_deg, in(1, 90), "deg",
                  "the half width is at least this")
          .number("hue_width_max_deg", &FieldColorParams::hue_width_max_deg, in(1, 90), "deg",
                  "the half width is at most this")
          .number("chroma_k", &FieldColorParams::chroma_k, in(0, 1), "",
                  "a pixel needs this share of the carpet's median chroma per luma (up to its median luma)")
          .number("luma_margin", &FieldColorParams::luma_margin, in(0, 255), "",
                  "the darkest field luma is the carpet's 1st percentile minus this")
          .number("min_carpet_chroma", &FieldColorParams::min_carpet_chroma, in(0, 128), "",
                  "a carpet is clearly coloured: its median chroma reaches this (tinted walls, a hall do not)...")
          .number("min_carpet_chroma_per_luma", &FieldColorParams::min_carpet_chroma_per_luma, in(0, 4), "",
                  "...or, a dark carpet, this median chroma per median luma; else the image has no field")
          .number("luma_min_of_ref", &FieldColorParams::luma_min_of_ref, in(0, 1), "",
                  "the darkest field luma is at least this share of the carpet's median luma (dark noise is no field)")
          .number("min_share", &FieldColorParams::min_share, in(0, 1), "",
                  "the carpet must cover this share of the region's samples, else the image has no field")
          .number("good_share", &FieldColorParams::good_share, in(0, 1), "",
                  "a carpet share this high makes an estimate's quality 1 (min_share: 0)")
          .number("smoothing", &FieldColorParams::smoothing, runtime::Limits{0, 1, true, false}, "",
                  "weight of a new estimate in the model (exponential average)")
          .number("confident", &FieldColorParams::confident, in(0, 1), "",
                  "model confidence from which it replaces the configured green box");
  return t;
}

void validate(const FieldColorParams& p)
{
  if (const std::string what = field_color_table().check(p); !what.empty()) {
    throw std::invalid_argument("field colour parameter " + what);
  }
  if (!(p.hue_min_deg < p.hue_max_deg)) {
    throw std::invalid_argument("field colour parameter hue_max_deg: must be above hue_min_deg");
  }
  if (!(p.hue_width_min_deg <= p.hue_width_max_deg)) {
    throw std::invalid_argument("field colour parameter hue_width_max_deg: must be at least hue_width_min_deg");
  }
  if (!(p.min_share < p.good_share)) {
    throw std::invalid_argument("field colour parameter good_share: must be above min_share");
  }
}

double chroma_hue_deg(uint8_t cb, uint8_t cr)
{
  return chroma_table().hue[chroma_index(cb, cr)];
}

double chroma_strength(uint8_t cb, uint8_t cr)
{
  return chroma_table().chroma[chroma_index(cb, cr)];
}

bool FieldColor::is_field(uint8_t y, uint8_t cb, uint8_t cr) const
{
  if (!field || y < luma_min) return false;
  const size_t i = chroma_index(cb, cr);
  const double c = chroma_table().chroma[i];
  if (c < chroma_floor || hue_distance(chroma_table().hue[i], hue_deg) > hue_half_width_deg) return false;
  return c >= chroma_ratio * std::min<double>(y, luma_ref);
}

GreenClassifier classifier_from(const FieldColor& fc)
{
  auto table = std::make_shared<GreenClassifier::Table>();
  GreenBox bounds{255, 0, 255, 0, 255, 0};
  const ChromaTable& ct = chroma_table();
  const int lo = std::clamp(static_cast<int>(std::ceil(fc.luma_min)), 0, 255);
  for (int cb = 0; cb < 256; ++cb) {
    for (int cr = 0; cr < 256; ++cr) {
      const size_t i = (static_cast<size_t>(cb) << 8) | static_cast<size_t>(cr);
      GreenClassifier::Range& r = (*table)[i];
      const double c = ct.chroma[i];
      if (!fc.field || c < fc.chroma_floor || hue_distance(ct.hue[i], fc.hue_deg) > fc.hue_half_width_deg) continue;
      // chroma >= ratio * min(y, luma_ref): every luma when the chroma reaches the carpet's
      // need at luma_ref, else the lumas up to chroma / ratio.
      int hi = 255;
      if (fc.chroma_ratio > 0 && c < fc.chroma_ratio * fc.luma_ref) {
        hi = std::min(255, static_cast<int>(std::floor(c / fc.chroma_ratio)));
      }
      if (hi < lo) continue;
      r.lo = static_cast<uint8_t>(lo);
      r.hi = static_cast<uint8_t>(hi);
      bounds.y_min = std::min(bounds.y_min, lo);
      bounds.y_max = std::max(bounds.y_max, hi);
      bounds.cb_min = std::min(bounds.cb_min, cb);
      bounds.cb_max = std::max(bounds.cb_max, cb);
      bounds.cr_min = std::min(bounds.cr_min, cr);
      bounds.cr_max = std::max(bounds.cr_max, cr);
    }
  }
  if (bounds.y_min > bounds.y_max) bounds = GreenBox{0, 0, 0, 0, 0, 0};  // nothing is field
  return GreenClassifier(std::move(table), bounds, true);
}

FieldColorEstimator::FieldColorEstimator(const FieldColorParams& p) : p_(p)
{
  validate(p_);
  hist_.assign(static_cast<size_t>(std::ceil((p_.hue_max_deg - p_.hue_min_deg) / p_.hue_bin_deg)) + 1, 0);
}

FieldColor FieldColorEstimator::estimate(const YuyvView& img, const std::function<int(int x)>& first_row,
                                         std::string* why)
{
  FieldColor out;
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return out;
  };
  if (!img.valid()) return fail("no image");
  const ChromaTable& ct = chroma_table();
  std::fill(hist_.begin(), hist_.end(), 0);
  hue_.clear();
  chroma_.clear();
  luma_.clear();
  int samples = 0;
  const int step = p_.step_px;
  for (int x = step / 2; x < img.width; x += step) {
    int r0 = std::max(0, first_row(x));
    // Rows on the grid of the whole image, so a region's samples do not depend on where it starts.
    r0 = (r0 + step - 1) / step * step;
    for (int r = r0; r < img.height; r += step) {
      ++samples;
      const uint8_t* m = img.row(r) + (x & ~1) * 2;
      const size_t i = chroma_index(m[1], m[3]);
      const float c = ct.chroma[i];
      const float h = ct.hue[i];
      if (c < p_.chroma_floor || h < p_.hue_min_deg || h > p_.hue_max_deg) continue;
      ++hist_[static_cast<size_t>((h - p_.hue_min_deg) / p_.hue_bin_deg)];
      hue_.push_back(h);
      chroma_.push_back(c);
      luma_.push_back(m[(x & 1) * 2]);
    }
  }
  out.samples = samples;
  if (samples < p_.min_samples) {
    return fail("region has " + std::to_string(samples) + " samples, fewer than min_samples " +
                std::to_string(p_.min_samples));
  }
  if (hue_.empty()) return fail("nothing coloured in the green sector");

  // The dominant hue peak and the bins joined to it.
  const auto peak = static_cast<size_t>(std::max_element(hist_.begin(), hist_.end()) - hist_.begin());
  const double join = p_.bin_fraction * hist_[peak];
  size_t lo = peak, hi = peak;
  while (lo > 0 && hist_[lo - 1] > 0 && hist_[lo - 1] >= join) --lo;
  while (hi + 1 < hist_.size() && hist_[hi + 1] > 0 && hist_[hi + 1] >= join) ++hi;
  const double h_lo = p_.hue_min_deg + static_cast<double>(lo) * p_.hue_bin_deg;
  const double h_hi = p_.hue_min_deg + static_cast<double>(hi + 1) * p_.hue_bin_deg;

  work_.clear();
  for (float h : hue_) {
    if (h >= h_lo && h < h_hi) work_.push_back(h);
  }
  const double h0 = quantile(work_, 0.5);
  for (float& h : work_) h = static_cast<float>(std::abs(h - h0));
  const double sigma = 1.4826 * quantile(work_, 0.5);
  const double half = std::clamp(p_.hue_width_k * sigma, p_.hue_width_min_deg, p_.hue_width_max_deg);

  // The carpet's pixels: within the hue range. Their chroma and luma statistics.
  size_t n = 0;
  for (size_t k = 0; k < hue_.size(); ++k) {
    if (std::abs(hue_[k] - h0) <= half) {
      chroma_[n] = chroma_[k];
      luma_[n] = luma_[k];
      ++n;
    }
  }
  chroma_.resize(n);
  luma_.resize(n);
  out.share = static_cast<double>(n) / samples;
  if (out.share < p_.min_share) {
    return fail("the carpet's hue peak holds " + std::to_string(static_cast<int>(out.share * 100 + 0.5)) +
                " % of the region, less than min_share " + std::to_string(static_cast<int>(p_.min_share * 100 + 0.5)) +
                " %: no field");
  }
  const double c_med = quantile(chroma_, 0.5);
  const double y_med = std::max(1.0f, quantile(luma_, 0.5));
  const double y_low = quantile(luma_, 0.01);
  if (c_med < p_.min_carpet_chroma && c_med / y_med < p_.min_carpet_chroma_per_luma) {
    // Grey or white surfaces under a tinted light (walls, a hall's floor): weakly coloured.
    return fail("the dominant hue is weakly coloured (median chroma " + std::to_string(c_med) + ", per luma " +
                std::to_string(c_med / y_med) + "): no carpet, no field");
  }

  out.field = true;
  out.hue_deg = h0;
  out.hue_half_width_deg = half;
  out.chroma_floor = p_.chroma_floor;
  out.chroma_ratio = p_.chroma_k * c_med / y_med;
  out.luma_ref = y_med;
  out.luma_min = std::max({0.0, y_low - p_.luma_margin, p_.luma_min_of_ref * y_med});
  out.quality = std::clamp((out.share - p_.min_share) / (p_.good_share - p_.min_share), 0.0, 1.0);
  out.confidence = out.quality;
  if (why) why->clear();
  return out;
}

void FieldColorModel::add(const FieldColor& e)
{
  ++estimates_;
  const double a = p_.smoothing;
  if (!e.field) {
    // Keep the carpet; only trust it less.
    state_.confidence *= 1 - a;
    state_.share = e.share;
    state_.quality = 0;
    state_.samples = e.samples;
    return;
  }
  if (!state_.field) {
    const double c = state_.confidence;
    state_ = e;
    state_.confidence = (1 - a) * c + a * e.quality;
    return;
  }
  auto mix = [a](double& x, double y) { x = (1 - a) * x + a * y; };
  mix(state_.hue_deg, e.hue_deg);
  mix(state_.hue_half_width_deg, e.hue_half_width_deg);
  mix(state_.chroma_ratio, e.chroma_ratio);
  mix(state_.luma_ref, e.luma_ref);
  mix(state_.luma_min, e.luma_min);
  mix(state_.confidence, e.quality);
  state_.chroma_floor = e.chroma_floor;
  state_.share = e.share;
  state_.quality = e.quality;
  state_.samples = e.samples;
}

}  // namespace naostack::color

namespace naostack::color {

bool FieldColorClassifiers::update(int camera, const FieldColor& fc, bool confident)
{
  const int c = camera == 1 ? 1 : 0;
  FieldColor& used = used_[c];
  if (!confident || !fc.field) {
    if (!used.field) return false;
    used = FieldColor{};
    current_[c] = start_;
    ++rebuilds_;
    return true;
  }
  const bool moved = !used.field || std::abs(fc.hue_deg - used.hue_deg) > 0.5 ||
                     std::abs(fc.hue_half_width_deg - used.hue_half_width_deg) > 0.5 ||
                     std::abs(fc.chroma_ratio - used.chroma_ratio) > 0.02 * std::max(used.chroma_ratio, 1e-3) ||
                     std::abs(fc.luma_ref - used.luma_ref) > 2 || std::abs(fc.luma_min - used.luma_min) > 1 ||
                     fc.chroma_floor != used.chroma_floor;
  if (!moved) return false;
  used = fc;
  current_[c] = classifier_from(fc);
  ++rebuilds_;
  return true;
}

}  // namespace naostack::color
