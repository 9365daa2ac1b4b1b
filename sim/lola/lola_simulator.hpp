// A LoLA simulator: a Unix stream socket server that behaves like the NAO V6's LoLA
// (DESIGN.md §6): once a client is connected it sends one 896-byte msgpack sensor map every
// 12 ms with real timing (CLOCK_MONOTONIC, absolute deadlines), reads the client's one actuator
// map per frame, and applies the commanded positions and stiffness to simulated joints.
//
// The sensor values come from the simulator's own plausible models (a standing robot: gravity
// on the accelerometer, weight on the FSRs, battery draining, joint temperatures rising with
// current, sonar from obstacles given in the options). A world (the naostack-sim process) can
// override any of them through LolaWorld::update, called once per frame on the simulator
// thread before the frame is encoded.
//
// Fault injection (tests, the command line): drop the client, stall (send nothing for a while),
// send malformed or truncated frames.
//
// Thread model: start() binds the socket and starts one thread that serves it; every public
// method may be called from any thread while it runs.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hal_nao/lola_layout.hpp"

namespace naostack::lola_sim {

using lola::kJointCount;

// The simulated joints, as the simulator applied them.
struct JointState {
  std::array<float, kJointCount> position_rad{};            // measured (follows the command)
  std::array<float, kJointCount> stiffness{};               // applied stiffness 0..1
  std::array<float, kJointCount> commanded_position_rad{};  // last Position the client sent
  std::array<float, kJointCount> current_a{};               // motor current from the model
  std::array<float, kJointCount> temperature_c{};
};

// LEDs and sonar enable as last commanded by the client (LoLA keeps commands until replaced).
struct ActuatorState {
  std::array<float, lola::kChestCount> chest{};
  std::array<float, lola::kEarCount> l_ear{}, r_ear{};
  std::array<float, lola::kEyeCount> l_eye{}, r_eye{};
  std::array<float, lola::kFootLedCount> l_foot{}, r_foot{};
  std::array<float, lola::kSkullCount> skull{};
  std::array<bool, 2> sonar_enable{true, true};
  uint64_t replies = 0;  // actuator maps received and applied
};

// Everything one sensor frame carries, in LoLA order and units (joint arrays indexed by
// lola::Joint, touch by lola::Touch, FSR by lola::Fsr, sonar by lola::Side).
struct SensorValues {
  std::array<float, kJointCount> position_rad{};
  std::array<float, kJointCount> stiffness{};
  std::array<float, kJointCount> temperature_c{};
  std::array<float, kJointCount> current_a{};
  std::array<int32_t, kJointCount> status{};
  float battery_charge = 1.0f;      // 0..1
  float battery_status = 0.0f;      // raw status word (float on the wire)
  float battery_current_a = -1.0f;  // negative: discharging
  float battery_temperature_c = 30.0f;
  std::array<float, 3> accelerometer_mps2{};
  std::array<float, 3> gyroscope_radps{};
  std::array<float, 2> angles_rad{};  // torso angle X, Y
  std::array<float, 2> sonar_m{};     // left, right
  std::array<float, lola::kFsrCount> fsr_kg{};
  std::array<float, lola::kTouchCount> touch{};
  // RobotConfig: 20-character ids and 5-character versions make the frame exactly 896 bytes,
  // as on a real NAO V6.
  std::string body_id = "P0000074A05S94F00014";
  std::string body_version = "6.0.0";
  std::string head_id = "P0000073A07S94F00049";
  std::string head_version = "6.0.0";
};

// The hook through which a world feeds the simulator. `out` arrives filled by the simulator's
// own models (joint arrays from `joints`); the world overwrites what it knows (sonar, IMU, FSR,
// touch, ...). Called on the simulator thread once per frame; must not block.
class LolaWorld {
public:
  virtual ~LolaWorld() = default;
  virtual void update(uint64_t t_ns, const JointState& joints, SensorValues& out) = 0;
};

// An obstacle for the built-in sonar model: a cylinder at (x, y) metres, robot-relative
// (x forward, y left).
struct Obstacle {
  double x_m = 0.0;
  double y_m = 0.0;
  double radius_m = 0.1;
};

struct LolaSimOptions {
  std::string socket_path = "/tmp/robocup";
  std::chrono::nanoseconds period{lola::kCyclePeriodNs};
  lola::BatteryOrder battery_order = lola::BatteryOrder::ChargeStatusCurrentTemp;
  std::vector<Obstacle> obstacles;            // built-in sonar model (no world, or world leaves sonar)
  double sonar_max_m = 5.0;                   // what the sonar reports with no echo
  double battery_drain_per_s = 1.0 / 3600.0;  // charge fraction per second (about an hour)
  double battery_start = 1.0;
  double ambient_c = 30.0;       // joint and battery start temperature
  double joint_response = 0.3;   // fraction of the position error removed per cycle at stiffness 1
  double heat_c_per_a2s = 0.05;  // joint heating per A^2 per second (I^2 R)
  double cool_per_s = 0.002;     // Newton cooling towards ambient, per second
  double noise = 0.0;            // std-dev scale of sensor noise (0: deterministic)
  uint32_t seed = 1;
  std::array<float, kJointCount> initial_position_rad{};  // zero: the standing pose below
  bool use_standing_pose = true;
  // SCHED_FIFO priority of the serving thread (LoLA runs real-time on the robot); 0: normal
  // scheduling. Where not permitted, a warning on stderr.
  int realtime_priority = 0;
  int cpu = -1;  // CPU the serving thread is pinned to, -1: any
};

// What the simulator counted, for tests and bench_hal.
struct LolaSimStats {
  bool client_connected = false;
  uint64_t clients_accepted = 0;
  uint64_t frames_sent = 0;         // complete sensor frames
  uint64_t faulty_frames_sent = 0;  // malformed or truncated
  uint64_t replies = 0;             // actuator maps received
  uint64_t missed_replies = 0;      // frames with no reply before the next frame was due
  uint64_t late_frames = 0;         // frames sent more than half a period after their deadline
  uint64_t reply_errors = 0;        // replies that were not a valid actuator map
  uint64_t stalls = 0;
  std::string last_reply_error;
};

// Reply latency as the LoLA side sees it: frame written -> reply complete.
struct LatencySummary {
  uint64_t count = 0;
  double p50_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
};

class LolaSimulator {
public:
  // world may be null (built-in models only); it must outlive the simulator.
  explicit LolaSimulator(LolaSimOptions options, LolaWorld* world = nullptr);
  ~LolaSimulator();  // stop()
  LolaSimulator(const LolaSimulator&) = delete;
  LolaSimulator& operator=(const LolaSimulator&) = delete;

  // Binds the socket (replacing a stale socket file) and starts the serving thread. Throws
  // std::runtime_error naming the path when it cannot bind.
  void start();
  // Stops the thread, closes the client and removes the socket file. Idempotent.
  void stop();
  bool running() const { return running_.load(); }
  const LolaSimOptions& options() const { return options_; }

  JointState joints() const;
  ActuatorState actuators() const;
  SensorValues last_sensors() const;  // the values of the last frame sent
  LolaSimStats stats() const;
  LatencySummary reply_latency() const;  // over every reply since start (or reset)
  void reset_latency();

  // Fault injection. Each takes effect at the next frame.
  void drop_client();                             // close the client's connection
  void stall(std::chrono::nanoseconds duration);  // send no frame for this long (client stays)
  void send_malformed(int frames);                // next frames: 896 bytes that are not a sensor map
  void send_truncated(int frames);                // next frames: cut after half their bytes

private:
  void run();
  struct Impl;
  LolaSimOptions options_;
  LolaWorld* world_;
  std::atomic<bool> running_{false};
  std::unique_ptr<Impl> impl_;
};

// Parses "x,y[,radius]" (metres); throws std::invalid_argument naming the text.
Obstacle parse_obstacle(const std::string& text);

// The built-in sonar model: distance seen by the left/right sonar to the nearest obstacle
// surface inside its cone, else max_m. Cones after DESIGN.md §6 (B-Human 2013): 90 degree
// opening, axes rotated +-22.5 degrees, transducers at (50.7, +-37.85) mm.
std::array<float, 2> sonar_from_obstacles(const std::vector<Obstacle>& obstacles, double max_m);

// A plausible standing pose (radians, LoLA joint order).
std::array<float, kJointCount> standing_pose();

}  // namespace naostack::lola_sim
