// The ultrasound obstacle grid of B-Human 2013 (paper §2.1), plain C++ without DDS.
//
// A robot-centred grid of N x N cells (80 x 80, about 2.7 m). The grid is aligned with the
// odometry frame and follows the robot in whole cells; it is never rotated, the robot's rotation
// relative to the grid is kept instead. Every cell is a ring buffer of its last 16 measurements
// (free / occupied); a cell belongs to an obstacle when at least 10 of them say occupied.
// Measurements are 2-D cones (90 deg) of one transmitter/receiver pair; occupied cells are
// clustered and each cluster becomes an obstacle at the mean of its cells weighted by how often
// each was measured as occupied.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "services/runtime/param_table.hpp"

namespace naostack::us_obstacles {

// The four transmitter/receiver pairs of the paper's NAO (§2.1). LoLA on a NAO V6 measures
// left-to-left and right-to-right only; the model takes whatever a source gives.
enum class Pair : uint8_t { LeftToLeft = 0, RightToRight = 1, LeftToRight = 2, RightToLeft = 3 };
inline constexpr size_t kPairs = 4;
inline constexpr size_t kMaxEchoes = 10;     // the V4 sonar reports up to 10 echoes per measurement
inline constexpr size_t kMaxHistory = 16;    // bits of a cell's ring buffer
inline constexpr size_t kMaxObstacles = 32;  // nao::MAX_OBSTACLES

struct Pose2 {
  double x_m = 0;
  double y_m = 0;
  double theta_rad = 0;
};

// A measuring cone in the robot frame: origin between transmitter and receiver, axis angle,
// full opening angle.
struct Cone {
  double x_m;
  double y_m;
  double angle_rad;
  double opening_rad;
};

// The grid's parameters; their keys, limits, units and meaning are config_table(), their values
// config/us_obstacles.yaml (the paper's: 80 x 80 cells over 2.7 m, 16 entries, threshold 10).
struct Config {
  int cells;                     // grid cells per side
  double size_m;                 // grid side length
  int history;                   // measurements kept per cell
  int occupied_threshold;        // occupied when at least this many say so
  double max_distance_m;         // measurements capped here
  double min_distance_m;         // at or below: a "close" measurement
  double arc_thickness_m;        // occupied arc at the measured distance
  double forget_period_s;        // a free pass over every cell this often
  bool further_echoes_occupied;  // later echoes occupy too (else they only free up to themselves)
  int min_cluster_cells;         // smaller clusters are not reported
  double merge_distance_m;       // clusters with centres nearer than this are one obstacle (0: never)
  // An echo's arc marks only the cells within this many occupied entries of its best-supported
  // cell (arcs intersect down to the obstacle); -1: the whole arc, as §2.1.
  int arc_narrowing_slack;
  // The sonar hears the front of an obstacle, and the weighted centre of its cells lies half an
  // arc behind that front; consumers want the obstacle's centre. The reported centre is moved
  // back by centre_depth_m - arc_thickness_m / 2 along its direction (no move when the depth is
  // half the arc: the paper's plain weighted mean; B-Human 2013 moves its centres back as well).
  double centre_depth_m;
  std::array<Cone, kPairs> cones;  // indexed by Pair
  // §2.1 models in 2-D because the torso is upright whenever the sonar is relied on: above this
  // tilt of the torso from vertical (a fall, getting up) nothing is entered.
  double max_tilt_rad;
  // Floor echoes: a cone's lower edge meets the floor at a slant distance that shrinks as the
  // torso pitches forward (or rolls to that side). Echoes from there on are entered as "nothing
  // up to the floor" instead of as obstacles.
  double floor_sonar_height_m;  // sonar above the floor, upright
  double floor_depression_rad;  // the direction below horizontal the floor echoes from, upright
  double floor_margin_m;        // echoes this much before the expected floor count as floor too
  // Own arms held in front are heard by the cones; near echoes then are the arm, not an obstacle.
  double arm_max_shoulder_pitch_rad;  // an arm is in front below this shoulder pitch ...
  double arm_max_shoulder_roll_rad;   // ... and within this shoulder roll
  double arm_echo_within_m;           // echoes nearer than this are ignored while an arm is in front

  // Throws std::invalid_argument naming the key when a value is outside config_table()'s limits.
  void validate() const;
};

// Keys, limits, units and meaning of Config (config/us_obstacles.yaml, naostack-node --describe).
const runtime::ParamTable<Config>& config_table();

// One measurement of one transmitter/receiver pair: echo distances in metres, nearest first.
// A distance at or above max_distance_m means "nothing within range".
struct Measurement {
  Pair pair = Pair::LeftToLeft;
  uint8_t echo_count = 0;
  std::array<float, kMaxEchoes> echoes_m{};
  // > 0: the measurement says nothing beyond this distance (the floor's echo, UsObstacleModel::
  // gate()); "no echo" then frees the cone up to here only. 0: up to max_distance_m.
  float range_m = 0;
};

// What the body does while a measurement is taken (nao/sensors: LoLA Angles and joint positions).
struct Posture {
  double angle_x_rad = 0;                              // torso roll, LoLA Angles[0]
  double angle_y_rad = 0;                              // torso pitch (forward positive), LoLA Angles[1]
  std::array<double, 2> shoulder_pitch_rad{1.5, 1.5};  // left, right
  std::array<double, 2> shoulder_roll_rad{0.15, -0.15};
};
// Torso tilt from vertical (rad) for LoLA's torso angles; NaN when they are not finite.
double torso_tilt_rad(double angle_x_rad, double angle_y_rad);
// Expected slant distance of the floor echo of a cone (axis angle_rad in the robot frame) at a
// posture, or +inf when its lower edge does not meet the floor (leaning back).
double expected_floor_m(const Config& c, double cone_angle_rad, const Posture& p);
// Whether an arm is held where the cones hear it (left: 0, right: 1).
bool arm_in_front(const Config& c, const Posture& p, int side);

struct Cell {
  uint16_t history = 0;  // bit 0 newest; 1 = occupied
  uint8_t count = 0;     // occupied entries in history
};

struct Obstacle {
  double x_m = 0;  // robot-relative centre
  double y_m = 0;
  double cov_xx = 0, cov_xy = 0, cov_yy = 0;  // m^2
  int cells = 0;
  int weight = 0;  // sum of the cells' occupied counts
};

// The grid and its update rules. Cell coordinates (gx, gy) are relative to the centre cell,
// gx, gy in [-cells/2, cells/2 - 1], axes along the odometry frame's x and y; the centre of cell
// (gx, gy) is at (gx, gy) * cell_size_m from the grid origin.
class UsGrid {
public:
  explicit UsGrid(const Config& config);

  const Config& config() const { return config_; }
  int cells() const { return n_; }
  double cell_size_m() const { return cell_m_; }

  // Follows the robot to odometry pose `odom`: the grid moves by whole cells (cells that enter
  // are empty), never rotates. The first call only places the grid.
  void move_to(const Pose2& odom);
  // The robot's pose relative to the grid origin (|x|, |y| <= half a cell).
  Pose2 robot_in_grid() const { return robot_; }

  // Enters one measurement with the current pose (§2.1 close / normal measurements, echoes).
  // Throws std::invalid_argument for echoes that are not finite, not positive, not ascending or
  // more than kMaxEchoes; the grid is then unchanged.
  void add(const Measurement& m);
  // Why `m` would be rejected by add(), or nullptr when it is valid.
  const char* check(const Measurement& m) const;
  // §2.1 forgetting: one free entry in every cell.
  void forget();
  void clear();

  const Cell& cell(int gx, int gy) const { return cells_[index(gx, gy)]; }
  bool occupied(int gx, int gy) const { return cell(gx, gy).count >= config_.occupied_threshold; }
  // Cell (gx, gy) of the grid that contains a robot-relative point.
  void cell_of(double x_robot_m, double y_robot_m, int& gx, int& gy) const;
  // Robot-relative centre of cell (gx, gy).
  void cell_center(int gx, int gy, double& x_robot_m, double& y_robot_m) const;

  // Clusters cells at or above the threshold (8-neighbourhood) into obstacles, largest first is
  // not guaranteed; at most kMaxObstacles (the rest counted in dropped()). No allocation.
  std::span<const Obstacle> cluster();
  size_t dropped() const { return dropped_; }

  // Occupied counts, row-major (gy then gx, both from -cells/2), for the monitor snapshot.
  void snapshot(uint8_t* out, size_t size) const;

  // Test and debugging access: pushes one entry into one cell.
  void push(int gx, int gy, bool occupied);

private:
  enum class Action : uint8_t { Free, Occupy, Support };
  struct Segment {
    double r0_sq, r1_sq;
    Action action;
  };

  size_t index(int gx, int gy) const { return row_[gy + n_ / 2] + col_[gx + n_ / 2]; }
  void update_tables();
  void push(Cell& c, bool occupied);
  // Applies the segments to the cone's cells (scan: changes nothing and returns the highest count
  // among the Occupy segments' cells); Occupy marks only cells with at least occupy_min entries.
  int apply_cone(const Cone& cone, const Segment* segs, size_t n_segs, bool scan, int occupy_min);
  void merge_near();
  void clear_column(int wx);
  void clear_row(int wy);

  Config config_;
  int n_;
  double cell_m_;
  uint16_t mask_;
  std::vector<Cell> cells_;        // torus storage, indexed by world cell mod n
  std::vector<size_t> row_, col_;  // storage offset of relative row / column (no modulo per cell)
  int occupied_cells_ = 0;         // cells at or above the threshold: clustering skips an empty grid
  bool placed_ = false;
  long origin_x_ = 0, origin_y_ = 0;  // world cell index of the grid's centre cell
  Pose2 robot_;                       // robot relative to the centre cell's centre

  // Clustering scratch, preallocated.
  std::vector<uint8_t> visited_;
  std::vector<int> stack_;
  std::array<Obstacle, kMaxObstacles> obstacles_{};
  size_t n_obstacles_ = 0;
  size_t dropped_ = 0;
};

// The grid over time: forgetting every forget_period_s, cleared and frozen while penalized.
class UsObstacleModel {
public:
  explicit UsObstacleModel(const Config& config);

  void set_odometry(const Pose2& odom);
  // The posture of the measurements that follow (floor gating, tilt limit, own arms).
  void set_posture(const Posture& p) { posture_ = p; }
  // §2.1: the grid is cleared while the robot is penalized and takes no measurements then.
  void set_penalized(bool penalized);
  bool penalized() const { return penalized_; }

  // Enters the measurements of one sonar update at `stamp_ns` (robot clock) and clusters.
  // Invalid measurements are skipped and reported in `errors` (one line each, naming the pair
  // and the value); the others are still entered.
  std::span<const Obstacle> update(uint64_t stamp_ns, std::span<const Measurement> measurements,
                                   std::string* errors = nullptr);

  const UsGrid& grid() const { return grid_; }
  UsGrid& grid() { return grid_; }
  std::span<const Obstacle> obstacles() const { return {obstacles_.data(), n_obstacles_}; }
  uint64_t forgets() const { return forgets_; }
  uint64_t invalid() const { return invalid_; }
  uint64_t tilted() const { return tilted_; }       // measurements not entered: torso beyond max_tilt_rad
  uint64_t floor_echoes() const { return floor_; }  // echoes entered as floor, not as obstacles
  uint64_t arm_echoes() const { return arm_; }      // echoes ignored as the own arm
  // Applies the posture to one valid measurement: the measurement to enter (floor echoes become
  // "free up to the floor"), or false when nothing is to be entered (own arm).
  bool gate(const Measurement& in, Measurement& out);

private:
  UsGrid grid_;
  bool penalized_ = false;
  bool started_ = false;
  uint64_t last_forget_ns_ = 0;
  uint64_t forgets_ = 0;
  uint64_t invalid_ = 0;
  uint64_t tilted_ = 0, floor_ = 0, arm_ = 0;
  Posture posture_;
  std::array<Obstacle, kMaxObstacles> obstacles_{};
  size_t n_obstacles_ = 0;
};

const char* pair_name(Pair p);

}  // namespace naostack::us_obstacles
