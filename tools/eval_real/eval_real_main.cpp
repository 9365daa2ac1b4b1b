// naostack-eval-real: the field boundary (paper §3) and visual obstacle (§2.2) detectors on the
// real NAO images of ../shared/realimages, against the ground truth of tools/eval_real/README.md,
// one configuration (config/field_boundary.yaml, config/visual_obstacles.yaml) for every image.
// Prints one JSON object. No DDS.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "services/common/color/field_color.hpp"
#include "services/common/color/green_classifier.hpp"
#include "services/common/geometry/geometry.hpp"
#include "services/field_boundary/field_boundary.hpp"
#include "services/runtime/params.hpp"
#include "services/visual_obstacles/visual_obstacles.hpp"
#include "tools/eval_real/ground_truth.hpp"
#include "tools/eval_real/labels.hpp"
#include "tools/eval_real/uva.hpp"
#include "tools/perceive/image_io.hpp"
#include "tools/perceive/pose.hpp"

namespace fs = std::filesystem;
namespace geo = naostack::geometry;
namespace fb = naostack::field_boundary;
namespace vo = naostack::visual_obstacles;
namespace er = naostack::eval_real;
namespace pc = naostack::perceive;

namespace {

void usage(std::ostream& o)
{
  o << "usage: naostack-eval-real [--data DIR] [--labels FILE] [--config-dir DIR] [--overlay DIR] [--set NAME]\n"
       "                          [--metric-obstacles]\n"
       "Runs the field boundary and visual obstacle detectors on the real images of DIR (default: the\n"
       "shared/realimages folder beside the project) and prints one JSON object (tools/eval_real/README.md).\n\n"
       "  --data DIR        realimages folder (hulks/labelled, hulks/unlabelled, uva)\n"
       "  --labels FILE     labels of hulks/unlabelled (default tools/eval_real/labels/hulks_unlabelled.yaml)\n"
       "  --config-dir DIR  config folder (field_boundary.yaml, visual_obstacles.yaml)\n"
       "  --overlay DIR     write each image with detected (orange), naive (blue) and true (green) boundary\n"
       "  --set NAME        only this set: hulks_labelled, hulks_unlabelled or uva (repeatable)\n"
       "  --metric-obstacles  visual obstacles by the metric path also where the pose is the fallback\n"
       "                    (the image-space path's comparison)\n";
}

std::string num(double v)
{
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
std::string boolean(bool b)
{
  return b ? "true" : "false";
}
std::string str(const std::string& s)
{
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o += c;
  }
  return o + "\"";
}

double median(std::vector<double> v)
{
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

// Boundary figures of one image, or summed over a set.
struct BoundaryFigures {
  std::vector<double> errors;  // per scored column
  int images = 0, with_field = 0, no_field = 0, wrongly_reported = 0, missed = 0;
  void add(const BoundaryFigures& o)
  {
    errors.insert(errors.end(), o.errors.begin(), o.errors.end());
    images += o.images;
    with_field += o.with_field;
    no_field += o.no_field;
    wrongly_reported += o.wrongly_reported;
    missed += o.missed;
  }
  double within(double px) const
  {
    if (errors.empty()) return NAN;
    return double(std::count_if(errors.begin(), errors.end(), [&](double e) { return e <= px; })) / errors.size();
  }
};

struct ObstacleFigures {
  int images = 0, robots = 0, matched = 0, false_obstacles = 0, neutral = 0, detections = 0;
  bool scored = false;  // robots labelled (hulks/unlabelled)
  std::vector<double> foot_errors;
  void add(const ObstacleFigures& o)
  {
    images += o.images;
    robots += o.robots;
    matched += o.matched;
    false_obstacles += o.false_obstacles;
    neutral += o.neutral;
    detections += o.detections;
    scored = scored || o.scored;
    foot_errors.insert(foot_errors.end(), o.foot_errors.begin(), o.foot_errors.end());
  }
};

std::string boundary_json(const BoundaryFigures& f, bool per_image, bool reported, bool expected)
{
  std::string s = "{\"median_px\":" + num(median(f.errors)) + ",\"within4_share\":" + num(f.within(4)) +
                  ",\"columns\":" + std::to_string(f.errors.size());
  if (per_image) return s + ",\"reported\":" + boolean(reported) + ",\"expected\":" + boolean(expected) + "}";
  return s + ",\"images\":" + std::to_string(f.images) + ",\"images_with_field\":" + std::to_string(f.with_field) +
         ",\"images_without_field\":" + std::to_string(f.no_field) +
         ",\"boundary_on_no_field\":" + std::to_string(f.wrongly_reported) +
         ",\"no_boundary_on_field\":" + std::to_string(f.missed) + "}";
}

std::string obstacles_json(const ObstacleFigures& f)
{
  std::string s = "{\"detections\":" + std::to_string(f.detections);
  if (!f.scored) return s + ",\"scored\":false}";
  s += ",\"scored\":true,\"robots_visible_feet\":" + std::to_string(f.robots) +
       ",\"matched\":" + std::to_string(f.matched) +
       ",\"recall\":" + (f.robots ? num(double(f.matched) / f.robots) : "null") +
       ",\"foot_row_error_median_px\":" + num(median(f.foot_errors)) +
       ",\"false_obstacles\":" + std::to_string(f.false_obstacles) + ",\"neutral\":" + std::to_string(f.neutral);
  if (f.images > 1) s += ",\"false_per_image\":" + num(double(f.false_obstacles) / f.images);
  return s + "}";
}

struct Config {
  fb::Params fb;
  naostack::color::GreenBox fb_green;  // start values only: the naive baseline's classifier
  vo::Params vo;
  naostack::color::FieldColorParams field_color;
  bool metric_obstacles = false;  // --metric-obstacles: the metric path with the fallback pose too
};

// One image through both detectors, as naostack-perceive runs them.
struct Detection {
  fb::Boundary boundary;
  fb::Boundary naive;
  std::vector<int> columns;  // the scanline columns
  std::vector<std::array<double, 2>> feet;
  naostack::color::FieldColor field_color;  // the model the boundary was detected with
  vo::Stats obstacle_stats;                 // where the obstacle detector's spots went
  std::string obstacle_path = "none";       // "metric" (process) or "image_space" (process_image_space)
};

// pose_known: the camera matrix is the image's own (uva's record); without it (the hulks images,
// the fallback pose) visual obstacles take the image-space path, as naostack-perceive does.
Detection detect(const Config& c, const pc::YuyvImage& img, const geo::CameraMatrix& cm, geo::CameraId cam,
                 bool pose_known)
{
  const naostack::color::YuyvView view(img.data.data(), img.width, img.height);
  // The baseline with the configured box, as before the field-colour model.
  fb::FieldBoundaryDetector det(c.fb, naostack::color::GreenClassifier(c.fb_green));
  Detection d;
  d.naive = det.detect_naive(view, cm, cam);
  // The nodes' way on a still image: the field-colour model, then the boundary with it.
  naostack::color::FieldColorEstimator est(c.field_color);
  const fb::ModelledBoundary mb = fb::detect_with_field_color(det, est, view, cm, cam);
  d.boundary = mb.boundary;
  d.field_color = mb.field_color;
  for (const auto& l : det.scanlines()) d.columns.push_back(l.x);
  if (!d.boundary.valid) return d;  // no field: nothing stands on it (the visual_obstacles node's rule)
  vo::Detector od(c.vo, det.classifier());
  std::vector<float> rows;
  vo::boundary_rows_from_hull(d.boundary.hull, img.width, rows);
  const int camera = cam == geo::CameraId::Upper ? 0 : 1;
  const bool metric = pose_known || c.metric_obstacles;
  const auto& r = metric ? od.process(view, cm, camera, rows, {}, 1) : od.process_image_space(view, camera, rows);
  d.obstacle_path = metric ? "metric" : "image_space";
  for (const auto& o : r.obstacles) d.feet.push_back({o.foot_image.x(), o.foot_image.y()});
  d.obstacle_stats = r.stats;
  return d;
}

// Error per scanline column against the truth (columns the truth knows); an invalid boundary
// counts as the image's bottom row (no field seen).
BoundaryFigures score_boundary(const fb::Boundary& b, const std::vector<int>& columns, const er::BoundaryTruth& t)
{
  BoundaryFigures f;
  f.images = 1;
  if (!t.has_field) {
    f.no_field = 1;
    f.wrongly_reported = b.valid ? 1 : 0;
    return f;
  }
  f.with_field = 1;
  f.missed = b.valid ? 0 : 1;
  for (const int x : columns)
    if (t.known(x)) f.errors.push_back(t.error(x, b.row_at(x, t.height)));
  return f;
}

void draw_overlay(const fs::path& out, const pc::YuyvImage& img, const Detection& d, const er::BoundaryTruth* t,
                  const std::vector<std::array<double, 2>>& true_feet)
{
  cv::Mat bgr = pc::yuyv_to_bgr(img);
  if (t) {
    for (int x = 0; x + 1 < t->width; ++x)
      if (t->known(x) && t->known(x + 1)) {
        cv::line(bgr, {x, int(std::lround(t->row[x]))}, {x + 1, int(std::lround(t->row[x + 1]))}, {0, 255, 0}, 2);
        if (t->band_top[x] < t->band_bottom[x] - 1)
          cv::line(bgr, {x, int(t->band_top[x])}, {x, int(t->band_bottom[x])}, {0, 160, 0}, 1);
      }
  }
  auto poly = [&](const fb::Boundary& b, cv::Scalar col) {
    if (!b.valid) return;
    for (size_t i = 1; i < b.hull.size(); ++i)
      cv::line(bgr, {int(b.hull[i - 1].x()), int(b.hull[i - 1].y())}, {int(b.hull[i].x()), int(b.hull[i].y())}, col, 1);
  };
  poly(d.naive, {255, 80, 0});
  poly(d.boundary, {0, 140, 255});
  for (const auto& f : d.feet) cv::circle(bgr, {int(f[0]), int(f[1])}, 5, {0, 0, 255}, 2);
  for (const auto& f : true_feet) cv::drawMarker(bgr, {int(f[0]), int(f[1])}, {0, 255, 0}, cv::MARKER_CROSS, 10, 2);
  fs::create_directories(out.parent_path());
  if (!cv::imwrite(out.string(), bgr)) throw std::runtime_error(out.string() + ": cannot write overlay");
}

struct SetResult {
  BoundaryFigures boundary, naive;
  ObstacleFigures obstacles;
  std::string extra;  // set-specific members
};

std::string image_json(const std::string& set, const std::string& image, const BoundaryFigures& b,
                       const BoundaryFigures& n, const Detection& d, bool expected, const ObstacleFigures& o,
                       const std::string& extra)
{
  const auto& fc = d.field_color;
  const std::string field_color =
      ",\"field_color\":{\"field\":" + std::string(fc.field ? "true" : "false") + ",\"hue_deg\":" + num(fc.hue_deg) +
      ",\"hue_half_width_deg\":" + num(fc.hue_half_width_deg) + ",\"share\":" + num(fc.share) +
      ",\"field_share_below_boundary\":" + num(d.boundary.field_share) + "}";
  // What was detected, for checking an image's figures by eye: hull points and foot points [x, row].
  std::string hull, feet;
  for (const auto& q : d.boundary.hull) hull += (hull.empty() ? "[" : ",[") + num(q.x()) + "," + num(q.y()) + "]";
  for (const auto& f : d.feet) feet += (feet.empty() ? "[" : ",[") + num(f[0]) + "," + num(f[1]) + "]";
  const auto& st = d.obstacle_stats;
  const std::string detected =
      ",\"detected\":{\"hull\":[" + hull + "],\"straightened_ends\":" + std::to_string(d.boundary.straightened_ends) +
      ",\"feet\":[" + feet + "],\"obstacle_spots\":{\"spots\":" + std::to_string(st.spots) +
      ",\"too_low\":" + std::to_string(st.too_low) + ",\"no_foot\":" + std::to_string(st.no_foot) +
      ",\"hands\":" + std::to_string(st.hands) + ",\"clusters_off_field\":" + std::to_string(st.off_field) +
      ",\"clusters_narrow\":" + std::to_string(st.narrow) + ",\"clusters_wide\":" + std::to_string(st.wide) +
      "},\"obstacle_path\":" + str(d.obstacle_path) + "}";
  return "{\"set\":" + str(set) + ",\"image\":" + str(image) +
         ",\"boundary\":" + boundary_json(b, true, d.boundary.valid, expected) +
         ",\"naive\":" + boundary_json(n, true, d.naive.valid, expected) + ",\"obstacles\":" + obstacles_json(o) +
         field_color + detected + extra + "}";
}

void check_size(const pc::YuyvImage& img, const fs::path& p, int w, int h)
{
  if (img.width != w || img.height != h)
    throw std::runtime_error(p.string() + ": image is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                             ", expected " + std::to_string(w) + "x" + std::to_string(h));
}

// hulks/labelled: truth from the masks.
SetResult run_hulks_labelled(const Config& c, const fs::path& dir, const std::optional<fs::path>& overlay,
                             std::vector<std::string>& images)
{
  SetResult sr;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().ends_with("_RGB.png")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::runtime_error(dir.string() + ": no *_RGB.png images");
  for (const auto& p : files) {
    const std::string stem = p.filename().string().substr(0, p.filename().string().size() - 8);
    const fs::path mp = dir / (stem + "_mask.png");
    const pc::YuyvImage img = pc::load_image(p);
    const cv::Mat mbgr = cv::imread(mp.string(), cv::IMREAD_COLOR);
    if (mbgr.empty()) throw std::runtime_error(mp.string() + ": missing or not an image");
    check_size(img, mp, mbgr.cols, mbgr.rows);
    er::Mask m;
    m.width = mbgr.cols;
    m.height = mbgr.rows;
    m.cls.resize(static_cast<size_t>(m.width) * m.height);
    for (int y = 0; y < m.height; ++y)
      for (int x = 0; x < m.width; ++x) {
        const cv::Vec3b v = mbgr.at<cv::Vec3b>(y, x);
        const auto k = er::mask_class(v[2], v[1], v[0]);
        if (!k)
          throw std::runtime_error(mp.string() + ": pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                                   ") has colour " + std::to_string(v[2]) + "," + std::to_string(v[1]) + "," +
                                   std::to_string(v[0]) + ", not a class of the README");
        m.cls[static_cast<size_t>(y) * m.width + x] = *k;
      }
    const er::BoundaryTruth t = er::boundary_from_mask(m);
    const pc::CameraPose pose = pc::fallback_pose(geo::CameraId::Upper, img.width, img.height);
    const auto cm = pc::camera_matrix(pose, geo::CameraId::Upper, img.width, img.height);
    const Detection d = detect(c, img, cm, geo::CameraId::Upper, false);
    const BoundaryFigures b = score_boundary(d.boundary, d.columns, t), n = score_boundary(d.naive, d.columns, t);
    // These masks show no robots: an obstacle is false unless something labelled as standing on
    // the field (a column the truth bridges) is at its foot.
    ObstacleFigures o;
    o.images = 1;
    o.detections = static_cast<int>(d.feet.size());
    int truth_rows_out = 0;
    for (int x = 0; x < t.width; ++x)
      if (t.known(x) && (t.row[x] < 0 || t.row[x] > t.height - 1)) ++truth_rows_out;
    sr.boundary.add(b);
    sr.naive.add(n);
    sr.obstacles.add(o);
    int bridged = 0;
    for (const auto v : t.bridged) bridged += v;
    images.push_back(
        image_json("hulks_labelled", p.filename().string(), b, n, d, t.has_field, o,
                   ",\"truth\":{\"pose\":\"fallback\",\"columns_known\":" +
                       std::to_string(std::count_if(t.row.begin(), t.row.end(), [](float r) { return r >= 0; })) +
                       ",\"columns_bridged\":" + std::to_string(bridged) +
                       ",\"rows_outside_image\":" + std::to_string(truth_rows_out) + "}"));
    if (overlay) draw_overlay(*overlay / "hulks_labelled" / p.filename(), img, d, &t, {});
  }
  return sr;
}

// hulks/unlabelled: truth from the labels file.
SetResult run_hulks_unlabelled(const Config& c, const fs::path& dir, const fs::path& labels_path,
                               const std::optional<fs::path>& overlay, std::vector<std::string>& images)
{
  SetResult sr;
  const er::LabelsFile labels = er::read_labels(labels_path);
  for (const auto& li : labels.images) {
    const fs::path p = dir / li.image;
    if (!fs::exists(p))
      throw std::runtime_error(labels_path.string() + ": images." + li.image + ": no such image " + p.string());
    const pc::YuyvImage img = pc::load_image(p);
    check_size(img, p, labels.width, labels.height);
    const er::BoundaryTruth t =
        li.has_field ? er::boundary_from_polyline(li.boundary, img.width, img.height)
                     : er::BoundaryTruth{img.width, img.height, false, std::vector<float>(img.width, -1.f), {}, {}, {}};
    const pc::CameraPose pose = pc::fallback_pose(geo::CameraId::Upper, img.width, img.height);
    const auto cm = pc::camera_matrix(pose, geo::CameraId::Upper, img.width, img.height);
    const Detection d = detect(c, img, cm, geo::CameraId::Upper, false);
    const BoundaryFigures b = score_boundary(d.boundary, d.columns, t), n = score_boundary(d.naive, d.columns, t);
    const er::ObstacleScore os = er::score_obstacles(li, d.feet);
    ObstacleFigures o;
    o.images = 1;
    o.scored = true;
    o.detections = static_cast<int>(d.feet.size());
    o.robots = os.robots_visible_feet;
    o.matched = os.matched;
    o.false_obstacles = os.false_obstacles;
    o.neutral = os.neutral;
    o.foot_errors = os.foot_row_errors;
    sr.boundary.add(b);
    sr.naive.add(n);
    sr.obstacles.add(o);
    images.push_back(
        image_json("hulks_unlabelled", li.image, b, n, d, t.has_field, o,
                   ",\"truth\":{\"pose\":\"fallback\",\"robots\":" + std::to_string(li.robots.size()) + "}"));
    std::vector<std::array<double, 2>> tf;
    for (const auto& r : li.robots)
      if (r.feet_visible) tf.push_back({r.foot_x, r.foot_row});
    if (overlay) draw_overlay(*overlay / "hulks_unlabelled" / li.image, img, d, &t, tf);
  }
  sr.extra =
      ",\"labels\":" + str(labels_path.filename().string()) + ",\"labels_precision_px\":" + num(labels.precision_px);
  return sr;
}

// uva: camera matrix from the record, robot place fitted to the line pixels.
SetResult run_uva(const Config& c, const fs::path& dir, const std::optional<fs::path>& overlay,
                  std::vector<std::string>& images);

}  // namespace

namespace {

// A fitted place is trusted as ground truth when the projected lines lie this close (mean px,
// distances truncated at kTruncatePx) to the image's line pixels, over at least kMinSamples.
constexpr double kTruncatePx = 15.0;
constexpr double kTrustResidualPx = 3.0;
constexpr int kMinSamples = 150;
// The fit refines a convention's place only locally: a free search over the whole field finds
// places that see few line samples, all on white pixels (residual near 0 over 20-70 samples,
// headings 40-90 deg from the given ones), which are not the robot's place.
constexpr double kFitRadiusM = 0.3;
constexpr double kFitHeadingRad = 10.0 * M_PI / 180;

SetResult run_uva(const Config& c, const fs::path& dir, const std::optional<fs::path>& overlay,
                  std::vector<std::string>& images)
{
  SetResult sr;
  const auto places = er::read_uva_positions(dir / "positions.json");
  const er::FieldModel field = er::FieldModel::spl();
  std::string places_json;
  int trusted_places = 0;
  for (const auto& [name, given] : places) {
    const pc::CameraPose pose = er::read_uva_record(dir / (name + "_record.csv"));
    struct Cam {
      const char* suffix;
      geo::CameraId id;
      pc::YuyvImage img;
      cv::Mat bgr;
      geo::CameraMatrix cm;
      cv::Mat dist;
    };
    std::vector<Cam> cams;
    for (const auto& [suffix, id] :
         {std::pair{"_top.jpg", geo::CameraId::Upper}, std::pair{"_bottom.jpg", geo::CameraId::Lower}}) {
      Cam k{suffix, id, {}, {}, {}, {}};
      const fs::path p = dir / (name + suffix);
      k.img = pc::load_image(p);
      check_size(k.img, p, 640, 480);
      k.bgr = cv::imread(p.string(), cv::IMREAD_COLOR);
      k.cm = pc::camera_matrix(pose, id, k.img.width, k.img.height);
      k.dist = er::line_distance(k.bgr, k.cm);
      cams.push_back(std::move(k));
    }
    // Frame conventions: positions.json as given, and with y and the heading mirrored (the
    // README's note); the heading is searched in full for each (the field is symmetric under a
    // half turn, so (x, y) and (-x, -y) are the same fit).
    const double h = given.heading_deg * M_PI / 180;
    const std::vector<std::pair<std::string, geo::Pose2>> conventions{{"as_given", {given.x_m, given.y_m, h}},
                                                                      {"mirrored_y", {given.x_m, -given.y_m, -h}}};
    std::string conv_json;
    er::PlaceFit best;
    best.residual_px = 1e9;
    std::string best_conv;
    for (const auto& [cname, start] : conventions) {
      const double at_start = er::line_residual(field, cams[0].cm, start, cams[0].dist, kTruncatePx);
      const er::PlaceFit fit =
          er::fit_place(field, cams[0].cm, cams[0].dist, start, kFitRadiusM, kFitHeadingRad, kTruncatePx);
      conv_json += std::string(conv_json.empty() ? "" : ",") + "\"" + cname +
                   "\":{\"residual_at_given_px\":" + num(at_start) + ",\"fitted\":[" + num(fit.place.x) + "," +
                   num(fit.place.y) + "," + num(fit.place.theta * 180 / M_PI) +
                   "],\"residual_px\":" + num(fit.residual_px) +
                   ",\"moved_m\":" + num(std::hypot(fit.place.x - start.x, fit.place.y - start.y)) + "}";
      if (fit.residual_px < best.residual_px) {
        best = fit;
        best_conv = cname;
      }
    }
    int bottom_samples = 0;
    const double bottom_residual =
        er::line_residual(field, cams[1].cm, best.place, cams[1].dist, kTruncatePx, &bottom_samples);
    const bool trusted = best.residual_px <= kTrustResidualPx && best.samples >= kMinSamples;
    trusted_places += trusted ? 1 : 0;
    places_json += std::string(places_json.empty() ? "" : ",") + "\"" + name + "\":{\"conventions\":{" + conv_json +
                   "},\"best\":\"" + best_conv + "\",\"place\":[" + num(best.place.x) + "," + num(best.place.y) + "," +
                   num(best.place.theta * 180 / M_PI) + "],\"residual_top_px\":" + num(best.residual_px) +
                   ",\"samples_top\":" + std::to_string(best.samples) +
                   ",\"residual_bottom_px\":" + num(bottom_residual) +
                   ",\"samples_bottom\":" + std::to_string(bottom_samples) +
                   ",\"camera_height_top_m\":" + num(cams[0].cm.height_m()) + ",\"trusted\":" + boolean(trusted) + "}";
    for (const auto& k : cams) {
      const Detection d = detect(c, k.img, k.cm, k.id, true);
      er::BoundaryTruth t;
      t.width = k.img.width;
      t.height = k.img.height;
      t.row.assign(static_cast<size_t>(t.width), -1.f);
      if (trusted) {
        t.row = er::carpet_edge_rows(k.cm, best.place, t.width, t.height, 4.5 + 0.7, 3.0 + 0.7);
        t.has_field = std::any_of(t.row.begin(), t.row.end(), [](float r) { return r >= 0; });
      }
      t.band_top = t.row;
      t.band_bottom = t.row;
      t.bridged.assign(static_cast<size_t>(t.width), 0);
      BoundaryFigures b, n;
      if (trusted) {
        b = score_boundary(d.boundary, d.columns, t);
        n = score_boundary(d.naive, d.columns, t);
        sr.boundary.add(b);
        sr.naive.add(n);
      }
      ObstacleFigures o;
      o.images = 1;
      o.detections = static_cast<int>(d.feet.size());
      sr.obstacles.add(o);
      const auto hz = geo::horizon_row(k.cm);
      const std::string image = name + k.suffix;
      images.push_back(image_json("uva", image, b, n, d, trusted ? t.has_field : true, o,
                                  ",\"truth\":{\"pose\":\"record\",\"scored\":" + boolean(trusted) +
                                      ",\"horizon_row\":" + (hz ? num(*hz) : "null") + "}"));
      if (overlay) {
        draw_overlay(*overlay / "uva" /
                         (name + std::string(k.suffix).replace(std::string(k.suffix).find(".jpg"), 4, ".png")),
                     k.img, d, trusted ? &t : nullptr, {});
        // The fitted field lines, for checking the fit by eye.
        cv::Mat o2 = cv::imread(
            (*overlay / "uva" / (name + std::string(k.suffix).replace(std::string(k.suffix).find(".jpg"), 4, ".png")))
                .string());
        for (const auto& [a, b2] : field.lines) {
          for (int i = 0; i < 20; ++i) {
            const Eigen::Vector2d p0 = best.place.to_robot(a + (b2 - a) * (i / 20.0));
            const Eigen::Vector2d p1 = best.place.to_robot(a + (b2 - a) * ((i + 1) / 20.0));
            if (p0.x() < 0.05 || p1.x() < 0.05) continue;
            const auto q0 = geo::field_to_image(k.cm, p0), q1 = geo::field_to_image(k.cm, p1);
            if (q0 && q1) cv::line(o2, {int(q0->x()), int(q0->y())}, {int(q1->x()), int(q1->y())}, {255, 0, 255}, 1);
          }
        }
        cv::imwrite((*overlay / "uva" /
                     (name + std::string(k.suffix).replace(std::string(k.suffix).find(".jpg"), 4, ".png")))
                        .string(),
                    o2);
      }
    }
  }
  sr.extra = ",\"places\":{" + places_json + "},\"trusted_places\":" + std::to_string(trusted_places) +
             ",\"trust_rule\":{\"residual_px_at_most\":" + num(kTrustResidualPx) +
             ",\"truncate_px\":" + num(kTruncatePx) + ",\"fit_radius_m\":" + num(kFitRadiusM) +
             ",\"fit_heading_deg\":" + num(kFitHeadingRad * 180 / M_PI) +
             ",\"min_samples\":" + std::to_string(kMinSamples) + "}";
  return sr;
}

fs::path default_data()
{
#ifdef NAOSTACK_SOURCE_DIR
  return fs::path(NAOSTACK_SOURCE_DIR) / ".." / "shared" / "realimages";
#else
  return naostack::runtime::config_dir() / ".." / ".." / "shared" / "realimages";
#endif
}

fs::path default_labels()
{
#ifdef NAOSTACK_SOURCE_DIR
  return fs::path(NAOSTACK_SOURCE_DIR) / "tools" / "eval_real" / "labels" / "hulks_unlabelled.yaml";
#else
  return naostack::runtime::config_dir() / ".." / "tools" / "eval_real" / "labels" / "hulks_unlabelled.yaml";
#endif
}

std::string set_json(const SetResult& s)
{
  return "{\"boundary\":" + boundary_json(s.boundary, false, false, false) +
         ",\"naive\":" + boundary_json(s.naive, false, false, false) + ",\"obstacles\":" + obstacles_json(s.obstacles) +
         s.extra + "}";
}

}  // namespace

int main(int argc, char** argv)
{
  fs::path data = default_data(), labels = default_labels(), config_dir = naostack::runtime::config_dir();
  std::optional<fs::path> overlay;
  std::vector<std::string> only;
  bool metric_obstacles = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "naostack-eval-real: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      return 0;
    } else if (a == "--data") {
      data = value();
    } else if (a == "--labels") {
      labels = value();
    } else if (a == "--config-dir") {
      config_dir = value();
    } else if (a == "--overlay") {
      overlay = fs::path(value());
    } else if (a == "--metric-obstacles") {
      metric_obstacles = true;
    } else if (a == "--set") {
      const std::string v = value();
      if (v != "hulks_labelled" && v != "hulks_unlabelled" && v != "uva") {
        std::cerr << "naostack-eval-real: --set expects hulks_labelled, hulks_unlabelled or uva, got " << v << "\n";
        return 2;
      }
      only.push_back(v);
    } else {
      std::cerr << "naostack-eval-real: unknown argument " << a << "\n";
      usage(std::cerr);
      return 2;
    }
  }
  auto wanted = [&](const std::string& s) {
    return only.empty() || std::find(only.begin(), only.end(), s) != only.end();
  };
  try {
    if (!fs::is_directory(data)) throw std::runtime_error(data.string() + ": no such folder (give --data DIR)");
    Config c;
    c.metric_obstacles = metric_obstacles;
    const auto fbp = naostack::runtime::Params::load(config_dir / "field_boundary.yaml");
    c.fb = fb::params_table().read(fbp);
    c.fb_green = naostack::color::read_green_box(fbp, "green");
    const auto vop = naostack::runtime::Params::load(config_dir / "visual_obstacles.yaml");
    c.vo = vo::params_table().read(vop);
    c.field_color =
        naostack::color::field_color_table().read(naostack::runtime::Params::load(config_dir / "field_color.yaml"));

    std::vector<std::string> images;
    std::map<std::string, SetResult> sets;
    if (wanted("hulks_labelled"))
      sets["hulks_labelled"] = run_hulks_labelled(c, data / "hulks" / "labelled", overlay, images);
    if (wanted("hulks_unlabelled"))
      sets["hulks_unlabelled"] = run_hulks_unlabelled(c, data / "hulks" / "unlabelled", labels, overlay, images);
    if (wanted("uva")) sets["uva"] = run_uva(c, data / "uva", overlay, images);

    SetResult all;
    std::string out = "{\"data\":" + str(data.lexically_normal().string()) +
                      ",\"config\":" + str((config_dir).lexically_normal().string()) + ",\"sets\":{";
    bool first = true;
    for (const auto& [k, s] : sets) {
      out += std::string(first ? "" : ",") + "\"" + k + "\":" + set_json(s);
      first = false;
      all.boundary.add(s.boundary);
      all.naive.add(s.naive);
      all.obstacles.add(s.obstacles);
    }
    out += "},\"overall\":" + set_json(all) + ",\"images\":[";
    for (size_t i = 0; i < images.size(); ++i) out += (i ? "," : "") + images[i];
    out += "]}";
    std::cout << out << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "naostack-eval-real: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
