// A test node: publishes camera images and odometry like the camera/sim would, and records
// every nao/field_boundary (and, optionally, every camera image and ground truth it sees).
#pragma once

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "services/field_boundary/node.hpp"
#include "services/runtime/host.hpp"
#include "services/runtime/node.hpp"
#include "test/support/dds.hpp"

namespace naostack::fbtest {

struct Seen {
  uint64_t image_stamp_ns = 0;
  uint8_t camera = 0;
  bool valid = false;
  std::vector<std::pair<float, float>> hull;
};

class Probe : public runtime::Node {
public:
  explicit Probe(runtime::NodeContext& ctx)
      : Node(ctx), upper_(publish(topics::camera_upper)), lower_(publish(topics::camera_lower)),
        odo_(publish(topics::odometry))
  {
    subscribe(topics::field_boundary, [this](const nao::FieldBoundary& b) {
      Seen s{b.image_stamp_ns(), b.camera(), b.valid(), {}};
      for (const auto& p : b.hull_image()) s.hull.emplace_back(p.x(), p.y());
      std::lock_guard lock(mu);
      boundaries.push_back(std::move(s));
    });
  }
  // Also record images and ground truth arriving from elsewhere (the sim process).
  void watch_sim()
  {
    auto on_img = [this](const nao::CameraImage& i) {
      std::lock_guard lock(mu);
      images.emplace_back(i.header().stamp_ns(), i.camera());
    };
    subscribe(topics::camera_upper, on_img);
    subscribe(topics::camera_lower, on_img);
    subscribe(topics::ground_truth, [this](const nao::GroundTruth& g) {
      if (g.camera() > 1) return;
      std::lock_guard lock(mu);
      truth[{g.image_stamp_ns(), g.camera()}] = std::vector<int16_t>(g.boundary_row().begin(), g.boundary_row().end());
    });
  }
  runtime::Publication<nao::CameraImage>& upper_;
  runtime::Publication<nao::CameraImage>& lower_;
  runtime::Publication<nao::Odometry>& odo_;

  std::mutex mu;
  std::vector<Seen> boundaries;
  std::vector<std::pair<uint64_t, uint8_t>> images;
  std::map<std::pair<uint64_t, uint8_t>, std::vector<int16_t>> truth;
};

// One node per host, as separate processes would run them, on this test's domain.
inline runtime::HostOptions host_options(const std::string& robot, const std::string& node)
{
  runtime::HostOptions o;
  o.participant = test::participant_options(robot, robot + "-" + node);
  o.nodes = {node};
  o.publish_status = false;
  return o;
}

inline runtime::NodeRegistry registry()
{
  runtime::NodeRegistry r;
  r.add<field_boundary::FieldBoundaryNode>("field_boundary");
  r.add<Probe>("fb_probe");
  return r;
}

// The boundary's image row at column x, linear between hull points (480, the image bottom,
// for an empty hull: nothing of the field seen).
inline double row_on(const std::vector<std::pair<float, float>>& hull, double x)
{
  if (hull.empty()) return 480;
  if (x <= hull.front().first) return hull.front().second;
  if (x >= hull.back().first) return hull.back().second;
  for (size_t i = 1; i < hull.size(); ++i) {
    if (x <= hull[i].first) {
      const auto& a = hull[i - 1];
      const auto& b = hull[i];
      return a.second + (x - a.first) * (b.second - a.second) / (b.first - a.first);
    }
  }
  return hull.back().second;
}

}  // namespace naostack::fbtest
