#include "services/us_obstacles/node.hpp"

#include <cmath>
#include <iostream>

namespace naostack::us_obstacles {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

}  // namespace

Config config_from_params(const runtime::Params& p)
{
  Config c;
  c.cells = p.get<int>("grid.cells");
  c.size_m = p.get<double>("grid.size_m");
  c.history = p.get<int>("history");
  c.occupied_threshold = p.get<int>("occupied_threshold");
  c.max_distance_m = p.get<double>("max_distance_m");
  c.min_distance_m = p.get<double>("min_distance_m");
  c.arc_thickness_m = p.get<double>("arc_thickness_m");
  c.forget_period_s = p.get<double>("forget_period_s");
  c.further_echoes_occupied = p.get<bool>("further_echoes_occupied");
  c.min_cluster_cells = p.get<int>("min_cluster_cells");
  c.centre_depth_m = p.get<double>("centre_depth_m");
  for (size_t i = 0; i < kPairs; ++i) {
    const std::string k = std::string("cones.") + pair_name(static_cast<Pair>(i)) + ".";
    c.cones[i] = {p.get<double>(k + "x_m"), p.get<double>(k + "y_m"), p.get<double>(k + "angle_deg") * kDeg,
                  p.get<double>(k + "opening_deg") * kDeg};
  }
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    // "us_obstacles config: history must be in 1..16, is 17": the first word after the colon is
    // the key (grid.cells, cones.<pair>.opening_deg, ...).
    std::string what = e.what();
    const auto colon = what.find(": ");
    std::string key = colon == std::string::npos ? "" : what.substr(colon + 2);
    key = key.substr(0, key.find_first_of(" :"));
    throw runtime::ParamError(p.origin(), key, what);
  }
  return c;
}

UsObstaclesNode::UsObstaclesNode(runtime::NodeContext& ctx)
    : Node(ctx), model_(config_from_params(params())), pub_(publish<nao::UsObstacles>(topics::us_obstacles))
{
  frames_per_measurement_ = param<int>("sonar.frames_per_measurement");
  if (frames_per_measurement_ < 1 || frames_per_measurement_ > 100) {
    throw runtime::ParamError(params().origin(), "sonar.frames_per_measurement",
                              "expected 1..100, got " + std::to_string(frames_per_measurement_));
  }
  const int snapshot_ms = param<int>("snapshot_period_ms");
  if (snapshot_ms < 0) {
    throw runtime::ParamError(params().origin(), "snapshot_period_ms", "expected >= 0 (0: no snapshot)");
  }
  const int cells = model_.grid().cells();
  if (snapshot_ms > 0 && cells * cells > 6400) {
    throw runtime::ParamError(params().origin(), "snapshot_period_ms",
                              "a snapshot of " + std::to_string(cells) +
                                  "^2 cells exceeds nao::UsObstacles.grid (6400)");
  }
  snapshot_period_ns_ = static_cast<uint64_t>(snapshot_ms) * 1'000'000ull;
  team_number_ = param<int>("game.team_number");
  player_number_ = param<int>("game.player_number");
  if (team_number_ < 0 || team_number_ > 255 || player_number_ < 0 || player_number_ > 20) {
    throw runtime::ParamError(params().origin(), "game.player_number",
                              "team 0..255 and player 0..20, got " + std::to_string(team_number_) + "/" +
                                  std::to_string(player_number_));
  }

  // Preallocated once: the handler then neither allocates nor blocks.
  msg_.obstacles().reserve(kMaxObstacles);
  msg_.grid().reserve(static_cast<size_t>(cells) * cells);
  msg_.grid_cells(static_cast<uint16_t>(cells));
  msg_.cell_size_m(static_cast<float>(model_.grid().cell_size_m()));
  errors_.reserve(256);

  subscribe<nao::SensorFrame>(topics::sensors, [this](const nao::SensorFrame& s) { on_sensors(s); });
  subscribe<nao::Odometry>(topics::odometry, [this](const nao::Odometry& o) {
    model_.set_odometry({o.pose().x_m(), o.pose().y_m(), o.pose().theta_rad()});
  });
  if (team_number_ != 0) {
    subscribe<nao::GameState>(topics::game_state, [this](const nao::GameState& g) { on_game_state(g); });
  }
}

void UsObstaclesNode::on_game_state(const nao::GameState& g)
{
  if (player_number_ < 1) return;
  for (const auto& team : g.teams()) {
    if (team.team_number() != team_number_) continue;
    model_.set_penalized(team.players()[static_cast<size_t>(player_number_ - 1)].penalty() != 0);
    return;
  }
}

void UsObstaclesNode::on_sensors(const nao::SensorFrame& s)
{
  if (frames_++ % static_cast<uint64_t>(frames_per_measurement_) != 0) return;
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
    const uint64_t now = runtime::now_ns();
    if (now - last_error_log_ns_ > 1'000'000'000ull) {  // at most one line a second
      last_error_log_ns_ = now;
      std::cerr << "us_obstacles: nao/sensors sonar_m (seq " << s.header().seq() << ", left " << s.sonar_m()[0]
                << ", right " << s.sonar_m()[1] << ") skipped: " << errors_;
    }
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
