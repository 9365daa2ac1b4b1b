// naostack-sim-frame: renders one camera frame of a scenario offline (no DDS) and writes it as
// PNG and/or raw YUYV, with the ground truth as JSON. For docs, debugging and perception tools.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/render/render.hpp"

using namespace naostack;

namespace {
int usage()
{
  std::cerr << "usage: naostack-sim-frame --scenario FILE [--t SECONDS] [--camera upper|lower]\n"
               "                          [--png OUT.png [--scale S]] [--raw OUT.yuyv] [--truth OUT.json] [--frame N]\n"
               "                          [--both-png OUT.png [--scale S]]  (upper above lower)\n"
               "                          [--beside REAL.png|jpg --side-png OUT.png [--scale S]]\n"
               "                          (the rendered frame left of a real image, both at 640x480 x S)\n";
  return 2;
}
}  // namespace

int main(int argc, char** argv)
{
  std::string scenario, png, raw, truth, both, beside, side, camera = "upper";
  double t = 0, scale = 1.0;
  uint64_t frame = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error("missing value after " + a);
      return argv[++i];
    };
    try {
      if (a == "--scenario")
        scenario = next();
      else if (a == "--t")
        t = std::stod(next());
      else if (a == "--camera")
        camera = next();
      else if (a == "--png")
        png = next();
      else if (a == "--raw")
        raw = next();
      else if (a == "--truth")
        truth = next();
      else if (a == "--frame")
        frame = std::stoull(next());
      else if (a == "--both-png")
        both = next();
      else if (a == "--beside")
        beside = next();
      else if (a == "--side-png")
        side = next();
      else if (a == "--scale")
        scale = std::stod(next());
      else
        return usage();
    } catch (const std::exception& e) {
      std::cerr << "naostack-sim-frame: " << e.what() << "\n";
      return usage();
    }
  }
  if (scenario.empty() || (camera != "upper" && camera != "lower") || beside.empty() != side.empty()) return usage();
  try {
    sim::World world(sim::load_scenario(scenario));
    sim::Renderer renderer(world);
    sim::WorldState s;
    world.at(t, s);
    const auto cam = camera == "upper" ? geometry::CameraId::Upper : geometry::CameraId::Lower;
    const geometry::CameraMatrix cm = world.camera_matrix(s, cam);
    std::vector<uint8_t> img(renderer.frame_bytes());
    renderer.render(s, cm, frame * 2 + (cam == geometry::CameraId::Lower ? 1 : 0), img.data());
    if (!raw.empty()) {
      std::ofstream out(raw, std::ios::binary);
      out.write(reinterpret_cast<const char*>(img.data()), static_cast<std::streamsize>(img.size()));
      if (!out) throw std::runtime_error(raw + ": cannot write");
    }
    if (!png.empty()) {
      if (!(scale > 0 && scale <= 1)) throw std::runtime_error("--scale must be in (0, 1]");
      cv::Mat yuyv(renderer.height(), renderer.width(), CV_8UC2, img.data()), bgr;
      cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
      if (scale < 1) cv::resize(bgr, bgr, cv::Size(), scale, scale, cv::INTER_AREA);
      if (!cv::imwrite(png, bgr, {cv::IMWRITE_PNG_COMPRESSION, 9})) throw std::runtime_error(png + ": cannot write");
    }
    if (!both.empty()) {
      if (!(scale > 0 && scale <= 1)) throw std::runtime_error("--scale must be in (0, 1]");
      std::vector<cv::Mat> parts;
      for (auto c : {geometry::CameraId::Upper, geometry::CameraId::Lower}) {
        std::vector<uint8_t> buf(renderer.frame_bytes());
        renderer.render(s, world.camera_matrix(s, c), frame * 2 + (c == geometry::CameraId::Lower ? 1 : 0), buf.data());
        cv::Mat yuyv(renderer.height(), renderer.width(), CV_8UC2, buf.data()), bgr, small;
        cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
        cv::resize(bgr, small, cv::Size(), scale, scale, cv::INTER_AREA);
        parts.push_back(small);
      }
      cv::Mat out;
      cv::vconcat(parts, out);
      if (!cv::imwrite(both, out, {cv::IMWRITE_PNG_COMPRESSION, 9})) throw std::runtime_error(both + ": cannot write");
    }
    if (!side.empty()) {
      // For docs: composed at doc-build time, the real image is read where it lies, never copied.
      if (!(scale > 0 && scale <= 1)) throw std::runtime_error("--scale must be in (0, 1]");
      const cv::Mat real = cv::imread(beside, cv::IMREAD_COLOR);
      if (real.empty()) throw std::runtime_error(beside + ": cannot read the image");
      cv::Mat yuyv(renderer.height(), renderer.width(), CV_8UC2, img.data()), bgr, a, b, out;
      cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
      const cv::Size size(static_cast<int>(std::lround(640 * scale)), static_cast<int>(std::lround(480 * scale)));
      cv::resize(bgr, a, size, 0, 0, cv::INTER_AREA);
      cv::resize(real, b, size, 0, 0, cv::INTER_AREA);
      cv::hconcat(a, b, out);
      if (!cv::imwrite(side, out, {cv::IMWRITE_PNG_COMPRESSION, 9})) throw std::runtime_error(side + ": cannot write");
    }
    if (!truth.empty()) {
      sim::GroundTruthFrame gt;
      renderer.ground_truth(s, cm, gt);
      std::ofstream out(truth);
      out << "{\"scenario\":\"" << world.scenario().name << "\",\"t\":" << t << ",\"camera\":\"" << camera
          << "\",\"robot\":[" << gt.robot.x << "," << gt.robot.y << "," << gt.robot.theta << "],\"ball\":["
          << gt.ball.x() << "," << gt.ball.y() << "],\"obstacles\":[";
      for (size_t i = 0; i < gt.obstacles.size(); ++i) {
        const auto& o = gt.obstacles[i];
        out << (i ? "," : "") << "{\"id\":" << o.id << ",\"field\":[" << o.position_field.x() << ","
            << o.position_field.y() << "],\"robot\":[" << o.position_robot.x() << "," << o.position_robot.y()
            << "],\"in_image\":" << (o.in_image ? "true" : "false") << ",\"foot_image\":[" << o.foot_image.x() << ","
            << o.foot_image.y() << "],\"bbox\":[" << o.bbox_px[0] << "," << o.bbox_px[1] << "," << o.bbox_px[2] << ","
            << o.bbox_px[3] << "],\"visible_height_px\":" << o.visible_height_px
            << ",\"posture\":" << static_cast<int>(o.posture) << "}";
      }
      out << "],\"boundary_row\":[";
      for (size_t i = 0; i < gt.boundary_row.size(); ++i) out << (i ? "," : "") << gt.boundary_row[i];
      out << "],\"boundary_hidden\":[";
      for (size_t i = 0; i < gt.boundary_hidden.size(); ++i) out << (i ? "," : "") << int{gt.boundary_hidden[i]};
      out << "]}\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "naostack-sim-frame: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
