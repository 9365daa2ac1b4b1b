#include "sim/render/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace naostack::sim {

namespace {
constexpr float kFar = std::numeric_limits<float>::max();
constexpr int kJitter = 4093;  // prime: carpet texture repeats nowhere visible

inline uint8_t clamp8(int v)
{
  return static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

// Directions of the 12 icosahedron vertices: the ball's black patches.
const std::array<Eigen::Vector3d, 12>& patch_dirs()
{
  static const std::array<Eigen::Vector3d, 12> dirs = [] {
    const double g = (1 + std::sqrt(5.0)) / 2;
    std::array<Eigen::Vector3d, 12> d{{{0, 1, g},
                                       {0, -1, g},
                                       {0, 1, -g},
                                       {0, -1, -g},
                                       {1, g, 0},
                                       {-1, g, 0},
                                       {1, -g, 0},
                                       {-1, -g, 0},
                                       {g, 0, 1},
                                       {-g, 0, 1},
                                       {g, 0, -1},
                                       {-g, 0, -1}}};
    for (auto& v : d) v.normalize();
    return d;
  }();
  return dirs;
}

std::vector<int8_t> make_jitter(uint64_t seed)
{
  std::vector<int8_t> j(kJitter);
  for (int i = 0; i < kJitter; ++i)
    j[static_cast<size_t>(i)] =
        static_cast<int8_t>(static_cast<int>(hash64(seed ^ static_cast<uint64_t>(i) * 77) & 7) - 4);
  return j;
}
}  // namespace

Renderer::Renderer(const World& world, int width, int height)
    : world_(world), width_(width), height_(height), yuv_(static_cast<size_t>(width) * static_cast<size_t>(height) * 3),
      depth_(static_cast<size_t>(width) * static_cast<size_t>(height)), noise_(1 << 16),
      row_sum_(static_cast<size_t>(width + 1) * 3), jitter_(make_jitter(world.scenario().seed))
{
  const Scenario& sc = world.scenario();
  for (size_t i = 0; i < noise_.size(); ++i)
    noise_[i] = static_cast<int16_t>(std::lround(4.0 * sc.lighting.noise_sigma * hash_gauss(sc.seed ^ 0x4015eULL, i)));
  label_colour_[World::Floor] = yuv_from_rgb(105, 100, 95);
  label_colour_[World::Carpet] = yuv_from_rgb(40, 135, 45);
  label_colour_[World::Line] = yuv_from_rgb(225, 225, 225);
  label_colour_[World::NeighbourCarpet] = yuv_from_rgb(45, 140, 50);
  label_colour_[World::NeighbourLine] = yuv_from_rgb(225, 225, 225);
  // Venue colours: wall, three skin tones, eight shirts, trousers.
  static const std::array<std::array<int, 3>, 13> rgb{{{70, 75, 90},
                                                       {225, 180, 150},
                                                       {160, 110, 80},
                                                       {95, 65, 45},
                                                       {200, 40, 40},
                                                       {40, 40, 160},
                                                       {230, 230, 230},
                                                       {30, 30, 30},
                                                       {240, 200, 40},
                                                       {60, 140, 60},
                                                       {120, 60, 140},
                                                       {250, 130, 30},
                                                       {50, 50, 70}}};
  for (size_t i = 0; i < rgb.size(); ++i) palette_[i] = yuv_from_rgb(rgb[i][0], rgb[i][1], rgb[i][2]);
  solids_.reserve(256);
}

void Renderer::wall_colour(const Eigen::Vector3d& p, bool x_wall, uint8_t* out) const
{
  // The venue: walls with people standing in front of them (a crowd band up to 1.85 m).
  const Scenario& sc = world_.scenario();
  const double s = x_wall ? p.y() : p.x();
  Yuv c = palette_[0];
  if (sc.crowd && p.z() < 1.85) {
    const double cell = 0.55;
    const double k = std::floor(s / cell);
    const double local = s - k * cell - cell / 2;
    const uint64_t h = hash64(sc.seed ^ (static_cast<uint64_t>(static_cast<int64_t>(k)) * 2 + (x_wall ? 1 : 0)));
    if ((h & 3) != 0) {
      const double z = p.z() - 0.1 * static_cast<double>((h >> 8) & 3) / 3.0;  // people of different heights
      if (z > 1.55 && z < 1.8 && std::abs(local) < 0.1)
        c = palette_[1 + ((h >> 5) & 3) % 3];  // skin
      else if (z > 0.9 && z <= 1.55 && std::abs(local) < 0.2)
        c = palette_[4 + ((h >> 2) & 7)];  // shirt
      else if (z <= 0.9 && std::abs(local) < 0.13)
        c = palette_[12];  // trousers
    }
  }
  out[0] = c.y;
  out[1] = c.u;
  out[2] = c.v;
}

void Renderer::background(const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& bu,
                          const Eigen::Vector3d& bv)
{
  const int8_t* jitter = jitter_.data();
  const Eigen::Vector2d lo = world_.room_min(), hi = world_.room_max();
  const double inv_res = 1.0 / world_.label_res();
  const int cols = world_.label_cols(), rows = world_.label_rows();
  const uint8_t* labels = world_.labels().data();
  const double height = world_.scenario().venue_height_m;
  const Yuv ceiling = ceiling_;
  const float lox = static_cast<float>(lo.x()), loy = static_cast<float>(lo.y());
  const float hix = static_cast<float>(hi.x()), hiy = static_cast<float>(hi.y());
  const float ox = static_cast<float>(o.x()), oy = static_cast<float>(o.y()), oz = static_cast<float>(o.z());
  const float fres = static_cast<float>(inv_res);
  const float bux = static_cast<float>(bu.x()), buy = static_cast<float>(bu.y()), buz = static_cast<float>(bu.z());
  for (int r = 0; r < height_; ++r) {
    const Eigen::Vector3d row = a + bv * r;
    uint8_t* px = yuv_.data() + static_cast<size_t>(r) * static_cast<size_t>(width_) * 3;
    float* dp = depth_.data() + static_cast<size_t>(r) * static_cast<size_t>(width_);
    float dx = static_cast<float>(row.x()), dy = static_cast<float>(row.y()), dz = static_cast<float>(row.z());
    for (int c = 0; c < width_; ++c, px += 3, dx += bux, dy += buy, dz += buz) {
      if (dz < 0) {
        // Ground: the floor of the venue, carpets and lines from the 1 cm label map.
        const float t = -oz / dz;
        const float x = ox + t * dx, y = oy + t * dy;
        if (x > lox && x < hix && y > loy && y < hiy) {
          const int ci = std::min(cols - 1, static_cast<int>((x - lox) * fres));
          const int ri = std::min(rows - 1, static_cast<int>((y - loy) * fres));
          const size_t idx = static_cast<size_t>(ri) * static_cast<size_t>(cols) + static_cast<size_t>(ci);
          const Yuv& col = label_colour_[labels[idx]];
          px[0] = clamp8(col.y + jitter[idx % kJitter]);
          px[1] = col.u;
          px[2] = col.v;
          dp[c] = t;
          continue;
        }
      }
      // Walls (or the ceiling) of the venue box.
      const Eigen::Vector3d d = row + bu * c;
      const double tx = std::abs(d.x()) > 1e-12 ? ((d.x() > 0 ? hi.x() : lo.x()) - o.x()) / d.x() : 1e30;
      const double ty = std::abs(d.y()) > 1e-12 ? ((d.y() > 0 ? hi.y() : lo.y()) - o.y()) / d.y() : 1e30;
      const double tw = std::min(tx, ty);
      const Eigen::Vector3d p = o + tw * d;
      if (p.z() > height) {
        px[0] = ceiling.y;
        px[1] = ceiling.u;
        px[2] = ceiling.v;
        dp[c] = static_cast<float>((height - o.z()) / d.z());
      } else {
        wall_colour(p, tx < ty, px);
        dp[c] = static_cast<float>(tw);
      }
    }
  }
}

void Renderer::draw_solid(const Solid& sd, const Eigen::Isometry3d& cam_to_world, const geometry::CameraMatrix& cm,
                          const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& bu,
                          const Eigen::Vector3d& bv)
{
  // Screen rectangle from the projected corners of the solid's bounding box.
  const Eigen::Matrix3d rz = geometry::rot_z(sd.yaw);
  const Eigen::Isometry3d world_to_cam = cam_to_world.inverse();
  const auto& in = cm.intrinsics;
  double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
  int behind = 0;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner(i & 1 ? sd.half.x() : -sd.half.x(), i & 2 ? sd.half.y() : -sd.half.y(),
                                 i & 4 ? sd.half.z() : -sd.half.z());
    const Eigen::Vector3d pc = world_to_cam * (sd.centre + rz * corner);
    if (pc.x() <= 1e-3) {
      ++behind;
      continue;
    }
    const double u = in.center_px_x - in.focal_px_x * pc.y() / pc.x();
    const double v = in.center_px_y - in.focal_px_y * pc.z() / pc.x();
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  if (behind == 8) return;
  int c0 = 0, c1 = width_ - 1, r0 = 0, r1 = height_ - 1;
  if (behind == 0) {
    c0 = std::max(0, static_cast<int>(std::floor(u0)) - 1);
    c1 = std::min(width_ - 1, static_cast<int>(std::ceil(u1)) + 1);
    r0 = std::max(0, static_cast<int>(std::floor(v0)) - 1);
    r1 = std::min(height_ - 1, static_cast<int>(std::ceil(v1)) + 1);
  }
  if (c0 > c1 || r0 > r1) return;

  const Eigen::Matrix3d inv = rz.transpose();
  const Eigen::Vector3d ol = inv * (o - sd.centre);
  const Eigen::Vector3d al = inv * a, bul = inv * bu, bvl = inv * bv;
  const double radius = sd.half.x();
  if (sd.kind == Solid::Box) {
    // Slab test in float, branch-free: 1/d may be inf for rays parallel to a face, which the
    // min/max handle (IEEE). Faces: top lit, front and sides darker (§ lighting from above).
    const float lo[3] = {static_cast<float>(-sd.half.x() - ol.x()), static_cast<float>(-sd.half.y() - ol.y()),
                         static_cast<float>(-sd.half.z() - ol.z())};
    const float hi[3] = {static_cast<float>(sd.half.x() - ol.x()), static_cast<float>(sd.half.y() - ol.y()),
                         static_cast<float>(sd.half.z() - ol.z())};
    const float bux = static_cast<float>(bul.x()), buy = static_cast<float>(bul.y()), buz = static_cast<float>(bul.z());
    const uint8_t y_face[3] = {static_cast<uint8_t>(sd.colour.y * 0.88), static_cast<uint8_t>(sd.colour.y * 0.74),
                               sd.colour.y};
    for (int r = r0; r <= r1; ++r) {
      uint8_t* row_px = yuv_.data() + static_cast<size_t>(r) * static_cast<size_t>(width_) * 3;
      float* row_d = depth_.data() + static_cast<size_t>(r) * static_cast<size_t>(width_);
      const Eigen::Vector3d rowd = al + bvl * r;
      float dx = static_cast<float>(rowd.x() + bul.x() * c0), dy = static_cast<float>(rowd.y() + bul.y() * c0),
            dz = static_cast<float>(rowd.z() + bul.z() * c0);
      for (int c = c0; c <= c1; ++c, dx += bux, dy += buy, dz += buz) {
        const float ix = 1.0f / dx, iy = 1.0f / dy, iz = 1.0f / dz;
        const float ax = lo[0] * ix, bx = hi[0] * ix, ay = lo[1] * iy, by = hi[1] * iy, az = lo[2] * iz,
                    bz = hi[2] * iz;
        const float nx = std::min(ax, bx), ny = std::min(ay, by), nz = std::min(az, bz);
        const float tnear = std::max(nx, std::max(ny, nz));
        const float tfar = std::min(std::max(ax, bx), std::min(std::max(ay, by), std::max(az, bz)));
        if (!(tnear <= tfar) || !(tnear > 0) || tnear >= row_d[c]) continue;
        row_d[c] = tnear;
        const int axis = tnear == nz ? 2 : (tnear == nx ? 0 : 1);
        uint8_t* px = row_px + static_cast<size_t>(c) * 3;
        px[0] = y_face[axis];
        px[1] = sd.colour.u;
        px[2] = sd.colour.v;
      }
    }
    return;
  }
  for (int r = r0; r <= r1; ++r) {
    uint8_t* row_px = yuv_.data() + static_cast<size_t>(r) * static_cast<size_t>(width_) * 3;
    float* row_d = depth_.data() + static_cast<size_t>(r) * static_cast<size_t>(width_);
    const Eigen::Vector3d rowd = al + bvl * r;
    for (int c = c0; c <= c1; ++c) {
      const Eigen::Vector3d d = rowd + bul * c;
      const double aa = d.squaredNorm(), b = ol.dot(d), cc = ol.squaredNorm() - radius * radius;
      const double disc = b * b - aa * cc;
      if (disc < 0) continue;
      const double t = (-b - std::sqrt(disc)) / aa;
      if (t <= 0 || t >= row_d[c]) continue;
      const Eigen::Vector3d n = (ol + t * d) / radius;
      double shade = 0.55 + 0.45 * std::max(0.0, n.z() * 0.7 + 0.3);
      if (sd.pattern == 1) {
        for (const auto& pd : patch_dirs())
          if (n.dot(pd) > 0.9) {
            shade = 0.1;
            break;
          }
      }
      row_d[c] = static_cast<float>(t);
      uint8_t* px = row_px + static_cast<size_t>(c) * 3;
      px[0] = static_cast<uint8_t>(sd.colour.y * shade);
      px[1] = sd.colour.u;
      px[2] = sd.colour.v;
    }
  }
}

void Renderer::blur_rows(int length)
{
  // Horizontal box filter: a head turning during the exposure smears the image along the rows.
  const int half = length / 2;
  for (int r = 0; r < height_; ++r) {
    uint8_t* px = yuv_.data() + static_cast<size_t>(r) * static_cast<size_t>(width_) * 3;
    for (int k = 0; k < 3; ++k) row_sum_[static_cast<size_t>(k)] = 0;
    for (int c = 0; c < width_; ++c)
      for (int k = 0; k < 3; ++k)
        row_sum_[static_cast<size_t>((c + 1) * 3 + k)] = row_sum_[static_cast<size_t>(c * 3 + k)] + px[c * 3 + k];
    for (int c = 0; c < width_; ++c) {
      const int a = std::max(0, c - half), b = std::min(width_, c + half + 1);
      for (int k = 0; k < 3; ++k)
        px[c * 3 + k] = static_cast<uint8_t>(
            (row_sum_[static_cast<size_t>(b * 3 + k)] - row_sum_[static_cast<size_t>(a * 3 + k)]) / (b - a));
    }
  }
}

void Renderer::render(const WorldState& s, const geometry::CameraMatrix& cm, uint64_t frame_index, uint8_t* out)
{
  const Eigen::Isometry3d cam = World::camera_to_world(s, cm);
  const Eigen::Matrix3d& r = cam.linear();
  const auto& in = cm.intrinsics;
  // Ray of pixel centre (c + 0.5, r + 0.5): a + c * bu + r * bv (not normalised; depths compare).
  const Eigen::Vector3d bu = -r.col(1) / in.focal_px_x;
  const Eigen::Vector3d bv = -r.col(2) / in.focal_px_y;
  const Eigen::Vector3d a = r.col(0) + r.col(1) * ((in.center_px_x - 0.5) / in.focal_px_x) +
                            r.col(2) * ((in.center_px_y - 0.5) / in.focal_px_y);
  const Eigen::Vector3d o = cam.translation();
  background(o, a, bu, bv);
  world_.solids(s, solids_);
  for (const Solid& sd : solids_) draw_solid(sd, cam, cm, o, a, bu, bv);

  const Scenario& sc = world_.scenario();
  if (sc.motion_blur) {
    const double rate = std::abs(s.head_yaw_rate + s.robot_velocity.theta);
    const int len = static_cast<int>(std::lround(rate * sc.exposure_s * in.focal_px_x));
    if (len >= 2) blur_rows(len);
  }
  // Lighting gain and white balance as lookup tables, then seeded noise, packed to YUYV.
  std::array<uint8_t, 256> gain{};
  for (int i = 0; i < 256; ++i) gain[static_cast<size_t>(i)] = clamp8(static_cast<int>(std::lround(i * s.brightness)));
  const int wu = static_cast<int>(std::lround(sc.lighting.white_balance_u));
  const int wv = static_cast<int>(std::lround(sc.lighting.white_balance_v));
  const uint64_t h = hash64(sc.seed ^ hash64(frame_index));
  uint32_t ni = static_cast<uint32_t>(h);
  const uint32_t step = static_cast<uint32_t>(h >> 32) | 1u;  // odd: visits the whole table
  const int16_t* nz = noise_.data();
  const uint8_t* src = yuv_.data();
  const size_t pairs = static_cast<size_t>(width_) * static_cast<size_t>(height_) / 2;
  for (size_t i = 0; i < pairs; ++i, src += 6, out += 4) {
    const int n1 = nz[ni & 0xFFFF];
    ni += step;
    const int n2 = nz[ni & 0xFFFF];
    ni += step;
    const int n3 = nz[ni & 0xFFFF];
    ni += step;
    out[0] = clamp8(gain[src[0]] + n1 / 4);
    out[1] = clamp8(((src[1] + src[4]) >> 1) + wu + n3 / 8);
    out[2] = clamp8(gain[src[3]] + n2 / 4);
    out[3] = clamp8(((src[2] + src[5]) >> 1) + wv - n3 / 8);
  }
}

void Renderer::ground_truth(const WorldState& s, const geometry::CameraMatrix& cm, GroundTruthFrame& gt)
{
  gt.robot = s.robot;
  gt.ball = s.ball;
  const Eigen::Isometry3d cam = World::camera_to_world(s, cm);
  const Eigen::Isometry3d world_to_cam = cam.inverse();
  const auto& in = cm.intrinsics;
  const Eigen::Matrix3d& r = cam.linear();
  const Eigen::Vector3d o = cam.translation();
  auto project = [&](const Eigen::Vector3d& p, Eigen::Vector2d& px) {
    const Eigen::Vector3d c = world_to_cam * p;
    if (c.x() <= 1e-6) return false;
    px = {in.center_px_x - in.focal_px_x * c.y() / c.x(), in.center_px_y - in.focal_px_y * c.z() / c.x()};
    return true;
  };

  // Boundary: per column, the ground points of the column lie on one ray on the ground from the
  // bottom row's point towards the horizon; clip that ray with the own carpet and project the
  // far end back (Liang-Barsky against the carpet rectangle in field coordinates).
  gt.boundary_row.assign(static_cast<size_t>(width_), static_cast<int16_t>(height_));
  const FieldPlacement& f = world_.own_field();
  const double hl = f.dims.carpet_half_length(), hw = f.dims.carpet_half_width();
  const Eigen::Vector3d bu = -r.col(1) / in.focal_px_x, bv = -r.col(2) / in.focal_px_y;
  const Eigen::Vector3d a0 =
      r.col(0) + r.col(1) * (in.center_px_x / in.focal_px_x) + r.col(2) * (in.center_px_y / in.focal_px_y);
  for (int c = 0; c < width_; ++c) {
    const Eigen::Vector3d top = a0 + bu * (c + 0.5);  // ray at v = 0 of this column
    const Eigen::Vector3d bottom = top + bv * (height_ - 0.5);
    if (bottom.z() >= 0 || std::abs(bv.z()) < 1e-15) continue;  // column never sees the ground
    const double vh = -top.z() / bv.z();                        // horizon row of this column
    const Eigen::Vector3d hd = top + bv * vh;
    const Eigen::Vector2d start_w = (o + (-o.z() / bottom.z()) * bottom).head<2>();
    const Eigen::Vector2d start = f.pose.to_robot(start_w);
    const Eigen::Vector2d dir = f.pose.to_robot(start_w + hd.head<2>()) - start;
    double s0 = 0, s1 = 1e30;
    bool hit = true;
    for (int k = 0; k < 2 && hit; ++k) {
      const double lim = k == 0 ? hl : hw;
      if (std::abs(dir(k)) < 1e-15) {
        hit = std::abs(start(k)) <= lim;
        continue;
      }
      double ta = (-lim - start(k)) / dir(k), tb = (lim - start(k)) / dir(k);
      if (ta > tb) std::swap(ta, tb);
      s0 = std::max(s0, ta);
      s1 = std::min(s1, tb);
      hit = s0 <= s1;
    }
    if (!hit) continue;
    const Eigen::Vector2d e = f.pose.to_field(start + s1 * dir);
    Eigen::Vector2d px;
    if (!project({e.x(), e.y(), 0.0}, px)) continue;
    const int row = static_cast<int>(std::ceil(px.y() - 0.5));
    gt.boundary_row[static_cast<size_t>(c)] = static_cast<int16_t>(row < 0 ? -1 : std::min(row, height_));
  }

  // Obstacles: ground position, its projection, and the clipped box of all its solids' corners.
  world_.solids(s, solids_);
  gt.obstacles.resize(s.obstacles.size());
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    ObstacleTruth& t = gt.obstacles[i];
    const ObstacleState& ob = s.obstacles[i];
    t.id = ob.id;
    t.position_field = {ob.pose.x, ob.pose.y};
    t.position_robot = s.robot.to_robot(t.position_field);
    Eigen::Vector2d foot;
    t.foot_image = project({ob.pose.x, ob.pose.y, 0.0}, foot) ? foot : Eigen::Vector2d(-1, -1);
    double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
    for (const Solid& sd : solids_) {
      if (sd.obstacle != static_cast<int32_t>(i)) continue;
      const Eigen::Matrix3d rz = geometry::rot_z(sd.yaw);
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d corner(k & 1 ? sd.half.x() : -sd.half.x(), k & 2 ? sd.half.y() : -sd.half.y(),
                                     k & 4 ? sd.half.z() : -sd.half.z());
        Eigen::Vector2d px;
        if (!project(sd.centre + rz * corner, px)) continue;
        u0 = std::min(u0, px.x()), u1 = std::max(u1, px.x()), v0 = std::min(v0, px.y()), v1 = std::max(v1, px.y());
      }
    }
    const double cu0 = std::max(0.0, u0), cu1 = std::min<double>(width_, u1);
    const double cv0 = std::max(0.0, v0), cv1 = std::min<double>(height_, v1);
    t.in_image = cu0 < cu1 && cv0 < cv1;
    if (t.in_image) {
      t.bbox_px = {static_cast<float>(cu0), static_cast<float>(cv0), static_cast<float>(cu1), static_cast<float>(cv1)};
      t.visible_height_px = static_cast<float>(cv1 - cv0);
    } else {
      t.bbox_px = {0, 0, 0, 0};
      t.visible_height_px = 0;
    }
  }
}

}  // namespace naostack::sim
