// naostack-calibrate: fits a robot's extrinsic camera calibration (config/robots/<robot>/camera.yaml,
// `calibration.*`) to images of the field taken at known places, and prints JSON.
//   naostack-calibrate [options] --shot CAMERA,IMAGE,POSE [--shot ...]
// The fit is tools/calibrate/calibration.hpp; how a team uses it: docs/camera_calibration.md.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "services/common/geometry/calibration_table.hpp"
#include "services/runtime/description.hpp"
#include "services/runtime/params.hpp"
#include "tools/calibrate/calibration.hpp"
#include "tools/perceive/image_io.hpp"
#include "tools/perceive/pose.hpp"

namespace geo = naostack::geometry;
namespace cal = naostack::calibrate;
namespace pc = naostack::perceive;

namespace {

void usage(std::ostream& o)
{
  o << "usage: naostack-calibrate [options] --shot CAMERA,IMAGE,POSE [--shot ...]\n"
       "Fits the robot's camera corrections (roll, pitch, yaw per camera; with --fit-body the body's\n"
       "roll and pitch) so that the SPL field's lines and border, projected through the camera matrix,\n"
       "lie on the lines and border seen in the images. Prints JSON.\n\n"
       "  --shot CAMERA,IMAGE,POSE  CAMERA upper|lower; IMAGE a PNG/JPEG (or raw YUYV with --raw) of\n"
       "                       the field; POSE the pose file of that moment (head_yaw, head_pitch,\n"
       "                       torso_angle_x, torso_angle_y in rad, and the robot's place x, y, heading:\n"
       "                       required here). Repeatable; images at several head yaws pin the body.\n"
       "  --robot NAME         start from config/robots/NAME/camera.yaml (zeros without one)\n"
       "  --write FILE         write the fitted calibration into FILE, a camera.yaml overlay\n"
       "                       (e.g. config/robots/nao1/camera.yaml; other keys in it are kept)\n"
       "  --fit-body           also fit the body's roll and pitch (needs several head yaws)\n"
       "  --raw WxH            the images are raw YUYV of this size\n"
       "  --config-dir DIR     config folder (camera.yaml, field_color.yaml, field_boundary.yaml);\n"
       "                       default $NAOSTACK_CONFIG_DIR\n"
       "  --max-residual PX    fail when the residual after the fit is larger (default 5)\n"
       "  --overlay DIR        write each image with the seen line points (red), border (yellow) and\n"
       "                       the field projected before (blue) and after the fit (green)\n"
       "  --help               this text\n";
}

std::string num(double v)
{
  std::ostringstream s;
  s.precision(5);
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

constexpr double kDegPerRad = 180.0 / M_PI;

std::string calibration_json(const geo::ExtrinsicCalibration& c)
{
  auto cam = [](const geo::CameraCorrection& k) {
    return "{\"roll_deg\":" + num(k.roll_rad * kDegPerRad) + ",\"pitch_deg\":" + num(k.pitch_rad * kDegPerRad) +
           ",\"yaw_deg\":" + num(k.yaw_rad * kDegPerRad) + "}";
  };
  return "{\"upper\":" + cam(c.upper) + ",\"lower\":" + cam(c.lower) +
         ",\"body_roll_deg\":" + num(c.body_roll_rad * kDegPerRad) +
         ",\"body_pitch_deg\":" + num(c.body_pitch_rad * kDegPerRad) + "}";
}

struct ShotArg {
  geo::CameraId camera;
  std::string image, pose;
};

// Writes the calibration into `file` (a camera.yaml overlay), keeping its other keys.
void write_overlay(const std::filesystem::path& file, const geo::ExtrinsicCalibration& c, const std::string& note,
                   const std::filesystem::path& config_dir)
{
  if (file.filename() != "camera.yaml")
    throw std::runtime_error("--write " + file.string() +
                             ": the calibration is the camera node's overlay, a file named camera.yaml "
                             "(config/robots/<robot>/camera.yaml)");
  YAML::Node root;
  if (std::filesystem::exists(file)) {
    try {
      root = YAML::LoadFile(file.string());
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(file.string() + ": not valid YAML, not overwritten: " + e.what());
    }
    if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    if (!root.IsMap()) throw std::runtime_error(file.string() + ": not a YAML map, not overwritten");
  }
  root["calibration"] = YAML::Load(geo::calibration_yaml(c))["calibration"];
  YAML::Emitter out;
  out << root;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream f(tmp);
    f << "# Overlay of config/camera.yaml for this robot. calibration.* written by naostack-calibrate\n"
         "# (docs/camera_calibration.md): "
      << note << "\n"
      << out.c_str() << "\n";
    if (!f) throw std::runtime_error(tmp.string() + ": cannot write");
  }
  // What the camera node will read: the overlay must load against the base config.
  try {
    std::filesystem::path check =
        std::filesystem::temp_directory_path() / ("naostack-calibrate-" + std::to_string(::getpid()));
    std::filesystem::create_directories(check);
    std::filesystem::copy_file(tmp, check / "camera.yaml", std::filesystem::copy_options::overwrite_existing);
    geo::read_calibration(config_dir, check);
    std::filesystem::remove_all(check);
  } catch (const std::exception& e) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(file.string() + ": not written, the overlay would not load: " + e.what());
  }
  std::filesystem::rename(tmp, file);
}

}  // namespace

int main(int argc, char** argv)
{
  std::vector<ShotArg> shots;
  std::string robot, write, overlay_dir;
  int raw_w = 0, raw_h = 0;
  cal::Options opt;
  std::filesystem::path config_dir = naostack::runtime::config_dir();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "naostack-calibrate: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      return 0;
    } else if (a == "--shot") {
      const std::string v = value();
      const size_t c1 = v.find(','), c2 = c1 == std::string::npos ? c1 : v.find(',', c1 + 1);
      if (c2 == std::string::npos) {
        std::cerr << "naostack-calibrate: --shot expects CAMERA,IMAGE,POSE, got '" << v << "'\n";
        return 2;
      }
      const std::string cam = v.substr(0, c1);
      if (cam != "upper" && cam != "lower") {
        std::cerr << "naostack-calibrate: --shot " << v << ": camera must be upper or lower, got '" << cam << "'\n";
        return 2;
      }
      shots.push_back({cam == "upper" ? geo::CameraId::Upper : geo::CameraId::Lower, v.substr(c1 + 1, c2 - c1 - 1),
                       v.substr(c2 + 1)});
    } else if (a == "--robot") {
      robot = value();
    } else if (a == "--write") {
      write = value();
    } else if (a == "--overlay") {
      overlay_dir = value();
    } else if (a == "--fit-body") {
      opt.fit_body = true;
    } else if (a == "--raw") {
      const std::string v = value();
      if (std::sscanf(v.c_str(), "%dx%d", &raw_w, &raw_h) != 2) {
        std::cerr << "naostack-calibrate: --raw expects WxH, got " << v << "\n";
        return 2;
      }
    } else if (a == "--config-dir") {
      config_dir = value();
    } else if (a == "--max-residual") {
      const std::string v = value();
      char* end = nullptr;
      opt.max_residual_px = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end || !(opt.max_residual_px > 0)) {
        std::cerr << "naostack-calibrate: --max-residual expects a positive number of pixels, got " << v << "\n";
        return 2;
      }
    } else {
      std::cerr << "naostack-calibrate: unknown argument " << a << "\n";
      usage(std::cerr);
      return 2;
    }
  }
  if (shots.empty()) {
    std::cerr << "naostack-calibrate: no --shot given: at least one image of the field with its pose file\n";
    usage(std::cerr);
    return 2;
  }

  try {
    geo::ExtrinsicCalibration start;
    if (!robot.empty()) {
      const auto dir = config_dir / "robots" / robot;
      if (!std::filesystem::exists(dir / "camera.yaml"))
        std::cerr << "naostack-calibrate: " << (dir / "camera.yaml").string()
                  << " does not exist: starting from zero corrections\n";
      start = geo::read_calibration(config_dir, dir);
    }
    std::vector<pc::YuyvImage> images;
    images.reserve(shots.size());
    std::vector<cal::Shot> in;
    for (const auto& s : shots) {
      const pc::CameraPose pose = pc::read_pose_file(s.pose);
      if (!pose.field_place)
        throw std::runtime_error(s.pose +
                                 ": no robot place (x, y, heading): calibration needs where the robot "
                                 "stood on the field when " +
                                 s.image + " was taken");
      images.push_back(pc::load_image(s.image, raw_w, raw_h));
      cal::Shot shot;
      shot.name = s.image;
      shot.camera = s.camera;
      shot.image = naostack::color::YuyvView(images.back().data.data(), images.back().width, images.back().height);
      shot.joints = geo::standing_joint_angles();
      shot.joints[geo::HeadYaw] = static_cast<float>(pose.head_yaw_rad);
      shot.joints[geo::HeadPitch] = static_cast<float>(pose.head_pitch_rad);
      shot.torso_angle_x_rad = pose.torso_angle_x_rad;
      shot.torso_angle_y_rad = pose.torso_angle_y_rad;
      shot.place = *pose.field_place;
      in.push_back(shot);
    }
    const auto res = cal::fit(in, naostack::eval_real::FieldModel::spl(), cal::Detectors::load(config_dir), opt, start);

    if (!overlay_dir.empty()) {
      std::filesystem::create_directories(overlay_dir);
      const auto field = naostack::eval_real::FieldModel::spl();
      for (size_t i = 0; i < in.size(); ++i) {
        cv::Mat bgr = pc::yuyv_to_bgr(images[i]);
        auto draw_field = [&](const geo::ExtrinsicCalibration& c, const cv::Scalar& colour) {
          const auto cm = cal::shot_camera_matrix(in[i], c);
          for (const auto* segs : {&field.lines, &field.carpet_edge})
            for (const auto& [a, b] : *segs)
              for (int k = 0; k < 400; ++k) {
                const Eigen::Vector2d p0 = in[i].place.to_robot(a + (b - a) * (k / 400.0));
                const Eigen::Vector2d p1 = in[i].place.to_robot(a + (b - a) * ((k + 1) / 400.0));
                if (p0.x() < 0.05 || p1.x() < 0.05) continue;
                const auto q0 = geo::field_to_image(cm, p0), q1 = geo::field_to_image(cm, p1);
                if (q0 && q1 && (geo::in_image(cm, *q0) || geo::in_image(cm, *q1)))
                  cv::line(bgr, {int(q0->x()), int(q0->y())}, {int(q1->x()), int(q1->y())}, colour, 1);
              }
        };
        for (const auto& p : res.shots[i].seen.line_points) cv::circle(bgr, {int(p.x()), int(p.y())}, 1, {0, 0, 255});
        for (const auto& p : res.shots[i].seen.border_points)
          cv::circle(bgr, {int(p.x()), int(p.y())}, 2, {0, 255, 255}, cv::FILLED);
        draw_field(start, {255, 80, 0});
        draw_field(res.calibration, {0, 255, 0});
        const auto file = std::filesystem::path(overlay_dir) /
                          (std::to_string(i) + "_" + std::filesystem::path(shots[i].image).stem().string() + ".png");
        if (!cv::imwrite(file.string(), bgr)) throw std::runtime_error(file.string() + ": cannot write");
      }
    }
    std::string out = "{\"images\":[";
    for (size_t i = 0; i < res.shots.size(); ++i) {
      const auto& s = res.shots[i];
      out += std::string(i ? "," : "") + "{\"image\":" + json_string(s.name) + ",\"camera\":\"" +
             (shots[i].camera == geo::CameraId::Upper ? "upper" : "lower") +
             "\",\"line_points\":" + std::to_string(s.line_points) +
             ",\"border_points\":" + std::to_string(s.border_points) + ",\"samples\":" + std::to_string(s.samples) +
             ",\"matched\":" + std::to_string(s.matched) + ",\"residual_before_px\":" + num(s.residual_before_px) +
             ",\"residual_after_px\":" + num(s.residual_after_px) + "}";
    }
    out += "],\"start\":" + calibration_json(start) + ",\"calibration\":" + calibration_json(res.calibration);
    out += ",\"sigma_deg\":{";
    for (size_t k = 0; k < res.fitted.size(); ++k)
      out += std::string(k ? "," : "") + json_string(res.fitted[k]) + ":" + num(res.sigma_deg[k]);
    out += "},\"residual_before_px\":" + num(res.residual_before_px) +
           ",\"residual_after_px\":" + num(res.residual_after_px) + ",\"median_after_px\":" + num(res.median_after_px) +
           ",\"matched\":" + std::to_string(res.matched) + ",\"iterations\":" + std::to_string(res.iterations);
    if (!write.empty()) {
      std::string note = std::to_string(shots.size()) + " image(s), residual " + num(res.residual_before_px) + " -> " +
                         num(res.residual_after_px) + " px, " + std::to_string(res.matched) + " matched points";
      write_overlay(write, res.calibration, note, config_dir);
      out += ",\"written\":" + json_string(write);
    }
    std::cout << out << "}" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "naostack-calibrate: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
