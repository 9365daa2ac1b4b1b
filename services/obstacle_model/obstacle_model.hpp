// Obstacle model: fuses every way the NAO perceives obstacles (paper §2: "visually, through
// ultrasound, with its foot bumpers, and with its arms") into one list of tracked obstacles in
// robot-relative coordinates: position, covariance, velocity when known, last-seen time and the
// sensors that saw them. Measurements join the nearest track, tracks that come close are merged,
// tracks not seen for a while are forgotten, and odometry moves them all as the robot walks.
//
// Plain C++ on Eigen (no DDS); the node converts messages into the inputs below.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "services/common/geometry/geometry.hpp"
#include "services/runtime/param_table.hpp"

namespace naostack::obstacle_model {

// Source bits, as nao::SOURCE_* in the IDL.
enum Source : uint8_t { sonar = 1, vision = 2, bumper = 4, arm = 8 };

// The model's parameters; their keys, limits, units and meaning are params_table(), their values
// config/obstacle_model.yaml (the paper gives no numbers for the fusion: starting values, each
// with its reason there).
struct Params {
  // Tracking.
  double association_distance_m;  // a measurement joins the nearest track within this
  double merge_distance_m;        // tracks this close to each other become one
  double forget_after_s;          // tracks not seen for this long are forgotten
  double max_position_sigma_m;    // tracks more uncertain than this are forgotten
  double accel_noise_mps2;        // constant-velocity model: random acceleration (1 sigma)
  double initial_velocity_sigma_mps;
  int velocity_min_updates;       // velocity reported after this many updates ...
  double velocity_min_span_s;     // ... over at least this long ...
  double velocity_max_sigma_mps;  // ... once this certain
  // Vision: foot points get a radial error proportional to distance.
  double vision_distance_sigma_ratio;
  double vision_min_sigma_m;
  double vision_bearing_sigma_rad;
  // Sonar: the cluster covariance of nao/us_obstacles, at least this.
  double sonar_min_sigma_m;
  // Foot bumpers: a press means an obstacle just in front of that foot.
  double bumper_threshold;  // touch value that counts as pressed
  int bumper_min_frames;    // consecutive pressed frames (debounce)
  double bumper_x_m;        // obstacle position: ahead of the toes ...
  double bumper_y_m;        // ... of the left (+) or right (-) foot
  double bumper_sigma_m;
  // Arms: measured shoulder pitch far from the command (a few frames ago) = arm pushed.
  double arm_delay_s;     // joint controller lag: compare with the command this old
  int arm_window_frames;  // mean error over this many frames
  double arm_error_threshold_rad;
  double arm_min_stiffness;      // a limp arm is never "pushed"
  double arm_command_timeout_s;  // no command this long: no arm contact
  double arm_x_m;                // obstacle ahead (+, arm pushed back) or behind (-) ...
  double arm_y_m;                // ... beside the left (+) or right (-) shoulder
  double arm_sigma_m;
};

// Keys (config/obstacle_model.yaml: tracking.*, velocity.*, vision.*, sonar.*, bumper.*, arm.*),
// limits, units and meaning of Params.
const runtime::ParamTable<Params>& params_table();

// Throws std::invalid_argument naming the key when a value is outside params_table()'s limits.
void validate(const Params& p);

struct Measurement {
  Eigen::Vector2d position{0, 0};  // robot-relative, m
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity() * 0.01;
  uint8_t source = 0;
};

struct Track {
  uint32_t id = 0;
  Eigen::Vector4d x = Eigen::Vector4d::Zero();  // px, py, vx, vy (robot frame)
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
  uint64_t t_ns = 0;  // time x refers to
  uint64_t first_seen_ns = 0;
  uint64_t last_seen_ns = 0;
  std::array<uint64_t, 4> source_seen_ns{};  // per source bit: last time that source saw it
  int updates = 0;

  Eigen::Vector2d position() const { return x.head<2>(); }
  Eigen::Vector2d velocity() const { return x.tail<2>(); }
  Eigen::Matrix2d position_covariance() const { return P.topLeftCorner<2, 2>(); }
  bool velocity_valid(const Params& p) const;
  // Sources that saw it within forget_after_s of `now`.
  uint8_t sources(uint64_t now_ns, const Params& p) const;
};

// Measurement models (covariances in the robot frame).
Measurement vision_measurement(const Eigen::Vector2d& foot, const Params& p);
Measurement sonar_measurement(const Eigen::Vector2d& center, const Eigen::Matrix2d& covariance, const Params& p);

// Foot bumper contact (LoLA touch order: LFoot_Bumper_Left/Right, RFoot_Bumper_Left/Right).
class BumperContact {
public:
  explicit BumperContact(const Params& p) : p_(p) {}
  // One sensor frame's four bumper values; returns the measurements of the feet pressed long
  // enough (0, 1 or 2 written to out).
  int update(float l_left, float l_right, float r_left, float r_right, std::array<Measurement, 2>& out);

private:
  Params p_;
  std::array<int, 2> frames_{};  // consecutive pressed frames, left and right foot
};

// Arm contact: the commanded vs the measured shoulder pitch (paper §2 "with its arms", [1]).
class ArmContact {
public:
  explicit ArmContact(const Params& p);
  // A joint command's shoulder pitch targets and stiffness (left, right).
  void command(uint64_t t_ns, double l_pitch, double r_pitch, double l_stiffness, double r_stiffness);
  // A sensor frame's measured shoulder pitch; returns the measurements of the arms in contact.
  int update(uint64_t t_ns, double l_pitch, double r_pitch, std::array<Measurement, 2>& out);
  double mean_error(int side) const { return mean_[static_cast<size_t>(side)]; }

private:
  struct Cmd {
    uint64_t t_ns = 0;
    double pitch[2] = {0, 0};
    double stiffness[2] = {0, 0};
  };
  const Cmd* command_at(uint64_t t_ns) const;
  Params p_;
  std::array<Cmd, 64> cmds_{};  // ring, ~0.75 s at 83 Hz
  size_t cmd_next_ = 0, cmd_count_ = 0;
  std::array<std::array<double, 64>, 2> err_{};  // ring of the last arm_window_frames errors
  std::array<int, 2> err_count_{};
  std::array<size_t, 2> err_next_{};
  std::array<double, 2> mean_{};
};

class ObstacleModel {
public:
  static constexpr size_t max_tracks = 32;  // nao::ObstacleModel bound

  explicit ObstacleModel(const Params& p);

  // Accumulated odometry pose: the model moves every track by the change since the last call.
  void odometry(const geometry::Pose2& pose);
  // One measurement at time t (robot clock): joins the nearest track within the association
  // distance, else starts a track.
  void add(uint64_t t_ns, const Measurement& m);
  // Several measurements of one sensor reading: each joins a different track (two robots seen
  // in one image stay two tracks even when close).
  void add_all(uint64_t t_ns, std::span<const Measurement> ms);
  // Predicts to t, merges close tracks, forgets old or uncertain ones.
  void update(uint64_t t_ns);
  void clear() { tracks_.clear(); }

  std::span<const Track> tracks() const { return {tracks_.data(), tracks_.size()}; }
  const Params& params() const { return p_; }
  uint64_t latest_ns() const { return latest_ns_; }

private:
  void predict(Track& t, uint64_t t_ns) const;
  void correct(Track& t, uint64_t t_ns, const Measurement& m);
  int nearest(const Eigen::Vector2d& z, uint64_t used_mask) const;
  int start_track(uint64_t t_ns, const Measurement& m);

  Params p_;
  std::vector<Track> tracks_;
  uint32_t next_id_ = 1;
  geometry::Pose2 last_odometry_;
  bool have_odometry_ = false;
  uint64_t latest_ns_ = 0;
};

}  // namespace naostack::obstacle_model
