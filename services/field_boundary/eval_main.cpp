// naostack-eval-field-boundary: the §3 detector and the naive baseline over sim scenarios,
// offline (sim/world + sim/render, no DDS), against the renderer's ground-truth boundary rows.
//   naostack-eval-field-boundary [--step-s S] [--max-frames N] [--config-dir DIR] SCENARIO.yaml...
// Prints one JSON object: per scenario and camera, the median and 95th percentile of the
// per-column row error and the share of columns within 4 px, for "field_boundary" and "naive".
//
// Column error: predicted boundary row (hull, interpolated; "no field" = image height when the
// boundary is invalid) against the ground-truth row, both clamped to [0, height]: -1 (carpet
// above the image) counts as row 0, height (no own carpet in the column) as height.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "services/field_boundary/field_boundary.hpp"
#include "services/field_color/tracker.hpp"
#include "services/runtime/params.hpp"
#include "sim/render/render.hpp"

namespace fb = naostack::field_boundary;
namespace geo = naostack::geometry;
namespace sim = naostack::sim;

namespace {

// The ground truth ignores occlusion: a robot or goal right in front of the edge hides it. A
// column's edge counts as seen when at least 3 of the 4 pixels just below it show carpet green
// (carpet above the image, -1: the top 4 rows; no own carpet, height: nothing to hide).
bool edge_seen(const naostack::color::YuyvView& img, const naostack::color::GreenClassifier& g, int x, int gt)
{
  if (gt >= img.height) return true;
  gt = std::max(gt, 0);
  int n = 0;
  for (int r = gt; r < std::min(gt + 4, img.height); ++r) n += g.is_green(img, x, r) ? 1 : 0;
  return n >= 3;
}

struct Stats {
  std::vector<float> err;
  std::string json() const
  {
    std::vector<float> e = err;
    std::ostringstream s;
    s.precision(4);
    s << "{\"columns\":" << e.size();
    if (!e.empty()) {
      auto pct = [&](double q) {
        const size_t k = std::min(e.size() - 1, static_cast<size_t>(q * (e.size() - 1) + 0.5));
        std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(k), e.end());
        return e[k];
      };
      const double within = std::count_if(e.begin(), e.end(), [](float v) { return v <= 4.0f; }) / double(e.size());
      s << ",\"median_px\":" << pct(0.5) << ",\"p95_px\":" << pct(0.95) << ",\"within_4px\":" << within;
    }
    s << "}";
    return s.str();
  }
};

struct Errors {
  Stats all, seen;
  uint64_t images = 0;
  uint64_t valid = 0;
  double ms = 0;

  void add(const fb::Boundary& b, const std::vector<int16_t>& truth, const naostack::color::YuyvView& img,
           const naostack::color::GreenClassifier& g)
  {
    ++images;
    valid += b.valid ? 1 : 0;
    for (int x = 0; x < img.width; ++x) {
      const int t = truth[static_cast<size_t>(x)];
      const double pred = std::clamp(b.row_at(x, img.height), 0.0, static_cast<double>(img.height));
      const double gt = std::clamp(static_cast<double>(t), 0.0, static_cast<double>(img.height));
      const auto e = static_cast<float>(std::abs(pred - gt));
      all.err.push_back(e);
      if (edge_seen(img, g, x, t)) seen.err.push_back(e);
    }
  }
  std::string json() const
  {
    std::ostringstream s;
    s.precision(4);
    s << "{\"images\":" << images << ",\"valid_share\":" << (images ? double(valid) / images : 0.0)
      << ",\"all_columns\":" << all.json() << ",\"unoccluded_columns\":" << seen.json()
      << ",\"ms_per_image\":" << (images ? ms / images : 0.0) << "}";
    return s.str();
  }
};

void usage(std::ostream& o)
{
  o << "usage: naostack-eval-field-boundary [--step-s S] [--max-frames N] [--config-dir DIR] SCENARIO.yaml...\n"
       "Runs the field boundary detector (paper §3) and the naive first-green-from-the-top baseline over\n"
       "sim scenarios against ground truth; prints JSON. Default: every 0.2 s of each scenario.\n";
}

}  // namespace

int main(int argc, char** argv)
{
  double step_s = 0.2;
  long max_frames = -1;
  std::filesystem::path config_dir = naostack::runtime::config_dir();
  std::vector<std::string> scenarios;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "naostack-eval-field-boundary: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      return 0;
    } else if (a == "--step-s") {
      step_s = std::atof(value().c_str());
    } else if (a == "--max-frames") {
      max_frames = std::atol(value().c_str());
    } else if (a == "--config-dir") {
      config_dir = value();
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "naostack-eval-field-boundary: unknown option " << a << "\n";
      usage(std::cerr);
      return 2;
    } else {
      scenarios.push_back(a);
    }
  }
  if (scenarios.empty() || !(step_s > 0)) {
    usage(std::cerr);
    return 2;
  }

  try {
    const auto params = naostack::runtime::Params::load(config_dir / "field_boundary.yaml");
    // The node's keys, limits and green box, read as on the robot.
    const fb::Params p = fb::params_table().read(params);
    const naostack::color::GreenClassifier green(naostack::color::read_green_box(params, "green"));
    // The field-colour model as the field_color node keeps it (config/field_color.yaml): the §3
    // detector uses each camera's model once it is confident, the box before (as on the robot).
    const auto fc_params = naostack::runtime::Params::load(config_dir / "field_color.yaml");
    const auto fcp = naostack::color::field_color_table().read(fc_params);
    const double fc_max_age = fc_params.get<double>("boundary_max_age_s");

    std::string out = "{\"step_s\":" + std::to_string(step_s) + ",\"scenarios\":[";
    bool first = true;
    for (const auto& file : scenarios) {
      sim::World world(sim::load_scenario(file));
      sim::Renderer renderer(world);
      fb::FieldBoundaryDetector det(p, green);
      fb::FieldBoundaryDetector naive(p, green);
      naostack::field_color::FieldColorTracker trackers[2] = {{fcp, fc_max_age + step_s}, {fcp, fc_max_age + step_s}};
      naostack::color::FieldColorClassifiers classifiers(green);
      fb::LowerCameraMemory memory;
      sim::WorldState s;
      sim::GroundTruthFrame gt;
      std::vector<uint8_t> img(renderer.frame_bytes());
      Errors e[2], en[2];  // [camera]
      uint64_t frame = 0;
      for (double t = 0; t <= world.scenario().duration_s + 1e-9; t += step_s, ++frame) {
        if (max_frames >= 0 && static_cast<long>(frame) >= max_frames) break;
        world.at(t, s);
        // Lower first: its boundary is carried into the upper image of the same instant (§3).
        for (geo::CameraId cam : {geo::CameraId::Lower, geo::CameraId::Upper}) {
          const int ci = static_cast<int>(cam);
          const geo::CameraMatrix cm = world.camera_matrix(s, cam);
          renderer.render(s, cm, frame * 2 + static_cast<uint64_t>(ci), img.data());
          renderer.ground_truth(s, cm, gt);
          const naostack::color::YuyvView view(img.data(), renderer.width(), renderer.height());
          // Odometry: the true pose here; the sim process adds drift on DDS.
          const auto t0 = std::chrono::steady_clock::now();
          const uint64_t stamp = static_cast<uint64_t>(t * 1e9);
          const auto* carried =
              cam == geo::CameraId::Upper ? &memory.carried(s.robot, stamp, p.carry_max_age_s + step_s) : nullptr;
          det.set_classifier(classifiers.classifier(ci));
          const fb::Boundary& b = det.detect(view, cm, cam, carried);
          const auto t1 = std::chrono::steady_clock::now();
          trackers[ci].on_boundary(b.hull, b.valid, stamp);
          trackers[ci].on_image(view, cm, stamp);
          classifiers.update(ci, trackers[ci].model().state(), trackers[ci].model().confident());
          e[ci].ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
          e[ci].add(b, gt.boundary_row, view, green);
          if (cam == geo::CameraId::Lower) {
            if (b.valid)
              memory.remember(b.hull_field_m, s.robot, stamp);
            else
              memory.clear();
          }
          const auto t2 = std::chrono::steady_clock::now();
          const fb::Boundary& n = naive.detect_naive(view, cm, cam);
          en[ci].ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t2).count();
          en[ci].add(n, gt.boundary_row, view, green);
        }
      }
      out += std::string(first ? "" : ",") + "{\"scenario\":\"" + world.scenario().name +
             "\",\"frames\":" + std::to_string(frame) + ",\"field_boundary\":{\"upper\":" + e[0].json() +
             ",\"lower\":" + e[1].json() + "},\"naive\":{\"upper\":" + en[0].json() + ",\"lower\":" + en[1].json() +
             "}}";
      first = false;
    }
    out += "]}";
    std::cout << out << std::endl;
  } catch (const std::exception& ex) {
    std::cerr << "naostack-eval-field-boundary: " << ex.what() << "\n";
    return 1;
  }
  return 0;
}
