// naostack-eval-obstacles: the §2.2 visual obstacle detector over sim scenarios, offline
// (sim/world + sim/render, no DDS), against the renderer's ground truth.
//   naostack-eval-obstacles [--step-s S] [--max-frames N] [--config-dir DIR]
//                           [--boundary detected|truth] [--png-dir DIR] [--png-every N] [--verbose]
//                           SCENARIO.yaml...
// Images alternate upper, lower (as naostack-sim publishes them, 60 Hz in all); --step-s is the
// time between image pairs (default 1/30 s: every frame). Odometry is the sim's true pose.
// The field boundary comes from the field_boundary library (detected, default) or from the
// ground truth's boundary rows (truth).
//
// Prints one JSON object, per scenario and in total:
//   recall of fully visible robots by distance band (fully inside the upper image, not hidden
//   behind a nearer robot), precision of all detections by band (a detection matches a robot of
//   that image's ground truth within max(0.3 m, 20 % of the distance); a detection at a goal post
//   or the goal's net is an obstacle too and counted apart, one per post or net and image, the
//   rest are false positives), foot-point distance error relative to distance
//   (| |det| - |truth| | / |truth|, truth = the robot's position on the ground), false
//   positives per image pair, and the robots spanning both cameras (foot in the lower image,
//   body in the next upper image): found exactly once in the pair, and how often by stitching.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "services/field_boundary/field_boundary.hpp"
#include "services/field_color/tracker.hpp"
#include "services/runtime/params.hpp"
#include "services/runtime/participant.hpp"
#include "services/visual_obstacles/visual_obstacles.hpp"
#include "sim/render/render.hpp"

namespace fb = naostack::field_boundary;
namespace geo = naostack::geometry;
namespace sim = naostack::sim;
namespace vo = naostack::visual_obstacles;

namespace {

constexpr double kBands[] = {0.0, 1.0, 2.0, 3.0, 4.0, 6.0, 1e9};
constexpr int kBandCount = 6;
const char* kBandNames[] = {"0-1m", "1-2m", "2-3m", "3-4m", "4-6m", "6m+"};

int band_of(double d)
{
  for (int b = 0; b < kBandCount; ++b)
    if (d < kBands[b + 1]) return b;
  return kBandCount - 1;
}

double gate(double d)
{
  return std::max(0.3, 0.2 * d);
}

struct Band {
  int visible = 0, found = 0;  // recall: fully visible robots
  int detections = 0, tp = 0, fp = 0, posts = 0;
  std::vector<double> rel_err;  // of matched fully visible robots and all matched detections
};

struct Totals {
  std::array<Band, kBandCount> bands;
  int images = 0, pairs = 0, fp = 0, detections = 0;
  int spanning = 0, spanning_once = 0, spanning_stitched = 0, spanning_missed = 0, spanning_twice = 0;
  void add(const Totals& o)
  {
    for (int b = 0; b < kBandCount; ++b) {
      auto& x = bands[static_cast<size_t>(b)];
      const auto& y = o.bands[static_cast<size_t>(b)];
      x.visible += y.visible;
      x.found += y.found;
      x.detections += y.detections;
      x.tp += y.tp;
      x.fp += y.fp;
      x.posts += y.posts;
      x.rel_err.insert(x.rel_err.end(), y.rel_err.begin(), y.rel_err.end());
    }
    images += o.images;
    pairs += o.pairs;
    fp += o.fp;
    detections += o.detections;
    spanning += o.spanning;
    spanning_once += o.spanning_once;
    spanning_stitched += o.spanning_stitched;
    spanning_missed += o.spanning_missed;
    spanning_twice += o.spanning_twice;
  }
};

double pct(std::vector<double> v, double q)
{
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

std::string json(const Totals& t)
{
  std::ostringstream s;
  s.precision(4);
  int vis4 = 0, found4 = 0;
  std::vector<double> err_all, err4;
  s << "{\"images\":" << t.images << ",\"pairs\":" << t.pairs << ",\"detections\":" << t.detections
    << ",\"false_positives\":" << t.fp << ",\"fp_per_pair\":" << (t.pairs ? double(t.fp) / t.pairs : 0.0)
    << ",\"bands\":{";
  for (int b = 0; b < kBandCount; ++b) {
    const Band& x = t.bands[static_cast<size_t>(b)];
    if (b) s << ",";
    s << "\"" << kBandNames[b] << "\":{\"visible\":" << x.visible << ",\"found\":" << x.found
      << ",\"recall\":" << (x.visible ? double(x.found) / x.visible : 1.0) << ",\"detections\":" << x.detections
      << ",\"true_positives\":" << x.tp << ",\"false_positives\":" << x.fp << ",\"goal_posts\":" << x.posts
      << ",\"precision\":" << (x.tp + x.fp ? double(x.tp) / (x.tp + x.fp) : 1.0)
      << ",\"rel_dist_err_median\":" << pct(x.rel_err, 0.5) << ",\"rel_dist_err_p95\":" << pct(x.rel_err, 0.95)
      << ",\"rel_dist_err_max\":" << pct(x.rel_err, 1.0) << "}";
    err_all.insert(err_all.end(), x.rel_err.begin(), x.rel_err.end());
    if (kBands[b + 1] <= 4.0) {
      vis4 += x.visible;
      found4 += x.found;
      err4.insert(err4.end(), x.rel_err.begin(), x.rel_err.end());
    }
  }
  s << "},\"recall_within_4m\":" << (vis4 ? double(found4) / vis4 : 1.0) << ",\"visible_within_4m\":" << vis4
    << ",\"rel_dist_err_within_4m\":{\"median\":" << pct(err4, 0.5) << ",\"p95\":" << pct(err4, 0.95)
    << ",\"max\":" << pct(err4, 1.0) << ",\"n\":" << err4.size() << "}"
    << ",\"spanning\":{\"robots\":" << t.spanning << ",\"found_once\":" << t.spanning_once
    << ",\"by_stitching\":" << t.spanning_stitched << ",\"missed\":" << t.spanning_missed
    << ",\"duplicated\":" << t.spanning_twice << "}}";
  return s.str();
}

struct Det {
  Eigen::Vector2d p;
  bool stitched;
  int image;  // 0: the pair's upper image, 1: its lower image
};

struct Options {
  double step_s = 1.0 / 30.0;
  int max_frames = 0;
  std::filesystem::path config_dir;
  std::string boundary = "detected";
  std::string png_dir;
  int png_every = 30;
  bool verbose = false;
  int trace_pair = -1;  // --trace K: every spot, candidate and obstacle of pair K to stderr
  // --image-space: the detector's image-space path (process_image_space, no pose given to it); its
  // image-only foot points are put on the field with the true camera matrix to be scored.
  bool image_space = false;
  std::vector<std::string> scenarios;
};

int usage()
{
  std::cerr << "usage: naostack-eval-obstacles [--step-s S] [--max-frames N] [--config-dir DIR]\n"
               "                               [--boundary detected|truth] [--png-dir DIR] [--png-every N] "
               "[--image-space] SCENARIO.yaml...\n";
  return 2;
}

// The goals of every field in the world, as segments on the ground: each post (a point) and the
// net, a panel from the ground to the crossbar's height at goal_depth behind the goal line.
// Obstacles too (the robot must not walk into a goal), but not robots.
struct Segment {
  Eigen::Vector2d a, b;
  Eigen::Vector2d nearest(const Eigen::Vector2d& p) const
  {
    const Eigen::Vector2d d = b - a;
    const double t = d.squaredNorm() > 1e-12 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    return a + t * d;
  }
};

std::vector<Segment> goal_parts(const sim::World& w)
{
  std::vector<Segment> out;
  for (const auto& f : w.fields()) {
    const double hx = f.dims.length / 2, hy = f.dims.goal_width / 2 + f.dims.goal_post_diameter / 2;
    const double pr = f.dims.goal_post_diameter / 2;
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const Eigen::Vector2d post = f.pose.to_field({sx * hx, sy * hy});
        out.push_back({post, post});
      }
      const double nx = sx * (hx + pr + f.dims.goal_depth);
      out.push_back({f.pose.to_field({nx, -hy}), f.pose.to_field({nx, hy})});
    }
  }
  return out;
}

void draw(const std::string& file, const std::vector<uint8_t>& yuyv, const vo::Result& r,
          const sim::GroundTruthFrame& gt)
{
  cv::Mat src(480, 640, CV_8UC2, const_cast<uint8_t*>(yuyv.data()));
  cv::Mat bgr;
  cv::cvtColor(src, bgr, cv::COLOR_YUV2BGR_YUYV);
  for (const auto& s : r.spots) {
    const cv::Scalar c = s.state == vo::Spot::State::kept   ? cv::Scalar(255, 0, 0)
                         : s.state == vo::Spot::State::hand ? cv::Scalar(0, 255, 255)
                                                            : cv::Scalar(128, 128, 128);
    cv::circle(bgr, {s.x, s.y}, 1, c, -1);
  }
  for (const auto& o : gt.obstacles)
    if (o.in_image)
      cv::rectangle(bgr, {int(o.bbox_px[0]), int(o.bbox_px[1])}, {int(o.bbox_px[2]), int(o.bbox_px[3])}, {0, 255, 0});
  for (const auto& o : r.obstacles)
    if (o.camera == r.camera)
      cv::drawMarker(bgr, {int(o.foot_image.x()), int(o.foot_image.y())}, {0, 0, 255}, cv::MARKER_CROSS, 12, 2);
  cv::imwrite(file, bgr);
}

void trace(const std::string& file, int k, const vo::Result& r, const vo::Detector& det,
           const sim::GroundTruthFrame& gt)
{
  static const char* states[] = {"kept", "too_low", "no_foot", "hand", "buffered"};
  std::cerr << "TRACE " << file << " pair " << k << (r.camera == 0 ? " upper" : " lower") << "\n";
  for (const auto& o : gt.obstacles)
    std::cerr << "  truth " << o.id << " at (" << o.position_robot.x() << ", " << o.position_robot.y() << ") in_image "
              << o.in_image << " foot_image (" << o.foot_image.x() << ", " << o.foot_image.y() << ") bbox "
              << o.bbox_px[0] << " " << o.bbox_px[1] << " " << o.bbox_px[2] << " " << o.bbox_px[3] << "\n";
  for (const auto& sp : r.spots)
    std::cerr << "  spot " << sp.x << "," << sp.y << " n " << sp.n << " " << states[static_cast<int>(sp.state)]
              << " top " << sp.top_y << (sp.top_at_border ? "B" : "") << " foot " << sp.foot_y
              << (sp.foot_at_border ? "B" : "") << " field (" << sp.foot_field.x() << ", " << sp.foot_field.y()
              << ") h " << sp.height_m << " run " << sp.run_left << ".." << sp.run_right << " cluster " << sp.cluster
              << "\n";
  for (const auto& o : r.obstacles)
    std::cerr << "  obstacle cam " << o.camera << " foot_image (" << o.foot_image.x() << ", " << o.foot_image.y()
              << ") field (" << o.foot_field.x() << ", " << o.foot_field.y() << ") w " << o.width_m << " h "
              << o.height_m << " spots " << o.spots << (o.stitched ? " stitched" : "") << "\n";
  for (const auto& c : det.stitch_buffer())
    std::cerr << "  buffered (" << c.foot_robot.x() << ", " << c.foot_robot.y() << ") image (" << c.foot_image.x()
              << ", " << c.foot_image.y() << ") visible h " << c.visible_height_m << " w " << c.width_m << "\n";
  const auto& st = r.stats;
  std::cerr << "  stats spots " << st.spots << " too_low " << st.too_low << " no_foot " << st.no_foot << " hands "
            << st.hands << " off_field " << st.off_field << " buffered " << st.buffered << " stitch_tried "
            << st.stitch_tried << " stitched " << st.stitched << "\n";
}

// The field-colour model's settings (config/field_color.yaml), as the field_color node keeps it.
struct FieldColorSetup {
  naostack::color::FieldColorParams params;
  double boundary_max_age_s;
};

Totals run(const std::string& file, const Options& opt, const vo::Params& vp,
           const naostack::color::GreenClassifier& green, const fb::Params& fp, const FieldColorSetup& fcs)
{
  // Both detectors use each camera's field-colour model once it is confident, the box before.
  naostack::field_color::FieldColorTracker trackers[2] = {{fcs.params, fcs.boundary_max_age_s + opt.step_s},
                                                          {fcs.params, fcs.boundary_max_age_s + opt.step_s}};
  naostack::color::FieldColorClassifiers classifiers(green);
  sim::World world(sim::load_scenario(file));
  sim::Renderer renderer(world);
  vo::Detector det(vp, green);
  fb::FieldBoundaryDetector boundary(fp, green);
  const auto goals = goal_parts(world);
  std::vector<uint8_t> img(renderer.frame_bytes());
  std::vector<float> rows;
  sim::WorldState s;
  sim::GroundTruthFrame gt[2];
  Totals t;
  std::vector<Det> dets;
  const double half = 1.0 / 60.0;  // upper, then lower half a camera period later
  const int frames = static_cast<int>(world.scenario().duration_s / opt.step_s);
  const int n = opt.max_frames > 0 ? std::min(frames, opt.max_frames) : frames;
  for (int k = 0; k < n; ++k) {
    // Lower at t, then upper at t + half: the lower image's buffered obstacles meet the upper.
    dets.clear();
    std::vector<vo::Obstacle> per_image[2];
    for (int i = 0; i < 2; ++i) {
      const bool upper = i == 1;
      const int cam = upper ? 0 : 1;
      const double time = k * opt.step_s + (upper ? half : 0.0);
      world.at(time, s);
      const auto id = upper ? geo::CameraId::Upper : geo::CameraId::Lower;
      const geo::CameraMatrix cm = world.camera_matrix(s, id);
      renderer.render(s, cm, static_cast<uint64_t>(k) * 2 + (upper ? 0 : 1), img.data());
      renderer.ground_truth(s, cm, gt[cam]);
      const naostack::color::YuyvView view(img.data(), 640, 480);
      rows.assign(640, -1.0f);
      boundary.set_classifier(classifiers.classifier(cam));
      det.set_classifier(classifiers.classifier(cam));
      if (opt.boundary == "truth") {
        for (int x = 0; x < 640; ++x)
          rows[static_cast<size_t>(x)] = gt[cam].boundary_row[static_cast<size_t>(x)] - 0.5f;
      } else {
        const fb::Boundary& b = boundary.detect(view, cm, id);
        if (b.valid) {
          for (int x = 0; x < 640; ++x) rows[static_cast<size_t>(x)] = static_cast<float>(b.row_at(x + 0.5, 480));
        } else {
          rows.assign(640, 480.0f);  // no field: nothing to scan (the node's rule)
        }
        trackers[cam].on_boundary(b.hull, b.valid, static_cast<uint64_t>(time * 1e9));
      }
      const uint64_t stamp = 1'000'000'000ull + static_cast<uint64_t>(time * 1e9);
      const vo::Result& r =
          opt.image_space ? det.process_image_space(view, cam, rows) : det.process(view, cm, cam, rows, s.robot, stamp);
      trackers[cam].on_image(view, cm, static_cast<uint64_t>(time * 1e9));
      classifiers.update(cam, trackers[cam].model().state(), trackers[cam].model().confident());
      ++t.images;
      per_image[cam] = r.obstacles;
      if (opt.image_space)
        for (vo::Obstacle& o : per_image[cam]) {
          // On the ground with the true pose, pushed back from the toes as process() does.
          const auto f = geo::image_to_field(cm, o.foot_image);
          o.foot_field = f ? *f : Eigen::Vector2d(1e6, 1e6);  // above the horizon: matches nothing
          const Eigen::Vector2d c(cm.position().x(), cm.position().y());
          if (f && (*f - c).norm() > 1e-9) o.foot_field += (*f - c).normalized() * vp.foot_depth_offset_m;
        }
      const std::vector<vo::Obstacle>& obs = per_image[cam];
      if (k == opt.trace_pair) {
        trace(file, k, r, det, gt[cam]);
        std::cerr << "  boundary (x: used/truth):";
        for (int x = 0; x < 640; x += 20)
          std::cerr << " " << x << ":" << (rows.empty() ? -1 : static_cast<int>(rows[static_cast<size_t>(x)])) << "/"
                    << gt[cam].boundary_row[static_cast<size_t>(x)];
        std::cerr << "\n";
        if (!opt.png_dir.empty()) {
          // The classifier's view: green black, not green white.
          cv::Mat mask(480, 640, CV_8UC1);
          for (int y = 0; y < 480; ++y)
            for (int x = 0; x < 640; ++x) mask.at<uint8_t>(y, x) = det.classifier().is_green(view, x, y) ? 0 : 255;
          std::filesystem::create_directories(opt.png_dir);
          cv::imwrite((std::filesystem::path(opt.png_dir) /
                       (std::filesystem::path(file).stem().string() + "_" + std::to_string(k) +
                        (upper ? "_upper" : "_lower") + "_mask.png"))
                          .string(),
                      mask);
        }
      }
      if (!opt.png_dir.empty() && k % opt.png_every == 0) {
        std::filesystem::create_directories(opt.png_dir);
        const std::string name = std::filesystem::path(file).stem().string() + "_" + std::to_string(k) +
                                 (upper ? "_upper.png" : "_lower.png");
        draw((std::filesystem::path(opt.png_dir) / name).string(), img, r, gt[cam]);
      }
      // Per image: one-to-one matching with that image's robots, nearest pairs first.
      const auto& truth = gt[cam].obstacles;
      std::vector<std::tuple<double, size_t, size_t>> pairs;
      for (size_t a = 0; a < obs.size(); ++a)
        for (size_t g = 0; g < truth.size(); ++g) {
          if (!truth[g].in_image && !obs[a].stitched) continue;
          const double d = (obs[a].foot_field - truth[g].position_robot).norm();
          if (d <= gate(truth[g].position_robot.norm())) pairs.emplace_back(d, a, g);
        }
      std::sort(pairs.begin(), pairs.end());
      std::vector<int> det_match(obs.size(), -1), gt_match(truth.size(), -1);
      for (auto [d, a, g] : pairs) {
        if (det_match[a] >= 0 || gt_match[g] >= 0) continue;
        det_match[a] = static_cast<int>(g);
        gt_match[g] = static_cast<int>(a);
      }
      std::vector<bool> goal_used(goals.size(), false);
      for (size_t a = 0; a < obs.size(); ++a) {
        const auto& o = obs[a];
        Band& b = t.bands[static_cast<size_t>(band_of(o.foot_field.norm()))];
        ++b.detections;
        ++t.detections;
        if (det_match[a] >= 0) {
          ++b.tp;
          const double dt = truth[static_cast<size_t>(det_match[a])].position_robot.norm();
          b.rel_err.push_back(std::abs(o.foot_field.norm() - dt) / dt);
          if (opt.verbose && std::abs(o.foot_field.norm() - dt) / dt > 0.08)
            std::cerr << "ERR " << file << " pair " << k << (upper ? " upper" : " lower") << " robot "
                      << truth[static_cast<size_t>(det_match[a])].id << " at ("
                      << truth[static_cast<size_t>(det_match[a])].position_robot.x() << ", "
                      << truth[static_cast<size_t>(det_match[a])].position_robot.y() << ") det (" << o.foot_field.x()
                      << ", " << o.foot_field.y() << ") image (" << o.foot_image.x() << ", " << o.foot_image.y()
                      << ") rel " << std::abs(o.foot_field.norm() - dt) / dt << " spots " << o.spots
                      << (o.stitched ? " stitched" : "") << "\n";
          continue;
        }
        // A goal part (a post, the net) takes at most one detection per image, the nearest
        // within the gate: more detections around a goal are false positives.
        int part = -1;
        double part_d = 0;
        for (size_t gi = 0; gi < goals.size(); ++gi) {
          if (goal_used[gi]) continue;
          const Eigen::Vector2d qr = s.robot.to_robot(goals[gi].nearest(s.robot.to_field(o.foot_field)));
          const double d = (qr - o.foot_field).norm();
          if (d <= gate(qr.norm()) && (part < 0 || d < part_d)) {
            part = static_cast<int>(gi);
            part_d = d;
          }
        }
        if (part >= 0) {
          goal_used[static_cast<size_t>(part)] = true;
          ++b.posts;
        } else {
          ++b.fp;
          ++t.fp;
          if (opt.verbose)
            std::cerr << "FP " << file << " pair " << k << (upper ? " upper" : " lower") << " at (" << o.foot_field.x()
                      << ", " << o.foot_field.y() << ") image (" << o.foot_image.x() << ", " << o.foot_image.y()
                      << ") h " << o.height_m << " w " << o.width_m << " spots " << o.spots
                      << (o.stitched ? " stitched" : "") << "\n";
        }
      }
      if (upper) {
        // Recall: robots fully inside the upper image and not behind a nearer robot's box.
        for (size_t g = 0; g < truth.size(); ++g) {
          const auto& o = truth[g];
          if (!o.in_image) continue;
          const auto& bb = o.bbox_px;
          if (bb[0] <= 1 || bb[1] <= 1 || bb[2] >= 638 || bb[3] >= 478) continue;
          bool hidden = false;
          for (size_t h = 0; h < truth.size(); ++h) {
            const auto& q = truth[h];
            if (h == g || !q.in_image || q.position_robot.norm() >= o.position_robot.norm()) continue;
            hidden = hidden || (q.bbox_px[0] < bb[2] && q.bbox_px[2] > bb[0]);
          }
          if (hidden) continue;
          Band& b = t.bands[static_cast<size_t>(band_of(o.position_robot.norm()))];
          ++b.visible;
          b.found += gt_match[g] >= 0;
          if (opt.verbose && gt_match[g] < 0)
            std::cerr << "NOT FOUND " << file << " pair " << k << " robot " << o.id << " at (" << o.position_robot.x()
                      << ", " << o.position_robot.y() << ") foot image (" << o.foot_image.x() << ", "
                      << o.foot_image.y() << ")\n";
        }
        // Spanning both cameras: foot in the lower image, body in this upper image; one
        // detection in the pair (lower's own or the upper's, stitched or not).
        for (const auto& o : truth) {
          if (!o.in_image || o.foot_image.y() < 480) continue;
          const sim::ObstacleTruth* low = nullptr;
          for (const auto& q : gt[1].obstacles)
            if (q.id == o.id) low = &q;
          if (!low || !low->in_image || low->foot_image.y() < 0 || low->foot_image.y() >= 480 ||
              low->foot_image.x() < 0 || low->foot_image.x() >= 640)
            continue;
          bool hidden = false;
          for (const auto& q : truth)
            if (q.id != o.id && q.in_image && q.position_robot.norm() < o.position_robot.norm() &&
                q.bbox_px[0] < o.bbox_px[2] && q.bbox_px[2] > o.bbox_px[0])
              hidden = true;
          if (hidden) continue;
          ++t.spanning;
          int hits = 0;
          bool stitched = false;
          for (const auto& d : per_image[0])
            if ((d.foot_field - o.position_robot).norm() <= gate(o.position_robot.norm())) {
              ++hits;
              stitched = stitched || d.stitched;
            }
          for (const auto& d : per_image[1])
            if ((d.foot_field - low->position_robot).norm() <= gate(low->position_robot.norm())) ++hits;
          if (hits == 1) {
            ++t.spanning_once;
            t.spanning_stitched += stitched;
          } else if (hits == 0) {
            ++t.spanning_missed;
            if (opt.verbose)
              std::cerr << "MISSED spanning " << file << " pair " << k << " robot " << o.id << " at ("
                        << o.position_robot.x() << ", " << o.position_robot.y() << ") lower foot ("
                        << low->foot_image.x() << ", " << low->foot_image.y() << ")\n";
          } else {
            ++t.spanning_twice;
          }
        }
      }
    }
    ++t.pairs;
  }
  return t;
}

}  // namespace

int main(int argc, char** argv)
{
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error("missing value after " + a);
      return argv[++i];
    };
    try {
      if (a == "--step-s")
        opt.step_s = std::stod(next());
      else if (a == "--max-frames")
        opt.max_frames = std::stoi(next());
      else if (a == "--config-dir")
        opt.config_dir = next();
      else if (a == "--boundary")
        opt.boundary = next();
      else if (a == "--png-dir")
        opt.png_dir = next();
      else if (a == "--png-every")
        opt.png_every = std::max(1, std::stoi(next()));
      else if (a == "--image-space")
        opt.image_space = true;
      else if (a == "--verbose")
        opt.verbose = true;
      else if (a == "--trace")
        opt.trace_pair = std::stoi(next());
      else if (!a.empty() && a[0] == '-')
        return usage();
      else
        opt.scenarios.push_back(a);
    } catch (const std::exception& e) {
      std::cerr << "naostack-eval-obstacles: " << e.what() << "\n";
      return usage();
    }
  }
  if (opt.scenarios.empty() || opt.step_s <= 0 || (opt.boundary != "detected" && opt.boundary != "truth"))
    return usage();
  try {
    const auto dir = opt.config_dir.empty() ? naostack::runtime::config_dir() : opt.config_dir;
    const auto vparams = naostack::runtime::Params::load(dir / "visual_obstacles.yaml");
    const vo::Params vp = vo::params_table().read(vparams);
    const naostack::color::GreenClassifier green(naostack::color::read_green_box(vparams, "green"));
    const fb::Params fp = fb::params_table().read(naostack::runtime::Params::load(dir / "field_boundary.yaml"));
    const auto fcy = naostack::runtime::Params::load(dir / "field_color.yaml");
    const FieldColorSetup fcs{naostack::color::field_color_table().read(fcy), fcy.get<double>("boundary_max_age_s")};
    Totals all;
    std::ostringstream per;
    for (size_t i = 0; i < opt.scenarios.size(); ++i) {
      const Totals t = run(opt.scenarios[i], opt, vp, green, fp, fcs);
      all.add(t);
      per << (i ? "," : "") << "\"" << std::filesystem::path(opt.scenarios[i]).stem().string() << "\":" << json(t);
    }
    std::cout << "{\"boundary\":\"" << opt.boundary << "\",\"path\":\"" << (opt.image_space ? "image_space" : "metric")
              << "\",\"step_s\":" << opt.step_s << ",\"scenarios\":{" << per.str() << "},\"total\":" << json(all)
              << "}\n";
  } catch (const std::exception& e) {
    std::cerr << "naostack-eval-obstacles: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
