// The image-space path (issue 17): obstacles in an image whose camera pose is unknown or doubtful.
// Every rule of process() is metric (100 mm grid rows, the cross's size from the line width, the
// 0.2 m height check, the hand area, widths in metres) and so only as right as the pose: with a
// guessed pose they are wrong by a factor 2-5 for far robots. Here the scale comes from the image:
// dist, the rows between an obstacle's foot and the field boundary above it in its column.
//
// Why dist is a scale: a camera h above flat ground sees a point d away (d_far for the field's far
// edge) f * h * (1/d - 1/d_far) rows below the boundary, and an object H tall at d is f * H / d
// rows tall. So an object's height in rows over its dist is H / h / (1 - d / d_far) >= H / h: a
// robot (H 0.57 m, h about 0.5 m) is at least as tall as dist, its legs alone about 0.6 dist,
// while a field line's thickness or a ball is a small share of it (except at the far edge).
// Widths scale the same way: W / h / (1 - d / d_far) >= W / h.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "services/visual_obstacles/visual_obstacles.hpp"

namespace naostack::visual_obstacles {

namespace {

// The boundary row of column x (row 0 where it is above the image or unknown).
inline int boundary_row(std::span<const float> boundary, int x)
{
  const float b = boundary[static_cast<size_t>(x)];
  return b > 0 ? static_cast<int>(std::ceil(b)) : 0;
}

}  // namespace

const Result& Detector::process_image_space(const color::YuyvView& img, int camera, std::span<const float> boundary)
{
  begin_frame(img, camera, boundary);
  // Nothing to stitch with: an image without a pose has no odometry either.
  stitch_.clear();
  lower_seen_.clear();
  if (boundary.empty()) return r_;  // no field known: nothing stands on it
  image_space_columns(img, boundary);
  img_clusters_.clear();
  image_space_clusters(img, boundary);
  image_space_hands(img, boundary);
  std::sort(r_.obstacles.begin(), r_.obstacles.end(),
            [](const Obstacle& a, const Obstacle& b) { return a.foot_image.y() > b.foot_image.y(); });
  return r_;
}

// Per column, from the bottom up: each non-green run in turn, its foot the run's lowest row,
// scanned up bridging short green gaps. A run cut by the bottom border (too little green below
// it) is no obstacle but, when tall, something nearer than the image shows (hand removal); of
// the runs standing on green the first tall for its dist is the column's obstacle, one that is
// not (a line, a ball) is passed and the next one above tried, up to the boundary's margin.
void Detector::image_space_columns(const color::YuyvView& img, std::span<const float> boundary)
{
  const int w = img.width, h = img.height;
  const int step = p_.image_column_spacing_px;
  const int cols = (w - step / 2 + step - 1) / step;
  img_foot_.assign(static_cast<size_t>(std::max(0, cols)), -1);
  img_top_.assign(static_cast<size_t>(std::max(0, cols)), -1);
  img_edge_.assign(static_cast<size_t>(std::max(0, cols)), 0);
  img_cut_top_.assign(static_cast<size_t>(std::max(0, cols)), -1);
  img_margin_.assign(static_cast<size_t>(std::max(0, cols)), 0);
  // The edge's own depth: per column, the rows from the boundary down to where solid green
  // starts (image_edge_green_px green rows in a row). A blurred edge, a shadow or a dark strip
  // along the carpet's edge lies between the two and is not green; a robot standing in front of
  // the edge hides it in its own columns, so a column's margin is a low quantile of the depths
  // of the columns around it (image_edge_window_px either side).
  const int eg = p_.image_edge_green_px;
  for (int c = 0; c < cols; ++c) {
    const int x = step / 2 + c * step;
    int r = boundary_row(boundary, x), run = 0;
    const int yb = r;
    for (; r < h && run < eg; ++r) run = green_.is_green(img, x, r) ? run + 1 : 0;
    img_edge_[static_cast<size_t>(c)] = run >= eg ? r - eg - yb : h - yb;
  }
  const int g = p_.image_foot_green_px;
  for (int c = 0; c < cols; ++c) {
    const int x = step / 2 + c * step;
    const int yb = boundary_row(boundary, x);
    const int margin = p_.boundary_foot_margin_px;
    int y = h - 1;
    while (y >= 0) {
      // Through green up to the next non-green row: a foot if it stands on green, i.e. the green
      // below it is longer than a gap the scan up would bridge (or reaches the bottom border).
      // Non-green specks of at most image_bridge_min_px rows in it are colour noise (a dark
      // carpet), not feet.
      int green_below = 0;
      while (y >= 0) {
        if (green_.is_green(img, x, y)) {
          --y;
          ++green_below;
          continue;
        }
        int k = 1;
        while (k <= p_.image_bridge_min_px && y - k >= 0 && !green_.is_green(img, x, y - k)) ++k;
        if (green_below == 0 || k > p_.image_bridge_min_px || y - k < 0) break;
        y -= k;
        green_below += k;
      }
      if (y < 0) break;
      const int foot = y;
      const int dist = foot + 1 - yb;
      if (dist < margin || dist < 1) break;  // robots do not stand on the edge
      const int bridge = std::max(p_.image_bridge_min_px, static_cast<int>(std::lround(p_.image_bridge_share * dist)));
      const bool stands = green_below >= g && (green_below > bridge || foot + green_below >= h - 1);
      // A gap is bridged only when it is no longer than the non-green seen below it: a small
      // blob (a dark image corner, a line) and a robot above it beyond the green are not one.
      int top = foot, run = 0;
      for (int r = foot - 1; r >= 0; --r) {
        if (green_.is_green(img, x, r)) {
          if (++run > std::min(bridge, std::max(p_.image_bridge_min_px, foot - top + 1))) break;
        } else {
          run = 0;
          top = r;
        }
      }
      y = top - 1;
      // Something cut by the bottom border (its foot in the last rows) is only kept as nearer than
      // the image shows when it is tall (a close robot's legs), for hand removal.
      const bool cut = !stands && foot + green_below >= h - 1;  // too few green rows below it to stand on
      if (!stands && !cut) continue;                            // a gap in something taller
      bool tall = foot - top + 1 >= p_.image_min_height_share * dist;
      if (!tall) {
        // Or mostly not green over the rows it must cover: a robot's legs and body with gaps
        // between them (a green cast, a jersey the carpet's colour, the gap between its legs).
        const int need = static_cast<int>(std::ceil(p_.image_min_height_share * dist));
        const int r0 = std::max(0, foot - need + 1);
        int non_green = 0;
        for (int r = r0; r <= foot; ++r) non_green += green_.is_green(img, x, r) ? 0 : 1;
        tall = non_green >= p_.image_fill_share * (foot - r0 + 1);
      }
      if (!stands) {
        if (tall) img_cut_top_[static_cast<size_t>(c)] = top;
        continue;
      }
      ++r_.stats.spots;
      if (tall) {
        img_foot_[static_cast<size_t>(c)] = foot;
        img_top_[static_cast<size_t>(c)] = top;
        break;
      }
      ++r_.stats.too_low;
    }
  }
  // The edge's margin per standing column: a low quantile of the depths of the columns around it,
  // image_edge_window_px either side, or twice its dist where that is wider (a robot hides the
  // edge in its own columns; a close robot is about half its dist wide). A foot not that far below
  // the boundary is on the edge's blur or strip.
  for (int c = 0; c < cols; ++c) {
    const int foot = img_foot_[static_cast<size_t>(c)];
    if (foot < 0) continue;
    const int dist = foot + 1 - boundary_row(boundary, step / 2 + c * step);
    const int half = std::max(p_.image_edge_window_px, 2 * dist) / step;
    edge_buf_.assign(img_edge_.begin() + std::max(0, c - half), img_edge_.begin() + std::min(cols - 1, c + half) + 1);
    int margin = p_.boundary_foot_margin_px;
    if (!edge_buf_.empty()) {
      const size_t q = static_cast<size_t>(std::floor(p_.image_edge_quantile * (edge_buf_.size() - 1)));
      std::nth_element(edge_buf_.begin(), edge_buf_.begin() + static_cast<long>(q), edge_buf_.end());
      margin += edge_buf_[q];
    }
    img_margin_[static_cast<size_t>(c)] = margin;
    if (dist < margin) {
      img_foot_[static_cast<size_t>(c)] = -1;
      ++r_.stats.no_foot;
    }
  }
}

// Neighbouring columns (at most one column between them, or up to image_notch_share of dist of
// columns without a foot when the feet go on beyond them: the gap between the legs) whose feet
// lie within image_join_share of dist of the obstacle's lowest foot are one obstacle. Columns
// whose foot lies higher (the gap between a robot's legs scanned from the crotch, an arm) join
// when the
// obstacle's feet go on beyond them within image_notch_share of dist; a foot lower than the
// obstacle's is something nearer in front of it and starts the next one. The obstacle's foot is
// the lowest foot, its column the mean of the columns whose feet lie within
// image_foot_tolerance_share of dist of it (the near outline of its feet).
void Detector::image_space_clusters(const color::YuyvView& img, std::span<const float> boundary)
{
  const int step = p_.image_column_spacing_px;
  const int cols = static_cast<int>(img_foot_.size());
  auto col_x = [&](int k) { return step / 2 + k * step; };
  auto dist_at = [&](int k, int foot) { return std::max(1, foot + 1 - boundary_row(boundary, col_x(k))); };
  for (int c = 0; c < cols;) {
    if (img_foot_[static_cast<size_t>(c)] < 0) {
      ++c;
      continue;
    }
    const int first = c;
    int last = c;
    int top = img_top_[static_cast<size_t>(c)], foot = img_foot_[static_cast<size_t>(c)];
    int count = 1;
    for (int k = c + 1; k < cols; ++k) {
      const int f = img_foot_[static_cast<size_t>(k)];
      // Columns without a foot between the legs (green up to the crotch, or beyond the image's
      // top) are bridged up to image_notch_share of dist when the feet go on beyond them
      // (or image_leg_gap_share of the obstacle's width so far, one leg: the gap between a robot's
      // legs is about as wide as a leg, and dist is only a lower bound where the boundary is above
      // the image).
      const double gap_px =
          std::max(p_.image_notch_share * dist_at(last, foot), p_.image_leg_gap_share * (last - first + 1) * step);
      const int gap = std::max(1, static_cast<int>(gap_px / step));
      if (k > last + 1 + gap) break;
      if (f < 0) continue;
      if (k > last + 2 && std::abs(f - foot) > std::max(2.0, p_.image_join_share * dist_at(k, foot))) break;
      const double join = std::max(2.0, p_.image_join_share * dist_at(k, foot));
      if (f > foot + join) break;  // nearer: the next obstacle
      if (f < foot - join) {
        // Higher: a notch if the feet go on beyond it.
        const int notch_end =
            k + std::max(2, static_cast<int>(std::lround(p_.image_notch_share * dist_at(k, foot) / step)));
        int back = -1;
        for (int j = k + 1; j < cols && j <= notch_end; ++j) {
          const int fj = img_foot_[static_cast<size_t>(j)];
          if (fj >= 0 && std::abs(fj - foot) <= join) {
            back = j;
            break;
          }
        }
        if (back < 0) break;
        for (int j = k; j <= back; ++j)
          if (img_foot_[static_cast<size_t>(j)] >= 0) {
            top = std::min(top, img_top_[static_cast<size_t>(j)]);
            ++count;
          }
        foot = std::max(foot, img_foot_[static_cast<size_t>(back)]);
        last = back;
        k = back;
        continue;
      }
      last = k;
      top = std::min(top, img_top_[static_cast<size_t>(k)]);
      foot = std::max(foot, f);
      ++count;
    }
    c = last + 1;
    const int x_first = col_x(first), x_last = col_x(last);
    const int dist = std::max(1, foot + 1 - boundary_row(boundary, (x_first + x_last) / 2));
    const double tol = std::max(1.0, p_.image_foot_tolerance_share * dist);
    double sum_x = 0;
    int n = 0;
    for (int k = first; k <= last; ++k) {
      const int f = img_foot_[static_cast<size_t>(k)];
      if (f >= 0 && f >= foot - tol) {
        sum_x += step / 2 + k * step + 0.5;
        ++n;
      }
    }
    const int width = x_last - x_first + step;
    const bool cut_by_side = x_first - step < 0 || x_last + step >= img.width;
    if (width < p_.image_min_width_px || width < p_.image_min_width_share * dist ||
        (cut_by_side && width < p_.image_border_width_share * dist)) {
      ++r_.stats.narrow;
      continue;
    }
    if (width > p_.image_max_width_share * dist) {
      ++r_.stats.wide;
      continue;
    }
    // Field green beside the foot on one side at least (process()'s rule, in pixels): a window
    // as wide as half the obstacle, over the rows just above its foot.
    FootEnd ends[2];
    ends[0] = {x_first - step / 2, static_cast<double>(foot), 0.0};
    ends[1] = {x_last + step / 2, static_cast<double>(foot), 0.0};
    // Field green beside the foot (process()'s rule, in pixels; on both sides with
    // image_green_both_sides: without a metric scale, a dark or blurred strip along the far
    // edge is told from a robot standing on the carpet by the carpet on either side): a square
    // half as wide as the obstacle, from its foot up, at most up to the edge's margin. Beside a
    // robot near the far edge the carpet is seen up to the edge; a dark or blurred strip along
    // the edge goes on beside itself.
    const int window = std::max(4, width / 2);
    const int band = std::max(3, std::min(window, dist - p_.boundary_foot_margin_px));
    if (!green_beside_foot(img, ends, window, band, p_.image_green_both_sides)) {
      ++r_.stats.off_field;
      continue;
    }
    Obstacle o;
    o.foot_image = {sum_x / std::max(1, n), foot + 1.0};
    o.center_image = {(x_first + x_last) / 2.0 + 0.5, (top + foot) / 2.0 + 0.5};
    o.foot_field = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    o.width_m = std::numeric_limits<double>::quiet_NaN();
    o.height_m = std::numeric_limits<double>::quiet_NaN();
    o.camera = r_.camera;
    o.spots = count;
    o.image_only = true;
    if (r_.obstacles.size() < static_cast<size_t>(max_obstacles)) {
      r_.obstacles.push_back(o);
      img_clusters_.push_back({x_first - step / 2, x_last + step / 2, top, foot, dist});
    }
  }
}

// §2.2 hand removal in the image: from the lowest foot up, an obstacle whose foot lies higher than
// a nearer one's, inside that one's rows and within image_hand_reach_share of its dist beside it,
// and joined to it along its foot rows (non-green between them, gaps up to its own bridge), is
// that robot's arm, hand or the underside of its torso: removed.
void Detector::image_space_hands(const color::YuyvView& img, std::span<const float> boundary)
{
  // Columns cut by the bottom border belong to something nearer than the image shows (a close
  // robot's legs): runs of them ban like obstacles with their foot at the bottom border (§2.2:
  // spots cut by the bottom border ban too), and are not reported.
  const size_t n = r_.obstacles.size();
  const int step = p_.image_column_spacing_px;
  const int cols = static_cast<int>(img_cut_top_.size());
  for (int c = 0; c < cols;) {
    if (img_cut_top_[static_cast<size_t>(c)] < 0) {
      ++c;
      continue;
    }
    int last = c, top = img_cut_top_[static_cast<size_t>(c)];
    for (int k = c + 1; k < cols && k <= last + 2; ++k)
      if (img_cut_top_[static_cast<size_t>(k)] >= 0) {
        last = k;
        top = std::min(top, img_cut_top_[static_cast<size_t>(k)]);
      }
    const int x_first = step / 2 + c * step - step / 2, x_last = step / 2 + last * step + step / 2;
    const int yb = boundary_row(boundary, std::clamp((x_first + x_last) / 2, 0, img.width - 1));
    img_clusters_.push_back({x_first, x_last, top, img.height, std::max(1, img.height - yb)});
    c = last + 1;
  }
  const size_t all = img_clusters_.size();
  order_.clear();
  for (size_t i = 0; i < all; ++i) order_.push_back(static_cast<int>(i));
  std::sort(order_.begin(), order_.end(), [&](int a, int b) {
    return img_clusters_[static_cast<size_t>(a)].foot > img_clusters_[static_cast<size_t>(b)].foot;
  });
  parent_.assign(all, 0);  // 1: removed
  for (size_t ia = 0; ia < all; ++ia) {
    const size_t a = static_cast<size_t>(order_[ia]);
    if (parent_[a]) continue;
    const ImageCluster& A = img_clusters_[a];
    const double join = std::max(2.0, p_.image_join_share * A.dist);
    const int reach = static_cast<int>(std::lround(p_.image_hand_reach_share * A.dist));
    for (size_t ib = ia + 1; ib < all; ++ib) {
      const size_t b = static_cast<size_t>(order_[ib]);
      const ImageCluster& B = img_clusters_[b];
      if (b >= n || parent_[b] || B.foot > A.foot - join || B.foot < A.top) continue;
      if (B.x_last < A.x_first - reach || B.x_first > A.x_last + reach) continue;
      bool joined = B.x_last >= A.x_first && B.x_first <= A.x_last;
      // Gaps as the scan up bridges them at B's own dist (process(): hand_bridge_m at the spot's
      // own foot distance).
      const int bridge =
          std::max(p_.image_bridge_min_px, static_cast<int>(std::lround(p_.image_bridge_share * B.dist)));
      // Along rows just above B's foot, from B's side facing A to A.
      const int from = B.x_last < A.x_first ? B.x_last : B.x_first;
      const int to = B.x_last < A.x_first ? A.x_first : A.x_last;
      const int dir = to >= from ? 1 : -1;
      for (int r = std::max(0, B.foot - 3); !joined && r <= B.foot; ++r) {
        int run = 0;
        bool ok = true;
        for (int x = from; x != to && x >= 0 && x < img.width; x += dir) {
          if (green_.is_green(img, x, r)) {
            if (++run > bridge) {
              ok = false;
              break;
            }
          } else {
            run = 0;
          }
        }
        joined = ok;
      }
      if (!joined) continue;
      parent_[b] = 1;
      ++r_.stats.hands;
    }
  }
  size_t k = 0;
  for (size_t i = 0; i < n; ++i)
    if (!parent_[i]) r_.obstacles[k++] = r_.obstacles[i];
  r_.obstacles.resize(k);
}

}  // namespace naostack::visual_obstacles
