#include "sim/render/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace naostack::sim {

namespace {
constexpr float kFar = std::numeric_limits<float>::max();
constexpr int kJitter = 4093;         // prime: carpet texture repeats nowhere visible
constexpr double kShadowCell = 0.01;  // floor shadow map cells, metres
constexpr double kShadowEdge = 1.15;  // soft shadow edge: from 0.85 to 1.15 of the unit radius
constexpr double kPi = 3.14159265358979323846;

// 8x8 tiles: neighbouring pixels look up neighbouring cells in both directions, so the baked
// ground and the shadow map (megabytes each) are read a cache line per tile, not per cell.
inline size_t tiled(int c, int r, int tiles_x)
{
  return ((static_cast<size_t>(r >> 3) * static_cast<size_t>(tiles_x) + static_cast<size_t>(c >> 3)) << 6) +
         static_cast<size_t>(((r & 7) << 3) | (c & 7));
}
inline int tiles(int n)
{
  return (n + 7) / 8;
}

// Solids whose floor shadow never changes (baked once): all but the robots and the ball.
inline bool is_static(const Solid& sd)
{
  return sd.obstacle < 0 && sd.pattern != 1;
}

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

// Smooth seeded noise in [0, 1): bilinear between hashed grid corners, cell size `cell` metres.
double value_noise(uint64_t seed, double x, double y, double cell)
{
  const double gx = x / cell, gy = y / cell;
  const double fx = std::floor(gx), fy = std::floor(gy);
  const auto ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  auto h = [&](int64_t a, int64_t b) {
    return hash_uniform(seed, static_cast<uint64_t>(a) * 0x9E3779B1ULL ^ static_cast<uint64_t>(b) * 0x85EBCA77ULL);
  };
  const double tx = gx - fx, ty = gy - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double top = h(ix, iy) + sx * (h(ix + 1, iy) - h(ix, iy));
  const double bottom = h(ix, iy + 1) + sx * (h(ix + 1, iy + 1) - h(ix, iy + 1));
  return top + sy * (bottom - top);
}

// World to unit-sphere coordinates of an ellipsoid (boxes: the ellipsoid through their face
// centres, scaled by `grow`).
Eigen::Matrix3d to_unit(const Solid& sd, double grow = 1.0)
{
  const Eigen::Vector3d h = sd.kind == Solid::Sphere ? Eigen::Vector3d::Constant(sd.half.x()) : sd.half;
  return (h * grow).cwiseInverse().asDiagonal() * sd.rot.transpose();
}

// Ray o + t d against a solid: the nearest t > 0, or infinity.
double ray_hit(const Solid& sd, const Eigen::Vector3d& o, const Eigen::Vector3d& d)
{
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (sd.kind == Solid::Box) {
    const Eigen::Vector3d ol = sd.rot.transpose() * (o - sd.centre), dl = sd.rot.transpose() * d;
    double t0 = 0, t1 = inf;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(dl(k)) < 1e-15) {
        if (std::abs(ol(k)) > sd.half(k)) return inf;
        continue;
      }
      double a = (-sd.half(k) - ol(k)) / dl(k), b = (sd.half(k) - ol(k)) / dl(k);
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a), t1 = std::min(t1, b);
      if (t0 > t1) return inf;
    }
    return t0 > 0 ? t0 : inf;
  }
  const Eigen::Matrix3d m = to_unit(sd);
  const Eigen::Vector3d q = m * (o - sd.centre), w = m * d;
  const double a = w.squaredNorm(), b = q.dot(w), c = q.squaredNorm() - 1;
  const double disc = b * b - a * c;
  if (disc < 0) return inf;
  const double t = (-b - std::sqrt(disc)) / a;
  return t > 0 ? t : inf;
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
  palette_[0] = yuv_from_rgb(70, 75, 90);
  for (size_t i = 0; i < 3; ++i)
    palette_[1 + i] = yuv_from_rgb(skin_colours()[i][0], skin_colours()[i][1], skin_colours()[i][2]);
  for (size_t i = 0; i < 8; ++i)
    palette_[4 + i] = yuv_from_rgb(shirt_colours()[i][0], shirt_colours()[i][1], shirt_colours()[i][2]);
  palette_[12] = yuv_from_rgb(50, 50, 70);
  solids_.reserve(512);
  rects_.reserve(512);
  shadow_spans_.reserve(1 << 16);
  const Look& k = sc.look;
  if (k.enabled) {
    if (k.walls_set) palette_[0] = k.walls;
    light_ = {std::cos(k.light_elevation_rad) * std::cos(k.light_azimuth_rad),
              std::cos(k.light_elevation_rad) * std::sin(k.light_azimuth_rad), std::sin(k.light_elevation_rad)};
    build_ground();
    // Shadows go into the ground's cells (the label map's 1 cm grid).
    if (std::abs(world.label_res() - kShadowCell) > 1e-12) throw std::logic_error("shadow cells must be label cells");
    shadows_ = k.shadow_strength > 0;
    sh_cols_ = world.label_cols();
    sh_rows_ = world.label_rows();
    shade_k_ = static_cast<int>(std::lround(256 * k.shadow_strength));
    shade_c_ = static_cast<int>(std::lround(128 * k.shadow_strength));
    if (shadows_) bake_static_shadows();
  }
}

void Renderer::build_ground()
{
  // The look's ground, baked once per cell of the label map: carpet texture (fine grain and 15 cm
  // mottling), mowing stripes across each field's length, worn lines (patches where the line shows
  // the carpet through), the floor's texture, and sun patches (brighter, warmer, paler).
  const Look& k = world_.scenario().look;
  const uint64_t seed = world_.scenario().seed ^ 0x6a0d1dULL;
  const int cols = world_.label_cols(), rows = world_.label_rows();
  const double res = world_.label_res();
  const Eigen::Vector2d lo = world_.room_min();
  const auto& labels = world_.labels();
  ground_.resize(static_cast<size_t>(tiles(cols)) * static_cast<size_t>(tiles(rows)) * 64);
  const int tx = tiles(cols);
  const Yuv carpet = label_colour_[World::Carpet], line = label_colour_[World::Line],
            floor = label_colour_[World::Floor];
  for (int r = 0; r < rows; ++r) {
    const double y = lo.y() + (r + 0.5) * res;
    for (int c = 0; c < cols; ++c) {
      const double x = lo.x() + (c + 0.5) * res;
      const size_t idx = static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(c);
      const uint8_t lab = labels[idx];
      const double grain = 0.3 * (hash_uniform(seed, idx) - 0.5), mottle = value_noise(seed ^ 1, x, y, 0.15) - 0.5;
      double yy, u, v;
      if (lab == World::Floor) {
        yy = floor.y * (1 + 0.5 * k.texture * grain + 0.6 * k.texture * mottle);
        u = floor.u, v = floor.v;
      } else {
        // Field-local x of the carpet this cell is on (stripes run across the length).
        const FieldPlacement& f = world_.fields()[lab == World::Carpet || lab == World::Line ? 0 : 1];
        const double fx = f.pose.to_robot({x, y}).x();
        double stripe = 0;
        if (k.stripe_m > 0) stripe = std::clamp(3.0 * std::sin(kPi * fx / k.stripe_m), -1.0, 1.0);
        const double g = 1 + k.stripe_contrast * stripe + k.texture * (grain + 0.6 * mottle);
        yy = carpet.y * g;
        u = carpet.u + 40 * k.texture * mottle, v = carpet.v - 30 * k.texture * mottle;
        if (lab == World::Line || lab == World::NeighbourLine) {
          const double wear = value_noise(seed ^ 2, x, y, 0.06) * 0.7 + 0.3 * (grain + 0.5);
          const double keep = wear < k.line_wear ? 0.35 + 0.4 * (grain + 0.5) : 1.0;  // worn: the carpet shows
          yy = yy + keep * (line.y * (1 + 0.4 * k.texture * grain) - yy);
          u = u + keep * (line.u - u), v = v + keep * (line.v - v);
        }
      }
      for (const SunPatch& p : k.sun) {
        const Eigen::Vector2d q = p.pose.to_robot({x, y});
        const double ex = std::clamp((p.length / 2 - std::abs(q.x())) / 0.05, 0.0, 1.0);
        const double ey = std::clamp((p.width / 2 - std::abs(q.y())) / 0.05, 0.0, 1.0);
        const double w = ex * ey * p.gain;
        if (w <= 0) continue;
        yy *= 1 + w;
        const double pale = 1 / (1 + 0.6 * w);
        u = 128 + (u - 128) * pale - 2 * w, v = 128 + (v - 128) * pale + 4 * w;
      }
      ground_[tiled(c, r, tx)] = {clamp8(static_cast<int>(std::lround(yy))), clamp8(static_cast<int>(std::lround(u))),
                                  clamp8(static_cast<int>(std::lround(v))), 0};
    }
  }
}

template <class Span, class Cell> void Renderer::shadow_of(const Solid& sd, Span&& span, Cell&& cell) const
{
  // The floor shadow of one solid along the key light: a floor point g is in shadow when the ray
  // g + s L meets the solid's ellipsoid (boxes: the ellipsoid through their faces, 1.2x), i.e. when
  // the part of its unit-sphere coordinates orthogonal to the light's is shorter than 1: a
  // quadratic form in (gx, gy), rasterised by row spans. Soft edge between 0.85 and 1.15 of that
  // radius (lamps are not points).
  const Eigen::Vector2d lo = world_.room_min();
  const Eigen::Matrix3d m = to_unit(sd, sd.kind == Solid::Box ? 1.2 : 1.0);
  const Eigen::Vector3d w = (m * light_).normalized();
  const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - w * w.transpose();
  const Eigen::Vector3d a = proj * m.col(0), b = proj * m.col(1), k0 = proj * (m * sd.centre);
  // Q(g) = |gx a + gy b - k0|^2 = g^T G g - 2 h.g + kk: an ellipse around g0 = G^-1 h.
  const double aa = a.dot(a), ab = a.dot(b), bb = b.dot(b), hx = a.dot(k0), hy = b.dot(k0), kk = k0.dot(k0);
  const double det = aa * bb - ab * ab;
  if (det <= 1e-12) return;
  const double gx0 = (bb * hx - ab * hy) / det, gy0 = (aa * hy - ab * hx) / det;
  const double room = kShadowEdge - (kk - (hx * gx0 + hy * gy0));
  if (room <= 0) return;
  const double ey = std::sqrt(room * aa / det);
  const int r0 = std::max(0, static_cast<int>((gy0 - ey - lo.y()) / kShadowCell));
  const int r1 = std::min(sh_rows_ - 1, static_cast<int>((gy0 + ey - lo.y()) / kShadowCell));
  for (int r = r0; r <= r1; ++r) {
    // This row's span: aa gx^2 + 2 gx (ab gy - hx) + (bb gy^2 - 2 hy gy + kk) <= edge.
    const double gy = lo.y() + (r + 0.5) * kShadowCell;
    const double bh = ab * gy - hx, cq = bb * gy * gy - 2 * hy * gy + kk;
    const double disc = bh * bh - aa * (cq - kShadowEdge);
    if (disc <= 0) continue;
    const double sq = std::sqrt(disc);
    const int c0 = std::max(0, static_cast<int>((((-bh - sq) / aa) - lo.x()) / kShadowCell));
    const int c1 = std::min(sh_cols_ - 1, static_cast<int>((((-bh + sq) / aa) - lo.x()) / kShadowCell));
    if (c0 > c1) continue;
    span(r, c0, c1);
    const float faa = static_cast<float>(aa), fb2 = static_cast<float>(2 * bh), fc = static_cast<float>(cq);
    float gx = static_cast<float>(lo.x() + (c0 + 0.5) * kShadowCell);
    for (int c = c0; c <= c1; ++c, gx += static_cast<float>(kShadowCell)) {
      const float q = (faa * gx + fb2) * gx + fc;
      if (q >= static_cast<float>(kShadowEdge)) continue;
      cell(c, r, q <= 0.85f ? 255 : static_cast<int>((static_cast<float>(kShadowEdge) - q) * (255.0f / 0.3f)));
    }
  }
}

void Renderer::bake_static_shadows()
{
  // Goals, boards, people and furniture do not move: their shadows are darkened into the baked
  // ground once (where a robot's shadow falls on one of them, the two darken each other).
  WorldState s;
  world_.at(0, s);
  world_.solids(s, solids_);
  const int stx = tiles(sh_cols_);
  std::vector<uint8_t> shade(ground_.size(), 0);
  for (const Solid& sd : solids_)
    if (sd.casts_shadow && is_static(sd))
      shadow_of(
          sd, [](int, int, int) {},
          [&](int c, int r, int v) {
            uint8_t& m = shade[tiled(c, r, stx)];
            m = static_cast<uint8_t>(std::max<int>(m, v));
          });
  for (size_t i = 0; i < ground_.size(); ++i) {
    if (!shade[i]) continue;
    GroundCell& g = ground_[i];
    int yy = g.y, u = g.u, v = g.v;
    shade_ground(shade[i], yy, u, v);
    g.y = static_cast<uint8_t>(yy), g.u = static_cast<uint8_t>(u), g.v = static_cast<uint8_t>(v);
  }
}

void Renderer::cast_shadows()
{
  // This frame's shadows of the robots and the ball into the ground's shade bytes; last frame's
  // spans back to lit first.
  const int stx = tiles(sh_cols_);
  for (const auto& sp : shadow_spans_)
    for (int c = sp[1]; c <= sp[2]; ++c) ground_[tiled(c, sp[0], stx)].shade = 0;
  shadow_spans_.clear();
  for (const Solid& sd : solids_) {
    if (!sd.casts_shadow || is_static(sd)) continue;
    shadow_of(
        sd,
        [&](int r, int c0, int c1) {
          shadow_spans_.push_back({r, c0, c1});
        },
        [&](int c, int r, int v) {
          uint8_t& m = ground_[tiled(c, r, stx)].shade;
          if (v > m) m = static_cast<uint8_t>(v);
        });
  }
}

void Renderer::shade_ground(int m, int& yy, int& u, int& v) const
{
  // Shadowed (m: 0 lit .. 255 full shadow): less light, and the chroma shrinks with it (the
  // sky-lit shade is greyer).
  const int f = 256 - ((m * shade_k_) >> 8), fc = 256 - ((m * shade_c_) >> 8);
  yy = (yy * f) >> 8;
  u = 128 + (((u - 128) * fc) >> 8);
  v = 128 + (((v - 128) * fc) >> 8);
}

void Renderer::jpeg_blocks(int step)
{
  // JPEG-like artefacts of a compressed camera stream: each 8x8 block's mean luma rounded to the
  // step (blocking), chroma pulled half-way to its 16x8 block's mean (chroma subsampling).
  for (int br = 0; br + 8 <= height_; br += 8) {
    for (int bc = 0; bc + 16 <= width_; bc += 16) {
      int sum[2] = {0, 0}, su = 0, sv = 0;
      for (int r = br; r < br + 8; ++r) {
        const uint8_t* px =
            yuv_.data() + (static_cast<size_t>(r) * static_cast<size_t>(width_) + static_cast<size_t>(bc)) * 3;
        for (int c = 0; c < 16; ++c) sum[c >> 3] += px[c * 3], su += px[c * 3 + 1], sv += px[c * 3 + 2];
      }
      int delta[2];
      for (int h = 0; h < 2; ++h) {
        const int mean = sum[h] / 64;
        delta[h] = (mean + step / 2) / step * step - mean;
      }
      const int mu = su / 128, mv = sv / 128;
      for (int r = br; r < br + 8; ++r) {
        uint8_t* px =
            yuv_.data() + (static_cast<size_t>(r) * static_cast<size_t>(width_) + static_cast<size_t>(bc)) * 3;
        for (int c = 0; c < 16; ++c) {
          px[c * 3] = clamp8(px[c * 3] + delta[c >> 3]);
          px[c * 3 + 1] = static_cast<uint8_t>((px[c * 3 + 1] + mu + 1) >> 1);
          px[c * 3 + 2] = static_cast<uint8_t>((px[c * 3 + 2] + mv + 1) >> 1);
        }
      }
    }
  }
}

void Renderer::wall_colour(const Eigen::Vector3d& p, bool x_wall, uint8_t* out, WallCache& cache) const
{
  // The venue: walls with people standing in front of them (a crowd band up to 1.85 m).
  const Scenario& sc = world_.scenario();
  const double s = x_wall ? p.y() : p.x();
  Yuv c = palette_[0];
  if (sc.crowd && p.z() < 1.85) {
    const double cell = 0.55;
    const double k = std::floor(s / cell);
    const double local = s - k * cell - cell / 2;
    const uint64_t key = static_cast<uint64_t>(static_cast<int64_t>(k)) * 2 + (x_wall ? 1 : 0);
    if (key != cache.key || !cache.valid) cache = {key, hash64(sc.seed ^ key), true};  // same person: same hash
    const uint64_t h = cache.hash;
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
  const GroundCell* ground = ground_.empty() ? nullptr : ground_.data();
  const int gtx = tiles(cols);
  const int grain_k = static_cast<int>(std::lround(80 * world_.scenario().look.texture));
  WallCache wall_cache;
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
          if (ground) {
            const GroundCell& col = ground[tiled(ci, ri, gtx)];
            int yy = col.y, u = col.u, v = col.v;
            if (const int m = col.shade) shade_ground(m, yy, u, v);
            // Carpet grain finer than the 1 cm cells (3 mm), from the jitter table.
            const uint32_t gi = static_cast<uint32_t>(static_cast<int>(x * 333.0f)) * 73856093u ^
                                static_cast<uint32_t>(static_cast<int>(y * 333.0f)) * 19349663u;
            px[0] = clamp8(yy + ((jitter[gi % kJitter] * grain_k) >> 2));
            px[1] = static_cast<uint8_t>(u);
            px[2] = static_cast<uint8_t>(v);
            dp[c] = t;
            continue;
          }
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
        wall_colour(p, tx < ty, px, wall_cache);
        dp[c] = static_cast<float>(tw);
      }
    }
  }
}

bool Renderer::screen_rect(const Solid& sd, const Eigen::Isometry3d& world_to_cam, const geometry::Intrinsics& in,
                           int& c0, int& c1, int& r0, int& r1) const
{
  c0 = 0, c1 = width_ - 1, r0 = 0, r1 = height_ - 1;
  if (sd.kind == Solid::Ellipsoid) {
    // Exact: planes through the camera centre tangent to the ellipsoid {c + A s, |s| <= 1} satisfy
    // n^T (A A^T - c c^T) n = 0; the image columns u and rows v are such planes.
    const Eigen::Vector3d c = world_to_cam * sd.centre;
    const Eigen::Matrix3d a = world_to_cam.linear() * sd.rot * sd.half.asDiagonal();
    if (c.x() - a.row(0).norm() > 1e-3) {
      const Eigen::Matrix3d m = a * a.transpose() - c * c.transpose();
      const double du = m(0, 1) * m(0, 1) - m(0, 0) * m(1, 1), dv = m(0, 2) * m(0, 2) - m(0, 0) * m(2, 2);
      if (du < 0 || dv < 0 || m(0, 0) >= 0) return false;
      const double ua = in.focal_px_x * (m(0, 1) + std::sqrt(du)) / m(0, 0),
                   ub = in.focal_px_x * (m(0, 1) - std::sqrt(du)) / m(0, 0);
      const double va = in.focal_px_y * (m(0, 2) + std::sqrt(dv)) / m(0, 0),
                   vb = in.focal_px_y * (m(0, 2) - std::sqrt(dv)) / m(0, 0);
      const double u0 = in.center_px_x - std::max(ua, ub), u1 = in.center_px_x - std::min(ua, ub);
      const double v0 = in.center_px_y - std::max(va, vb), v1 = in.center_px_y - std::min(va, vb);
      c0 = std::max(0, static_cast<int>(std::floor(u0)) - 1);
      c1 = std::min(width_ - 1, static_cast<int>(std::ceil(u1)) + 1);
      r0 = std::max(0, static_cast<int>(std::floor(v0)) - 1);
      r1 = std::min(height_ - 1, static_cast<int>(std::ceil(v1)) + 1);
      return c0 <= c1 && r0 <= r1;
    }
  }
  // From the projected corners of the solid's bounding box; a box crossing the plane just in
  // front of the camera is clipped there (its edges' crossings project far out but stay finite).
  constexpr double kNear = 1e-3;
  std::array<Eigen::Vector3d, 8> pc;
  int behind = 0;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner(i & 1 ? sd.half.x() : -sd.half.x(), i & 2 ? sd.half.y() : -sd.half.y(),
                                 i & 4 ? sd.half.z() : -sd.half.z());
    pc[static_cast<size_t>(i)] = world_to_cam * (sd.centre + sd.rot * corner);
    behind += pc[static_cast<size_t>(i)].x() <= kNear;
  }
  if (behind == 8) return false;
  double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
  auto add = [&](const Eigen::Vector3d& p) {
    const double u = in.center_px_x - in.focal_px_x * p.y() / p.x();
    const double v = in.center_px_y - in.focal_px_y * p.z() / p.x();
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  };
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d& p = pc[static_cast<size_t>(i)];
    if (p.x() > kNear) add(p);
    if (behind == 0) continue;
    for (int k = 0; k < 3; ++k) {
      const int j = i | (1 << k);
      if (j == i) continue;
      const Eigen::Vector3d& q = pc[static_cast<size_t>(j)];
      if ((p.x() > kNear) == (q.x() > kNear)) continue;
      add(p + (q - p) * ((2 * kNear - p.x()) / (q.x() - p.x())));  // the crossing, just in front
    }
  }
  const double lim = 1e7;  // far outside the image: clip before converting to int
  u0 = std::clamp(u0, -lim, lim), u1 = std::clamp(u1, -lim, lim), v0 = std::clamp(v0, -lim, lim),
  v1 = std::clamp(v1, -lim, lim);
  c0 = std::max(0, static_cast<int>(std::floor(u0)) - 1);
  c1 = std::min(width_ - 1, static_cast<int>(std::ceil(u1)) + 1);
  r0 = std::max(0, static_cast<int>(std::floor(v0)) - 1);
  r1 = std::min(height_ - 1, static_cast<int>(std::ceil(v1)) + 1);
  return c0 <= c1 && r0 <= r1;
}

void Renderer::draw_ellipsoid(const Solid& sd, const Eigen::Vector3d& o, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& bu, const Eigen::Vector3d& bv, int c0, int c1, int r0, int r1)
{
  // In the ellipsoid's unit-sphere coordinates the ray q0 + t w hits where |q0 + t w| = 1; w is
  // linear in the column. Shading: ambient plus Lambert on the key light, and the self-shadow of
  // the body's casters (torso, head, pelvis) on the ray towards the light.
  const Look& look = world_.scenario().look;
  const Eigen::Matrix3d m = to_unit(sd);
  const Eigen::Vector3d q0 = m * (o - sd.centre);
  const Eigen::Vector3d wu = m * bu, wv = m * bv, wa = m * a;
  const float qx = static_cast<float>(q0.x()), qy = static_cast<float>(q0.y()), qz = static_cast<float>(q0.z());
  const float cc = qx * qx + qy * qy + qz * qz - 1.0f;
  const float sux = static_cast<float>(wu.x()), suy = static_cast<float>(wu.y()), suz = static_cast<float>(wu.z());
  // Normal in world coordinates of a unit-sphere point q: rot * (q / half), normalised; n . L =
  // q . (nm^T L) / |nm q|.
  const Eigen::Matrix3f nm = (sd.rot * sd.half.cwiseInverse().asDiagonal()).cast<float>();
  const Eigen::Vector3f ln = nm.transpose() * light_.cast<float>();
  const float self = static_cast<float>(look.self_shadow);
  // Casters in their unit-sphere coordinates: the hit o + t d is co + t (ca + c cbu + r cbv) there,
  // the ray towards the light ww.
  struct Caster {
    Eigen::Vector3f co, ca, cbu, cbv, ww;
    float a2;
  };
  std::array<Caster, 4> casters;
  int ncast = 0;
  if (self > 0 && sd.casters >= 0) {
    ncast = std::min<int>(sd.n_casters, 4);
    for (int k = 0; k < ncast; ++k) {
      const Solid& cs = solids_[static_cast<size_t>(sd.casters + k)];
      const Eigen::Matrix3d cm = to_unit(cs);
      Caster& cc2 = casters[static_cast<size_t>(k)];
      cc2.co = (cm * (o - cs.centre)).cast<float>();
      cc2.ca = (cm * a).cast<float>();
      cc2.cbu = (cm * bu).cast<float>();
      cc2.cbv = (cm * bv).cast<float>();
      cc2.ww = (cm * light_).cast<float>();
      cc2.a2 = cc2.ww.squaredNorm();
    }
  }
  const float y = sd.colour.y;
  for (int r = r0; r <= r1; ++r) {
    uint8_t* row_px = yuv_.data() + static_cast<size_t>(r) * static_cast<size_t>(width_) * 3;
    float* row_d = depth_.data() + static_cast<size_t>(r) * static_cast<size_t>(width_);
    const Eigen::Vector3d w0 = wa + wv * r + wu * c0;
    float wx = static_cast<float>(w0.x()), wy = static_cast<float>(w0.y()), wz = static_cast<float>(w0.z());
    for (int c = c0; c <= c1; ++c, wx += sux, wy += suy, wz += suz) {
      const float aa = wx * wx + wy * wy + wz * wz, b = qx * wx + qy * wy + qz * wz;
      const float disc = b * b - aa * cc;
      if (disc < 0) continue;
      const float t = (-b - std::sqrt(disc)) / aa;
      if (!(t > 0) || t >= row_d[c]) continue;
      row_d[c] = t;
      const Eigen::Vector3f q(qx + t * wx, qy + t * wy, qz + t * wz);
      const float nl = q.dot(ln) / (nm * q).norm();
      float shade = 0.62f + 0.45f * std::max(0.0f, nl);
      if (ncast > 0 && nl > 0) {
        const float fc = static_cast<float>(c), fr = static_cast<float>(r);
        for (int k = 0; k < ncast; ++k) {
          const Caster& cs = casters[static_cast<size_t>(k)];
          const Eigen::Vector3f qq = cs.co + t * (cs.ca + fc * cs.cbu + fr * cs.cbv);
          const float bb = qq.dot(cs.ww), c2 = qq.squaredNorm() - 1;
          if (bb < 0 && bb * bb - cs.a2 * c2 >= 0) {
            shade -= self * (0.45f * nl + 0.1f);
            break;
          }
        }
      }
      uint8_t* px = row_px + static_cast<size_t>(c) * 3;
      px[0] = clamp8(static_cast<int>(y * shade));
      px[1] = sd.colour.u;
      px[2] = sd.colour.v;
    }
  }
}

void Renderer::draw_solid(const Solid& sd, const Eigen::Isometry3d& cam_to_world, const geometry::CameraMatrix& cm,
                          const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& bu,
                          const Eigen::Vector3d& bv)
{
  (void)cm;
  const Eigen::Isometry3d world_to_cam = cam_to_world.inverse();
  int c0 = 0, c1 = 0, r0 = 0, r1 = 0;
  if (!screen_rect(sd, world_to_cam, cm.intrinsics, c0, c1, r0, r1)) return;

  if (sd.kind == Solid::Ellipsoid) {
    draw_ellipsoid(sd, o, a, bu, bv, c0, c1, r0, r1);
    return;
  }
  const Eigen::Matrix3d inv = sd.rot.transpose();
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
  std::array<uint64_t, 1024> magic{};
  for (size_t n = 1; n < magic.size(); ++n) magic[n] = ((uint64_t{1} << 40) + n - 1) / n;
  if (width_ >= static_cast<int>(magic.size())) throw std::logic_error("blur_rows: image wider than 1023 px");
  // A sliding window over a copy of each row (row_sum_ holds the copy): the sum of columns a..b-1
  // around c, clipped at the borders.
  for (int r = 0; r < height_; ++r) {
    uint8_t* px = yuv_.data() + static_cast<size_t>(r) * static_cast<size_t>(width_) * 3;
    int32_t* src = row_sum_.data();
    for (int i = 0; i < width_ * 3; ++i) src[i] = px[i];
    const uint64_t full = magic[static_cast<size_t>(std::min(width_, 2 * half + 1))];
    for (int k = 0; k < 3; ++k) {
      // Division by the window length as a multiplication: floor(x * ceil(2^40 / n) / 2^40) is
      // x / n exactly while x * n < 2^40 (x <= 255 * 1023 here).
      auto put = [&](int c, int32_t sum, uint64_t m) {
        px[c * 3 + k] = static_cast<uint8_t>((static_cast<uint64_t>(sum) * m) >> 40);
      };
      int a = 0, b = std::min(width_, half + 1), c = 0;
      int32_t sum = 0;
      for (int j = 0; j < b; ++j) sum += src[j * 3 + k];
      for (; c < width_ && c <= half; ++c) {  // the window grows from the left border
        for (const int nb = std::min(width_, c + half + 1); b < nb;) sum += src[(b++) * 3 + k];
        put(c, sum, magic[static_cast<size_t>(b - a)]);
      }
      if (c + half + 1 <= width_) {  // inside: the window slides, its length is 2 half + 1
        for (; c + half + 1 <= width_; ++c) {
          sum += src[(c + half) * 3 + k] - src[(c - half - 1) * 3 + k];
          put(c, sum, full);
        }
        a = c - half - 1, b = c + half;
      }
      for (; c < width_; ++c) {  // it shrinks at the right border
        for (const int na = c - half; a < na;) sum -= src[(a++) * 3 + k];
        put(c, sum, magic[static_cast<size_t>(b - a)]);
      }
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
  world_.solids(s, solids_);
  if (shadows_) cast_shadows();
  background(o, a, bu, bv);
  for (const Solid& sd : solids_) draw_solid(sd, cam, cm, o, a, bu, bv);

  const Scenario& sc = world_.scenario();
  if (sc.motion_blur) {
    const double rate = std::abs(s.head_yaw_rate + s.robot_velocity.theta);
    const int len = static_cast<int>(std::lround(rate * sc.exposure_s * in.focal_px_x));
    if (len >= 2) blur_rows(len);
  }
  if (sc.look.jpeg_step >= 1) jpeg_blocks(static_cast<int>(std::lround(sc.look.jpeg_step)));
  // Lighting gain and white balance as lookup tables, then seeded noise, packed to YUYV.
  std::array<uint8_t, 256> gain{};
  for (int i = 0; i < 256; ++i) gain[static_cast<size_t>(i)] = clamp8(static_cast<int>(std::lround(i * s.brightness)));
  const int wu = static_cast<int>(std::lround(s.white_balance_u));
  const int wv = static_cast<int>(std::lround(s.white_balance_v));
  const uint64_t h = hash64(sc.seed ^ hash64(frame_index));
  uint32_t ni = static_cast<uint32_t>(h);
  const uint32_t step = static_cast<uint32_t>(h >> 32) | 1u;  // odd: visits the whole table
  const int16_t* nz = noise_.data();
  auto noise = [&] {  // the next value of the seeded table (in order: n1, n2, n3 per pixel pair)
    const int n = nz[ni & 0xFFFF];
    ni += step;
    return n;
  };
  const uint8_t* src = yuv_.data();
  const size_t pairs = static_cast<size_t>(width_) * static_cast<size_t>(height_) / 2;
  if (sc.look.enabled) {
    // Over-exposure: where the gain drives luma towards white the sensor saturates in all three
    // channels, so the chroma fades (linearly from 240 to 255 of the brighter pixel's luma).
    std::array<int, 256> pale{};
    for (int i = 0; i < 256; ++i) pale[static_cast<size_t>(i)] = i <= 240 ? 256 : (255 - i) * 256 / 15;
    for (size_t i = 0; i < pairs; ++i, src += 6, out += 4) {
      const int n1 = noise(), n2 = noise(), n3 = noise();
      const int y1 = gain[src[0]], y2 = gain[src[3]];
      const int f = pale[static_cast<size_t>(std::max(y1, y2))];
      out[0] = clamp8(y1 + n1 / 4);
      out[1] = clamp8(128 + ((((src[1] + src[4]) >> 1) - 128 + wu) * f >> 8) + n3 / 8);
      out[2] = clamp8(y2 + n2 / 4);
      out[3] = clamp8(128 + ((((src[2] + src[5]) >> 1) - 128 + wv) * f >> 8) - n3 / 8);
    }
    return;
  }
  for (size_t i = 0; i < pairs; ++i, src += 6, out += 4) {
    const int n1 = noise(), n2 = noise(), n3 = noise();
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

  // Occlusion of the edge: the boundary pixel's ray against the solids whose screen rectangle
  // holds it, nearer than the carpet.
  world_.solids(s, solids_);
  rects_.resize(solids_.size());
  for (size_t k = 0; k < solids_.size(); ++k) {
    auto& rc = rects_[k];
    if (!screen_rect(solids_[k], world_to_cam, in, rc[0], rc[1], rc[2], rc[3])) rc = {1, 0, 1, 0};
  }
  gt.boundary_hidden.assign(static_cast<size_t>(width_), 0);
  for (int c = 0; c < width_; ++c) {
    const int row = gt.boundary_row[static_cast<size_t>(c)];
    if (row < 0 || row >= height_) continue;
    const Eigen::Vector3d d = a0 + bu * (c + 0.5) + bv * (row + 0.5);
    if (d.z() >= 0) continue;
    const double t_ground = -o.z() / d.z();
    for (size_t k = 0; k < solids_.size(); ++k) {
      const auto& rc = rects_[k];
      if (c < rc[0] || c > rc[1] || row < rc[2] || row > rc[3]) continue;
      if (ray_hit(solids_[k], o, d) < t_ground) {
        gt.boundary_hidden[static_cast<size_t>(c)] = 1;
        break;
      }
    }
  }

  // Obstacles: ground position, its projection, and the clipped box of all its solids (boxes by
  // their corners, ellipsoids by their exact outline).
  gt.obstacles.resize(s.obstacles.size());
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    ObstacleTruth& t = gt.obstacles[i];
    const ObstacleState& ob = s.obstacles[i];
    t.id = ob.id;
    t.posture = ob.posture;
    t.position_field = {ob.pose.x, ob.pose.y};
    t.position_robot = s.robot.to_robot(t.position_field);
    Eigen::Vector2d foot;
    t.foot_image = project({ob.pose.x, ob.pose.y, 0.0}, foot) ? foot : Eigen::Vector2d(-1, -1);
    double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
    for (size_t k = 0; k < solids_.size(); ++k) {
      const Solid& sd = solids_[k];
      if (sd.obstacle != static_cast<int32_t>(i)) continue;
      if (sd.kind == Solid::Ellipsoid) {
        const Eigen::Vector3d c = world_to_cam * sd.centre;
        const Eigen::Matrix3d am = world_to_cam.linear() * sd.rot * sd.half.asDiagonal();
        if (c.x() - am.row(0).norm() > 1e-3) {
          // The outline's exact extent (screen_rect's tangent planes, unrounded, unclipped).
          const Eigen::Matrix3d m = am * am.transpose() - c * c.transpose();
          const double du = std::sqrt(std::max(0.0, m(0, 1) * m(0, 1) - m(0, 0) * m(1, 1)));
          const double dv = std::sqrt(std::max(0.0, m(0, 2) * m(0, 2) - m(0, 0) * m(2, 2)));
          const double ua = in.focal_px_x * (m(0, 1) + du) / m(0, 0), ub = in.focal_px_x * (m(0, 1) - du) / m(0, 0);
          const double va = in.focal_px_y * (m(0, 2) + dv) / m(0, 0), vb = in.focal_px_y * (m(0, 2) - dv) / m(0, 0);
          u0 = std::min(u0, in.center_px_x - std::max(ua, ub)), u1 = std::max(u1, in.center_px_x - std::min(ua, ub));
          v0 = std::min(v0, in.center_px_y - std::max(va, vb)), v1 = std::max(v1, in.center_px_y - std::min(va, vb));
          continue;
        }
      }
      for (int k2 = 0; k2 < 8; ++k2) {
        const Eigen::Vector3d corner(k2 & 1 ? sd.half.x() : -sd.half.x(), k2 & 2 ? sd.half.y() : -sd.half.y(),
                                     k2 & 4 ? sd.half.z() : -sd.half.z());
        Eigen::Vector2d px;
        if (!project(sd.centre + sd.rot * corner, px)) continue;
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
