// The sim node: the simulated NAO on the simulated field. It renders both cameras from the world
// (30 Hz each, each image with its camera matrix), publishes odometry (true motion with
// configurable drift) and ground truth (per image, and per odometry cycle with camera 255), and
// serves the LoLA socket through the embedded LoLA simulator (sim/lola), whose sonar, IMU and
// head joint angles come from the same world as the images; the world is the scenario
// config/sim.yaml names (config/scenarios/<name>.yaml).
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include "services/runtime/node.hpp"
#include "sim/lola/lola_simulator.hpp"
#include "sim/render/render.hpp"

namespace naostack::sim {

// Odometry drift (systematic errors of a walking robot's odometry).
struct OdometryDrift {
  double scale_x, scale_y, scale_theta;  // relative errors of the measured motion
  double theta_per_m;                    // heading drift per metre walked, rad
};

// Integrates true robot motion into drifting odometry (robot frame at start = origin). Plain C++.
class DriftingOdometry {
public:
  explicit DriftingOdometry(OdometryDrift d) : drift_(d) {}
  void reset(const Pose2& truth) { last_ = truth, odom_ = {}, started_ = true; }
  // Feeds the true world pose; returns the odometry pose.
  const Pose2& update(const Pose2& truth);
  const Pose2& pose() const { return odom_; }

private:
  OdometryDrift drift_;
  Pose2 last_, odom_;
  bool started_ = false;
};

// Feeds the LoLA simulator from the world (its hook, on the simulator thread).
class WorldLola : public lola_sim::LolaWorld {
public:
  WorldLola(const World& world, uint64_t start_ns, bool loop, SonarConfig sonar);
  void update(uint64_t t_ns, const lola_sim::JointState& joints, lola_sim::SensorValues& out) override;

private:
  const World& world_;
  uint64_t start_ns_;
  bool loop_;
  SonarConfig sonar_;
  WorldState state_;
  uint64_t frames_ = 0;
  std::array<float, 2> sonar_m_{};
  double last_angle_x_ = 0, last_angle_y_ = 0;
  uint64_t last_t_ns_ = 0;
};

// Scenario time from the robot clock (looping after duration_s when loop).
double scenario_time(const Scenario& s, uint64_t start_ns, uint64_t now_ns, bool loop);

// The node's parameters (config/sim.yaml); keys, limits, units and meaning are node_table().
struct SimParams {
  std::string scenario;  // config/scenarios/<name>.yaml, or a path
  bool loop;
  bool ground_truth;
  double camera_rate_hz;
  bool camera[2];  // upper, lower
  double odometry_rate_hz;
  OdometryDrift drift;
  SonarConfig sonar;
  bool lola_enabled;
  std::string lola_socket;
  int lola_realtime_priority;
};
const runtime::ParamTable<SimParams>& node_table();

class SimNode : public runtime::Node {
public:
  explicit SimNode(runtime::NodeContext& ctx);
  ~SimNode() override;
  const World& world() const { return *world_; }

protected:
  void on_shutdown() override;

private:
  struct CameraPipe;
  // The world, the renderers and the LoLA simulator (not while describing()).
  void start();
  void camera_loop(CameraPipe& p);
  void publish_odometry();
  void publish_camera_status();
  void apply_fault(const nao::SimFault& f);

  SimParams p_;
  std::unique_ptr<World> world_;  // none while describing()
  uint64_t start_ns_ = 0;

  runtime::Publication<nao::CameraImage>* pub_image_[2] = {nullptr, nullptr};
  runtime::Publication<nao::GroundTruth>* pub_truth_ = nullptr;
  runtime::Publication<nao::Odometry>* pub_odom_ = nullptr;
  runtime::Publication<nao::CameraStatus>* pub_camera_status_ = nullptr;
  nao::CameraStatus camera_status_;
  uint64_t camera_status_ns_ = 0;  // when the last one went out
  // One rendering thread per camera (each its own renderer and buffers): two cores when there
  // are two, and a fair share of a busy machine for each camera.
  struct CameraPipe {
    int cam = 0;
    std::unique_ptr<Renderer> renderer;
    std::unique_ptr<nao::CameraImage> image;
    std::unique_ptr<nao::GroundTruth> truth_msg;
    GroundTruthFrame truth;
    WorldState state;
    std::thread thread;
    // Frames published, and camera periods skipped because rendering fell behind (the
    // driver_sequence numbers that never came): CameraState.not_rendered, not `dropped`.
    std::atomic<uint64_t> frames{0};
    std::atomic<uint64_t> not_rendered{0};
    uint64_t frames_at_last_status = 0;
    // sim/fault camera_stall: no frame until then (steady-clock ns); the last frame's time.
    std::atomic<uint64_t> stall_until_ns{0};
    std::atomic<uint64_t> last_frame_ns{0};
  };
  std::vector<std::unique_ptr<CameraPipe>> pipes_;
  std::mutex truth_mu_;  // both camera threads publish ground truth
  WorldState odom_state_;
  std::unique_ptr<DriftingOdometry> odometry_;
  nao::Odometry odom_msg_;
  std::unique_ptr<nao::GroundTruth> cycle_truth_;  // camera 255: the world at each odometry cycle

  std::unique_ptr<WorldLola> lola_world_;
  std::unique_ptr<lola_sim::LolaSimulator> lola_;
  std::atomic<bool> stop_{false};
};

}  // namespace naostack::sim
