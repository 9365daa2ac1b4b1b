#include "tools/eval_real/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace naostack::eval_real {

std::optional<MaskClass> mask_class(uint8_t r, uint8_t g, uint8_t b)
{
  struct Entry {
    uint8_t r, g, b;
    MaskClass c;
  };
  static constexpr Entry table[] = {{245, 41, 5, MaskClass::Field},   {70, 199, 10, MaskClass::Line},
                                    {199, 92, 10, MaskClass::Ball},   {199, 10, 193, MaskClass::Goal},
                                    {10, 193, 199, MaskClass::Robot}, {45, 10, 199, MaskClass::Other},
                                    {0, 0, 0, MaskClass::Uncertain}};
  for (const auto& e : table)
    if (e.r == r && e.g == g && e.b == b) return e.c;
  return std::nullopt;
}

namespace {

bool is_field(MaskClass c)
{
  return c == MaskClass::Field || c == MaskClass::Line || c == MaskClass::Ball;
}

}  // namespace

std::vector<float> upper_hull_rows(const std::vector<std::pair<int, int>>& pts)
{
  std::vector<std::pair<int, int>> h;
  for (const auto& p : pts) {
    // Keep only the upper point of equal columns.
    if (!h.empty() && h.back().first == p.first) {
      if (p.second < h.back().second)
        h.pop_back();
      else
        continue;
    }
    while (h.size() >= 2) {
      const auto& a = h[h.size() - 2];
      const auto& b = h.back();
      // b lies on or below the line a -> p (rows grow downwards): drop it.
      const long cross = static_cast<long>(b.first - a.first) * (p.second - a.second) -
                         static_cast<long>(b.second - a.second) * (p.first - a.first);
      if (cross <= 0)
        h.pop_back();
      else
        break;
    }
    h.push_back(p);
  }
  std::vector<float> rows;
  if (h.empty()) return rows;
  rows.resize(static_cast<size_t>(h.back().first - h.front().first + 1));
  for (size_t i = 0; i + 1 < h.size(); ++i) {
    const auto& a = h[i];
    const auto& b = h[i + 1];
    for (int x = a.first; x <= b.first; ++x)
      rows[static_cast<size_t>(x - h.front().first)] =
          static_cast<float>(a.second + (b.second - a.second) * double(x - a.first) / (b.first - a.first));
  }
  if (h.size() == 1) rows[0] = static_cast<float>(h[0].second);
  return rows;
}

double BoundaryTruth::error(int x, double d) const
{
  const auto i = static_cast<size_t>(x);
  if (d < band_top[i]) return band_top[i] - d;
  if (d > band_bottom[i]) return d - band_bottom[i];
  return 0.0;
}

BoundaryTruth boundary_from_mask(const Mask& m, const TruthRules& rules)
{
  if (m.width <= 0 || m.height <= 0 || m.cls.size() != static_cast<size_t>(m.width) * m.height)
    throw std::invalid_argument("mask size does not match its pixels");
  const int w = m.width, h = m.height;
  // 1. The field connected to the bottom row: field, line and ball pixels, reached from field
  //    pixels of the bottom row through field and uncertain pixels (4-neighbours; the labellers'
  //    uncertain outlines around lines and balls must not cut the field apart).
  std::vector<uint8_t> seen(static_cast<size_t>(w) * h, 0);
  std::vector<int> stack;
  for (int x = 0; x < w; ++x)
    if (is_field(m.at(x, h - 1))) {
      seen[static_cast<size_t>(h - 1) * w + x] = 1;
      stack.push_back((h - 1) * w + x);
    }
  long field_pixels = 0;
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    const int x = i % w, y = i / w;
    if (is_field(m.cls[static_cast<size_t>(i)])) ++field_pixels;
    const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
    for (const auto& n : nb) {
      if (n[0] < 0 || n[0] >= w || n[1] < 0 || n[1] >= h) continue;
      const size_t j = static_cast<size_t>(n[1]) * w + n[0];
      if (seen[j]) continue;
      const MaskClass c = m.cls[j];
      if (is_field(c) || c == MaskClass::Uncertain) {
        seen[j] = 1;
        stack.push_back(static_cast<int>(j));
      }
    }
  }
  BoundaryTruth t;
  t.width = w;
  t.height = h;
  t.row.assign(static_cast<size_t>(w), -1.f);
  t.band_top.assign(static_cast<size_t>(w), -1.f);
  t.band_bottom.assign(static_cast<size_t>(w), -1.f);
  t.bridged.assign(static_cast<size_t>(w), 0);
  if (field_pixels < rules.min_field_share * w * h) return t;

  // 2. Each column's field top: its highest reached field pixel.
  std::vector<int> top(static_cast<size_t>(w), -1);
  std::vector<std::pair<int, int>> pts;
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) {
      const size_t j = static_cast<size_t>(y) * w + x;
      if (seen[j] && is_field(m.cls[j])) {
        top[static_cast<size_t>(x)] = y;
        pts.emplace_back(x, y);
        break;
      }
    }
  }
  // 3. The field is a convex region on the ground, so in the image its top is the upper convex
  //    hull of the column tops: whatever stands on the field (robots, goals, people, boxes) and
  //    hides its far edge is bridged.
  const std::vector<float> hull = upper_hull_rows(pts);
  const int x0 = pts.front().first;
  for (int x = x0; x < x0 + static_cast<int>(hull.size()); ++x) {
    const auto i = static_cast<size_t>(x);
    const float r = hull[static_cast<size_t>(x - x0)];
    t.row[i] = r;
    const int tp = top[i];
    if (tp < 0 || tp - r > rules.occluded_gap_px) {
      t.bridged[i] = 1;
      t.band_top[i] = t.band_bottom[i] = r;
      continue;
    }
    // 4. Tolerance band: from the column's field top (and the uncertain pixels right above it,
    //    at most max_uncertain_px) to the hull through it; both are the edge within the labels'
    //    precision (a blurred or curved edge lies a few px below its hull).
    int e = tp;
    while (e > 0 && tp - (e - 1) <= rules.max_uncertain_px && m.at(x, e - 1) == MaskClass::Uncertain) --e;
    t.band_top[i] = std::min(r, static_cast<float>(e));
    t.band_bottom[i] = static_cast<float>(tp);
  }
  t.has_field = true;
  return t;
}

BoundaryTruth boundary_from_polyline(const Polyline& p, int width, int height)
{
  BoundaryTruth t;
  t.width = width;
  t.height = height;
  t.row.assign(static_cast<size_t>(width), -1.f);
  t.band_top = t.row;
  t.band_bottom = t.row;
  t.bridged.assign(static_cast<size_t>(width), 0);
  for (size_t k = 0; k + 1 < p.points.size(); ++k) {
    const auto [xa, ya] = p.points[k];
    const auto [xb, yb] = p.points[k + 1];
    for (int x = static_cast<int>(std::ceil(xa)); x <= static_cast<int>(std::floor(xb)); ++x) {
      if (x < 0 || x >= width) continue;
      const double r = xb > xa ? ya + (yb - ya) * (x - xa) / (xb - xa) : std::min(ya, yb);
      const auto i = static_cast<size_t>(x);
      t.row[i] = t.band_top[i] = t.band_bottom[i] = static_cast<float>(r);
      t.has_field = true;
    }
  }
  return t;
}

}  // namespace naostack::eval_real
