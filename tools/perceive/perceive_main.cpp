// naostack-perceive: runs the perception libraries on one image and prints JSON.
//   naostack-perceive [options] IMAGE
// IMAGE is a PNG/JPEG (converted to YUYV as the camera delivers it) or raw YUYV (--raw WxH).
// The camera pose comes from --pose FILE or --head-yaw/--head-pitch/--torso-roll/--torso-pitch
// (these override the file's values); with neither, a warning and the documented fallback of
// tools/perceive/pose.hpp (horizon above the image: the whole image is scanned, nothing clipped).
//
// Output: one JSON object, one member per perception section. Each section is a function
// below taking the same Input; to add one (e.g. visual obstacles), write a function like
// field_boundary_section() and call it in main() where marked.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "services/common/color/field_color.hpp"
#include "services/common/color/green_classifier.hpp"
#include "services/common/geometry/calibration_table.hpp"
#include "services/common/geometry/geometry.hpp"
#include "services/field_boundary/field_boundary.hpp"
#include "services/field_boundary/node.hpp"
#include "services/runtime/description.hpp"
#include "services/runtime/params.hpp"
#include "services/runtime/participant.hpp"
#include "services/visual_obstacles/visual_obstacles.hpp"
#include "tools/perceive/image_io.hpp"
#include "tools/perceive/pose.hpp"

namespace geo = naostack::geometry;
namespace fb = naostack::field_boundary;
using naostack::perceive::YuyvImage;

namespace {

void usage(std::ostream& o)
{
  o << "usage: naostack-perceive [options] IMAGE\n"
       "Runs naostack perception on one image (PNG/JPEG, or raw YUYV with --raw) and prints JSON.\n\n"
       "options:\n"
       "  --raw WxH            IMAGE is raw YUYV of this size (e.g. 640x480)\n"
       "  --camera upper|lower camera the image came from (default upper)\n"
       "  --pose FILE          camera pose file (YAML/JSON: head_yaw, head_pitch, torso_angle_x,\n"
       "                       torso_angle_y in rad; optional x, y, heading on the field)\n"
       "  --head-yaw RAD       head yaw (overrides the pose file; otherwise 0)\n"
       "  --head-pitch RAD     head pitch, positive looks down (same)\n"
       "  --torso-roll RAD     torso angle X from the IMU (same)\n"
       "  --torso-pitch RAD    torso angle Y from the IMU (same)\n"
       "  Without --pose and angles: a warning, and the fallback pose (horizon above the image,\n"
       "  the whole image scanned; see tools/perceive/README.md)\n"
       "  --robot NAME         apply that robot's camera calibration (config/robots/NAME/camera.yaml)\n"
       "  --config-dir DIR     config folder (field_boundary.yaml); default $NAOSTACK_CONFIG_DIR\n"
       "  --calibrate          auto-calibrate the green classifier on this image first\n"
       "  --naive              also print the naive baseline (first green from the top)\n"
       "  --overlay FILE.png   write the image with spots (blue) and boundary (orange) drawn on it\n"
       "  --help               this text\n";
}

std::string num(double v)
{
  if (!std::isfinite(v)) return "null";  // unknown (an image-space obstacle's metres)
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// JSON string literal of s (paths and messages may hold quotes, backslashes, control bytes).
std::string json_string(const std::string& s)
{
  std::string o;
  naostack::runtime::append_json_string(o, s);
  return o;
}

std::string points_json(const std::vector<fb::Point>& pts)
{
  std::string s = "[";
  for (size_t i = 0; i < pts.size(); ++i) {
    if (i) s += ",";
    s += "[" + num(pts[i].x()) + "," + num(pts[i].y()) + "]";
  }
  return s + "]";
}

// Everything a section needs.
struct Input {
  YuyvImage image;
  naostack::color::YuyvView view;
  geo::CameraId camera = geo::CameraId::Upper;
  geo::CameraMatrix cm;
  bool pose_known = true;  // false: the fallback pose (visual obstacles take the image-space path)
  std::filesystem::path config_dir;
  bool calibrate = false;
  bool naive = false;
  std::string calibration_note;  // set by the first section that calibrates
};

std::string boundary_json(const fb::Boundary& b, int width, int height)
{
  std::string s = "{\"valid\":" + std::string(b.valid ? "true" : "false");
  s += ",\"spots\":" + points_json(b.spots);
  s += ",\"hull\":" + points_json(b.hull);
  s += ",\"hull_field_m\":" + points_json(b.hull_field_m);
  s += ",\"hulls_computed\":" + std::to_string(b.hulls_computed);
  s += ",\"best_hull\":" + std::to_string(b.best_hull);
  s += ",\"best_hull_score\":" + std::to_string(b.best_hull_score);
  // The boundary row of every 32nd column, for a quick look.
  s += ",\"row_every_32_px\":[";
  for (int x = 0; x < width; x += 32) s += (x ? "," : "") + num(std::round(b.row_at(x, height) * 10) / 10);
  return s + "]}";
}

// The field_boundary node's green box, or with --calibrate the field-colour model estimated on
// this image below the horizon (config/field_color.yaml), as the field_color node would.
naostack::color::GreenClassifier green_for(Input& in, const fb::NodeParams& node)
{
  naostack::color::GreenClassifier g(node.green);
  if (!in.calibrate) return g;
  naostack::color::FieldColorEstimator est(
      naostack::color::field_color_table().read(naostack::runtime::Params::load(in.config_dir / "field_color.yaml")));
  std::string why;
  const auto fc = est.estimate(
      in.view, [&](int x) { return fb::first_row_below_horizon(in.cm, x, in.image.height); }, &why);
  if (fc.field) {
    in.calibration_note = "field colour: hue " + num(fc.hue_deg) + " +- " + num(fc.hue_half_width_deg) +
                          " deg, chroma ratio " + num(fc.chroma_ratio) + " up to luma " + num(fc.luma_ref) +
                          ", luma from " + num(fc.luma_min) + ", share " + num(fc.share);
    return naostack::color::classifier_from(fc);
  }
  in.calibration_note = "no field colour found, configured box used: " + why;
  return g;
}

// Section "field_boundary" (paper §3), plus "field_boundary_naive" with --naive.
std::string field_boundary_section(Input& in, std::vector<fb::Point>* hull_out, std::vector<fb::Point>* spots_out)
{
  const fb::NodeParams node =
      fb::node_table().read(naostack::runtime::Params::load(in.config_dir / "field_boundary.yaml"));
  fb::FieldBoundaryDetector det(node.detector, green_for(in, node));
  const fb::Boundary& b = det.detect(in.view, in.cm, in.camera);
  if (hull_out) *hull_out = b.hull;
  if (spots_out) *spots_out = b.spots;
  std::string s = "\"field_boundary\":" + boundary_json(b, in.image.width, in.image.height);
  if (in.naive) {
    s += ",\"field_boundary_naive\":" +
         boundary_json(det.detect_naive(in.view, in.cm, in.camera), in.image.width, in.image.height);
  }
  return s;
}

// Section "visual_obstacles" (paper §2.2; visual_obstacles engineer): obstacles below the
// boundary found above. One image: nothing to stitch with; a lower image's cut obstacles are
// listed as stitch candidates. Without a pose (the fallback) the metric rules would be guesses:
// the image-space path (Detector::process_image_space), foot points in the image only.
std::string visual_obstacles_section(const Input& in, const std::vector<fb::Point>& hull)
{
  namespace vo = naostack::visual_obstacles;
  const auto params = naostack::runtime::Params::load(in.config_dir / "visual_obstacles.yaml");
  vo::Detector det(vo::params_table().read(params),
                   naostack::color::GreenClassifier(naostack::color::read_green_box(params, "green")));
  std::vector<float> rows;
  if (!hull.empty()) vo::boundary_rows_from_hull(hull, in.image.width, rows);
  const int cam = in.camera == geo::CameraId::Upper ? 0 : 1;
  const vo::Result& r =
      in.pose_known ? det.process(in.view, in.cm, cam, rows, {}, 1) : det.process_image_space(in.view, cam, rows);
  std::string s = std::string("\"visual_obstacles\":{\"path\":\"") + (in.pose_known ? "metric" : "image_space") +
                  "\",\"obstacles\":[";
  for (size_t i = 0; i < r.obstacles.size(); ++i) {
    const auto& o = r.obstacles[i];
    s += std::string(i ? "," : "") + "{\"foot_image\":[" + num(o.foot_image.x()) + "," + num(o.foot_image.y()) +
         "],\"foot_field_m\":[" + num(o.foot_field.x()) + "," + num(o.foot_field.y()) +
         "],\"width_m\":" + num(o.width_m) + ",\"height_m\":" + num(o.height_m) +
         ",\"spots\":" + std::to_string(o.spots) + "}";
  }
  s += "],\"stitch_candidates\":[";
  const auto sc = det.stitch_buffer();
  for (size_t i = 0; i < sc.size(); ++i)
    s += std::string(i ? "," : "") + "{\"foot_field_m\":[" + num(sc[i].foot_robot.x()) + "," +
         num(sc[i].foot_robot.y()) + "],\"visible_height_m\":" + num(sc[i].visible_height_m) + "}";
  const auto& st = r.stats;
  s += "],\"grid_rows\":" + std::to_string(st.grid_rows) + ",\"grid_points\":" + std::to_string(st.grid_points) +
       ",\"spots\":" + std::to_string(st.spots) + ",\"too_low\":" + std::to_string(st.too_low) +
       ",\"no_foot\":" + std::to_string(st.no_foot) + ",\"hands\":" + std::to_string(st.hands) + "}";
  return s;
}

}  // namespace

int main(int argc, char** argv)
{
  std::string path, overlay, pose_file, robot;
  int raw_w = 0, raw_h = 0;
  std::optional<double> head_yaw, head_pitch, torso_roll, torso_pitch;
  Input in;
  in.config_dir = naostack::runtime::config_dir();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "naostack-perceive: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    auto number = [&]() {
      const std::string v = value();
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end) {
        std::cerr << "naostack-perceive: " << a << ": not a number: " << v << "\n";
        std::exit(2);
      }
      return d;
    };
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      return 0;
    } else if (a == "--raw") {
      const std::string v = value();
      if (std::sscanf(v.c_str(), "%dx%d", &raw_w, &raw_h) != 2) {
        std::cerr << "naostack-perceive: --raw expects WxH, got " << v << "\n";
        return 2;
      }
    } else if (a == "--camera") {
      const std::string v = value();
      if (v == "upper")
        in.camera = geo::CameraId::Upper;
      else if (v == "lower")
        in.camera = geo::CameraId::Lower;
      else {
        std::cerr << "naostack-perceive: --camera expects upper or lower, got " << v << "\n";
        return 2;
      }
    } else if (a == "--pose") {
      pose_file = value();
    } else if (a == "--head-yaw") {
      head_yaw = number();
    } else if (a == "--head-pitch") {
      head_pitch = number();
    } else if (a == "--torso-roll") {
      torso_roll = number();
    } else if (a == "--torso-pitch") {
      torso_pitch = number();
    } else if (a == "--robot") {
      robot = value();
    } else if (a == "--config-dir") {
      in.config_dir = value();
    } else if (a == "--calibrate") {
      in.calibrate = true;
    } else if (a == "--naive") {
      in.naive = true;
    } else if (a == "--overlay") {
      overlay = value();
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "naostack-perceive: unknown option " << a << "\n";
      usage(std::cerr);
      return 2;
    } else if (path.empty()) {
      path = a;
    } else {
      std::cerr << "naostack-perceive: one image only (got " << path << " and " << a << ")\n";
      return 2;
    }
  }
  if (path.empty()) {
    usage(std::cerr);
    return 2;
  }

  try {
    in.image = naostack::perceive::load_image(path, raw_w, raw_h);
    in.view = naostack::color::YuyvView(in.image.data.data(), in.image.width, in.image.height);
    namespace pc = naostack::perceive;
    pc::CameraPose pose;
    pc::PoseSource source = pc::PoseSource::Options;
    if (!pose_file.empty()) {
      pose = pc::read_pose_file(pose_file);
      source = pc::PoseSource::File;
    } else if (!head_yaw && !head_pitch && !torso_roll && !torso_pitch) {
      pose = pc::fallback_pose(in.camera, in.image.width, in.image.height);
      source = pc::PoseSource::Fallback;
      in.pose_known = false;
      std::cerr << "naostack-perceive: warning: no camera pose given (--pose FILE or --head-pitch etc.): using the "
                   "fallback pose (head pitch "
                << num(pose.head_pitch_rad)
                << " rad, horizon above the image, the whole image scanned); distances are guesses\n";
    }
    if (head_yaw) pose.head_yaw_rad = *head_yaw;
    if (head_pitch) pose.head_pitch_rad = *head_pitch;
    if (torso_roll) pose.torso_angle_x_rad = *torso_roll;
    if (torso_pitch) pose.torso_angle_y_rad = *torso_pitch;
    geo::ExtrinsicCalibration calibration;
    if (!robot.empty()) {
      const auto dir = in.config_dir / "robots" / robot;
      if (!std::filesystem::exists(dir / "camera.yaml"))
        throw std::runtime_error((dir / "camera.yaml").string() + ": no calibration for robot " + robot);
      calibration = geo::read_calibration(in.config_dir, dir);
    }
    in.cm = pc::camera_matrix(pose, in.camera, in.image.width, in.image.height, calibration);

    std::vector<fb::Point> hull, spots;
    std::string out = "{\"image\":" + json_string(path) + ",\"width\":" + std::to_string(in.image.width) +
                      ",\"height\":" + std::to_string(in.image.height) + ",\"camera\":\"" +
                      (in.camera == geo::CameraId::Upper ? "upper" : "lower") + "\"";
    out += ",\"robot_calibration\":" + (robot.empty() ? std::string("null") : json_string(robot));
    out += std::string(",\"pose\":\"") + pc::to_string(source) + "\",\"camera_pose\":" + pc::pose_json(pose, source);
    const auto horizon = geo::horizon_row(in.cm);
    out += ",\"horizon_row\":" + (horizon ? num(*horizon) : std::string("null"));
    out += "," + field_boundary_section(in, &hull, &spots);
    out += "," + visual_obstacles_section(in, hull);
    // More sections here: out += "," + your_section(in);
    if (!in.calibration_note.empty()) out += ",\"green\":" + json_string(in.calibration_note);
    out += "}";
    std::cout << out << std::endl;

    if (!overlay.empty()) {
      cv::Mat bgr = naostack::perceive::yuyv_to_bgr(in.image);
      for (const auto& s : spots) cv::circle(bgr, {int(s.x()), int(s.y())}, 2, {255, 0, 0}, cv::FILLED);
      for (size_t i = 1; i < hull.size(); ++i)
        cv::line(bgr, {int(hull[i - 1].x()), int(hull[i - 1].y())}, {int(hull[i].x()), int(hull[i].y())}, {0, 140, 255},
                 2);
      if (!cv::imwrite(overlay, bgr)) throw std::runtime_error(overlay + ": cannot write");
    }
  } catch (const std::exception& e) {
    std::cerr << "naostack-perceive: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
