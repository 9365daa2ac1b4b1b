// The simulated world: an SPL field (DESIGN.md §6 dimensions), an optional neighbouring field,
// other robots, a ball, boards and a crowd around the carpet, and our robot following a path with
// head motion. Everything is a function of the scenario and time t, so a run is reproducible
// (seeded noise). Plain C++ (Eigen, yaml-cpp); no DDS: perception evaluation tools use it offline.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "services/common/geometry/geometry.hpp"
#include "services/runtime/param_table.hpp"

namespace naostack::sim {

using geometry::Pose2;

// "config/scenarios/x.yaml: robots[2].path[0]: missing key 't'"
class ScenarioError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// A colour in YCbCr (BT.601, full range) as the camera delivers it.
struct Yuv {
  uint8_t y = 0, u = 128, v = 128;
};
Yuv yuv_from_rgb(int r, int g, int b);
// The venue's people (RGB): shirts and skin tones, for the crowd on the walls and the people
// standing beyond the border.
const std::array<std::array<int, 3>, 8>& shirt_colours();
const std::array<std::array<int, 3>, 3>& skin_colours();

// SPL field dimensions (DESIGN.md §6), metres.
struct FieldDims {
  double length = 9.0;  // inside the lines, x
  double width = 6.0;   // inside the lines, y
  double border = 0.7;  // carpet beyond the lines
  double line_width = 0.05;
  double centre_circle_diameter = 1.5;
  double penalty_area_length = 1.65;
  double penalty_area_width = 4.0;
  double goal_area_length = 0.6;
  double goal_area_width = 2.2;
  double penalty_mark_distance = 1.3;  // from the goal line
  double goal_width = 1.5;             // inside the posts
  double goal_height = 0.8;
  double goal_post_diameter = 0.1;
  double goal_depth = 0.5;
  double carpet_half_length() const { return length / 2 + border; }
  double carpet_half_width() const { return width / 2 + border; }
};

// A field placed in the world: its centre and heading in world coordinates (the own field's centre
// is the world origin, x towards the opponent goal).
struct FieldPlacement {
  Pose2 pose;
  FieldDims dims;
  bool inside_carpet(const Eigen::Vector2d& world) const;
};

// Piecewise-linear path over time; holds the last pose (or loops).
struct Keyframe {
  double t = 0;
  Pose2 pose;
};
struct Path {
  std::vector<Keyframe> keys;
  bool loop = false;
  Pose2 at(double t) const;
  // Speed in the moving frame (x forward, y left, rad/s), by finite difference.
  Pose2 velocity(double t) const;
};

enum class ArmPosture : uint8_t { Down, Forward, Back, Wide };
// How another robot stands: walking swings its legs and arms (look.robots: nao); fallen robots lie
// on their front, back or side, centred on their position.
enum class RobotPose : uint8_t { Standing, Walking, FallenFront, FallenBack, FallenSide };

struct RobotSpec {
  uint32_t id = 0;
  Path path;
  Yuv jersey;
  ArmPosture arms = ArmPosture::Down;
  bool posture_given = false;  // otherwise walking while its path moves, else standing
  RobotPose posture = RobotPose::Standing;
};

// A fall of our robot: from t on, the torso tips over in duration_s to lie on its front (forward),
// back, left or right side (LoLA torso angle Y +-pi/2 or X -+pi/2).
struct Fall {
  bool enabled = false;
  double t = 0;
  char direction = 'f';  // f, b, l, r
  double duration_s = 0.8;
};

// Head motion of our robot: yaw sweep and pitch (HeadPitch positive looks down).
struct HeadMotion {
  double yaw_offset_rad = 0, yaw_amplitude_rad = 0, yaw_period_s = 4;
  double pitch_rad = 0, pitch_amplitude_rad = 0, pitch_period_s = 3;
};

struct Board {
  Pose2 pose;  // centre on the ground, theta = direction of its face normal
  double width = 2.0, height = 0.5, elevation = 0.0;
  Yuv colour;
};

struct Lighting {
  double brightness = 1.0;  // luma gain
  double variation = 0.0;   // relative amplitude of the slow brightness change
  double period_s = 10.0;
  double noise_sigma = 2.0;                         // sensor noise, luma DN
  double white_balance_u = 0, white_balance_v = 0;  // chroma offset (colour temperature)
};

// A patch of sunlight on the floor (through a window): a rectangle, brighter by gain.
struct SunPatch {
  Pose2 pose;  // centre, theta = direction of its length
  double length = 2.0, width = 1.0, gain = 0.6;
};

// The scenario's `look:` (sim/README.md): what the renderer draws beyond the classic look (box
// robots in flat colours, a flat carpet under even light). Absent: the classic look, byte for byte.
struct Look {
  bool enabled = false;
  bool nao_robots = false;                                    // NAO silhouettes (else boxes)
  double stripe_m = 0, stripe_contrast = 0, texture = 0;      // mowing stripes, carpet texture
  double line_wear = 0;                                       // 0..1: share of worn line
  double light_azimuth_rad = 0.8, light_elevation_rad = 1.0;  // key light (hall lamps or sun)
  double shadow_strength = 0;                                 // 0..1: luma lost in a shadow
  double self_shadow = 0;                                     // 0..1: robots' own shading
  std::vector<SunPatch> sun;
  double exposure_drift = 0, exposure_period_s = 7;             // relative gain amplitude
  double white_balance_drift = 0, white_balance_period_s = 11;  // chroma amplitude, DN
  double jpeg_step = 0;                                         // 8x8 block DC step, DN
  bool walls_set = false;
  Yuv walls;
  int people = 0;          // standing beyond the carpet's border
  bool furniture = false;  // tables, chairs, a laptop desk beyond the border
};

struct NeighbourField {
  bool enabled = false;
  char side = 'l';     // l (+y), r (-y), f (+x), b (-x) of the own field
  double gap_m = 3.0;  // between the two carpets
  bool barrier = false;
  double barrier_height_m = 0.3;
};

struct Scenario {
  std::string name;
  std::string file;
  uint64_t seed = 1;
  double duration_s = 30;
  FieldDims field;
  NeighbourField neighbour;
  double venue_margin_m = 4.0;  // floor beyond the carpets up to the walls
  double venue_height_m = 5.0;
  bool crowd = true;
  Lighting lighting;
  bool motion_blur = false;
  double exposure_s = 0.01;  // for motion blur
  Path robot_path;
  HeadMotion head;
  double sway_rad = 0.0;               // torso roll amplitude while walking
  double pitch_rad = 0.0;              // torso pitch (LoLA angle Y, forward positive) standing and walking
  double pitch_sway_rad = 0.0;         // torso pitch amplitude at 2 Hz while walking
  ArmPosture arms = ArmPosture::Down;  // our robot's arms (joint angles, the sonar's own-arm echoes)
  Fall fall;
  std::vector<RobotSpec> robots;
  Path ball_path;
  std::vector<Board> boards;
  Look look;
};

// Reads a scenario file; throws ScenarioError naming the file and key on any problem (missing
// keys, wrong types, unknown keys).
Scenario load_scenario(const std::filesystem::path& file);
Scenario parse_scenario(const std::string& yaml, const std::string& origin);

// An obstacle robot at one time.
struct ObstacleState {
  uint32_t id = 0;
  Pose2 pose;  // world
  ArmPosture arms = ArmPosture::Down;
  Yuv jersey;
  RobotPose posture = RobotPose::Standing;
  double step_phase = 0;  // walking: rad, legs and arms swing with its sine
};

// The world at time t. Fill one with World::at(t, state): no allocation after the first call.
struct WorldState {
  double t = 0;
  Pose2 robot;           // our robot, world frame
  Pose2 robot_velocity;  // robot frame
  geometry::JointAngles joints{};
  double torso_angle_x = 0, torso_angle_y = 0;
  double head_yaw_rate = 0;  // rad/s
  std::vector<ObstacleState> obstacles;
  Eigen::Vector2d ball{0, 0};
  double brightness = 1.0;
  double white_balance_u = 0, white_balance_v = 0;  // chroma offsets, DN (lighting + drift)
};

// An oriented box, a sphere or an oriented ellipsoid: what the renderer draws.
struct Solid {
  enum Kind : uint8_t { Box, Sphere, Ellipsoid } kind = Box;
  Eigen::Vector3d centre{0, 0, 0};                    // world
  Eigen::Vector3d half{0, 0, 0};                      // half extents / semi-axes (sphere: half.x = radius)
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();  // solid frame to world
  Yuv colour;
  int32_t obstacle = -1;      // index into WorldState::obstacles, or -1
  uint8_t pattern = 0;        // 1: ball patches
  bool casts_shadow = false;  // onto the floor (look.light.shadows); static unless a robot's or the ball
  // Self-shadow: solids [casters, casters + n_casters) of the same body may shade this one.
  int32_t casters = -1;
  uint8_t n_casters = 0;
};

// Sonar cone (DESIGN.md §6, B-Human 2013): position on the torso, heading, opening angle.
struct SonarCone {
  double x_m, y_m, heading_rad, opening_rad;
};
// Floor echoes: the floor returns an echo from the direction edge_rad below the cone axis (the
// cone's lower edge as far as the floor is concerned), at the slant distance where that direction
// meets the floor; it depends on the sonar's height and the torso pitch and roll.
struct SonarFloor {
  double probability;    // per measurement, when no nearer echo, upright
  double certain_rad;    // from this depression below horizontal on, the floor always echoes
  double edge_rad;       // below the cone axis
  double noise_sigma_m;  // range spread of the floor echo
  double max_range_m;    // farther floor hits return nothing
};
// The simulated sonar as a NAO V6 behaves through LoLA; its values are config/sim.yaml's sonar.*
// (read through sonar_table() by the sim node, naostack-eval-us and the tests, sim_sonar()).
struct SonarConfig {
  SonarCone left, right;
  double min_m, max_m, noise_sigma_m;
  double z_m;                    // cone origins above the torso origin
  double tilt_rad;               // cone axes below the torso's x-y plane
  double vertical_opening_rad;   // full vertical opening (which obstacles and own arms are heard)
  int update_frames;             // one measurement every this many LoLA frames, repeated in between
  double dropout_probability;    // no echo at all: the no-echo value max_m
  double crosstalk_probability;  // a receiver hears the other transmitter's echo
  double arm_probability;        // an own arm inside a cone echoes
  SonarFloor floor;
};
// Where a sonar value came from (tests and evaluation; LoLA only gives the distance).
enum class EchoSource : uint8_t { None, Obstacle, Floor, Arm, Crosstalk, Dropout };
struct SonarEcho {
  float distance_m = 0;
  EchoSource source = EchoSource::None;
};
// Keys (under sonar. in config/sim.yaml), limits, units and meaning of SonarConfig.
const runtime::ParamTable<SonarConfig>& sonar_table();
// sonar.* of <config_dir>/sim.yaml through sonar_table().
SonarConfig sim_sonar(const std::filesystem::path& config_dir);

class World {
public:
  explicit World(Scenario scenario);
  const Scenario& scenario() const { return scenario_; }
  const FieldPlacement& own_field() const { return own_; }
  const std::vector<FieldPlacement>& fields() const { return fields_; }
  // Walls of the venue: |x| <= room_half.x(), |y - room_centre_y| ...: an axis-aligned box.
  Eigen::Vector2d room_min() const { return room_min_; }
  Eigen::Vector2d room_max() const { return room_max_; }

  void at(double t, WorldState& out) const;
  // Solids at state (goals, boards, barrier, robots, ball) into out (cleared, capacity reused).
  void solids(const WorldState& s, std::vector<Solid>& out) const;
  // Camera matrix of our robot (relative to the ground under it) from the state's joints/torso.
  geometry::CameraMatrix camera_matrix(const WorldState& s, geometry::CameraId cam,
                                       const geometry::Intrinsics& intr = geometry::Intrinsics::nao_v6()) const;
  // Camera pose in world coordinates.
  static Eigen::Isometry3d camera_to_world(const WorldState& s, const geometry::CameraMatrix& cm);
  // Sonar distances (left, right) in m from the same world, the first echo of each receiver as
  // LoLA gives it on a NAO V6: the nearest of the robots and goal posts inside the cone, the floor
  // (torso pitch and roll), the own arms, the other transmitter's echo (cross-talk); dropouts
  // read max_m; min..max; seeded noise and events per sample index (the LoLA frame).
  std::array<float, 2> sonar(const WorldState& s, uint64_t sample, const SonarConfig& cfg) const;
  // The same with each value's source.
  std::array<SonarEcho, 2> sonar_echoes(const WorldState& s, uint64_t sample, const SonarConfig& cfg) const;

  // Ground label map (1 cm cells over the venue floor), used by the renderer.
  enum Label : uint8_t { Floor = 0, Carpet, Line, NeighbourCarpet, NeighbourLine };
  Label label_at(const Eigen::Vector2d& world) const;
  const std::vector<uint8_t>& labels() const { return labels_; }
  int label_cols() const { return cols_; }
  int label_rows() const { return rows_; }
  double label_res() const { return res_; }

  static Eigen::Vector3d robot_size() { return {0.16, 0.31, 0.574}; }  // NAO footprint and height
  static constexpr double kRobotRadius = 0.15;                         // sonar / GT footprint

  // People beyond the border (look.people), seeded: where they stand and how they look.
  struct Person {
    Pose2 pose;  // facing the field
    double height_m = 1.75;
    Yuv shirt, trousers, skin;
  };
  const std::vector<Person>& people() const { return people_; }

private:
  void build_labels();
  void place_people();
  void add_nao(const ObstacleState& o, int32_t index, std::vector<Solid>& out) const;
  void add_person(const Person& p, std::vector<Solid>& out) const;
  void add_furniture(std::vector<Solid>& out) const;
  std::vector<Person> people_;
  Scenario scenario_;
  FieldPlacement own_;
  std::vector<FieldPlacement> fields_;  // own first
  Eigen::Vector2d room_min_, room_max_;
  std::vector<uint8_t> labels_;
  int cols_ = 0, rows_ = 0;
  double res_ = 0.01;
};

// Deterministic noise (splitmix64): same seed and index, same value.
uint64_t hash64(uint64_t x);
double hash_uniform(uint64_t seed, uint64_t index);  // [0, 1)
double hash_gauss(uint64_t seed, uint64_t index);    // N(0, 1)

}  // namespace naostack::sim
