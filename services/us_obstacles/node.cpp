#include "services/us_obstacles/node.hpp"

#include <cmath>

#include "hal_nao/lola_layout.hpp"

namespace naostack::us_obstacles {

const runtime::ParamTable<NodeParams>& node_table()
{
  using runtime::in;
  static const auto t =
      runtime::ParamTable<NodeParams>()
          .nested("", &NodeParams::grid, config_table())
          .number("sonar.frames_per_measurement", &NodeParams::frames_per_measurement, in(1, 100), "frames",
                  "one sonar measurement entered every this many nao/sensors frames (LoLA repeats a value ~8x)")
          .number("snapshot_period_ms", &NodeParams::snapshot_period_ms, in(0, 60000), "ms",
                  "grid snapshot in nao/us_obstacles this often for the monitor; 0: none")
          .rule("snapshot_period_ms", [](const NodeParams& p) {
            return p.snapshot_period_ms == 0 || p.grid.cells * p.grid.cells <= 6400
                       ? ""
                       : "a snapshot of " + std::to_string(p.grid.cells) +
                             "^2 cells exceeds nao::UsObstacles.grid (6400); set 0 or fewer grid.cells";
          });
  return t;
}

UsObstaclesNode::UsObstaclesNode(runtime::NodeContext& ctx)
    : Node(ctx), p_(declare(node_table())), model_(p_.grid), pub_(publish(topics::us_obstacles))
{
  snapshot_period_ns_ = static_cast<uint64_t>(p_.snapshot_period_ms) * 1'000'000ull;
  const int cells = model_.grid().cells();

  // Preallocated once: the handler then neither allocates nor blocks.
  msg_.obstacles().reserve(kMaxObstacles);
  msg_.grid().reserve(static_cast<size_t>(cells) * cells);
  msg_.grid_cells(static_cast<uint16_t>(cells));
  msg_.cell_size_m(static_cast<float>(model_.grid().cell_size_m()));
  errors_.reserve(256);

  subscribe(topics::sensors, [this](const nao::SensorFrame& s) { on_sensors(s); });
  subscribe(topics::odometry, [this](const nao::Odometry& o) {
    model_.set_odometry({o.pose().x_m(), o.pose().y_m(), o.pose().theta_rad()});
  });
  // Penalties clear the grid (§2.1): those of the robot's own number (its identity).
  follow_identity();
  subscribe(topics::game_state, [this](const nao::GameState& g) { on_game_state(g); });
}

void UsObstaclesNode::on_game_state(const nao::GameState& g)
{
  const int team = identity().team_number;
  const int player = identity().player_number;
  if (team == 0 || player < 1 || player > 20) return;
  for (const auto& t : g.teams()) {
    if (t.team_number() != team) continue;
    model_.set_penalized(t.players()[static_cast<size_t>(player - 1)].penalty() != 0);
    return;
  }
}

void UsObstaclesNode::on_sensors(const nao::SensorFrame& s)
{
  if (frames_++ % static_cast<uint64_t>(p_.frames_per_measurement) != 0) return;
  // The posture the sonar measured in: torso angles (tilt limit, floor distance) and shoulders
  // (own arms in front).
  Posture posture;
  posture.angle_x_rad = s.angles_rad()[0];
  posture.angle_y_rad = s.angles_rad()[1];
  posture.shoulder_pitch_rad = {s.position_rad()[lola::LShoulderPitch], s.position_rad()[lola::RShoulderPitch]};
  posture.shoulder_roll_rad = {s.position_rad()[lola::LShoulderRoll], s.position_rad()[lola::RShoulderRoll]};
  model_.set_posture(posture);
  const uint64_t tilted_before = model_.tilted();
  std::array<Measurement, 2> m{};
  for (size_t i = 0; i < 2; ++i) {
    m[i].pair = i == 0 ? Pair::LeftToLeft : Pair::RightToRight;
    m[i].echo_count = 1;
    m[i].echoes_m[0] = s.sonar_m()[i];
  }
  const uint64_t stamp = s.header().stamp_ns();
  errors_.clear();
  const auto obstacles = model_.update(stamp, m, &errors_);
  if (!errors_.empty()) {
    diag(runtime::Severity::warning, "sonar", [&] {
      return "nao/sensors sonar_m (seq " + std::to_string(s.header().seq()) + ", left " +
             std::to_string(s.sonar_m()[0]) + ", right " + std::to_string(s.sonar_m()[1]) +
             ") skipped: " + errors_.substr(0, errors_.size() - 1);  // without its last newline
    });
  }

  if (model_.tilted() != tilted_before) {
    diag(runtime::Severity::info, "tilted", [&] {
      return "torso tilted " + std::to_string(torso_tilt_rad(posture.angle_x_rad, posture.angle_y_rad)) +
             " rad (max_tilt_rad " + std::to_string(p_.grid.max_tilt_rad) + "): sonar not entered, " +
             std::to_string(model_.tilted()) + " measurements so far";
    });
  }
  msg_.header().stamp_ns(stamp);
  auto& out = msg_.obstacles();
  out.clear();
  for (const auto& o : obstacles) {
    nao::UsObstacle u;
    u.center_m().x(static_cast<float>(o.x_m));
    u.center_m().y(static_cast<float>(o.y_m));
    u.covariance().xx(static_cast<float>(o.cov_xx));
    u.covariance().xy(static_cast<float>(o.cov_xy));
    u.covariance().yy(static_cast<float>(o.cov_yy));
    u.cells(static_cast<uint16_t>(std::min(o.cells, 65535)));
    out.push_back(u);
  }
  const Pose2 r = model_.grid().robot_in_grid();
  msg_.grid_pose().x_m(static_cast<float>(r.x_m));
  msg_.grid_pose().y_m(static_cast<float>(r.y_m));
  msg_.grid_pose().theta_rad(static_cast<float>(r.theta_rad));
  auto& grid = msg_.grid();
  if (snapshot_period_ns_ > 0 &&
      (last_snapshot_ns_ == 0 || stamp - last_snapshot_ns_ >= snapshot_period_ns_ || stamp < last_snapshot_ns_)) {
    last_snapshot_ns_ = stamp;
    grid.resize(static_cast<size_t>(msg_.grid_cells()) * msg_.grid_cells());
    model_.grid().snapshot(grid.data(), grid.size());
  } else {
    grid.clear();
  }
  pub_.publish(msg_);
}

}  // namespace naostack::us_obstacles
