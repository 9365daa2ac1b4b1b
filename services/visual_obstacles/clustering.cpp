// §2.2 clustering: spots whose foot points are close are one obstacle; centre of mass per cluster.
// The steps of Detector::cluster(): union-find over the spots' foot points, one accumulator per
// cluster (with a lower-image stitch candidate's sides), the near outline of each cluster's feet,
// and the obstacles (or stitch candidates) the clusters give.
#include "services/visual_obstacles/visual_obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "services/visual_obstacles/detector_geometry.hpp"

namespace naostack::visual_obstacles {

namespace {

using detail::camera_ground;
using geometry::CameraMatrix;

// Depth on the ground of the band beside an obstacle's feet that must be green (four field-line
// widths: a line under the feet cannot fill it).
constexpr double kFootBandDepthM = 0.2;

// Where the ray through `px` passes the vertical plane through the foot point, facing the camera,
// on the ground: the obstacle's side seen at that pixel, at the foot's distance.
std::optional<Eigen::Vector2d> on_foot_plane(const CameraMatrix& cm, const Eigen::Vector2d& px,
                                             const Eigen::Vector2d& foot)
{
  const Eigen::Vector3d c = cm.position();
  const Eigen::Vector3d r = geometry::pixel_ray(cm, px);
  const Eigen::Vector2d v(foot.x() - c.x(), foot.y() - c.y());
  const double along = r.x() * v.x() + r.y() * v.y();
  if (along <= 1e-9) return std::nullopt;
  const double t = v.squaredNorm() / along;
  return Eigen::Vector2d(c.x() + t * r.x(), c.y() + t * r.y());
}

// Ground width between two image columns at an image row (pixels -> metres on the field).
double ground_width(const CameraMatrix& cm, double u0, double u1, double v)
{
  const auto a = geometry::image_to_field(cm, {u0, v});
  const auto b = geometry::image_to_field(cm, {u1, v});
  if (!a || !b) return 0.0;
  return (*a - *b).norm();
}

}  // namespace

bool Detector::green_beside_foot(const color::YuyvView& img, const FootEnd ends[2], int window, int band,
                                 bool both) const
{
  // The obstacle's last rows, just left and right of it, following its foot outline on from
  // either end: green on at least one side (both: on each side inside the image). A strip of
  // venue floor above a straight carpet edge continues along the edge; a robot's feet end beside
  // green carpet.
  bool any_side = false;
  for (int side = 0; side < 2; ++side) {
    const FootEnd& e = ends[side];
    // The next grid column beyond the outline's end was no spot, but the obstacle (or its
    // blurred edge) may reach almost to it: the window starts past that column.
    const int gap = p_.column_spacing_px / 2 + 2;
    const int a = side == 0 ? e.x - gap - window : e.x + gap + 1;
    const int b = a + window;
    if (a < 0 || b > img.width) continue;
    any_side = true;
    int green = 0, total = 0;
    for (int x = a; x < b; ++x) {
      const int row = static_cast<int>(std::lround(e.row + e.slope * (x - e.x)));
      for (int r = std::max(0, row - band + 1); r <= std::min(img.height - 1, row); ++r) {
        green += green_.is_green(img, x, r) ? 1 : 0;
        ++total;
      }
    }
    const bool green_side = total > 0 && green >= p_.foot_green_share * total;
    if (both && !green_side) return false;
    if (!both && green_side) return true;
  }
  return both || !any_side;  // both sides outside the image: nothing to say
}

void Detector::cluster(const color::YuyvView& img, const CameraMatrix& cm, int camera)
{
  join_spots();
  accumulate_clusters(cm);
  foot_outlines(cm);
  report_clusters(img, cm, camera);
}

// Root of spot i in the union-find forest, halving the path on the way.
int Detector::cluster_root(int i)
{
  while (parent_[static_cast<size_t>(i)] != i) {
    parent_[static_cast<size_t>(i)] = parent_[static_cast<size_t>(parent_[static_cast<size_t>(i)])];
    i = parent_[static_cast<size_t>(i)];
  }
  return i;
}

// Joins the kept and buffered spots whose foot points are closer than cluster_distance_m.
void Detector::join_spots()
{
  const size_t n = r_.spots.size();
  parent_.assign(n, -1);
  order_.clear();
  for (size_t i = 0; i < n; ++i)
    if (r_.spots[i].state == Spot::State::kept || r_.spots[i].state == Spot::State::buffered) {
      parent_[i] = static_cast<int>(i);
      order_.push_back(static_cast<int>(i));
    }
  // Spots of one column with the same foot row share their foot point (one height scan): they
  // join that column's representative at once, and only representatives are compared.
  reps_.clear();
  std::fill(col_rep_.begin(), col_rep_.end(), -1);
  for (int i : order_) {
    const Spot& si = r_.spots[static_cast<size_t>(i)];
    int& rep = col_rep_[static_cast<size_t>(si.x / p_.column_spacing_px)];
    if (rep >= 0 && r_.spots[static_cast<size_t>(rep)].foot_y == si.foot_y) {
      parent_[static_cast<size_t>(i)] = rep;
    } else {
      rep = i;
      reps_.push_back(i);
    }
  }
  const double d2 = p_.cluster_distance_m * p_.cluster_distance_m;
  for (size_t a = 0; a < reps_.size(); ++a) {
    const Spot& sa = r_.spots[static_cast<size_t>(reps_[a])];
    for (size_t b = a + 1; b < reps_.size(); ++b) {
      const Spot& sb = r_.spots[static_cast<size_t>(reps_[b])];
      if ((sa.foot_field - sb.foot_field).squaredNorm() > d2) continue;
      const int ra = cluster_root(reps_[a]), rb = cluster_root(reps_[b]);
      if (ra != rb) parent_[static_cast<size_t>(std::max(ra, rb))] = std::min(ra, rb);
    }
  }
}

// One accumulator per cluster: centre of mass, extent, height and, in lower images, the sides
// of a stitch candidate.
void Detector::accumulate_clusters(const CameraMatrix& cm)
{
  const size_t n = r_.spots.size();
  acc_.clear();
  cluster_of_root_.assign(n, -1);
  for (int i : order_) {
    const int root = cluster_root(i);
    int& c = cluster_of_root_[static_cast<size_t>(root)];
    Spot& s = r_.spots[static_cast<size_t>(i)];
    if (c < 0) {
      c = static_cast<int>(acc_.size());
      ClusterAcc a;
      a.min_x = a.max_x = s.x;
      acc_.push_back(a);
    }
    s.cluster = c;
    ClusterAcc& a = acc_[static_cast<size_t>(c)];
    a.sum_x += s.x + 0.5;
    a.sum_y += s.y + 0.5;
    a.min_x = std::min(a.min_x, s.x);
    a.max_x = std::max(a.max_x, s.x);
    a.max_foot = std::max(a.max_foot, s.foot_y);
    a.height = std::max(a.height, s.height_m);
    a.kept += s.state == Spot::State::kept;
    ++a.count;
    if (s.state == Spot::State::buffered) add_stitch_sides(a, i, cm);
  }
}

// Lower image: a stitch candidate's sides (§2.2 stitching), on the vertical plane through its
// foot: its spots and the spots beside them along their rows whose height check failed but
// whose feet lie with theirs. Those are the same obstacle: close by at the lower image's side
// borders its vertical edges lean outwards, so their column scans leave it below the top border.
void Detector::add_stitch_sides(ClusterAcc& a, int i, const CameraMatrix& cm) const
{
  const size_t n = r_.spots.size();
  const Eigen::Vector2d cam = camera_ground(cm);
  const Eigen::Vector3d axis = cm.camera_to_ground.linear().col(0);
  const int step = p_.column_spacing_px;
  const double near2 = p_.cluster_distance_m * p_.cluster_distance_m;
  auto beside = [&](const Spot& s, size_t j, int x) {
    const Spot& t = r_.spots[j];
    return t.y == s.y && t.x == x && (t.state == Spot::State::too_low || t.state == Spot::State::buffered) &&
           (t.foot_field - s.foot_field).squaredNorm() <= near2;
  };
  const Spot& s = r_.spots[static_cast<size_t>(i)];
  int x_lo = s.x, x_hi = s.x;
  for (size_t j = static_cast<size_t>(i); j > 0 && beside(s, j - 1, x_lo - step); --j) x_lo -= step;
  for (size_t j = static_cast<size_t>(i) + 1; j < n && beside(s, j, x_hi + step); ++j) x_hi += step;
  for (const int x : {x_lo, x_hi}) {
    const auto g = on_foot_plane(cm, {x + 0.5, s.y + 0.5}, s.foot_field);
    if (!g) continue;
    const Eigen::Vector2d d = *g - cam;
    const double bearing = std::atan2(axis.x() * d.y() - axis.y() * d.x(), axis.x() * d.x() + axis.y() * d.y());
    if (!a.sides_valid) {
      a.side[0] = a.side[1] = *g;
      a.side_bearing[0] = a.side_bearing[1] = bearing;
      a.sides_valid = true;
    }
    if (bearing > a.side_bearing[0]) {
      a.side[0] = *g;
      a.side_bearing[0] = bearing;
    }
    if (bearing < a.side_bearing[1]) {
      a.side[1] = *g;
      a.side_bearing[1] = bearing;
    }
  }
}

void Detector::foot_outlines(const CameraMatrix& cm)
{
  const Eigen::Vector2d c = camera_ground(cm);
  // The obstacle's outline on the ground: per column of a cluster its lowest foot point. The
  // nearest of them is the robot's nearest toe or heel (at the image's lowest spot, §2.2); the
  // mean of the outline not much further away is the front of its feet whatever way it faces,
  // from which the robot's position is foot_depth_offset_m further back. Columns between the
  // legs see green further back (a notch in the outline): the outline is the lower convex hull
  // of the columns' feet in the image, which bridges such notches.
  contour_.clear();
  for (int i : reps_) {
    const Spot& s = r_.spots[static_cast<size_t>(i)];
    contour_.push_back({s.cluster, s.x, s.foot_y});
  }
  std::sort(contour_.begin(), contour_.end(), [](const ContourPoint& a, const ContourPoint& b) {
    if (a.cluster != b.cluster) return a.cluster < b.cluster;
    if (a.x != b.x) return a.x < b.x;
    return a.foot_y > b.foot_y;
  });
  for (size_t k = 0; k < contour_.size();) {
    const int cl = contour_[k].cluster;
    const size_t e = lower_hull(k);
    // The hull's row at every column of the cluster, on the ground.
    outline_.clear();
    double d_min = 1e9;
    size_t h = 0;
    for (int x = hull_.front().x; x <= hull_.back().x; x += p_.column_spacing_px) {
      while (h + 1 < hull_.size() && hull_[h + 1].x < x) ++h;
      double row = hull_[h].foot_y;
      if (h + 1 < hull_.size() && hull_[h + 1].x > hull_[h].x)
        row += (hull_[h + 1].foot_y - hull_[h].foot_y) * double(x - hull_[h].x) / (hull_[h + 1].x - hull_[h].x);
      const auto g = geometry::image_to_field(cm, {x + 0.5, row + 1.0});
      if (!g) continue;
      outline_.push_back(*g);
      d_min = std::min(d_min, (*g - c).norm());
    }
    Eigen::Vector2d sum(0, 0);
    int m = 0;
    for (const Eigen::Vector2d& g : outline_)
      if ((g - c).norm() <= d_min + p_.foot_outline_depth_m) {
        sum += g;
        ++m;
      }
    ClusterAcc& a = acc_[static_cast<size_t>(cl)];
    // The outline's ends and the slopes of its end segments (rows per column, at most 0.5).
    const int half = p_.column_spacing_px / 2;
    const size_t last = hull_.size() - 1;
    auto slope = [&](const ContourPoint& u, const ContourPoint& v) {
      return v.x == u.x ? 0.0 : std::clamp(double(v.foot_y - u.foot_y) / (v.x - u.x), -0.5, 0.5);
    };
    a.ends[0] = {hull_[0].x - half, hull_[0].foot_y + 0.0, last > 0 ? slope(hull_[0], hull_[1]) : 0.0};
    a.ends[1] = {hull_[last].x + half, hull_[last].foot_y + 0.0, last > 0 ? slope(hull_[last - 1], hull_[last]) : 0.0};
    a.ends[0].row -= a.ends[0].slope * half;
    a.ends[1].row += a.ends[1].slope * half;
    a.outline_valid = m > 0;
    a.outline = sum / std::max(1, m);
    k = e;
  }
}

// Lower hull (image y down: on or below every column's foot), Andrew's monotone chain over the
// columns' lowest feet, left to right, of the cluster whose contour starts at contour_[k]; into
// hull_. Returns where the next cluster's contour starts.
size_t Detector::lower_hull(size_t k)
{
  const int cl = contour_[k].cluster;
  hull_.clear();
  size_t e = k;
  for (; e < contour_.size() && contour_[e].cluster == cl; ++e) {
    if (e > k && contour_[e].x == contour_[e - 1].x) continue;
    const ContourPoint& q = contour_[e];
    while (hull_.size() >= 2) {
      const ContourPoint& a = hull_[hull_.size() - 2];
      const ContourPoint& b = hull_.back();
      // b is above the line a-q (or on it): drop it.
      const long cross =
          static_cast<long>(b.x - a.x) * (q.foot_y - a.foot_y) - static_cast<long>(b.foot_y - a.foot_y) * (q.x - a.x);
      if (cross < 0) break;
      hull_.pop_back();
    }
    hull_.push_back(q);
  }
  return e;
}

// The clusters as obstacles: a cluster with a kept spot is reported, one of buffered spots only
// (lower image) becomes a stitch candidate. Upper image: clusters without field green beside
// their feet, and narrow ones, are dropped.
void Detector::report_clusters(const color::YuyvView& img, const CameraMatrix& cm, int camera)
{
  const Eigen::Vector2d c = camera_ground(cm);
  for (const ClusterAcc& a : acc_) {
    if (a.count < p_.min_cluster_spots) continue;
    Obstacle o;
    if (!a.outline_valid) continue;
    o.center_image = {a.sum_x / a.count, a.sum_y / a.count};
    const auto fi = geometry::field_to_image(cm, a.outline);
    if (!fi) continue;
    o.foot_image = *fi;
    Eigen::Vector2d foot = a.outline;
    const Eigen::Vector2d v = foot - c;
    if (v.norm() > 1e-9) foot += v.normalized() * p_.foot_depth_offset_m;
    o.foot_field = foot;
    const double wpx = a.max_x - a.min_x + p_.column_spacing_px;
    const int window =
        std::max(4, static_cast<int>(p_.foot_side_m * cm.intrinsics.focal_px_x / std::max(0.1, v.norm())));
    // The band beside the feet reaches kFootBandDepthM further back on the ground: a field line
    // under the feet fills at most a quarter of it.
    int band = 3;
    if (v.norm() > 1e-9) {
      const auto far = geometry::field_to_image(cm, Eigen::Vector2d(a.outline + v.normalized() * kFootBandDepthM));
      if (far) band = std::max(band, static_cast<int>(std::lround(fi->y() - far->y())));
    }
    if (camera == 0 && !green_beside_foot(img, a.ends, window, band)) {
      ++r_.stats.off_field;
      continue;
    }
    o.width_m = ground_width(cm, o.center_image.x() - wpx / 2, o.center_image.x() + wpx / 2, o.foot_image.y());
    // Upper images: a robot's leg alone is wider than this at its foot. Narrower clusters are the
    // edge of a close robot whose feet are below the image, seen down to a gap between its legs.
    const bool cut_by_side = a.min_x - p_.column_spacing_px < 0 || a.max_x + p_.column_spacing_px >= img.width;
    if (camera == 0 && (o.width_m < p_.min_width_m || (cut_by_side && o.width_m < p_.border_min_width_m))) {
      ++r_.stats.narrow;
      continue;
    }
    o.height_m = a.height;
    o.camera = camera;
    o.spots = a.count;
    if (a.kept > 0) {
      add_obstacle(o);
    } else if (stitch_next_.size() < stitch_next_.capacity()) {
      StitchCandidate sc;
      sc.foot_robot = o.foot_field;
      sc.foot_image = o.foot_image;
      sc.visible_height_m = o.height_m;
      sc.width_m = o.width_m;
      sc.spots = o.spots;
      sc.side_robot[0] = a.side[0];
      sc.side_robot[1] = a.side[1];
      sc.sides_valid = a.sides_valid;
      stitch_next_.push_back(sc);
    }
  }
}

}  // namespace naostack::visual_obstacles
