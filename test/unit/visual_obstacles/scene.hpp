// A tiny ray caster for the visual obstacle tests: axis-aligned boxes (robots, hands) standing on
// a green ground with white field lines, grey beyond the horizon. Each pixel's ray is cast in
// the ground frame of a geometry::CameraMatrix, so synthetic images and the detector's projection
// agree exactly and expected foot points and heights are known.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "services/common/geometry/geometry.hpp"

namespace naostack::visual_obstacles::test {

struct Yuv {
  uint8_t y, cb, cr;
};
inline constexpr Yuv kGreen{100, 90, 90};    // inside the default GreenBox
inline constexpr Yuv kWhite{210, 128, 128};  // robot body, field lines
inline constexpr Yuv kGrey{120, 128, 132};   // beyond the field
inline constexpr Yuv kJersey{110, 95, 92};   // a green jersey: classified green

struct Box {
  Eigen::Vector3d lo, hi;  // ground frame, metres
  Yuv colour = kWhite;
};
struct Line {  // a field line on the ground: segment a-b, 50 mm wide
  Eigen::Vector2d a, b;
  double width = 0.05;
};

struct Scene {
  std::vector<Box> boxes;
  std::vector<Line> lines;
  Yuv ground = kGreen;
  Yuv sky = kGrey;
};

inline bool hit_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Box& b, double& t_hit)
{
  double t0 = 0, t1 = std::numeric_limits<double>::max();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d(i)) < 1e-12) {
      if (o(i) < b.lo(i) || o(i) > b.hi(i)) return false;
      continue;
    }
    double a = (b.lo(i) - o(i)) / d(i), c = (b.hi(i) - o(i)) / d(i);
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
    if (t0 > t1) return false;
  }
  t_hit = t0;
  return true;
}

inline bool on_line(const Eigen::Vector2d& p, const Line& l)
{
  const Eigen::Vector2d ab = l.b - l.a;
  const double t = std::clamp((p - l.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (l.a + t * ab)).norm() <= l.width / 2;
}

// Renders 640x480 (the camera matrix's size) YUYV into `out`.
inline void render(const geometry::CameraMatrix& cm, const Scene& s, std::vector<uint8_t>& out)
{
  const int w = cm.intrinsics.width, h = cm.intrinsics.height;
  out.assign(static_cast<size_t>(w) * h * 2, 0);
  const Eigen::Vector3d o = cm.position();
  std::vector<Yuv> row(static_cast<size_t>(w));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d d = geometry::pixel_ray(cm, {u + 0.5, v + 0.5});
      double best = std::numeric_limits<double>::max();
      Yuv c = s.sky;
      if (d.z() < -1e-12) {
        best = -o.z() / d.z();
        const Eigen::Vector3d g = o + best * d;
        c = s.ground;
        for (const auto& l : s.lines)
          if (on_line({g.x(), g.y()}, l)) c = kWhite;
      }
      for (const auto& b : s.boxes) {
        double t;
        if (hit_box(o, d, b, t) && t < best) {
          best = t;
          c = b.colour;
        }
      }
      row[static_cast<size_t>(u)] = c;
    }
    uint8_t* p = out.data() + static_cast<size_t>(v) * w * 2;
    for (int u = 0; u < w; u += 2) {
      const Yuv& a = row[static_cast<size_t>(u)];
      const Yuv& b = row[static_cast<size_t>(u) + 1];
      p[u * 2] = a.y;
      p[u * 2 + 1] = static_cast<uint8_t>((a.cb + b.cb) / 2);
      p[u * 2 + 2] = b.y;
      p[u * 2 + 3] = static_cast<uint8_t>((a.cr + b.cr) / 2);
    }
  }
}

// A NAO-sized obstacle: legs, torso (jersey), head, centred at ground point (x, y).
inline void add_robot(Scene& s, double x, double y, Yuv jersey = kWhite)
{
  s.boxes.push_back({{x - 0.06, y - 0.12, 0.0}, {x + 0.06, y - 0.02, 0.30}, kWhite});   // left leg
  s.boxes.push_back({{x - 0.06, y + 0.02, 0.0}, {x + 0.06, y + 0.12, 0.30}, kWhite});   // right leg
  s.boxes.push_back({{x - 0.07, y - 0.14, 0.30}, {x + 0.07, y + 0.14, 0.48}, jersey});  // torso
  s.boxes.push_back({{x - 0.06, y - 0.07, 0.48}, {x + 0.06, y + 0.07, 0.58}, kWhite});  // head
}

}  // namespace naostack::visual_obstacles::test
